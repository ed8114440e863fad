//! Beyond the paper: the segmentation is judged by the patterns it gives.
//!
//! The paper stops at FLV, which any partition raises (NOTES.md decision
//! 6); our users cut material, so a seam is worth making only when it
//! makes the patterns better. [`plan`] decides the segments in three steps:
//! 1. the input's components, uncut, are flattened; if every one meets the
//!    target (no flips, no overlaps, `edge_max` within `edge_max_target`, or
//!    at least `edge_p99`: a few sliver edges are no reason for a seam)
//!    nothing is cut;
//! 2. otherwise the paper's segmentation runs (section 5, one cut per
//!    feature cluster), and every piece is flattened (worked out side by
//!    side with step 1, and dropped when step 1 meets the target);
//! 3. refinement: the worst piece missing the target is cut again. First a
//!    dart ([`crate::surgery::dart`]: a slit from the boundary to the cone
//!    point of the region that misses the target), which adds no piece;
//!    then separating cuts: the paper's method on that piece alone (its own
//!    features and thresholds, largest cluster first), else a cut through
//!    the region where its pattern misses the target, else a split across
//!    its pattern halfway along the pattern's long axis. A change is kept only
//!    when it makes the piece better by [`Badness::improves_on`] (a split
//!    only when it also beats the dart); a piece nothing improves is left as
//!    it is and the report says why. This repeats until every piece meets
//!    the target or nothing improves any more; splits stop at
//!    `max_segments` pieces, darts at `max_darts` per piece. A change may
//!    raise the job's worst `edge_max` on the way to a better one; if
//!    refinement ends above the worst it had before that change, the
//!    change and all that followed are undone, and refinement goes on
//!    from there with no change allowed to raise the worst: it never ends
//!    above the worst `edge_max` of the segmentation it started from.
//!
//! The seams are held to their 3D length only once the segments are
//! known (`crate::export::seams`), and the hold can take a piece that met
//! the target over it (head at `max_segments` 64: 13 of its 30 pieces
//! met the target as flattened and missed it held). So a refined segmentation is
//! then held ([`State::refine_held`]), and such pieces are refined again
//! towards an aim below the target, while that puts more of the area in
//! pieces that meet it as published.
//!
//! Beyond the default budget ([`BASE_SEGMENTS`]) refinement climbs a
//! [`ladder`] of budgets, doubling: at each rung the one below's result,
//! the same refined further and the job worked out anew at that budget
//! are weighed by their patterns as published, the seams held
//! ([`Judge`]), and the best kept ([`climb`]), so doubling `max_segments`
//! never makes the published patterns worse.
//!
//! Finally, if the cut result is not better than the uncut one (a
//! developable surface whose worst edge is a local defect of the mesh that
//! no seam removes), the uncut result is kept: seams that buy nothing are
//! not made.
use std::collections::{HashMap, HashSet};
use std::f64::consts::TAU;
use std::time::Instant;

use rayon::prelude::*;

use serde::Serialize;

use crate::cut::{
    BASE_SEGMENTS, ClusterRefusal, CutKind, CutLine, CutProblem, Method, Piece, Proposal, Segment,
    Segmenter, blind, clusters,
};
use crate::error::Result;
use crate::features;
use crate::flatten::{Memo, Pattern, unfold};
use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::params::{JobParams, RefineParams};
use crate::surgery::{Disk, dart, make_disk};
use crate::topology::{NONE, Topology};

/// One piece opened into a disk and flattened.
#[derive(Clone)]
pub struct Flat {
    pub disk: Disk,
    pub pattern: Pattern,
}

impl Flat {
    /// Opens `mesh` into a disk ([`make_disk`]) and flattens it, the
    /// reweighted rounds aimed at the refinement's target.
    pub fn of(mesh: &Mesh, memo: &Memo) -> Result<Self> {
        Self::folding(mesh, Folding::Unfold, memo)
    }

    /// A part of a cut piece: opened and flattened ([`Self::of`]), and,
    /// where it holds the apex of one of the piece's darts (`apexes`,
    /// points of the input), also with those darts made again
    /// ([`dart`]); the darted pattern is kept where it improves on the
    /// plain one ([`Badness::improves_on`]: a seam must pay). The piece's
    /// darts were kept because they improved it; flattened without them,
    /// its parts were judged against a darted parent they could not match
    /// (three_peaks' piece 0, three darts: every cut's parts 0.47 to 1.16
    /// against its 0.138).
    pub fn of_part(part: &Piece, apexes: &[u32], params: &JobParams, memo: &Memo) -> Result<Self> {
        let plain = Self::of(&part.mesh, memo)?;
        let rp = &params.refine;
        let mut disk = plain.disk.clone();
        let mut darts = 0;
        for &apex in apexes {
            if darts >= rp.max_darts {
                break;
            }
            let Some(v) = (0..disk.origin.len()).find(|&d| {
                let o = disk.origin[d];
                o != NONE && part.point[o as usize] == apex
            }) else {
                continue;
            };
            if let Ok(darted) = dart(&disk, v as u32) {
                disk = darted;
                darts += 1;
            }
        }
        if darts == 0 {
            return Ok(plain);
        }
        let pattern = match memo.flatten(&disk.mesh) {
            Ok(p) => p,
            Err(_) => return Ok(plain),
        };
        if Badness::of(&pattern).improves_on(Badness::of(&plain.pattern), rp) {
            Ok(Self { disk, pattern })
        } else {
            Ok(plain)
        }
    }

    fn folding(mesh: &Mesh, folding: Folding, memo: &Memo) -> Result<Self> {
        let disk = make_disk(mesh)?;
        let pattern = match folding {
            Folding::Unfold => memo.flatten(&disk.mesh)?,
            Folding::Defer => memo.flatten_folding(&disk.mesh)?,
        };
        Ok(Self { disk, pattern })
    }
}

/// Whether a pattern that folds goes through the injective fallback at
/// once, or only when its result is asked for ([`State::unfold`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Folding {
    Unfold,
    Defer,
}

/// How far patterns are from usable: their flipped triangles and boundary
/// overlaps (a pattern with either cannot be cut), then the worst
/// `edge_max`, then `edge_rms` pooled over all their edges. The order
/// compares in that sequence (which piece is worst); [`Self::improves_on`]
/// says when a change is worth a seam.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
pub struct Badness {
    pub flaws: usize,
    pub edge_max: f64,
    pub edge_rms: f64,
}

impl Badness {
    pub fn of(p: &Pattern) -> Self {
        Self::worst([p])
    }

    /// Of several patterns: their flaws added up, the largest `edge_max`,
    /// the root mean square of the relative edge errors of all their edges.
    pub fn worst<'p>(patterns: impl IntoIterator<Item = &'p Pattern>) -> Self {
        let (mut flaws, mut edge_max, mut sum_sq, mut edges) = (0, 0.0f64, 0.0, 0usize);
        for p in patterns {
            let d = &p.distortion;
            flaws += p.flaws();
            edge_max = edge_max.max(if d.edge_max.is_nan() {
                f64::INFINITY
            } else {
                d.edge_max
            });
            sum_sq += d.edge_rms * d.edge_rms * p.edge_count() as f64;
            edges += p.edge_count();
        }
        let edge_rms = (sum_sq / edges.max(1) as f64).sqrt();
        Self {
            flaws,
            edge_max,
            edge_rms: if edge_rms.is_nan() {
                f64::INFINITY
            } else {
                edge_rms
            },
        }
    }

    /// Whether `self` (after a cut) is better enough than `before` to be
    /// worth the seam, with `g = min_gain`: fewer flaws; or as many,
    /// and either the worst `edge_max` lower by the share `g` with the
    /// pooled `edge_rms` no higher, or — while `before`'s pooled `edge_rms`
    /// is above `edge_max_target` — that `edge_rms` lower by the share `g`.
    /// The pooled error matters because `edge_max` is one edge: a few
    /// triangles at a horn's tip can hold it up while the rest of the
    /// surface flattens far better in pieces. Once the error is within the
    /// target on average, only the worst edge is worth a seam: a
    /// developable surface is not cut to polish an already good pattern.
    pub fn improves_on(self, before: Self, params: &RefineParams) -> bool {
        let g = params.min_gain;
        let gain = |now: f64, was: f64| now <= (1.0 - g) * was;
        self.flaws < before.flaws
            || (self.flaws == before.flaws
                && ((gain(self.edge_max, before.edge_max) && self.edge_rms <= before.edge_rms)
                    || (before.edge_rms > params.edge_max_target
                        && gain(self.edge_rms, before.edge_rms))))
    }

    /// Whether `self`, in place of a piece that was `before` and missed
    /// `aim` (the target, or the piece's aim for the hold), is worth a
    /// seam: it improves on `before` ([`Self::improves_on`]), or it brings
    /// the piece within `aim` with no flaw, however small the gain. A
    /// piece that meets its target is what the budget is spent for: one
    /// at 0.0205 that a dart takes to 0.0195 is cut, though 5 % is less
    /// than `min_gain`.
    fn worth(self, before: Self, aim: f64, params: &RefineParams) -> bool {
        self.improves_on(before, params) || (self.meets(aim) && !before.meets(aim))
    }

    /// No flaw, and `edge_max` within `aim` (the target, or a piece's aim
    /// for the hold: [`State::aim`]).
    fn meets(self, aim: f64) -> bool {
        self.flaws == 0 && self.edge_max <= aim
    }

    /// Whether `self`, in place of a piece that was `before`, raises the
    /// worst `edge_max` above `ceiling` without removing a flaw.
    fn raises(self, before: Self, ceiling: f64) -> bool {
        self.flaws >= before.flaws && self.edge_max > ceiling
    }

    /// Whether `self` is nowhere worse than `other`: no more flaws, no
    /// higher `edge_max`.
    fn within(self, other: Self) -> bool {
        self.flaws <= other.flaws && self.edge_max <= other.edge_max
    }
}

impl std::fmt::Display for Badness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "edge_max {:.4}, edge_rms {:.4}",
            self.edge_max, self.edge_rms
        )?;
        if self.flaws > 0 {
            write!(f, " with {} flips/overlaps", self.flaws)?;
        }
        Ok(())
    }
}

/// How whole segmentations are compared where refinement weighs one
/// against another ([`climb`]): by their patterns as they will be
/// published, each relaxed again with the sides of its seams held
/// (`crate::export::seams::Held`, above this module: the seams are
/// matched on the segments). The hold can raise a piece's `edge_max`
/// several times over or lower it (mannequin-devil at 32: 2.45 before,
/// 3.33 after; head's piece 0 at 8: 0.259 before, 0.146 after), so the
/// patterns before it say little of what the job will publish.
pub trait Judge: Sync {
    /// The segmentation's patterns as they will be published; `prior[i]`,
    /// where given, is what an earlier judgement held piece `i` to, its
    /// pattern the same since (its seams may have changed).
    fn held(
        &self,
        segments: &[Segment],
        flats: Vec<Flat>,
        prior: &[Option<Pattern>],
    ) -> Result<Judged>;
}

/// A segmentation's patterns as a [`Judge`] found them.
#[derive(Clone, Debug)]
pub struct Judged {
    /// Per segment, its pattern held (`None`: it stays as flattened).
    pub held: Vec<Option<Pattern>>,
    /// Seams and darts whose sides miss their 3D length by more than
    /// `[refine] seam_tolerance` once held: they cannot be sewn.
    pub seams_over: usize,
}

/// The segments decided on, each with its flattening, and the cuts made.
pub struct Plan {
    pub segments: Vec<Segment>,
    pub flats: Vec<Flat>,
    /// The patterns held by the [`Judge`], per segment, where refinement
    /// judged this plan so (`None`: not held yet).
    pub held: Option<Vec<Option<Pattern>>>,
    pub cuts: Vec<CutLine>,
    /// Cuts tried and not made, and segments left missing the target.
    pub refused: Vec<Refusal>,
    /// Time spent cutting and flattening (ms).
    pub cut_ms: f64,
    pub flatten_ms: f64,
    /// The threads of the job's compute pool that flattened pieces, bit
    /// `i` for thread `i` (63: any beyond).
    pub flatten_threads: u64,
}

