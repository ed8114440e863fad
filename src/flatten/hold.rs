//! [`hold_seams`]: a final pattern relaxed again with the sides of its
//! seams and darts held to their 3D lengths ([`rim`]), so they can be
//! sewn. Only then are a piece's seams known for good (a neighbour cut
//! later splits them), so it runs once the segments are final.
use std::cell::RefCell;

use super::{
    FlattenError, FlattenParams, Pattern, Prepared, REWEIGHT_RMS_COST, Reweigh, Start, arap, rim,
};
use crate::geometry::dist3;
use crate::mesh::Mesh;

/// Rounds of [`rim::Rim::aimed_past`] after each hold taken, while its
/// worst side is still off by more than half the tolerance.
const HOLD_AIM_ROUNDS: usize = 3;

/// The rounds aimed past the lengths may cost at most this many times the
/// `edge_max` of the hold they start from.
const HOLD_AIM_COST: f64 = 1.05;

/// A held pattern's `edge_max` may be at most this many times the
/// pattern's: the price of seams that match (head at 8 pieces: up to
/// 4.7×). Beyond it, a weaker hold is tried. Measured without the bound:
/// one of elephant's pieces, from the injective fallback, went from 0.78 to
/// 17.5 for seams within 0.5 %.
const HOLD_EDGE_MAX_COST: f64 = 5.0;

/// An ARAP hold whose `edge_max` misses the target by at most this factor
/// goes on in reweighted rounds ([`Reweigh::Near`]), each kept while its
/// sides stay as close to their lengths: they spread the strain the hold
/// piles on the edges next to the outline (`--max-segments 64`, area in
/// target: three_peaks 80.8 → 93.3 %, head, holes, mushroom, fandisk
/// within 0.3 points; every job's worst `edge_max` the same, also at the
/// default on the 15 shared meshes). Beyond it a piece misses by too much
/// for the rounds to bring it in, and they cost time (every hold
/// reweighted: head at 64 1.6 → 2.8 s, no piece more in target).
const HOLD_REWEIGHT_REACH: f64 = 2.0;

/// The weaker hold tried when the hold costs too much.
const HOLD_WEAKER: f64 = 0.1;

/// The stronger holds tried, in turn, while a held pattern's sides still
/// miss their lengths and each stronger one brings them closer.
const HOLD_STRONGER: [f64; 3] = [1.0, 10.0, 100.0];

/// A stronger hold may cost at most this many times the `edge_max` of the
/// one before it.
const HOLD_STEP_COST: f64 = 2.0;

/// Where the kept hold raised a pattern's `edge_max` (or the target, if
/// higher) by more than this factor, [`Hold::retry`] tries SLIM's holds.
const HOLD_RETRY_COST: f64 = 1.0;

/// The holds [`Hold::retry`] tries, each then aimed past the lengths:
/// SLIM at the hold's weight and at [`HOLD_WEAKER`], and ARAP at the
/// weaker weight (the ladder tries it only when the first hold costs too
/// much).
const HOLD_RETRIES: [(f64, Solver); 3] = [
    (1.0, Solver::Slim),
    (HOLD_WEAKER, Solver::Slim),
    (HOLD_WEAKER, Solver::ArapFirst),
];