/// Decides the segments of `mesh` (see the module documentation).
/// `feature` flags the input's feature vertices for the paper's cuts.
pub fn plan(
    mesh: &Mesh,
    topo: &Topology,
    feature: &[bool],
    params: &JobParams,
    judge: &dyn Judge,
) -> Result<Plan> {
    // the job's flattenings, shared by every segmentation it weighs
    let memo = Memo::new(&params.flatten, params.refine.edge_max_target);
    let plan = match params.cut.method {
        Method::Refined => plan_refined(mesh, topo, feature, params, &memo, judge),
        Method::Paper => {
            let mut paper = State::new(Segmenter::new(mesh, topo, &params.cut), params, &memo);
            paper.cut_features(topo, feature);
            paper.flatten_new()?;
            Ok(paper.finish())
        }
        Method::Blind => {
            let mut blind = State::new(Segmenter::new(mesh, topo, &params.cut), params, &memo);
            blind.split_blind();
            blind.flatten_new()?;
            blind.refine()?;
            blind.budget_spent(params.cut.max_segments);
            Ok(blind.finish())
        }
    };
    let (made, recalled) = memo.asked();
    tracing::debug!(
        made,
        recalled,
        "flattenings of the job: made, and recalled from the memo"
    );
    plan
}

/// [`Method::Refined`]: see the module documentation.
fn plan_refined(
    mesh: &Mesh,
    topo: &Topology,
    feature: &[bool],
    params: &JobParams,
    memo: &Memo,
    judge: &dyn Judge,
) -> Result<Plan> {
    // The uncut flattening and the segmentation are worked out side by side:
    // most inputs that reach the cutting stage need both (the segmentation
    // is thrown away when the uncut result already meets the target). The
    // injective fallback of an uncut surface that folds is most of some
    // jobs (holes: 845 of 1132 ms) and is not needed once the cut result
    // is known to be kept whatever the fallback gives ([`settles`]): where
    // [`State::spared`] says it could be spared, it is left until the cut
    // result is in, and runs only if that does not settle. Run beside the
    // segmentation instead (and abandoned once it settled), it finished
    // before the cut result on every shared mesh where it ran, its work
    // thrown away on all but cheese: measured over three runs each,
    // waiting took the job's CPU time from 0.73 to 0.54 s on holes, 1.37
    // to 1.27 s on elephant, 3.77 to 3.51 s on mannequin-devil and 5.22 to
    // 4.96 s on man, the wall times the same within noise (cheese 1.55
    // against 1.58 s), the reports identical.
    //
    // When the uncut result meets the target (but for slivers), the
    // segmentation is thrown away: the cut side stops at its next step
    // (a refinement round or a candidate cut, [`UncutMeets`]). Run to its
    // end, it was most of such a job: cylinder_locally_refined took 2.11 s
    // of CPU and 1.50 s of wall time, 1.05 and 0.66 s with the stop (three
    // runs each; blade unchanged, its cut side done first), the reports
    // the same.
    let ladder = ladder(params);
    let target = params.refine.edge_max_target;
    let flat_but_slivers =
        |f: &Flat| f.pattern.flaws() == 0 && f.pattern.distortion.edge_p99 <= target;
    let meets = UncutMeets::default();
    let (uncut, cut) = rayon::join(
        || -> Result<State<'_>> {
            let mut uncut = State::new(Segmenter::new(mesh, topo, &params.cut), params, memo);
            uncut.folding = Folding::Defer;
            uncut.flatten_new()?;
            if uncut.spared().is_none() {
                uncut.unfold()?;
            }
            if uncut.flats.values().all(flat_but_slivers) {
                meets.set();
            }
            Ok(uncut)
        },
        || climb(mesh, topo, feature, &ladder, &meets, memo, judge),
    );
    let mut uncut = uncut?;
    if meets.is_set() {
        let all_edges = uncut
            .flats
            .values()
            .all(|f| params.refine.meets_target(&f.pattern));
        uncut.refused.push(Refusal::Uncut {
            edge_max_target: target,
            slivers_only: !all_edges,
        });
        return Ok(uncut.finish());
    }
    let cut = cut?;
    if let Some(folded) = uncut.spared() {
        if settles(cut.worst(), folded, &params.refine) {
            tracing::debug!(uncut = %folded, cut = %cut.worst(), "the cut result is better than the uncut surface's folded patterns: their injective fallback is not run");
        } else {
            uncut.unfold()?;
        }
    }

    let (before, after) = (uncut.worst(), cut.worst());
    let (mut uncut, mut cut) = (uncut.finish(), cut.finish());
    let threads = uncut.flatten_threads | cut.flatten_threads;
    let mut kept = if after.improves_on(before, &params.refine) {
        cut.cut_ms += uncut.cut_ms;
        cut.flatten_ms += uncut.flatten_ms;
        cut
    } else {
        uncut.refused.push(Refusal::CutsNotKept {
            cuts: cut.cuts.len(),
            after,
            before,
            min_gain: params.refine.min_gain,
        });
        uncut
            .refused
            .extend(cut.refused.drain(..).map(|r| Refusal::NotKept {
                refusal: Box::new(r),
            }));
        uncut.cut_ms += cut.cut_ms;
        uncut.flatten_ms += cut.flatten_ms;
        uncut
    };
    kept.refused.shrink_to_fit();
    kept.flatten_threads = threads;
    Ok(kept)
}

/// The budgets [`climb`] works at, in turn: `max_segments` up to
/// [`BASE_SEGMENTS`] (the default) in one rung; beyond, [`BASE_SEGMENTS`]
/// doubled until `max_segments`, which ends it. (A rung per doubling, not
/// per piece: each rung works the job out anew once more, so a budget
/// of N costs about twice the work of N alone.)
fn ladder(params: &JobParams) -> Vec<JobParams> {
    let top = params.cut.max_segments;
    let mut rungs = vec![top.min(BASE_SEGMENTS)];
    while let Some(&r) = rungs.last().filter(|&&r| r < top) {
        rungs.push((2 * r).min(top));
    }
    rungs
        .into_iter()
        .map(|max_segments| {
            let mut rung = params.clone();
            rung.cut.max_segments = max_segments;
            rung
        })
        .collect()
}

/// The runners-up a rung of the [`ladder`] passes on to be refined
/// further at the next ([`climb`]).
const RUNNERS_UP: usize = 2;

/// The cut side of [`plan_refined`] at the job's `max_segments`, climbing
/// the [`ladder`]: at its first rung (the budget, or [`BASE_SEGMENTS`] if
/// that is larger) the paper's cuts then refinement. At each rung after,
/// three segmentations are weighed by their patterns as published, the
/// seams held ([`Judge`]): the rung below's result as it is; the same
/// refined further at this budget ([`State::go_on`]); and the job worked
/// out anew at this budget ([`State::fresh`]: the paper's cuts it allows,
/// then refinement), the last two worked out side by side; the
/// [`RUNNERS_UP`] of the rung below refined further too; and the rung
/// below's refined further by the other [`SplitRule`]. The lowest by
/// [`Published`] is kept (on a tie the one refined further, then the one
/// worked out anew), and the next lowest new ones, each as published
/// unlike the kept and each other (the same segmentation found two ways
/// is no runner-up: one took head's only runner-up slot from a better
/// path, 86.4 → 83.7 % in target at 64), are the runners-up this rung
/// passes on. Measured at `--max-segments` 64 against one runner-up and
/// one rule (head, holes, three_peaks, mushroom, fandisk): the other rule
/// took holes from 82.7 % of its area in target at a worst 0.0645 to 100 %
/// at 0.0195 (at 32, 0.0645 → 0.0297), the others as they were; with one
/// runner-up instead of two, head fell 86.4 → 83.7 % (0.0406 → 0.0407);
/// `min_gain = 0.03` for every candidate of every rung instead took head
/// to 95.9 % but fandisk's worst 0.058 → 0.152, and every piece's splits
/// worth what they bring within on every rung took head's worst 0.0406 →
/// 0.0736. Refinement is
/// greedy, so which segmentation of a rung goes furthest on the next is
/// not known from its figures: fandisk at `--max-segments 64` went from
/// a worst 0.152 to 0.058 with the runner-up (at 114, 0.085 to 0.058),
/// head 0.0407 to 0.0406. So the published patterns at each rung are no worse
/// than at the one below (no more flips or overlaps, then no more seams
/// over the tolerance, then no higher worst `edge_max`): doubling
/// `max_segments` from 8, or raising it to any budget from the power of
/// two below it, never makes the published patterns worse. Worked out at its budget alone,
/// refinement took another path at each: mannequin-devil 2.83 at 8 and
/// 3.32 at 16, elephant 0.52 at 16 and 0.71 at 32. Refined further
/// alone, the paper's cuts stopped at 8: fandisk at 64 0.598 against
/// 0.355. Judged before the hold, mannequin-devil at 32 kept 2.45 against
/// 3.22 refined further, which the hold took to 3.33 against 2.83.
fn climb<'a>(
    mesh: &'a Mesh,
    topo: &'a Topology,
    feature: &[bool],
    ladder: &'a [JobParams],
    meets: &'a UncutMeets,
    memo: &'a Memo,
    judge: &dyn Judge,
) -> Result<State<'a>> {
    let mut best = State::fresh(mesh, topo, feature, &ladder[0], meets, memo)?;
    let top = ladder.last().map_or(BASE_SEGMENTS, |r| r.cut.max_segments);
    if !best.needless() {
        best.refine_held(judge)?;
    }
    // the runners-up of the rung below, refined further too
    let mut runners: Vec<State<'a>> = Vec::new();
    for rung in &ladder[1..] {
        if best.needless() {
            break;
        }
        let below = best.clone();
        let other = best.clone().other_rule();
        let ((on, further), (anew, other)) = rayon::join(
            || {
                rayon::join(
                    || best.go_on(rung),
                    || {
                        std::mem::take(&mut runners)
                            .into_par_iter()
                            .map(|r| r.go_on(rung))
                            .collect::<Result<Vec<_>>>()
                    },
                )
            },
            || {
                rayon::join(
                    || State::fresh(mesh, topo, feature, rung, meets, memo),
                    || other.go_on(rung),
                )
            },
        );
        let (mut on, mut anew, mut further, mut other) = (on?, anew?, further?, other?);
        if on.needless() || anew.needless() {
            best = on;
            break;
        }
        let held = |s: &mut State<'a>| s.refine_held(judge);
        let ((a, b), (c, d)) = rayon::join(
            || rayon::join(|| held(&mut on), || held(&mut anew)),
            || {
                rayon::join(
                    || further.par_iter_mut().try_for_each(held),
                    || held(&mut other),
                )
            },
        );
        a?;
        b?;
        c?;
        d?;
        tracing::info!(
            max_segments = rung.cut.max_segments,
            below = %below.published(),
            refined_further = %on.published(),
            anew = %anew.published(),
            other_rule = %other.published(),
            runners_up_refined_further = ?further.iter().map(|f| f.published().to_string()).collect::<Vec<_>>(),
            "a larger budget: the segmentation below, the same refined further and the job worked out anew, their seams held"
        );
        // the work of this rung is those worked out (the one below is
        // part of the one refined further)
        let clocks = (
            on.cut_ms + anew.cut_ms + other.cut_ms + further.iter().map(|f| f.cut_ms).sum::<f64>(),
            on.flatten_ms
                + anew.flatten_ms
                + other.flatten_ms
                + further.iter().map(|f| f.flatten_ms).sum::<f64>(),
            on.threads
                | anew.threads
                | other.threads
                | further.iter().fold(0, |t, f| t | f.threads),
        );
        // (the one below is weighed third: on a tie the one refined
        // further, then the one worked out anew, is kept)
        const BELOW: usize = 2;
        let other_published = other.published();
        let mut weighed: Vec<State<'a>> = vec![on, anew, below];
        weighed.extend(further);
        weighed.push(other);
        let mut order: Vec<usize> = (0..weighed.len()).collect();
        order.sort_by(|&x, &y| {
            let (bx, by) = (weighed[x].published(), weighed[y].published());
            bx.partial_cmp(&by)
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(x.cmp(&y))
        });
        let kept = order[0];
        if kept == BELOW {
            let [refined_further, anew] = [&weighed[0], &weighed[1]].map(State::published);
            let refusal = Refusal::LargerBudgetWorse {
                max_segments: rung.cut.max_segments,
                pieces: weighed[BELOW].segmenter.pieces().len(),
                kept: weighed[BELOW].published(),
                refined_further,
                anew,
                other_rule: other_published,
            };
            weighed[BELOW].refused.push(refusal);
        }
        // (one as published as the kept is most likely the same
        // segmentation, found by two ways: no runner-up)
        let mut taken = vec![weighed[kept].published()];
        let mut next = Vec::new();
        for &i in &order[1..] {
            let p = weighed[i].published();
            if next.len() < RUNNERS_UP && i != BELOW && !taken.contains(&p) {
                taken.push(p);
                next.push(i);
            }
        }
        let mut slots: Vec<Option<State<'a>>> = weighed.into_iter().map(Some).collect();
        runners = next.into_iter().filter_map(|i| slots[i].take()).collect();
        best = slots[kept].take().expect("the kept state is in its slot");
        (best.cut_ms, best.flatten_ms, best.threads) = clocks;
    }
    // (a segmentation stopped as needless may have pieces not flattened
    // yet, and is thrown away: nothing to say of its budget)
    if !best.needless() {
        best.paper_stops(top);
        best.budget_spent(top);
    }
    Ok(best)
}

/// How a segmentation's published patterns compare ([`climb`]): by their
/// flips and overlaps (they cannot be cut), then by their seams over
/// `seam_tolerance` (they cannot be sewn: man at 833 kept a result of
/// 1.42 whose darts missed by 26 %, against 1.95 with its seams within
/// 2 %), then by their [`Badness`].
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize)]
pub struct Published {
    pub flaws: usize,
    pub seams_over: usize,
    pub badness: Badness,
}

impl std::fmt::Display for Published {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}, {} seams over tolerance",
            self.badness, self.seams_over
        )
    }
}

/// Set by [`plan_refined`]'s uncut side when its patterns meet the target
/// (but for slivers): the segmentation beside it is then thrown away, so
/// the cut side stops at the next step where it looks
/// ([`State::needless`]).
#[derive(Default)]
struct UncutMeets(std::sync::atomic::AtomicBool);

impl UncutMeets {
    fn set(&self) {
        self.0.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    fn is_set(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
}

/// How far below the folded patterns' `edge_max` and `edge_rms` the
/// injective fallback's may come. Measured over the fallback runs on the
/// 15 shared meshes (default config, `slim::ARAP_WEIGHT` = 1000): the kept
/// injective pattern's edge_max was at least 0.678 times the folded
/// one's, its edge_rms at least 0.888 times (104 runs, SLIM's 2n × 2n
/// proxy); 0.681 and 0.891 with the isotropic proxy (101 runs). (With
/// the pure symmetric Dirichlet energy it never came below on edge_rms,
/// 99 of 99.) These bounds have a margin under those minima.
const FALLBACK_GAIN: (f64, f64) = (0.6, 0.85);

/// Whether the cut result `after` is kept over uncut patterns that fold
/// (`folded`) without making those injective first: `after` has no flaw
/// and improves on the folded patterns' distortion as if they had none and
/// the fallback had gained the most it was measured to gain
/// ([`FALLBACK_GAIN`]), so that the decision is the one the fallback's
/// result would have given.
fn settles(after: Badness, folded: Badness, rp: &RefineParams) -> bool {
    let best_injective = Badness {
        flaws: 0,
        edge_max: FALLBACK_GAIN.0 * folded.edge_max,
        edge_rms: FALLBACK_GAIN.1 * folded.edge_rms,
    };
    after.flaws == 0 && after.improves_on(best_injective, rp)
}

/// What [`State::recut`] found for a piece.
enum Recut {
    Change(Box<Change>),
    /// Nothing improves the piece: what was tried.
    Stuck(Vec<Attempt>),
}

/// A change to one piece that improves it.
enum Change {
    /// A dart: the piece's new flattening.
    Dart(Flat),
    /// A separating cut and the flattenings of its parts.
    Split {
        kind: CutKind,
        proposal: Proposal,
        parts: Vec<Flat>,
    },
}

impl Change {
    /// The badness of what replaces the piece.
    fn badness(&self) -> Badness {
        match self {
            Change::Dart(f) => Badness::of(&f.pattern),
            Change::Split { parts, .. } => Badness::worst(parts.iter().map(|f| &f.pattern)),
        }
    }
}

/// The segmentation as it was before a change that raised the job's worst
/// `edge_max` (`worst`, before the change): see [`State::refine`].
struct Excursion<'a> {
    before: State<'a>,
    worst: Badness,
}

/// Whether refinement may split a piece (else only dart it), in the
/// order of what they allow: a piece stuck under one is tried again under
/// a later one ([`Stuck`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Split {
    No,
    /// At `max_segments`, but the piece is [`RefineParams::unusable`].
    BeyondBudget,
    /// Fewer than `max_segments` pieces.
    WithinBudget,
}

/// A piece no change improved, with what was tried and the [`Split`] it
/// was tried under. On a higher rung of the [`ladder`] it is tried again
/// where that could end otherwise ([`Self::may_change`]); its dart, if
/// that failed for a reason no ceiling changes, not again
/// ([`Attempt::dart_settled`]).
#[derive(Clone)]
struct Stuck {
    split: Split,
    /// The smallest part the cuts tried were allowed ([`State::min_share`]).
    min_share: f64,
    tried: Vec<Attempt>,
    /// The largest part a cut tried was refused for being too small (0 if
    /// none was).
    small: f64,
    /// Whether apex splits were among the cuts tried ([`State::apex`]).
    apex: bool,
    /// The [`SplitRule`] the cuts tried were judged by.
    rule: SplitRule,
}

impl Stuck {
    fn new(split: Split, min_share: f64, tried: Vec<Attempt>, apex: bool, rule: SplitRule) -> Self {
        let small = tried
            .iter()
            .filter_map(|a| match a {
                Attempt::CutRefused { problem, .. } => problem.small_part(),
                _ => None,
            })
            .fold(0.0, f64::max);
        Self {
            split,
            min_share,
            tried,
            small,
            apex,
            rule,
        }
    }

    /// Whether trying the piece again under `split`, whose parts may be
    /// down to `min_share`, could end otherwise: a split is allowed where
    /// it was not, or parts may be smaller and either one refused as too
    /// small would now be taken or `min_share` has halved since (a level
    /// set's small loops are then left uncut otherwise, so its cuts
    /// differ). (Each retry needs a smaller `min_share` or a freer `split`
    /// than the last, so a piece is retried a bounded number of times.)
    fn may_change(&self, split: Split, min_share: f64) -> bool {
        split > self.split
            || (split != Split::No
                && min_share < self.min_share
                && (self.small >= min_share || min_share <= 0.5 * self.min_share))
    }
}

/// What [`State::recut`] tries on a piece stuck before ([`State::retry`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Retry {
    /// Nothing could end otherwise.
    No,
    /// The dart and every cut.
    All,
    /// The apex splits alone: the rest was tried under the same terms.
    Apex,
}

/// The rounds of [`State::refine_held`] at most: each holds the whole
/// segmentation once more.
const HELD_ROUNDS: usize = 3;

/// A split across an unusable piece's pattern may leave parts down to
/// this share of the piece, when that is below
/// [`crate::cut::CutParams::min_share`] of the whole: the worst pieces are
/// often small (mannequin-devil's piece 8: 3.7 % of the area, `edge_p99`
/// 0.82), and halving one under twice the whole's minimum left halves
/// that were all refused as small, so it could never be split. Within the
/// budget too (`State::min_share`): man at `--max-segments 833` stopped at
/// 502 pieces with one of 113 triangles and 0.04 % of the area at
/// `edge_p99` 0.510, every split of it refused as leaving a part under
/// the whole's 0.03 %.
const UNUSABLE_PART_SHARE: f64 = 0.25;

/// The smallest share of the whole a split of a piece holding `piece` of
/// it may leave: the cut's `min_share`, or for an `unusable` piece
/// [`UNUSABLE_PART_SHARE`] of the piece where that is less.
fn part_min_share(min_share: f64, piece: f64, unusable: bool) -> f64 {
    if unusable {
        min_share.min(UNUSABLE_PART_SHARE * piece)
    } else {
        min_share
    }
}

/// A segmentation under way, with the flattening of each piece by uid.
#[derive(Clone)]
struct State<'a> {
    segmenter: Segmenter<'a>,
    params: &'a JobParams,
    /// The job's flattenings, by disk: a part met again is recalled.
    memo: &'a Memo,
    flats: HashMap<u64, Flat>,
    cuts: Vec<CutLine>,
    refused: Vec<Refusal>,
    /// Pieces that no re-cut improved, with what was tried.
    stuck: HashMap<u64, Stuck>,
    cut_ms: f64,
    flatten_ms: f64,
    /// Bit `i` set when pool thread `i` flattened a piece (63: any beyond).
    threads: u64,
    folding: Folding,
    /// The cut side's signal that its work will be thrown away.
    uncut_meets: Option<&'a UncutMeets>,
    /// The patterns with their seams held ([`Self::judge`]), while
    /// nothing changed since.
    judged: Option<Judged>,
    /// Per piece (uid), its pattern as the last judgement held it, while
    /// the piece's own pattern is unchanged: offered to the next
    /// judgement, so a piece whose neighbour was cut keeps its hold where
    /// that is the better one ([`Judge::held`]).
    prior: HashMap<u64, Pattern>,
    /// Per piece (uid), the `edge_max` its pattern must come within before
    /// the hold for the held one to meet the target, where that is below
    /// the target ([`Self::aims_held`]); a piece's parts take its aim.
    aims: HashMap<u64, f64>,
    /// The pieces (uids) usable as flattened but
    /// [`RefineParams::unusable`] once their seams are held
    /// ([`Self::unusable_held`]): split beyond the budget like those
    /// unusable as flattened ([`Self::split_for`]).
    held_unusable: HashSet<u64>,
    /// Whether pieces may be split beyond `max_segments`
    /// ([`Split::BeyondBudget`]): not until the segmentation within the
    /// budget is held and weighed ([`Self::refine_held`]).
    beyond: bool,
    /// Whether apex splits are tried ([`CutKind::ApexSplit`]): not until
    /// refinement within the budget is stuck without them
    /// ([`Self::apex_splits`]).
    apex: bool,
    /// How readily a split is worth its seam.
    rule: SplitRule,
}

impl<'a> State<'a> {
    fn new(segmenter: Segmenter<'a>, params: &'a JobParams, memo: &'a Memo) -> Self {
        Self {
            segmenter,
            params,
            memo,
            flats: HashMap::new(),
            cuts: Vec::new(),
            refused: Vec::new(),
            stuck: HashMap::new(),
            cut_ms: 0.0,
            flatten_ms: 0.0,
            threads: 0,
            folding: Folding::Unfold,
            uncut_meets: None,
            judged: None,
            prior: HashMap::new(),
            aims: HashMap::new(),
            held_unusable: HashSet::new(),
            beyond: false,
            apex: false,
            rule: SplitRule::Sparing,
        }
    }

    /// Whether this segmentation will be thrown away, the uncut surface
    /// meeting the target ([`UncutMeets`]).
    fn needless(&self) -> bool {
        self.uncut_meets.is_some_and(UncutMeets::is_set)
    }

    /// The paper's cuts (section 5) of the input's feature clusters.
    fn cut_features(&mut self, topo: &Topology, feature: &[bool]) {
        let clock = Instant::now();
        let (lines, refused) = self.segmenter.cut_features(topo, feature);
        self.cut_ms += ms(clock);
        self.cuts = lines;
        self.refused = refused.into_iter().map(Refusal::Cluster).collect();
    }