/// `pattern` of the disk `mesh` relaxed again with the sides of its seams
/// and darts (`chains`) held to their 3D lengths by the rim term at
/// `params.seam_weight`: ARAP from the pattern, or, where that folds or
/// the pattern came from the injective fallback, SLIM from it (which
/// cannot fold an unfolded start). A held pattern is taken when it brings
/// the worst side closer to its length without adding a flaw and costs at
/// most [`HOLD_EDGE_MAX_COST`] in `edge_max` (or takes it up to `target`,
/// if that is more). A piece within the target is held like any other,
/// even where that takes it over: seams that cannot be sewn cost the job
/// its `target` verdict anyway, and the pieces counted in target are then
/// those that are flat enough with their seams matched. Measured against
/// holding such pieces only within the target (head, holes, mushroom;
/// every job's worst edge_max the same to four digits): head at
/// `max_segments` 32 from 27 of 78 seams over `seam_tolerance` (worst
/// 1.56 %) to none (0.24 %), its pieces in target 20 → 7 of 27; holes at
/// 16 from 11 of 40 (1.43 %) to none (0.41 %), 11 → 5 of 16; mushroom at
/// 64 from 20 of 74 (1.76 %) to none (0.25 %), 29 → 25 of 30; the 15
/// shared meshes at the default config unchanged. While the taken pattern's worst
/// side is still off by more than half of `tolerance`, the hold is tried
/// again stronger ([`HOLD_STRONGER`]), each taken while it brings the
/// sides closer at most [`HOLD_STEP_COST`] times the `edge_max` of the one
/// before (measured on the 15 shared meshes, default config, against one
/// hold: worst seam fandisk 3.22 → 0.17 %, elephant 2.74 → 0.23 %,
/// mannequin-devil 4.14 → 0.41 %, mushroom 0.92 → 0.24 %, man 6.95 →
/// 1.22 %; worst edge_max fandisk 0.459 → 0.430, elephant 0.895 → 0.611,
/// mannequin-devil 3.29 → 3.19, man 2.99 → 3.27, three_peaks 0.288 →
/// 0.305; without the step bound man went to 5.17). A stronger hold is
/// relaxed both from the unheld pattern and from the hold taken before
/// it, and the better taken (against the unheld start alone: worst seam
/// man 1.22 → 0.87 %, mannequin-devil 0.41 → 0.26 %; worst edge_max man
/// 3.27 → 2.94, mannequin-devil 3.19 → 2.88, three_peaks 0.305 → 0.293).
/// When the first hold costs too much, the same at a tenth of the weight,
/// once. Every hold taken whose worst side is still off by more than half
/// of `tolerance` goes on, before any stronger one, in up to
/// [`HOLD_AIM_ROUNDS`] rounds at its own weight aimed past the lengths by
/// what each side missed ([`rim::Rim::aimed_past`]), each kept while it
/// brings the sides closer within [`HOLD_AIM_COST`] of that hold's
/// `edge_max`; a stronger hold is then judged against the aimed one.
/// Against the ladder alone (15 shared meshes, default config): worst
/// seam man 0.80 → 0.32 %; worst edge_max man 5.20 → 2.97 (its piece 10
/// took 100× at 5.20 for sides 0.8 → 0.4 % off), mannequin-devil 2.876 →
/// 2.830, elephant 0.570 → 0.567, fandisk 0.460 → 0.458, three_peaks
/// 0.293 → 0.292, none higher (at `max_segments` 4, holes 0.207 → 0.211).
/// Aiming only after the ladder, man's seam reached 0.46 % with its worst
/// at 5.20; at a 1.25× bound 5.97; at 1× (no rise) man kept 0.80 %.
/// The ladder's kept hold, where still off, goes on in as many rounds
/// again from the term it ended with (man's worst disk seam 0.57 →
/// 0.26 %; the other 14 shared meshes at the default, the ladder 4..32,
/// `--max-segments 64` and the xatlas counts to 114 unchanged). Six
/// rounds for every hold instead fixed man too, but took a piece of
/// mannequin-devil at 4 from 3.26 to 3.57: the rounds at 1× came within
/// the tolerance at a higher `edge_max` than 10× reached.
/// Where the kept hold raised `edge_max` (over the pattern's, or the
/// target), SLIM's holds are tried too ([`Hold::retry`]). `None`: the
/// pattern stays as it is, as it does when every side is within half of
/// `tolerance` of its length already (both sides of a seam then agree
/// within `tolerance`; patch-01's pieces are within 1e-5, and holding them
/// cost a fifth of the job's flattening). A pattern with no chain at all
/// has its whole outline held instead, where that lowers its `edge_max`
/// ([`hold_outline`]).
///
/// All of that is done three times, side by side: holding the sides
/// alone; holding with them every outline edge no side holds (the scan's
/// free rim, [`free_rim`]) at its 3D length; and the same with every held
/// edge weighed by its relative error ([`rim::Rim::relative`]). Each is
/// measured by the sides alone, and [`Rules::better`] picks. Held with the
/// sides alone, the free rim takes up what the sides are pulled to: on a
/// sphere cap with part of its rim held, the worst edge is a free rim
/// edge at 2.3–2.6× the plain `edge_max`. On a dense scan the absolute
/// term lets short outline edges stretch most (a term per edge is cheaper
/// on a short edge at the same relative error). Measured against the
/// sides alone (each job's figures from its report): at the default
/// config ALSTOM_TEST4's worst `edge_max` 0.0751 → 0.0387, head 0.1464 →
/// 0.1375, and over the 15 shared meshes 29 pieces lower with the free
/// rim and 19 more with the relative term, none higher; at
/// `--max-segments 64` fandisk's area in target 81.2 → 94.1 %, its worst
/// 0.0583 → 0.0519, head's 0.0406 → 0.0388; head Loop-subdivided once
/// (11,672 triangles) 0.514 → 0.260, three times (186,752) 1.216 →
/// 0.528.
pub fn hold_seams(
    mesh: &Mesh,
    pattern: &Pattern,
    chains: &[rim::Chain],
    params: &FlattenParams,
    target: f64,
    tolerance: f64,
) -> Result<Option<Pattern>, FlattenError> {
    if chains.is_empty() {
        return hold_outline(mesh, pattern, params, target);
    }
    let Some((held, disk)) = sides(mesh, pattern, chains, params, tolerance)? else {
        return Ok(None);
    };
    let rules = Rules { target, tolerance };
    let hold = |term: rim::Rim| {
        let h = Hold::new(mesh, pattern, params, &disk, &held, term, rules);
        h.retry(h.ladder()?)
    };
    let free = disk
        .topo
        .boundary_loops
        .first()
        .map_or_else(Vec::new, |outline| free_rim(chains, outline, mesh));
    if free.is_empty() {
        return hold(held.clone());
    }
    let all: Vec<rim::Chain> = chains.iter().cloned().chain(free).collect();
    let (kept, (rimmed, relative)) = rayon::join(
        || hold(held.clone()),
        || {
            rayon::join(
                || hold(rim::Rim::new(&all, params.seam_weight, &mesh.positions)),
                || {
                    hold(rim::Rim::relative(
                        &all,
                        params.seam_weight,
                        &mesh.positions,
                    ))
                },
            )
        },
    );
    let kept = rules.better(&held, kept?, rimmed?);
    Ok(rules.better(&held, kept, relative?))
}