    /// The paper's clusters left uncut at a smaller budget than the job's
    /// `max_segments` (this segmentation refined further from a lower
    /// rung of the [`ladder`]), refused as [`CutProblem::PaperBudget`]:
    /// refinement spent the budget beyond.
    fn paper_stops(&mut self, max_segments: usize) {
        for r in &mut self.refused {
            if let Refusal::Cluster(c) = r
                && let CutProblem::MaxSegments {
                    max_segments: pieces,
                } = c.problem
                && pieces < max_segments
            {
                c.problem = CutProblem::PaperBudget {
                    pieces,
                    max_segments,
                };
            }
        }
    }

    /// [`Method::Blind`]: the largest piece that can be split is halved by
    /// [`blind::two_means`] until there are `max_segments` pieces.
    fn split_blind(&mut self) {
        let clock = Instant::now();
        let max = self.params.cut.max_segments;
        let mut id = 0;
        'split: while self.segmenter.pieces().len() < max {
            let n = self.segmenter.pieces().len();
            let mut order: Vec<usize> = (0..self.segmenter.pieces().len()).collect();
            let area = |i: usize| crate::cut::area(&self.segmenter.pieces()[i].mesh);
            order.sort_by(|&a, &b| area(b).total_cmp(&area(a)));
            let mut problems = Vec::new();
            for w in order {
                let mesh = &self.segmenter.pieces()[w].mesh;
                let Some(phi) = blind::two_means(mesh, &Topology::build(mesh)) else {
                    continue;
                };
                let min_share = self.params.cut.min_share();
                match self.segmenter.propose_split(w, &phi, 0.0, min_share, id) {
                    // a level set can part a piece in more than two: not
                    // past the budget
                    Ok(proposal) if n + proposal.parts().len() - 1 > max => {
                        problems.push(CutProblem::MaxSegments { max_segments: max });
                    }
                    Ok(proposal) => {
                        let mut line = self.segmenter.apply(proposal);
                        line.kind = CutKind::Blind;
                        self.cuts.push(line);
                        id += 1;
                        continue 'split;
                    }
                    Err(problem) => problems.push(problem),
                }
            }
            self.refused.push(Refusal::BlindStopped {
                segments: self.segmenter.pieces().len(),
                problem: CutProblem::Tries { tries: problems },
            });
            break;
        }
        self.cut_ms += ms(clock);
    }

    /// Flattens every piece not flattened yet, in parallel.
    fn flatten_new(&mut self) -> Result<()> {
        let clock = Instant::now();
        let todo: Vec<usize> = (0..self.segmenter.pieces().len())
            .filter(|&i| !self.flats.contains_key(&self.segmenter.uid(i)))
            .collect();
        let pieces = self.segmenter.pieces();
        let threads = std::sync::atomic::AtomicU64::new(0);
        let flat: Vec<Flat> = todo
            .par_iter()
            .map(|&i| {
                let bit = rayon::current_thread_index().map_or(63, |t| t.min(63));
                threads.fetch_or(1 << bit, std::sync::atomic::Ordering::Relaxed);
                Flat::folding(&pieces[i].mesh, self.folding, self.memo)
            })
            .collect::<Result<_>>()?;
        self.threads |= threads.into_inner();
        for (i, f) in todo.into_iter().zip(flat) {
            self.flats.insert(self.segmenter.uid(i), f);
        }
        self.flatten_ms += ms(clock);
        Ok(())
    }

    /// Every pattern left folded by [`Folding::Defer`] made injective, in
    /// parallel.
    fn unfold(&mut self) -> Result<()> {
        let clock = Instant::now();
        let fp = &self.params.flatten;
        // (patterns change: what they were held to is no prior of theirs)
        self.prior.clear();
        self.flats = std::mem::take(&mut self.flats)
            .into_par_iter()
            .map(|(uid, f)| -> Result<(u64, Flat)> {
                if f.pattern.flaws() == 0 {
                    return Ok((uid, f));
                }
                let pattern = unfold(&f.disk.mesh, fp, f.pattern)?;
                Ok((uid, Flat { pattern, ..f }))
            })
            .collect::<Result<_>>()?;
        self.folding = Folding::Unfold;
        self.flatten_ms += ms(clock);
        Ok(())
    }

    fn flat(&self, i: usize) -> &Flat {
        &self.flats[&self.segmenter.uid(i)]
    }

    fn worst(&self) -> Badness {
        Badness::worst(self.flats.values().map(|f| &f.pattern))
    }

    /// The patterns' badness when some fold and their injective fallback
    /// could be spared: none could meet the target by its edge_p99 (the
    /// fallback only adds distortion, see [`settles`]), so none could be
    /// `flat_but_slivers` in [`plan_refined`] after it.
    fn spared(&self) -> Option<Badness> {
        let folded = self.worst();
        let target = self.params.refine.edge_max_target;
        (folded.flaws > 0
            && self
                .flats
                .values()
                .all(|f| f.pattern.distortion.edge_p99 > target))
        .then_some(folded)
    }

    /// The cut side at one budget from the start: the paper's cuts within
    /// `rung`'s `max_segments`, their pieces flattened, then refinement
    /// (step 3 of the module documentation).
    fn fresh(
        mesh: &'a Mesh,
        topo: &'a Topology,
        feature: &[bool],
        rung: &'a JobParams,
        meets: &'a UncutMeets,
        memo: &'a Memo,
    ) -> Result<Self> {
        let mut cut = State::new(Segmenter::new(mesh, topo, &rung.cut), rung, memo);
        cut.uncut_meets = Some(meets);
        cut.cut_features(topo, feature);
        if !cut.needless() {
            cut.flatten_new()?;
            cut.refine()?;
        }
        Ok(cut)
    }

    /// The refinement parameters a split is judged by: in
    /// [`SplitRule::Eager`], `min_gain` scaled by `BASE_SEGMENTS /
    /// max_segments` below 1, like `min_area_share`.
    fn split_gain(&self) -> RefineParams {
        let mut rp = self.params.refine.clone();
        if self.rule == SplitRule::Eager {
            rp.min_gain *= (BASE_SEGMENTS as f64 / self.params.cut.max_segments as f64).min(1.0);
        }
        rp
    }

    /// The same segmentation, refined on by the other [`SplitRule`].
    fn other_rule(mut self) -> Self {
        self.rule = self.rule.other();
        self
    }

    /// This segmentation refined further at `rung`'s larger budget.
    fn go_on(mut self, rung: &'a JobParams) -> Result<Self> {
        self.judged = None;
        self.beyond = false;
        self.params = rung;
        self.segmenter.set_params(&rung.cut);
        self.refine()?;
        Ok(self)
    }

    /// Holds the seams of every pattern by `judge` (see [`Judge`]), and
    /// keeps the held patterns: the segmentation is weighed by them, and
    /// published with them if kept.
    fn judge(&mut self, judge: &dyn Judge) -> Result<()> {
        let clock = Instant::now();
        let segments = self.segmenter.segments();
        let n = segments.len();
        let flats = (0..n).map(|i| self.flat(i).clone()).collect();
        let uids: Vec<u64> = (0..n).map(|i| self.segmenter.uid(i)).collect();
        let prior: Vec<Option<Pattern>> = uids.iter().map(|u| self.prior.remove(u)).collect();
        let judged = judge.held(&segments, flats, &prior)?;
        self.prior = uids
            .into_iter()
            .zip(&judged.held)
            .filter_map(|(u, h)| Some((u, h.clone()?)))
            .collect();
        self.judged = Some(judged);
        self.flatten_ms += ms(clock);
        Ok(())
    }

    /// The `edge_max` piece `i`'s pattern must come within (before the
    /// hold): the target, or its aim ([`Self::aims_held`]).
    fn aim(&self, i: usize) -> f64 {
        let target = self.params.refine.edge_max_target;
        self.aims
            .get(&self.segmenter.uid(i))
            .map_or(target, |&a| a.min(target))
    }

    /// Whether piece `i`'s pattern has no flaw and is within its
    /// [`Self::aim`].
    fn meets_aim(&self, i: usize) -> bool {
        within(&self.flat(i).pattern, self.aim(i))
    }

    /// Aims below the target for the pieces that meet their aim as
    /// flattened but miss the target once their seams are held (as
    /// [`Self::judge`] found): the hold scales a piece's `edge_max` by
    /// about the same factor whatever it starts from, so the aim is the
    /// pattern's `edge_max` times the target over the held one's: per
    /// piece (uid), its new aim.
    fn aims_held(&self) -> Vec<(u64, f64)> {
        let Some(judged) = &self.judged else {
            return Vec::new();
        };
        let target = self.params.refine.edge_max_target;
        let mut aimed = Vec::new();
        for (i, held) in judged.held.iter().enumerate() {
            let Some(held) = held else { continue };
            let held_max = held.distortion.edge_max;
            if self.meets_aim(i) && held_max > target {
                let unheld = self.flat(i).pattern.distortion.edge_max;
                aimed.push((self.segmenter.uid(i), unheld * target / held_max));
            }
        }
        aimed
    }

    /// The pieces (uids) that are usable as flattened but not once their
    /// seams are held (as [`Self::judge`] found), and not marked so yet:
    /// the hold can lift a piece's `edge_p99` over
    /// `unusable_edge_p99` (elephant's piece 9: 0.533 held), and
    /// refinement, which sees the pattern before the hold, would leave it.
    fn unusable_held(&self) -> Vec<u64> {
        let rp = &self.params.refine;
        (0..self.segmenter.pieces().len())
            .filter(|&i| {
                rp.unusable(self.published_pattern(i))
                    && !rp.unusable(&self.flat(i).pattern)
                    && !self.held_unusable.contains(&self.segmenter.uid(i))
            })
            .map(|i| self.segmenter.uid(i))
            .collect()
    }

    /// How many pieces are [`RefineParams::unusable`] as published.
    fn unusable_published(&self) -> usize {
        let rp = &self.params.refine;
        (0..self.segmenter.pieces().len())
            .filter(|&i| rp.unusable(self.published_pattern(i)))
            .count()
    }

    /// The share of the whole area in pieces that meet the target as
    /// published ([`Self::published`]'s patterns).
    fn area_in_target(&self) -> f64 {
        let rp = &self.params.refine;
        (0..self.segmenter.pieces().len())
            .filter(|&i| rp.meets_target(self.published_pattern(i)))
            .map(|i| self.segmenter.share(i))
            .sum()
    }

    /// Refinement judged by the held patterns: the segmentation is held
    /// ([`Self::judge`]), pieces stuck within the budget are given apex
    /// splits where that is better as published ([`Self::apex_splits`]),
    /// unusable pieces are split beyond the budget
    /// where that is better as published ([`Self::beyond_budget`]); pieces
    /// that meet the target as flattened but not once held are given an
    /// aim below it ([`Self::aims_held`]) and refined again towards it,
    /// and pieces usable as flattened but not
    /// once held ([`Self::unusable_held`]) may be split beyond the budget,
    /// in up to [`HELD_ROUNDS`] rounds, each held again and kept only
    /// where it puts more of the area in pieces that meet the target as
    /// published or leaves fewer pieces unusable as published, with no
    /// more unusable pieces, flaws or seams over the tolerance and no
    /// higher worst `edge_max` ([`Self::advances`]; else the segmentation
    /// before the round is restored and refinement ends).
    /// Ends with the patterns held.
    fn refine_held(&mut self, judge: &dyn Judge) -> Result<()> {
        self.judge(judge)?;
        self.apex_splits(judge)?;
        self.beyond_budget(judge)?;
        for _ in 0..HELD_ROUNDS {
            if self.needless() {
                break;
            }
            let aimed = self.aims_held();
            let unusable = self.unusable_held();
            if aimed.is_empty() && unusable.is_empty() {
                break;
            }
            let before = self.clone();
            self.aims.extend(aimed);
            self.held_unusable.extend(unusable);
            self.refine()?;
            if self.judged.is_some() {
                // nothing changed
                break;
            }
            self.judge(judge)?;
            let kept = self.advances(&before);
            tracing::debug!(kept, "pieces refined towards their aims for the hold");
            if !kept {
                self.restore(before);
                break;
            }
        }
        Ok(())
    }

    /// Whether this segmentation, judged, advances on `before` (judged):
    /// nothing worse as published (flaws, seams over the tolerance, the
    /// worst `edge_max`, unusable pieces), and more of its area in target
    /// or fewer pieces unusable.
    fn advances(&self, before: &Self) -> bool {
        let (now, was) = (self.published(), before.published());
        let (area_now, area_was) = (self.area_in_target(), before.area_in_target());
        let (unusable_now, unusable_was) = (self.unusable_published(), before.unusable_published());
        tracing::debug!(%now, %was, area_now, area_was, unusable_now, unusable_was, "weighed as published");
        (now.flaws, now.seams_over) <= (was.flaws, was.seams_over)
            && now.badness.edge_max <= was.badness.edge_max
            && unusable_now <= unusable_was
            && (area_now > area_was || unusable_now < unusable_was)
    }

    /// Apex splits ([`CutKind::ApexSplit`]) of the pieces refinement left
    /// stuck within the budget, once the segmentation is held (`self`),
    /// kept only where the job as published is better for them: lower
    /// ([`Published`]) with no more pieces unusable, or advanced
    /// ([`Self::advances`]). From then on refinement tries them on every
    /// piece, after the other cuts. Tried as soon as a piece is stuck,
    /// they changed the path refinement takes at the default budget
    /// (elephant's worst 0.523 → 0.646); a piece is seldom stuck there, so
    /// most jobs at the default never try one.
    fn apex_splits(&mut self, judge: &dyn Judge) -> Result<()> {
        if self.apex || self.needless() || self.params.cut.method != Method::Refined {
            return Ok(());
        }
        let n = self.segmenter.pieces().len();
        if n >= self.params.cut.max_segments {
            return Ok(());
        }
        let without = self.clone();
        self.apex = true;
        self.refine()?;
        if self.judged.is_some() {
            // nothing changed
            return Ok(());
        }
        self.judge(judge)?;
        let kept = self.advances(&without)
            || (self.published() < without.published()
                && self.unusable_published() <= without.unusable_published());
        tracing::debug!(kept, "apex splits of the pieces stuck within the budget");
        if !kept {
            self.restore(without);
        }
        Ok(())
    }

    /// Unusable pieces split beyond `max_segments`, the segmentation
    /// within the budget (held, `self`) kept unless the one beyond it is
    /// better as published ([`Published`]: flaws, seams over the
    /// tolerance, then the worst `edge_max`). Made before the hold and
    /// judged on unheld patterns, the splits were kept where the held job
    /// was worse for them (mannequin-devil at the default: 10 pieces at a
    /// worst 2.83, 8 pieces at 2.30 with `extra_segments = 0`).
    fn beyond_budget(&mut self, judge: &dyn Judge) -> Result<()> {
        if self.needless() || self.params.cut.method != Method::Refined {
            return Ok(());
        }
        self.beyond = true;
        // (no piece to split: the state is not copied, refinement would
        // change nothing)
        let n = self.segmenter.pieces().len();
        if !(0..n).any(|i| self.split_for(i, n) == Split::BeyondBudget) {
            return Ok(());
        }
        let within = self.clone();
        self.refine()?;
        if self.judged.is_some() {
            // nothing changed
            return Ok(());
        }
        self.judge(judge)?;
        let (now, was) = (self.published(), within.published());
        tracing::debug!(%now, %was, kept = now < was, "pieces split beyond max_segments");
        if now >= was {
            self.restore(within);
        }
        Ok(())
    }

    /// Goes back to `earlier`, a copy of this state, keeping the clocks:
    /// the time spent since was spent all the same.
    fn restore(&mut self, earlier: Self) {
        let clocks = (self.cut_ms, self.flatten_ms, self.threads);
        *self = earlier;
        (self.cut_ms, self.flatten_ms, self.threads) = clocks;
    }

    /// Piece `i`'s pattern as published: held where [`Self::judge`] held
    /// it.
    fn published_pattern(&self, i: usize) -> &Pattern {
        self.judged
            .as_ref()
            .and_then(|j| j.held.get(i))
            .and_then(Option::as_ref)
            .unwrap_or(&self.flat(i).pattern)
    }

    /// The patterns as published, held where [`Self::judge`] held them:
    /// their seams over the tolerance, and their [`Badness`].
    fn published(&self) -> Published {
        let n = self.segmenter.pieces().len();
        let seams_over = self.judged.as_ref().map_or(0, |j| j.seams_over);
        let badness = Badness::worst((0..n).map(|i| self.published_pattern(i)));
        Published {
            flaws: badness.flaws,
            seams_over,
            badness,
        }
    }

    /// A refusal saying the job's `max` pieces were reached while a piece
    /// misses the target.
    fn budget_spent(&mut self, max: usize) {
        let rp = &self.params.refine;
        let n = self.segmenter.pieces().len();
        if n >= max && (0..n).any(|i| !rp.meets_target(&self.flat(i).pattern)) {
            self.refused
                .push(Refusal::RefinementBudget { max_segments: max });
        }
    }

    /// What trying piece `i`, stuck as `s`, again could change while there
    /// are `n` pieces.
    fn retry(&self, s: &Stuck, i: usize, n: usize) -> Retry {
        let split = self.split_for(i, n);
        if s.may_change(split, self.min_share(split, i))
            || (self.rule > s.rule && split != Split::No)
        {
            Retry::All
        } else if self.apex && !s.apex && split != Split::No {
            Retry::Apex
        } else {
            Retry::No
        }
    }

    /// What piece `i` may be given while there are `n` pieces.
    fn split_for(&self, i: usize, n: usize) -> Split {
        let (rp, max) = (&self.params.refine, self.params.cut.max_segments);
        // a pattern that folds cannot be cut from one sheet, nor one
        // that misses by far on more than a sliver be formed back: it
        // may be split beyond the piece budget
        if n < max {
            Split::WithinBudget
        } else if self.beyond
            && self.params.cut.method == Method::Refined
            && n < max + rp.extra_segments
            && (rp.unusable(&self.flat(i).pattern)
                || self.held_unusable.contains(&self.segmenter.uid(i)))
        {
            // (the baseline keeps to its budget: evaluations compare it
            // with flatcut at equal piece counts)
            Split::BeyondBudget
        } else {
            Split::No
        }
    }

    /// The smallest share of the whole area a level-set split of piece `w`
    /// may leave under `split`: the cut's minimum, or for a piece split
    /// because it is unusable ([`Self::split_for`]'s rule, within the
    /// budget or beyond it) [`UNUSABLE_PART_SHARE`] of the piece where that
    /// is less.
    fn min_share(&self, split: Split, w: usize) -> f64 {
        let unusable = split == Split::BeyondBudget
            || (split == Split::WithinBudget
                && self.params.cut.method == Method::Refined
                && (self.params.refine.unusable(&self.flat(w).pattern)
                    || self.held_unusable.contains(&self.segmenter.uid(w))));
        part_min_share(
            self.params.cut.min_share(),
            self.segmenter.share(w),
            unusable,
        )
    }

    /// Refinement at one budget, `max_segments`. A change may raise the
    /// job's worst `edge_max` on the way to a better segmentation
    /// (elephant: a dart took a piece from 0.85 to 2.47, two cuts then
    /// brought it to 0.53); the segmentation before such a change is kept
    /// as an [`Excursion`], and restored if refinement ends without coming
    /// back below it. Refinement then goes on from there `steady`: no
    /// change may raise the worst any more (so there is at most one
    /// restore). So it never ends with a worst `edge_max` above one it had
    /// (mannequin-devil at `max_segments` 16: 5.22 before this, against
    /// 3.19 at 8).
    fn refine(&mut self) -> Result<()> {
        let mut excursion: Option<Excursion<'a>> = None;
        let mut steady = false;
        while !self.needless() {
            let n = self.segmenter.pieces().len();
            let worst = (0..n)
                .filter(|&i| {
                    self.stuck
                        .get(&self.segmenter.uid(i))
                        .is_none_or(|s| self.retry(s, i, n) != Retry::No)
                })
                .filter(|&i| !self.meets_aim(i))
                .max_by(|&a, &b| {
                    let (ba, bb) = (
                        Badness::of(&self.flat(a).pattern),
                        Badness::of(&self.flat(b).pattern),
                    );
                    ba.partial_cmp(&bb)
                        .unwrap_or(std::cmp::Ordering::Equal)
                        .then(b.cmp(&a))
                });
            let Some(w) = worst else {
                let Some(e) = excursion.take() else { break };
                tracing::info!(
                    worst = %self.worst(),
                    before = %e.worst,
                    "refinement ended above the worst edge_max it had: its changes since undone"
                );
                self.restore(e.before);
                steady = true;
                continue;
            };
            let split = self.split_for(w, n);
            let uid = self.segmenter.uid(w);
            let job = self.worst();
            let ceiling = steady.then_some(job.edge_max);
            let retry = self
                .stuck
                .get(&uid)
                .map_or(Retry::All, |s| self.retry(s, w, n));
            let earlier = self.stuck.remove(&uid).map(|s| s.tried);
            match self.recut(w, split, ceiling, earlier.as_deref(), retry)? {
                Recut::Stuck(mut tried) => {
                    let min_share = self.min_share(split, w);
                    if retry == Retry::Apex {
                        tried.splice(0..0, earlier.into_iter().flatten());
                    }
                    self.stuck.insert(
                        uid,
                        Stuck::new(split, min_share, tried, self.apex, self.rule),
                    );
                }
                Recut::Change(change) => {
                    let before = Badness::of(&self.flat(w).pattern);
                    if excursion.is_none() && change.badness().raises(before, job.edge_max) {
                        excursion = Some(Excursion {
                            before: self.clone(),
                            worst: job,
                        });
                    }
                    self.apply(w, *change);
                    if excursion
                        .as_ref()
                        .is_some_and(|e| self.worst().within(e.worst))
                    {
                        excursion = None;
                    }
                }
            }
        }
        Ok(())
    }

    /// Finds how to refine piece `w`: a dart first (it adds no piece),
    /// taken at once if it meets the target; else the separating cuts in
    /// turn (as `split` allows), the first that improves the piece taken
    /// unless the dart is as good; else the dart if it improves the piece;
    /// else [`Recut::Stuck`] with what was tried. With a `ceiling`, no
    /// change may raise the worst `edge_max` above it; beyond the budget no
    /// split may raise the piece's own. A dart `earlier` attempts settled
    /// is not tried again.
    fn recut(
        &mut self,
        w: usize,
        split: Split,
        ceiling: Option<f64>,
        earlier: Option<&[Attempt]>,
        retry: Retry,
    ) -> Result<Recut> {
        let rp = &self.params.refine;
        let before = Badness::of(&self.flat(w).pattern);
        let mut reasons = Vec::new();
        let aim = self.aim(w);
        let worst = Region::of(self.flat(w), aim);
        let settled = earlier
            .into_iter()
            .flatten()
            .find(|a| a.dart_settled())
            .cloned();
        // (retried for its apex splits alone, its dart is as it was)
        let darted = match settled {
            _ if retry == Retry::Apex => None,
            Some(attempt) => {
                reasons.push(attempt);
                None
            }
            None => self.try_dart(w, &worst, before, aim, ceiling, &mut reasons),
        };
        let darted = match darted {
            Some(f) if within(&f.pattern, aim) => {
                return Ok(Recut::Change(Box::new(Change::Dart(f))));
            }
            darted => darted,
        };
        // beyond the budget a split must not raise the worst edge either,
        // unless it removes flaws: a job's worst edge_max never rises
        // because max_segments was passed
        let split_ceiling = match split {
            Split::BeyondBudget => Some(before.edge_max),
            Split::WithinBudget | Split::No => ceiling,
        };
        let clock = Instant::now();
        let mut candidates = Vec::new();
        if split != Split::No {
            let (piece, flat) = (&self.segmenter.pieces()[w], self.flat(w));
            if retry != Retry::Apex {
                candidates = self::candidates(piece, flat, &worst.triangles, self.params);
            }
            if self.apex {
                candidates.extend(apex_splits(piece, flat, &worst));
            }
        }
        self.cut_ms += ms(clock);
        // the smallest part a level-set candidate may leave (piece `w`'s
        // share is the same for every candidate)
        let min_share = self.min_share(split, w);
        let apexes = self.dart_apexes(w);
        let split_gain = self.split_gain();
        for (kind, id, through) in candidates {
            // (the segmentation is thrown away: what is left is not tried)
            if self.needless() {
                break;
            }
            let clock = Instant::now();
            let proposal = match through {
                Through::Seeds(seeds) => self.segmenter.propose(w, &seeds, id),
                Through::Level(phi, level) => {
                    self.segmenter.propose_split(w, &phi, level, min_share, id)
                }
            };
            self.cut_ms += ms(clock);
            let proposal = match proposal {
                Ok(p) => p,
                Err(problem) => {
                    reasons.push(Attempt::CutRefused {
                        cut: kind,
                        id,
                        problem,
                    });
                    continue;
                }
            };
            let clock = Instant::now();
            let parts: Result<Vec<Flat>> = proposal
                .parts()
                .par_iter()
                .map(|p| Flat::of_part(p, &apexes, self.params, self.memo))
                .collect();
            self.flatten_ms += ms(clock);
            let parts = match parts {
                Ok(p) => p,
                Err(e) => {
                    reasons.push(Attempt::PartFails {
                        cut: kind,
                        id,
                        error: e.to_string(),
                    });
                    continue;
                }
            };
            let patterns: Vec<&Pattern> = parts.iter().map(|f| &f.pattern).collect();
            let after = Badness::worst(patterns.iter().copied());
            // a split is also worth what it brings within the aim: by the
            // sparing rule a held-over piece's, once stuck within the
            // budget; by the eager rule any piece's. A held-over piece
            // (aimed below the target) is split wherever its parts are no
            // worse as flattened: what the hold costs depends on the
            // outline it holds, which the split changes and the patterns
            // before the hold cannot show, so `refine_held` keeps the round
            // only where the job as held advances (head at `--max-segments 64`: area in target
            // 86.4 -> 95.0 %, worst 0.0388 -> 0.0369; its piece of 5.4 %
            // of the area at 0.0193 before the hold, 0.0388 held, had
            // parts at 0.0192; the 15 shared meshes at the default, the
            // ladder 4..32 on head, holes and mannequin-devil and the
            // xatlas counts to 114 unchanged)
            let aimed = match self.rule {
                SplitRule::Sparing => self.apex && aim < rp.edge_max_target,
                SplitRule::Eager => true,
            };
            let worth = after.worth(before, aim, &split_gain)
                || (aimed && brings_within(&patterns, after, before, aim))
                || (aim < rp.edge_max_target && after.within(before));
            if !worth {
                reasons.push(Attempt::PartsWorse {
                    cut: kind,
                    id,
                    after,
                    before,
                });
                continue;
            }
            if let Some(ceiling) = split_ceiling.filter(|&c| after.raises(before, c)) {
                reasons.push(Attempt::PartsRaiseWorst {
                    cut: kind,
                    id,
                    after,
                    ceiling,
                });
                continue;
            }
            if let Some(d) = &darted {
                let dart_badness = Badness::of(&d.pattern);
                if !after.improves_on(dart_badness, rp) {
                    reasons.push(Attempt::NoBetterThanDart {
                        cut: kind,
                        id,
                        after,
                        dart: dart_badness,
                    });
                    break;
                }
            }
            return Ok(Recut::Change(Box::new(Change::Split {
                kind,
                proposal,
                parts,
            })));
        }
        Ok(darted.map_or(Recut::Stuck(reasons), |f| {
            Recut::Change(Box::new(Change::Dart(f)))
        }))
    }

    /// The apexes of piece `w`'s darts, as points of the input (both ends
    /// of each dart's slit: its end on the boundary is no apex in a part
    /// either, and [`dart`] refuses it there).
    fn dart_apexes(&self, w: usize) -> Vec<u32> {
        let point = &self.segmenter.pieces()[w].point;
        self.flat(w)
            .disk
            .seams
            .iter()
            .filter(|s| s.dart)
            .filter_map(|s| Some([*s.vertices.first()?, *s.vertices.last()?]))
            .flatten()
            .map(|v| point[v as usize])
            .collect()
    }

    /// Makes the change [`Self::recut`] found for piece `w`.
    fn apply(&mut self, w: usize, change: Change) {
        let before = Badness::of(&self.flat(w).pattern);
        let after = change.badness();
        self.judged = None;
        match change {
            Change::Dart(f) => {
                tracing::info!(%before, %after, "dart cut");
                self.prior.remove(&self.segmenter.uid(w));
                self.flats.insert(self.segmenter.uid(w), f);
            }
            Change::Split {
                kind,
                proposal,
                parts,
            } => {
                let old = self.segmenter.uid(w);
                let count = parts.len();
                let mut line = self.segmenter.apply(proposal);
                line.kind = kind;
                self.flats.remove(&old);
                self.prior.remove(&old);
                // (its parts are new pieces, judged afresh)
                self.held_unusable.remove(&old);
                let aim = self.aims.remove(&old);
                for (i, f) in (w..w + count).zip(parts) {
                    let uid = self.segmenter.uid(i);
                    self.flats.insert(uid, f);
                    if let Some(aim) = aim {
                        self.aims.insert(uid, aim);
                    }
                }
                tracing::info!(%kind, %before, %after, "segment re-cut");
                self.cuts.push(line);
            }
        }
    }

    /// Piece `w` with one more dart, to the apex of the `worst` region,
    /// flattened; `None` (and the reason in `reasons`) when a dart cannot be
    /// cut or does not improve on `before`.
    fn try_dart(
        &mut self,
        w: usize,
        worst: &Region,
        before: Badness,
        aim: f64,
        ceiling: Option<f64>,
        reasons: &mut Vec<Attempt>,
    ) -> Option<Flat> {
        let rp = &self.params.refine;
        let flat = self.flat(w);
        let darts = flat.disk.seams.iter().filter(|s| s.dart).count();
        if darts >= rp.max_darts {
            reasons.push(Attempt::DartLimit {
                max_darts: rp.max_darts,
            });
            return None;
        }
        let clock = Instant::now();
        let failed = |e: &dyn std::fmt::Display| Attempt::DartFailed {
            error: e.to_string(),
        };
        let darted = dart_apex(flat, worst)
            .ok_or(Attempt::NoDartApex)
            .and_then(|apex| dart(&flat.disk, apex).map_err(|e| failed(&e)))
            .and_then(|disk| {
                self.memo
                    .flatten(&disk.mesh)
                    .map(|pattern| Flat { disk, pattern })
                    .map_err(|e| failed(&e))
            });
        self.flatten_ms += ms(clock);
        match darted {
            Ok(f) => {
                let after = Badness::of(&f.pattern);
                if !after.worth(before, aim, rp) {
                    reasons.push(Attempt::DartWorse { after, before });
                } else if let Some(ceiling) = ceiling.filter(|&c| after.raises(before, c)) {
                    reasons.push(Attempt::DartRaisesWorst { after, ceiling });
                } else {
                    return Some(f);
                }
            }
            Err(why) => reasons.push(why),
        }
        None
    }

    /// The segments in their final order, each with its flattening; a line
    /// in `refused` for every segment left missing the target.
    fn finish(mut self) -> Plan {
        let segments = self.segmenter.segments();
        let rp = &self.params.refine;
        let mut flats = Vec::with_capacity(segments.len());
        for i in 0..segments.len() {
            let uid = self.segmenter.uid(i);
            let aim = self.aim(i);
            let Some(f) = self.flats.remove(&uid) else {
                continue;
            };
            if !within(&f.pattern, aim) {
                let d = &f.pattern.distortion;
                self.refused.push(Refusal::MissesTarget {
                    segment: i,
                    edge_max: d.edge_max,
                    edge_max_target: rp.edge_max_target,
                    flipped: d.flipped,
                    overlaps: d.overlaps,
                    tried: self.stuck.remove(&uid).map(|s| s.tried).unwrap_or_default(),
                    held_over: false,
                    aim: self.aims.get(&uid).copied(),
                });
            }
            flats.push(f);
        }
        Plan {
            segments,
            flats,
            held: self.judged.map(|j| j.held),
            cuts: self.cuts,
            refused: self.refused,
            cut_ms: self.cut_ms,
            flatten_ms: self.flatten_ms,
            flatten_threads: self.threads,
        }
    }
}