/// A pattern with no seam or dart (a piece that is a whole component, or
/// a job left uncut) that misses `target`, relaxed again with its whole
/// outline held at its 3D lengths (the relative term,
/// [`rim::Rim::relative`], at [`OUTLINE_WEIGHT`]): ARAP and its
/// reweighted rounds from a pattern ARAP made, SLIM from it where that
/// folds or the pattern came from the injective fallback. Taken where it
/// lowers `edge_max` without a flaw more and at most
/// [`REWEIGHT_RMS_COST`] times the `edge_rms`, the reweighted rounds'
/// rule. ARAP leaves the outline freest (an outline edge is in one
/// triangle), so a pattern's worst edges are often there; held, the
/// strain goes inwards, over more edges. Such a piece had no hold at all
/// before: pig's 17 components at the default, worst 1.334 → 0.511, nine
/// lower (one 0.528 → 0.318 at 1.16× the `edge_rms`), none higher;
/// its worst, from the injective fallback, unchanged. Weights 0.3, 3 and
/// 10 measured too: 10 cost up to 1.4× the `edge_rms`, 0.3 lowered less.
fn hold_outline(
    mesh: &Mesh,
    pattern: &Pattern,
    params: &FlattenParams,
    target: f64,
) -> Result<Option<Pattern>, FlattenError> {
    if pattern.distortion.edge_max <= target || pattern.uv.len() != mesh.vertex_count() {
        return Ok(None);
    }
    let disk = Prepared::of(mesh)?;
    let outline = &disk.topo.boundary_loops[0];
    let term = rim::Rim::relative(
        &free_rim(&[], outline, mesh),
        OUTLINE_WEIGHT,
        &mesh.positions,
    );
    let better = |p: &Pattern| {
        p.flaws() <= pattern.flaws()
            && p.distortion.edge_max < pattern.distortion.edge_max
            && p.distortion.edge_rms <= REWEIGHT_RMS_COST * pattern.distortion.edge_rms
    };
    let with_iterations = |p: Pattern| Pattern {
        arap_iterations: pattern.arap_iterations + p.arap_iterations,
        ..p
    };
    if pattern.start.by_arap() {
        let (mut arap, p) =
            arap_relaxed(&disk, mesh, params, term.clone(), pattern, pattern.start)?;
        let p = disk.reweighted(mesh, &mut arap, p, params, Reweigh::Below(target));
        if better(&p) {
            return Ok(Some(with_iterations(p)));
        }
    }
    if pattern.flaws() > 0 {
        return Ok(None);
    }
    Ok(
        slim_relaxed(&disk, mesh, params, term, pattern, pattern.start)
            .filter(better)
            .map(with_iterations),
    )
}