/// Something the segmentation did not do, or a segment it left missing
/// the target, as data (report.json `refused_cuts`, each with its sentence
/// as `message`).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Refusal {
    /// A feature cluster of the paper's loop that was not cut.
    Cluster(ClusterRefusal),
    /// Nothing was cut: every component flattens within the target, or
    /// (`slivers_only`) within it on 99 % of its edge length (`edge_p99`):
    /// a developable surface is not cut for the sake of a few sliver
    /// triangles of the mesh.
    Uncut {
        edge_max_target: f64,
        slivers_only: bool,
    },
    /// The segmentation found was not kept: it does not buy the gain a
    /// seam must buy over the uncut surface.
    CutsNotKept {
        cuts: usize,
        after: Badness,
        before: Badness,
        min_gain: f64,
    },
    /// A refusal of the segmentation that was not kept.
    NotKept { refusal: Box<Refusal> },
    /// The feature-blind baseline could split no piece further.
    BlindStopped {
        segments: usize,
        problem: CutProblem,
    },
    /// Refinement stopped at the piece budget with pieces over target.
    RefinementBudget { max_segments: usize },
    /// At a rung of the ladder (`max_segments`), the segmentation below
    /// refined further and the job worked out anew were both worse once
    /// held than the one below, of `pieces`, which was kept.
    LargerBudgetWorse {
        max_segments: usize,
        pieces: usize,
        kept: Published,
        refined_further: Published,
        anew: Published,
        /// Refined further in the other [`SplitRule`] mode.
        other_rule: Published,
    },
    /// A segment left missing the target, and what was tried on it.
    MissesTarget {
        segment: usize,
        edge_max: f64,
        edge_max_target: f64,
        flipped: usize,
        overlaps: usize,
        tried: Vec<Attempt>,
        /// It met the target until its seams were held to their 3D length
        /// ([`restate_misses`]), so refinement tried nothing more on it.
        held_over: bool,
        /// The `edge_max` it was refined towards before the hold, for its
        /// held pattern to meet the target ([`State::refine_held`]).
        aim: Option<f64>,
    },
}

/// Every segment's [`Refusal::MissesTarget`] said again from its final
/// pattern (`patterns[i]` of segment `i`), once its seams were held
/// ([`crate::flatten::hold_seams`], after the plan): a segment the hold
/// took over the target gets one (nothing was tried on it), one it
/// brought within loses its own, and the figures are the final ones.
pub fn restate_misses(refused: &mut Vec<Refusal>, patterns: &[&Pattern], rp: &RefineParams) {
    let mut tried: HashMap<usize, (Vec<Attempt>, Option<f64>)> = HashMap::new();
    refused.retain_mut(|r| match r {
        Refusal::MissesTarget {
            segment,
            tried: t,
            aim,
            ..
        } => {
            tried.insert(*segment, (std::mem::take(t), *aim));
            false
        }
        _ => true,
    });
    for (segment, p) in patterns.iter().enumerate() {
        if !rp.meets_target(p) {
            let d = &p.distortion;
            let before = tried.remove(&segment);
            refused.push(Refusal::MissesTarget {
                segment,
                edge_max: d.edge_max,
                edge_max_target: rp.edge_max_target,
                flipped: d.flipped,
                overlaps: d.overlaps,
                held_over: before.is_none(),
                aim: before.as_ref().and_then(|b| b.1),
                tried: before.map(|b| b.0).unwrap_or_default(),
            });
        }
    }
}