/// `from` relaxed again by ARAP with the rim term `term`, measured as
/// made from `start`; with the solver, for its reweighted rounds.
fn arap_relaxed<'a>(
    disk: &'a Prepared,
    mesh: &'a Mesh,
    params: &FlattenParams,
    term: rim::Rim,
    from: &Pattern,
    start: Start,
) -> Result<(arap::Arap<'a>, Pattern), FlattenError> {
    let arap = disk.arap_with(mesh, term)?;
    let mut uv = from.uv.clone();
    let run = arap.run(&mut uv, params.arap_max_iterations, params.arap_tolerance);
    Ok((arap, disk.measure(mesh, uv, run, start)))
}

/// `from` (injective) relaxed again by SLIM with the rim term `term`, at
/// the fallback's tolerance, measured as made from `start`; `None` where
/// SLIM fails.
fn slim_relaxed(
    disk: &Prepared,
    mesh: &Mesh,
    params: &FlattenParams,
    term: rim::Rim,
    from: &Pattern,
    start: Start,
) -> Option<Pattern> {
    let mut uv = from.uv.clone();
    disk.slim_with(mesh, term)
        .run(
            &mut uv,
            &disk.topo.boundary_loops[0],
            params.arap_max_iterations,
            params.fallback_tolerance,
        )
        .ok()
        .map(|run| disk.measure(mesh, uv, run, start))
}

/// The weight of [`hold_outline`]'s term.
const OUTLINE_WEIGHT: f64 = 1.0;

/// [`hold_seams`] without [`Hold::retry`] and without the free rim held:
/// the ladder alone, for the test that the retry never ends above it
/// (`crate::testing`).
pub(crate) fn ladder_only(
    mesh: &Mesh,
    pattern: &Pattern,
    chains: &[rim::Chain],
    params: &FlattenParams,
    target: f64,
    tolerance: f64,
) -> Result<Option<Pattern>, FlattenError> {
    let Some((held, disk)) = sides(mesh, pattern, chains, params, tolerance)? else {
        return Ok(None);
    };
    let rules = Rules { target, tolerance };
    Hold::new(mesh, pattern, params, &disk, &held, held.clone(), rules).ladder()
}

/// The term of `chains` at `params.seam_weight` and the disk to relax,
/// or `None` where there is nothing to hold: no chain, or every side
/// within half of `tolerance` already.
fn sides(
    mesh: &Mesh,
    pattern: &Pattern,
    chains: &[rim::Chain],
    params: &FlattenParams,
    tolerance: f64,
) -> Result<Option<(rim::Rim, Prepared)>, FlattenError> {
    let held = rim::Rim::new(chains, params.seam_weight, &mesh.positions);
    if held.is_empty()
        || pattern.uv.len() != mesh.vertex_count()
        || worst(&held, &pattern.uv) <= 0.5 * tolerance
    {
        return Ok(None);
    }
    Ok(Some((held, Prepared::of(mesh)?)))
}