/// One refinement step tried on a piece and not kept.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "attempt", rename_all = "snake_case")]
pub enum Attempt {
    /// The piece has `max_darts` darts already.
    DartLimit { max_darts: usize },
    /// No interior vertex of positive curvature where the piece misses.
    NoDartApex,
    /// The dart could not be cut or flattened.
    DartFailed { error: String },
    /// The dart's pattern is not better enough.
    DartWorse { after: Badness, before: Badness },
    /// A separating cut could not be made.
    CutRefused {
        cut: CutKind,
        id: usize,
        problem: CutProblem,
    },
    /// A part of the cut does not flatten.
    PartFails {
        cut: CutKind,
        id: usize,
        error: String,
    },
    /// The cut's parts are not better enough than the piece.
    PartsWorse {
        cut: CutKind,
        id: usize,
        after: Badness,
        before: Badness,
    },
    /// The dart would raise the worst `edge_max` above `ceiling`
    /// ([`Badness::raises`]).
    DartRaisesWorst { after: Badness, ceiling: f64 },
    /// The cut's parts would raise the worst `edge_max` above `ceiling`
    /// ([`Badness::raises`]).
    PartsRaiseWorst {
        cut: CutKind,
        id: usize,
        after: Badness,
        ceiling: f64,
    },
    /// The cut's parts are no better than the dart.
    NoBetterThanDart {
        cut: CutKind,
        id: usize,
        after: Badness,
        dart: Badness,
    },
}

impl Attempt {
    /// Whether this is a dart's attempt whose outcome the same piece would
    /// have again at any budget or ceiling.
    fn dart_settled(&self) -> bool {
        matches!(
            self,
            Attempt::DartLimit { .. }
                | Attempt::NoDartApex
                | Attempt::DartFailed { .. }
                | Attempt::DartWorse { .. }
        )
    }
}

impl std::fmt::Display for Attempt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Attempt::DartLimit { max_darts } => {
                write!(f, "no dart: it has max_darts = {max_darts} already")
            }
            Attempt::NoDartApex => write!(
                f,
                "no dart: the region missing the target has no interior vertex of positive curvature"
            ),
            Attempt::DartFailed { error } => write!(f, "no dart: {error}"),
            Attempt::DartWorse { after, before } => {
                write!(f, "dart: gives {after} against {before}")
            }
            Attempt::CutRefused { cut, id, problem } => write!(f, "{cut} {id}: {problem}"),
            Attempt::PartFails { cut, id, error } => {
                write!(f, "{cut} {id}: a part does not flatten: {error}")
            }
            Attempt::PartsWorse {
                cut,
                id,
                after,
                before,
            } => write!(f, "{cut} {id}: its parts have {after} against {before}"),
            Attempt::DartRaisesWorst { after, ceiling } => write!(
                f,
                "dart: gives {after}, above the worst edge_max {ceiling:.4} it must not raise"
            ),
            Attempt::PartsRaiseWorst {
                cut,
                id,
                after,
                ceiling,
            } => write!(
                f,
                "{cut} {id}: its parts have {after}, above the worst edge_max {ceiling:.4} they must not raise"
            ),
            Attempt::NoBetterThanDart {
                cut,
                id,
                after,
                dart,
            } => write!(
                f,
                "{cut} {id}: its parts ({after}) are no better than a dart ({dart})"
            ),
        }
    }
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::Cluster(c) => write!(f, "{c}"),
            Refusal::Uncut {
                edge_max_target,
                slivers_only: false,
            } => write!(
                f,
                "not cut: every component flattens within the target (edge_max <= {edge_max_target}, no flips, no overlaps)"
            ),
            Refusal::Uncut {
                edge_max_target, ..
            } => write!(
                f,
                "not cut: every component flattens within the target on 99 % of its edge length (edge_p99 <= {edge_max_target}, no flips, no overlaps); the edges over it are slivers no seam is worth"
            ),
            Refusal::CutsNotKept {
                cuts,
                after,
                before,
                min_gain,
            } => write!(
                f,
                "not cut: the {cuts} cut(s) found leave {after} against {before} uncut, less than the gain of {} % a seam must buy",
                100.0 * min_gain
            ),
            Refusal::NotKept { refusal } => write!(f, "(not kept) {refusal}"),
            Refusal::BlindStopped { segments, problem } => write!(
                f,
                "feature-blind split: stopped at {segments} segments, no piece could be halved: {problem}"
            ),
            Refusal::RefinementBudget { max_segments } => write!(
                f,
                "refinement: max_segments = {max_segments} reached, so segments missing the target could only be given darts"
            ),
            Refusal::LargerBudgetWorse {
                max_segments,
                pieces,
                kept,
                refined_further,
                anew,
                other_rule,
            } => write!(
                f,
                "refinement at max_segments = {max_segments}: the {pieces} pieces of the budget below kept ({kept}, seams held); refined further it gave {refined_further}, worked out anew {anew}, refined further with the other rule for splits that bring area within the target {other_rule}"
            ),
            Refusal::MissesTarget {
                segment,
                edge_max,
                edge_max_target,
                flipped,
                overlaps,
                tried,
                held_over,
                aim,
            } => {
                write!(
                    f,
                    "segment {segment} misses the target: edge_max {edge_max:.4} (target {edge_max_target}), {flipped} flipped, {overlaps} overlaps"
                )?;
                if *held_over {
                    f.write_str(
                        "; it met the target until its seams were held to their 3D length, so refinement did not cut it further",
                    )?;
                }
                if let Some(aim) = aim {
                    write!(
                        f,
                        "; it met the target until its seams were held to their 3D length, so refinement aimed it at edge_max {aim:.4} before the hold"
                    )?;
                }
                for (i, t) in tried.iter().enumerate() {
                    f.write_str(if i == 0 {
                        "; no re-cut improved it: "
                    } else {
                        "; "
                    })?;
                    write!(f, "{t}")?;
                }
                Ok(())
            }
        }
    }
}

/// Where a candidate cut runs: through seed vertices of the piece (the
/// paper's construction), or along a level set of a value per vertex.
enum Through {
    Seeds(Vec<u32>),
    Level(Vec<f64>, f64),
}

/// The separating cuts to try on a piece that misses the target, in order:
/// the paper's method on the piece alone (its feature clusters, largest
/// first, at most `tries`), then through the region where its pattern
/// misses the target (`worst`, from [`worst_triangles`]), then across the
/// pattern halfway along its long axis (the pattern lies along x, see
/// [`crate::flatten::flatten`]): a piece too curved to lie flat in one
/// piece, such as a horn, is halved where it is longest.
fn candidates(
    piece: &Piece,
    flat: &Flat,
    worst: &[u32],
    params: &JobParams,
) -> Vec<(CutKind, usize, Through)> {
    let cp = &params.cut;
    let topo = Topology::build(&piece.mesh);
    let geo = Geometry::compute(&piece.mesh, &topo);
    let feats = features::compute(&piece.mesh, &topo, &geo, &params.features);
    let mut out: Vec<(CutKind, usize, Through)> = clusters(
        &topo,
        &feats.feature,
        cp.cluster_hops,
        cp.min_cluster_size.max(1),
    )
    .into_iter()
    .take(cp.tries.max(1))
    .enumerate()
    .map(|(id, c)| (CutKind::Refinement, id, Through::Seeds(c)))
    .collect();
    let mut seeds: Vec<u32> = worst
        .iter()
        .flat_map(|&t| flat.disk.mesh.triangles[t as usize])
        .map(|v| flat.disk.origin[v as usize])
        .filter(|&o| o != NONE)
        .collect();
    seeds.sort_unstable();
    seeds.dedup();
    if !seeds.is_empty() {
        out.push((CutKind::WorstRegion, 0, Through::Seeds(seeds)));
    }
    let x = pattern_axis(piece, flat, 0);
    if x.iter().all(|v| v.is_finite()) {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        out.push((CutKind::PatternSplit, 0, Through::Level(x, 0.5 * (lo + hi))));
    }
    // an unusable pattern's x (folded, or a stalled injective fallback)
    // says little about the surface: halve the piece by where its vertices
    // are and which way they face instead (tried only there: on a usable
    // piece it made worse choices than the above on head and elephant)
    if params.refine.unusable(&flat.pattern)
        && let Some(phi) = blind::two_means(&piece.mesh, &topo)
    {
        out.push((CutKind::MeansSplit, 0, Through::Level(phi, 0.0)));
    }
    out
}

/// The apex splits of a piece that misses the target: across its pattern,
/// along x and along y, through the interior vertex of the `worst` region
/// with the largest angle defect |2π − θ| (eq. 11), which then lies on the
/// seam. Its defect no longer stretches the pattern around it: each part
/// takes a share of θ as a corner of its outline, free to open or close.
/// A dart relieves only a positive defect; the apex split a saddle too.
const APEXES: usize = 8;
fn apex_splits(piece: &Piece, flat: &Flat, worst: &Region) -> Vec<(CutKind, usize, Through)> {
    let apexes: Vec<u32> = defect_apexes(flat, worst, f64::abs, APEXES)
        .into_iter()
        .map(|v| flat.disk.origin[v as usize])
        .filter(|&v| v != NONE)
        .collect();
    let axes = [0, 1].map(|axis| pattern_axis(piece, flat, axis));
    if apexes.is_empty() || axes.iter().flatten().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    apexes
        .into_iter()
        .enumerate()
        .flat_map(|(rank, apex)| {
            axes.iter().enumerate().map(move |(axis, phi)| {
                let level = phi[apex as usize];
                (
                    CutKind::ApexSplit,
                    2 * rank + axis,
                    Through::Level(phi.clone(), level),
                )
            })
        })
        .collect()
}

/// How readily a split is worth its seam ([`State::split_gain`],
/// [`brings_within`]). A rung of the [`ladder`] refines the one below
/// further by both ([`State::other_rule`]): greedy refinement does not
/// know which goes further. Ordered from the strictest: a split the eager
/// rule refuses the sparing one refuses too, so a piece stuck by the eager
/// rule is not tried again by the sparing one ([`State::retry`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum SplitRule {
    /// `min_gain` as configured; what the parts bring within the aim
    /// counts only for held-over pieces (aimed below the target), once
    /// refinement within the budget is stuck ([`State::apex`]). The
    /// default's one rung refines by this alone.
    Sparing,
    /// `min_gain` scaled to the budget like `min_area_share`
    /// (`BASE_SEGMENTS / max_segments`: a larger budget has pieces to
    /// spare for smaller gains), and what the parts bring within the aim
    /// counts for every piece from the start.
    Eager,
}

impl SplitRule {
    fn other(self) -> Self {
        match self {
            Self::Sparing => Self::Eager,
            Self::Eager => Self::Sparing,
        }
    }
}

/// The share of a piece's area its parts must bring within its aim for
/// [`brings_within`].
const WITHIN_SHARE: f64 = 0.5;

/// Whether the `parts` (their worst `after`) of a piece that was `before`
/// (held over the target, so aimed below it) bring at least [`WITHIN_SHARE`] of its area within
/// `aim`, with no flaw and none worse than the piece: worth its seam for
/// the area it brings within the target once held, though its worst part
/// gains too little on the piece (holes at `--max-segments 64`: a piece
/// of 14 % of the area, at 0.0186 against an aim of 0.0133, was cut only
/// into parts whose worst was 0.0169, 9 % lower).
fn brings_within(parts: &[&Pattern], after: Badness, before: Badness, aim: f64) -> bool {
    let total: f64 = parts.iter().map(|p| p.area_3d).sum();
    let within: f64 = parts
        .iter()
        .filter(|p| self::within(p, aim))
        .map(|p| p.area_3d)
        .sum();
    after.flaws == 0 && after.edge_max <= before.edge_max && within >= WITHIN_SHARE * total
}