/// The outline edges of the disk no chain holds (the scan's own free
/// rim), each a chain of its own at its 3D length, for the holds that
/// hold them too ([`hold_seams`]). Held with the seams alone, a piece's
/// free rim takes up what the seams are pulled to: on head subdivided
/// three times (Loop, 186,752 triangles, default config) a run of its
/// rim edges came out 1.97 times their 3D length, the piece's edge_max
/// 0.27 unheld and 1.22 held.
fn free_rim(chains: &[rim::Chain], outline: &[u32], mesh: &Mesh) -> Vec<rim::Chain> {
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let taken: std::collections::HashSet<(u32, u32)> = chains
        .iter()
        .flat_map(|c| c.edges.iter().map(|&[a, b]| key(a, b)))
        .collect();
    let n = outline.len();
    (0..n)
        .map(|i| [outline[i], outline[(i + 1) % n]])
        .filter(|&[a, b]| !taken.contains(&key(a, b)))
        .map(|[a, b]| rim::Chain {
            edges: vec![[a, b]],
            length: dist3(mesh.positions[a as usize], mesh.positions[b as usize]),
        })
        .collect()
}

/// What became of one attempt of [`hold_seams`].
#[derive(Clone)]
enum Held {
    /// Closer to the lengths, within the cost: taken.
    Taken(Pattern),
    /// No closer to the lengths than the pattern was (ARAP's minimum
    /// without the hold pulls back harder than a weak hold).
    NotCloser,
    /// A flaw added, or `edge_max` over the bound.
    Costly,
}

/// Which solver relaxes a held pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Solver {
    /// ARAP from a pattern ARAP made, SLIM where ARAP's is not taken (or
    /// the pattern came from the injective fallback).
    ArapFirst,
    /// SLIM alone: its barrier spreads the change a hold asks for, where
    /// ARAP may buy it with a few badly stretched edges.
    Slim,
}

/// The solver of one attempt.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Run {
    Arap,
    Slim,
}

/// What a hold is judged against: the job's `edge_max` target and its
/// seam tolerance.
#[derive(Clone, Copy)]
struct Rules {
    target: f64,
    tolerance: f64,
}

impl Rules {
    /// Whether every side of `p`, measured by `held`, is within half of
    /// the tolerance.
    fn within(&self, held: &rim::Rim, p: &Pattern) -> bool {
        worst(held, &p.uv) <= 0.5 * self.tolerance
    }

    /// Whether `b` is taken over `a`, their sides measured by `held`:
    /// where `a` is not within half the tolerance and `b` comes closer, or
    /// where `b` is within it at a lower `edge_max` ([`Hold::retry`], and
    /// [`hold_seams`] among its holds).
    fn prefers(&self, held: &rim::Rim, a: &Pattern, b: &Pattern) -> bool {
        (!self.within(held, a) && worst(held, &b.uv) < worst(held, &a.uv))
            || (self.within(held, b) && b.distortion.edge_max < a.distortion.edge_max)
    }

    /// Of two holds' results (`None`: the pattern as it is), the one
    /// [`Self::prefers`] takes.
    fn better(&self, held: &rim::Rim, a: Option<Pattern>, b: Option<Pattern>) -> Option<Pattern> {
        match (a, b) {
            (Some(a), Some(b)) => Some(if self.prefers(held, &a, &b) { b } else { a }),
            (a, b) => a.or(b),
        }
    }
}

/// One pattern's hold: the disk, the pattern, the term at its 3D lengths,
/// and the rules every attempt is judged by.
struct Hold<'a> {
    mesh: &'a Mesh,
    pattern: &'a Pattern,
    params: &'a FlattenParams,
    /// The disk every attempt relaxes (one symbolic analysis for all).
    disk: &'a Prepared,
    /// The chains at `params.seam_weight` and their 3D lengths: what the
    /// sides are measured against.
    held: &'a rim::Rim,
    /// The term solved: `held`, or `held` followed by the free rim's edges
    /// ([`free_rim`]), so that aiming past `held`'s chains addresses the
    /// same first chains.
    term: rim::Rim,
    rules: Rules,
    /// The pattern's worst side mismatch.
    before: f64,
    /// The `edge_max` no attempt may exceed.
    bound: f64,
    /// The attempts relaxed from the unheld pattern, by rim term and
    /// solver (`None`: SLIM failed). The ladder and the retry ask for
    /// some of the same ones, SLIM at 1× where ARAP's first hold is not
    /// taken and ARAP at [`HOLD_WEAKER`] where it costs too much: each is
    /// solved once.
    solved: RefCell<Vec<(rim::Rim, Run, Option<Held>)>>,
}

impl<'a> Hold<'a> {
    /// The hold of `pattern` solving `term`, its sides measured by `held`
    /// (which [`sides`] has found off).
    fn new(
        mesh: &'a Mesh,
        pattern: &'a Pattern,
        params: &'a FlattenParams,
        disk: &'a Prepared,
        held: &'a rim::Rim,
        term: rim::Rim,
        rules: Rules,
    ) -> Self {
        Self {
            mesh,
            pattern,
            params,
            disk,
            held,
            term,
            rules,
            before: worst(held, &pattern.uv),
            bound: (HOLD_EDGE_MAX_COST * pattern.distortion.edge_max).max(rules.target),
            solved: RefCell::new(Vec::new()),
        }
    }

    /// The worst side's mismatch at `uv`.
    fn worst(&self, uv: &[[f64; 2]]) -> f64 {
        worst(self.held, uv)
    }

    /// Whether every side of `p` is within half of the tolerance.
    fn done(&self, p: &Pattern) -> bool {
        self.rules.within(self.held, p)
    }

    fn judge(&self, p: Pattern, solver: &'static str) -> Held {
        tracing::debug!(
            triangles = self.mesh.triangle_count(),
            before = self.before,
            after = self.worst(&p.uv),
            flaws = p.flaws(),
            edge_max = p.distortion.edge_max,
            bound = self.bound,
            solver,
            "seams held"
        );
        if p.flaws() > self.pattern.flaws() || p.distortion.edge_max > self.bound {
            Held::Costly
        } else if self.worst(&p.uv) >= self.before {
            Held::NotCloser
        } else {
            Held::Taken(p)
        }
    }

    /// The held pattern at one strength of the rim term, relaxed from
    /// `from` by `solver`, judged.
    fn relax(&self, rim: rim::Rim, from: &Pattern, solver: Solver) -> Result<Held, FlattenError> {
        let mut held = Held::Costly;
        if self.pattern.start.by_arap() && solver == Solver::ArapFirst {
            held = self.attempt(&rim, from, Run::Arap)?.unwrap_or(Held::Costly);
        }
        if !matches!(held, Held::Taken(_))
            && from.flaws() == 0
            && let Some(h) = self.attempt(&rim, from, Run::Slim)?
        {
            held = h;
        }
        Ok(match held {
            Held::Taken(p) => Held::Taken(Pattern {
                arap_iterations: from.arap_iterations + p.arap_iterations,
                ..p
            }),
            other => other,
        })
    }

    /// One solver's pattern held by `rim`, relaxed from `from`, judged;
    /// `None` where SLIM fails. From the unheld pattern, each is solved
    /// once (`solved`).
    fn attempt(
        &self,
        rim: &rim::Rim,
        from: &Pattern,
        run: Run,
    ) -> Result<Option<Held>, FlattenError> {
        let unheld = std::ptr::eq(from, self.pattern);
        if unheld
            && let Some((_, _, held)) = self
                .solved
                .borrow()
                .iter()
                .find(|(r, k, _)| *k == run && r == rim)
        {
            tracing::debug!(
                triangles = self.mesh.triangle_count(),
                slim = run == Run::Slim,
                "seams held: attempt solved before"
            );
            return Ok(held.clone());
        }
        let (disk, mesh, params) = (self.disk, self.mesh, self.params);
        let start = self.pattern.start;
        let held = match run {
            Run::Arap => {
                let (mut arap, p) = arap_relaxed(disk, mesh, params, rim.clone(), from, start)?;
                // reweighted where that may bring it within the target,
                // its sides kept as close to their lengths
                let side = self.worst(&p.uv).max(0.5 * self.rules.tolerance);
                let keeps = |q: &Pattern| self.worst(&q.uv) <= side;
                let reweigh = Reweigh::Near {
                    target: self.rules.target,
                    reach: HOLD_REWEIGHT_REACH,
                    keeps: &keeps,
                };
                let p = disk.reweighted(mesh, &mut arap, p, params, reweigh);
                Some(self.judge(p, "ARAP"))
            }
            Run::Slim => slim_relaxed(disk, mesh, params, rim.clone(), from, start)
                .map(|p| self.judge(p, "SLIM")),
        };
        if unheld {
            self.solved
                .borrow_mut()
                .push((rim.clone(), run, held.clone()));
        }
        Ok(held)
    }