/// Each piece vertex's coordinate `axis` in `flat`'s pattern (a vertex a
/// dart duplicated takes one of its copies: the two lie side by side); NaN
/// for a vertex the disk lost.
fn pattern_axis(piece: &Piece, flat: &Flat, axis: usize) -> Vec<f64> {
    let mut out = vec![f64::NAN; piece.mesh.vertex_count()];
    for (v, &o) in flat.disk.origin.iter().enumerate() {
        if o != NONE && out[o as usize].is_nan() {
            out[o as usize] = flat.pattern.uv[v][axis];
        }
    }
    out
}

/// Whether `p` has no flaw and its `edge_max` is within `aim`
/// ([`Badness::meets`]).
fn within(p: &Pattern, aim: f64) -> bool {
    Badness::of(p).meets(aim)
}

/// The region where a pattern misses the target: the triangles of the
/// disk that are flipped or stretched by more than `1 + target`, worst
/// first; at least the ten worst triangles, so a region exists even when
/// only an edge misses.
fn worst_triangles(flat: &Flat, target: f64) -> Vec<u32> {
    let tris = &flat.disk.mesh.triangles;
    let uv = &flat.pattern.uv;
    // The pattern runs counter-clockwise, so a flipped triangle has a
    // negative signed area; it ranks above every stretch.
    let badness: Vec<f64> = tris
        .iter()
        .zip(&flat.pattern.stretch)
        .map(|(t, &s)| {
            let [a, b, c] = t.map(|v| uv[v as usize]);
            let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            if area <= 0.0 || s.is_nan() {
                f64::INFINITY
            } else {
                s
            }
        })
        .collect();
    let mut order: Vec<u32> = (0..tris.len() as u32).collect();
    order.sort_by(|&a, &b| {
        badness[b as usize]
            .total_cmp(&badness[a as usize])
            .then(a.cmp(&b))
    });
    let over = order
        .iter()
        .take_while(|&&t| badness[t as usize] > 1.0 + target)
        .count();
    order.truncate(over.max(10));
    order
}

/// The apex of a dart for a pattern missing the target: of the interior
/// vertices of the `worst` triangles, the one with the largest positive
/// angle defect 2π − θ (eq. 11 before the absolute value) on the disk. Only
/// there does a slit open into a gap; at a saddle (θ > 2π) its two sides
/// would have to overlap in the plane.
fn dart_apex(flat: &Flat, worst: &Region) -> Option<u32> {
    defect_apexes(flat, worst, |d| d, 1).first().copied()
}

/// A pattern's worst region ([`worst_triangles`]) with, per vertex of its
/// disk, the angle sum θ (eq. 11) and whether it lies on the outline: made
/// on first use and kept, so one recut's dart apex and apex splits read
/// one pass over the disk.
struct Region {
    triangles: Vec<u32>,
    sums: std::cell::OnceCell<(Vec<f64>, Vec<bool>)>,
}

impl Region {
    fn of(flat: &Flat, target: f64) -> Self {
        Self {
            triangles: worst_triangles(flat, target),
            sums: std::cell::OnceCell::new(),
        }
    }

    /// θ and the outline flags of `mesh`, the disk the region is of.
    fn sums(&self, mesh: &Mesh) -> &(Vec<f64>, Vec<bool>) {
        self.sums.get_or_init(|| {
            let topo = Topology::build(mesh);
            let geo = Geometry::compute(mesh, &topo);
            let mut theta = vec![0.0f64; mesh.vertex_count()];
            for (t, tri) in mesh.triangles.iter().enumerate() {
                for k in 0..3 {
                    theta[tri[k] as usize] += geo.corner_angle[t][k];
                }
            }
            (theta, topo.boundary_vertex)
        })
    }
}

/// Of the interior vertices of the `worst` triangles, the one whose angle
/// defect 2π − θ scores highest by `score` (`None` where it is not
/// positive).
fn defect_apexes(
    flat: &Flat,
    worst: &Region,
    score: impl Fn(f64) -> f64,
    count: usize,
) -> Vec<u32> {
    let mesh = &flat.disk.mesh;
    let (theta, boundary) = worst.sums(mesh);
    let mut apexes: Vec<u32> = worst
        .triangles
        .iter()
        .flat_map(|&t| mesh.triangles[t as usize])
        .filter(|&v| !boundary[v as usize] && score(TAU - theta[v as usize]) > 0.0)
        .collect();
    apexes.sort_unstable();
    apexes.dedup();
    let defect = |v: u32| score(TAU - theta[v as usize]);
    apexes.sort_by(|&a, &b| defect(b).total_cmp(&defect(a)).then(a.cmp(&b)));
    apexes.truncate(count);
    apexes
}

/// `mesh` as one piece split by its first apex split ([`apex_splits`]):
/// for `crate::testing`.
pub struct ApexSplitParts {
    /// The pattern of the piece whole.
    pub whole: Pattern,
    /// The apex, a vertex of `mesh`.
    pub apex: u32,
    /// Per part, its vertices (of `mesh`) and its pattern.
    pub parts: Vec<(Vec<u32>, Pattern)>,
}

/// [`ApexSplitParts`] of `mesh`; `None` where it has no apex split or the
/// split is refused.
pub(crate) fn first_apex_split(mesh: &Mesh, params: &JobParams) -> Result<Option<ApexSplitParts>> {
    let topo = Topology::build(mesh);
    let mut segmenter = Segmenter::new(mesh, &topo, &params.cut);
    let memo = Memo::new(&params.flatten, params.refine.edge_max_target);
    let flat = Flat::of(mesh, &memo)?;
    let worst = Region::of(&flat, params.refine.edge_max_target);
    let Some(&apex) = defect_apexes(&flat, &worst, f64::abs, 1).first() else {
        return Ok(None);
    };
    let cuts = apex_splits(&segmenter.pieces()[0], &flat, &worst);
    let Some((_, id, Through::Level(phi, level))) = cuts.into_iter().next() else {
        return Ok(None);
    };
    let Ok(proposal) = segmenter.propose_split(0, &phi, level, params.cut.min_share(), id) else {
        return Ok(None);
    };
    let parts = proposal
        .parts()
        .iter()
        .map(|p| {
            Ok((
                p.point.clone(),
                Flat::of_part(p, &[], params, &memo)?.pattern,
            ))
        })
        .collect::<Result<_>>()?;
    Ok(Some(ApexSplitParts {
        apex: flat.disk.origin[apex as usize],
        whole: flat.pattern,
        parts,
    }))
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    fn badness(flaws: usize, edge_max: f64, edge_rms: f64) -> Badness {
        Badness {
            flaws,
            edge_max,
            edge_rms,
        }
    }

    #[test]
    fn a_cut_result_settles_only_without_flaws_and_better_than_the_folded_distortion() {
        let rp = RefineParams::default();
        let folded = badness(4, 0.26, 0.038);
        assert!(settles(badness(0, 0.12, 0.012), folded, &rp));
        // a flaw of its own: the injective uncut pattern might beat it
        assert!(!settles(badness(1, 0.14, 0.012), folded, &rp));
        // worse than the folded distortion: the fallback's answer is needed
        assert!(!settles(badness(0, 0.30, 0.040), folded, &rp));
        // better than the folded distortion, but not than what the
        // fallback may gain on it (0.6 × 0.26 = 0.156 in edge_max)
        assert!(!settles(badness(0, 0.20, 0.033), folded, &rp));
    }

    #[test]
    fn a_change_that_brings_a_piece_within_its_aim_is_worth_a_seam_whatever_its_gain() {
        let rp = RefineParams::default();
        let target = rp.edge_max_target;
        let before = badness(0, 0.0205, 0.006);
        // 5 % lower: less than min_gain, but within the target
        let after = badness(0, 0.0195, 0.006);
        assert!(!after.improves_on(before, &rp));
        assert!(after.worth(before, target, &rp));
        // not within a tighter aim (the hold's): the gain alone decides
        assert!(!after.worth(before, 0.015, &rp));
        // within the target but with a flip: not a pattern to cut
        assert!(!badness(1, 0.0195, 0.006).worth(before, target, &rp));
        // a piece already within its aim is cut only for the gain
        let within = badness(0, 0.019, 0.006);
        assert!(!badness(0, 0.018, 0.006).worth(within, target, &rp));
        assert!(badness(0, 0.015, 0.005).worth(within, target, &rp));
    }

    /// Parts with 60 % of the area within the aim, the worst no worse than
    /// the piece, bring it within; not with 40 %, nor with a part worse
    /// than the piece or one that folds.
    #[test]
    fn a_split_brings_a_held_over_piece_within_its_aim_by_the_area_it_puts_there() {
        let before = badness(0, 0.0186, 0.005);
        let aim = 0.0133;
        let part = |edge_max: f64, area: f64| Pattern {
            area_3d: area,
            ..pattern(edge_max)
        };
        let brings_within = |parts: &[&Pattern], before, aim| {
            brings_within(parts, Badness::worst(parts.iter().copied()), before, aim)
        };
        let (inside, outside) = (part(0.012, 0.6), part(0.0185, 0.4));
        assert!(brings_within(&[&inside, &outside], before, aim));
        let (small, large) = (part(0.012, 0.4), part(0.0185, 0.6));
        assert!(!brings_within(&[&small, &large], before, aim));
        let worse = part(0.0190, 0.4);
        assert!(!brings_within(&[&inside, &worse], before, aim));
        let mut folded = part(0.0185, 0.4);
        folded.distortion.flipped = 1;
        assert!(!brings_within(&[&inside, &folded], before, aim));
    }

    /// man at `--max-segments 833`: a piece of 0.04 % of the area, unusable,
    /// within the budget, where a part must hold 0.031 % of the whole. Its
    /// parts may go down to a quarter of it; a usable piece's may not, nor
    /// may an unusable large piece's go below the cut's minimum.
    #[test]
    fn an_unusable_piece_may_be_split_into_parts_down_to_a_quarter_of_it() {
        let min = 0.0003125;
        assert_eq!(part_min_share(min, 0.0004, true), 0.0001);
        assert_eq!(part_min_share(min, 0.0004, false), min);
        assert_eq!(part_min_share(min, 0.1, true), min);
    }

    /// A pattern with only the figures [`restate_misses`] reads.
    fn pattern(edge_max: f64) -> Pattern {
        Pattern {
            uv: Vec::new(),
            distortion: crate::flatten::Distortion {
                edge_rms: edge_max / 4.0,
                edge_max,
                edge_p99: edge_max / 2.0,
                area_ratio: 1.0,
                stretch_max: 1.0 + edge_max,
                flipped: 0,
                overlaps: 0,
            },
            stretch: Vec::new(),
            arap_iterations: 0,
            arap_converged: true,
            start: crate::flatten::Start::Lscm,
            outline: Vec::new(),
            area_3d: 1.0,
            area_2d: 1.0,
        }
    }

    /// Segment 0 missed the target before the hold and still does, with
    /// what was tried on it; segment 1 met it and the hold took it over
    /// (held over: nothing was tried, and its message says why); segment 2
    /// missed it and the hold brought it within (its refusal goes).
    #[test]
    fn misses_said_again_after_the_hold_name_the_pieces_it_took_over() {
        let rp = RefineParams::default();
        let missed = |segment: usize, edge_max: f64| Refusal::MissesTarget {
            segment,
            edge_max,
            edge_max_target: rp.edge_max_target,
            flipped: 0,
            overlaps: 0,
            tried: vec![Attempt::NoDartApex],
            held_over: false,
            aim: None,
        };
        let mut refused = vec![missed(0, 0.05), missed(2, 0.03)];
        let held = [pattern(0.06), pattern(0.03), pattern(0.01)];
        restate_misses(&mut refused, &held.iter().collect::<Vec<_>>(), &rp);
        let said: Vec<(usize, f64, bool, usize)> = refused
            .iter()
            .map(|r| match r {
                Refusal::MissesTarget {
                    segment,
                    edge_max,
                    held_over,
                    tried,
                    ..
                } => (*segment, *edge_max, *held_over, tried.len()),
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(said, vec![(0, 0.06, false, 1), (1, 0.03, true, 0)]);
        assert!(refused[1].to_string().contains("until its seams were held"));
        assert!(!refused[0].to_string().contains("until its seams were held"));
    }
}