    /// `k`, held by `rim`, in rounds aimed past the lengths, each kept
    /// while it brings the sides closer at an `edge_max` within `bound`;
    /// with the term that held the pattern returned, so more rounds can
    /// go on from it.
    fn aim_past(
        &self,
        rim: rim::Rim,
        mut k: Pattern,
        solver: Solver,
        bound: f64,
    ) -> Result<(Pattern, rim::Rim), FlattenError> {
        let mut kept_rim = rim;
        for _ in 0..HOLD_AIM_ROUNDS {
            if self.done(&k) {
                break;
            }
            let rim = kept_rim.aimed_past(self.held, &k.uv);
            match self.relax(rim.clone(), &k, solver)? {
                Held::Taken(p)
                    if self.worst(&p.uv) < self.worst(&k.uv) && p.distortion.edge_max <= bound =>
                {
                    k = p;
                    kept_rim = rim;
                }
                _ => break,
            }
        }
        Ok((k, kept_rim))
    }

    /// The hold made stronger in turn ([`HOLD_STRONGER`]), see
    /// [`hold_seams`].
    fn ladder(&self) -> Result<Option<Pattern>, FlattenError> {
        let (held, pattern) = (&self.term, self.pattern);
        // the hold kept, with the term that held it
        let mut kept: Option<(Pattern, rim::Rim)> = None;
        // whether the kept hold is within the tolerance only by aiming past:
        // the next stronger hold is still tried once, and taken when it is
        // within it too at a lower edge_max (mannequin-devil at 16 pieces, a
        // 4273-triangle piece: 1× aimed past 4.36, 10× 3.35)
        let mut aimed_within = false;
        for scale in HOLD_STRONGER {
            // from the unheld pattern and from the hold taken before, the
            // better kept: the lower edge_max of those that come closer than
            // that hold. Either start alone did worse: from the unheld pattern
            // man's 4798-triangle piece was 3.3 % off at 10× where 1× had
            // 1.1 %; from the hold before, one of elephant's pieces kept 1×'s
            // basin at 10× (edge_max 0.89 where the unheld start gave 0.60)
            let rim = held.scaled(scale);
            let mut attempt = self.relax(rim.clone(), pattern, Solver::ArapFirst)?;
            if let Some((k, _)) = &kept {
                let again = self.relax(rim.clone(), k, Solver::ArapFirst)?;
                if aimed_within {
                    let lower = |h: &Held| match h {
                        Held::Taken(p)
                            if self.done(p) && p.distortion.edge_max < k.distortion.edge_max =>
                        {
                            Some(p.distortion.edge_max)
                        }
                        _ => None,
                    };
                    let pick = match (lower(&attempt), lower(&again)) {
                        (Some(a), Some(b)) if b < a => again,
                        (Some(_), _) => attempt,
                        (None, Some(_)) => again,
                        (None, None) => break,
                    };
                    if let Held::Taken(p) = pick {
                        kept = Some((p, rim));
                    }
                    break;
                }
                let bar = self.worst(&k.uv);
                let closer = |h: &Held| match h {
                    Held::Taken(p) if self.worst(&p.uv) < bar => Some(p.distortion.edge_max),
                    _ => None,
                };
                if match (closer(&attempt), closer(&again)) {
                    (Some(a), Some(b)) => b < a,
                    (None, Some(_)) => true,
                    _ => false,
                } {
                    attempt = again;
                }
            }
            match attempt {
                Held::Taken(p) => {
                    if kept.as_ref().is_some_and(|(k, _)| {
                        self.worst(&k.uv) <= self.worst(&p.uv)
                            || p.distortion.edge_max > HOLD_STEP_COST * k.distortion.edge_max
                    }) {
                        break;
                    }
                    if self.done(&p) {
                        kept = Some((p, rim));
                        break;
                    }
                    let bound = HOLD_AIM_COST * p.distortion.edge_max;
                    let aimed = self.aim_past(rim, p, Solver::ArapFirst, bound)?;
                    aimed_within = self.done(&aimed.0);
                    kept = Some(aimed);
                }
                // a stronger hold pulls the sides harder
                Held::NotCloser => {}
                Held::Costly if kept.is_none() && scale == HOLD_STRONGER[0] => {
                    let weaker = held.scaled(HOLD_WEAKER);
                    if let Held::Taken(p) =
                        self.relax(weaker.clone(), pattern, Solver::ArapFirst)?
                    {
                        let bound = HOLD_AIM_COST * p.distortion.edge_max;
                        kept = Some(self.aim_past(weaker, p, Solver::ArapFirst, bound)?);
                    }
                    break;
                }
                Held::Costly => break,
            }
        }
        // a hold the ladder leaves off its lengths goes on aimed past them
        // from where it ended: man's disk seam of a 10,637-triangle piece
        // from the injective fallback stopped with both sides 0.30 % off,
        // in opposite directions (0.57 % apart), after three rounds at 10×
        // of 0.42, 0.34 and 0.30 %; three more brought them within 0.11 %
        // at a lower edge_max (1.2193 -> 1.2169)
        Ok(match kept {
            Some((k, rim)) if !self.done(&k) => {
                let bound = HOLD_AIM_COST * k.distortion.edge_max;
                Some(self.aim_past(rim, k, Solver::ArapFirst, bound)?.0)
            }
            kept => kept.map(|(k, _)| k),
        })
    }

    /// The ladder's result `kept`, or the better of SLIM's holds
    /// ([`HOLD_RETRIES`]) where it raised `edge_max` by more than
    /// [`HOLD_RETRY_COST`]: a retry is taken when the ladder's is not
    /// within half the tolerance and it comes closer, or when it is
    /// within it at a lower `edge_max`. ARAP's hold may buy the lengths
    /// with a few badly stretched edges; SLIM's barrier spreads the same
    /// change. A retry's rounds aimed past the lengths may go up to the
    /// `edge_max` it must beat (at the ladder's 1.05×, SLIM's hold at 0.1×
    /// of a 1582-triangle piece of mannequin-devil stopped 0.44 % off at
    /// 1.55, against the ladder's 2.04). Shared meshes, default config,
    /// against the ladder alone: worst edge_max ALSTOM_TEST4 0.1086 →
    /// 0.0859, fandisk 0.4575 → 0.4410, holes 0.1417 → 0.1353,
    /// three_peaks 0.2918 → 0.2869, that mannequin-devil piece 2.04 →
    /// 1.52, 31 pieces lower in all and none higher. So it never ends
    /// above the ladder's.
    fn retry(&self, kept: Option<Pattern>) -> Result<Option<Pattern>, FlattenError> {
        let pattern = self.pattern;
        let costly = |k: &Pattern| {
            k.distortion.edge_max
                > HOLD_RETRY_COST * pattern.distortion.edge_max.max(self.rules.target)
        };
        let mut kept = match kept {
            Some(k) if pattern.start.by_arap() && pattern.flaws() == 0 && costly(&k) => k,
            other => return Ok(other),
        };
        for (scale, solver) in HOLD_RETRIES {
            let rim = self.term.scaled(scale);
            let Held::Taken(p) = self.relax(rim.clone(), pattern, solver)? else {
                continue;
            };
            // aimed past up to the edge_max to beat: that of the hold
            // kept, once one is within the tolerance
            let bound = if self.done(&kept) {
                kept.distortion.edge_max
            } else {
                self.bound
            };
            let (p, _) = self.aim_past(rim, p, solver, bound)?;
            if self.rules.prefers(self.held, &kept, &p) {
                kept = p;
            }
        }
        Ok(Some(kept))
    }
}

/// The worst side's mismatch of `held` at `uv`.
pub(super) fn worst(held: &rim::Rim, uv: &[[f64; 2]]) -> f64 {
    held.mismatches(uv)
        .into_iter()
        .fold(0.0f64, |w, m| w.max(m.abs()))
}
