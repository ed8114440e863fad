//! The injective fallback: ARAP reweighted by SLIM's weights
//! (Rabinovich, Poranne, Panozzo, Sorkine-Hornung 2017, "Scalable Locally
//! Injective Mappings"), its steps guarded by a barrier energy, from an
//! injective start (Tutte's embedding, or a folded pattern repaired by
//! [`super::repair`]), every step kept injective.
//!
//! ARAP from the LSCM start can fold a pattern where the surface is far
//! from developable (a horn's tip): triangles flip, or the boundary runs
//! over itself. ARAP cannot be made to stay injective by shortening its
//! steps: it has no barrier, so a squashed triangle keeps pulling towards
//! a flip and the steps shrink to nothing. The symmetric Dirichlet energy
//! `Σ_t A_t (σ1² + σ2² + σ1⁻² + σ2⁻²)` (σ the singular values of the
//! triangle's Jacobian `J`) grows without bound as a triangle degenerates,
//! so a line search that never crosses a zero area descends it freely.
//!
//! Alone it is the wrong target for cutting: it punishes compression far
//! more than stretch, and on scans with crumpled spots (mannequin-devil's
//! pieces hold interior vertices whose angles add up to 580–720°) its
//! minimum stretches a few edges 15–40×, where the folded ARAP pattern had
//! 1–4. So the energy is ARAP's with the symmetric Dirichlet term as its
//! barrier: per triangle `f(σ1) + f(σ2)`,
//! `f(σ) = σ² + σ⁻² + κ (σ − 1)²`, κ = [`ARAP_WEIGHT`]. Near the identity
//! the barrier is a small share of it; it only decides near a collapse.
//!
//! - Local step: per triangle, `J = U Σ Vᵀ`, the closest rotation
//!   `R = U Vᵀ` and SLIM's weights (eq. 7) `w² = f′(σ) / (2(σ − 1))
//!   = (σ + 1)(σ² + 1) / σ³ + κ` of its two singular values (in closed
//!   form: `f′(σ) = 2(σ − 1) ((σ + 1)(σ² + 1) / σ³ + κ)`).
//! - Global step: SLIM's proxy `Σ_t A_t |W_t (J_t − R_t)|²`, with
//!   `W = U diag(w1, w2) Uᵀ`, couples u and v wherever `w1 ≠ w2`: a
//!   2n × 2n system, whose numeric factorisation per iteration was 39 % of
//!   mannequin-devil's whole job. Here `W` is replaced by the isotropic
//!   `w̄ I`, `w̄² = max(w1², w2²)`: the step is ARAP's local-global step
//!   reweighted per triangle by `w̄²` (which grows as σ⁻³ where a triangle
//!   collapses), and u and v decouple. The system is one n × n weighted
//!   cotangent Laplacian `H = Σ_t A_t w̄_t² (∇φ_c · ∇φ_c′)` with the two
//!   right-hand sides `b = Σ_t A_t w̄_t² R_t ∇φ_c` (u and v).
//!
//!   This is not SLIM any more: its fixed points are those of the
//!   reweighted ARAP, not the minimum of the energy `E` below, which only
//!   guards the steps (the barrier, and the line search's judge). For
//!   cutting that is the better target. Measured on the 15 shared meshes
//!   at the default config (worst piece's edge_max; the fallback's time):
//!   - against SLIM's 2n × 2n proxy: mannequin-devil 5.22 → 3.29
//!     (13.0 → 3.3 s), man 3.28 → 2.99 (15.6 → 5.0 s), elephant 1.60 →
//!     0.90 (4.2 → 1.4 s), pig 1.33 both (1.9 → 0.5 s); the other eleven
//!     unchanged to four digits;
//!   - against the same matrix with the right-hand side corrected so that
//!     each step is `−H⁻¹ ∇E` (whose fixed point is `E`'s minimum):
//!     mannequin-devil 5.37, man 10.16, elephant 1.60;
//!   - the weights' mean instead of their max: mannequin-devil 2.63, man
//!     3.10, and slower;
//!   - reweighting (and refactoring) only every 4 or 8 iterations: man
//!     38.8, mannequin-devil 5.49.
//!
//!   The pattern is fixed, the values change: one symbolic analysis, a
//!   numeric factorisation per iteration.
//! - Line search: at most 0.9 of the first step at which a triangle's
//!   signed area reaches zero (Smith & Schaefer 2015, §4), halved until the
//!   energy does not rise.
//! - Contact: where the step would make the boundary loop cross itself,
//!   the vertices of the edges that would cross are frozen where they are
//!   (pinned from then on) and the global step is solved again, so the rest
//!   of the pattern keeps relaxing around the contact. Shortening the whole
//!   step instead stalls it: on mannequin-devil's segment 7 the pattern
//!   stopped at edge_rms 0.80 that way, and reaches 0.12 with freezing.
//!   After a few rounds that still cross, the step is halved until the
//!   boundary stays apart.
//! - Stall: from Tutte's embedding of a long piece (triangles squashed by
//!   1e-9 and more) every step towards the 3D shapes crosses a zero area
//!   within a tiny share of its length, and the descent used to stop
//!   there after two iterations as converged (man.off's 5k-triangle
//!   pieces, cheese.off: edge_max 22–244 left as Tutte made it). A step
//!   that changes the energy by less than the tolerance at a share of at
//!   most [`STALLED_STEP`], or that no share lowers, has stalled; from
//!   then on each step is taken from a progressive reference (Liu, Ye,
//!   Ni, Fu 2018, [`Slim::refer`]): the pattern's triangles taken part of
//!   the way back to their 3D shapes, no further than
//!   [`PROGRESSIVE_BOUND`] from the pattern, until the pattern is within
//!   it of the 3D shapes and the descent is plain again. A descent that
//!   does not stall is unchanged (the 15 shared meshes at the default:
//!   every job but man's and cheese's identical).
//! - With a [`Rim`] (the sides of seams held to their 3D length), its term
//!   joins the energy, the system (its stencils, shared by u and v) and so
//!   the line search, at [`PER_ARAP`] times ARAP's weight, so it
//!   keeps the share it has there.
use faer::Mat;
use rayon::prelude::*;

use super::arap::ArapRun;
use super::frames::{Frame, STEP_SHARE, cross2, norm2, sub2, zero_within};
use super::metrics::singular_values_2x2;
use super::overlap::{crossing_edges, crossing_pairs};
use super::rim::Rim;
use super::solve::{Analysis, Assembly, Factored};
use super::{FlattenError, PAR_MIN_TRIANGLES};
use crate::topology::Csr;

/// Halvings of a step before the run stops.
const MAX_HALVINGS: usize = 30;

/// Rounds of freezing contact vertices and solving again per step.
const MAX_FREEZES: usize = 8;

/// One triangle's map from its flat frame: `J = Σ_c uv_c ⊗ g_c`.
#[derive(Clone, Copy)]
struct Gradients {
    /// `∇φ_c` of the three hat functions in the triangle's frame.
    g: [[f64; 2]; 3],
    /// The area the energy is weighted by (floored).
    area: f64,
}

impl Gradients {
    fn of(f: &Frame, min_area: f64) -> Self {
        let [_, [p1x, _], [p2x, p2y]] = f.corners;
        let area = f.area.max(min_area);
        let p1x = p1x.max(min_area.sqrt());
        let p2y = p2y.max(2.0 * area / p1x);
        // J = Q P⁻¹, P = [[p1x, p2x], [0, p2y]]: the rows of P⁻¹ are ∇φ1, ∇φ2
        let g1 = [1.0 / p1x, -p2x / (p1x * p2y)];
        let g2 = [0.0, 1.0 / p2y];
        Self {
            g: [[-g1[0] - g2[0], -g1[1] - g2[1]], g1, g2],
            area,
        }
    }

    /// `J` as `[[a, b], [c, d]]` for the corner positions `uv`.
    #[inline]
    fn jacobian(&self, uv: [[f64; 2]; 3]) -> [f64; 4] {
        let mut j = [0.0; 4];
        for (p, g) in uv.iter().zip(&self.g) {
            j[0] += p[0] * g[0];
            j[1] += p[0] * g[1];
            j[2] += p[1] * g[0];
            j[3] += p[1] * g[1];
        }
        j
    }
}

/// κ, the weight of ARAP's term `(σ − 1)²` against the symmetric
/// Dirichlet barrier `σ² + σ⁻²`. Measured on the 15 shared meshes at the
/// default config (worst piece's edge_max, κ = 0 → 100 → 1000):
/// mannequin-devil 16.5 → 6.28 → 5.22, man 14.4 → 3.82 → 3.28, elephant
/// 1.88 → 0.90 → 1.60, pig 1.33 → 1.50 → 1.33; the other eleven
/// unchanged (their patterns do not fold, or fold nowhere that matters).
pub const ARAP_WEIGHT: f64 = 1000.0;

/// Near the identity the energy is this many times ARAP's
/// (`σ² + σ⁻² ≈ 2 + 4 (σ − 1)²`, plus κ `(σ − 1)²`): the rim's weight
/// here, per unit of its ARAP weight.
pub const PER_ARAP: f64 = 4.0 + ARAP_WEIGHT;

/// `A (f(σ1) + f(σ2))`, `f(σ) = σ² + σ⁻² + κ (σ − 1)²`; infinite for a
/// flipped or collapsed map.
#[inline]
fn energy_density(area: f64, j: [f64; 4]) -> f64 {
    let [a, b, c, d] = j;
    if a * d - b * c <= 0.0 {
        return f64::INFINITY;
    }
    let (s1, s2) = singular_values_2x2(a, b, c, d);
    let f = |s: f64| s * s + 1.0 / (s * s) + ARAP_WEIGHT * (s - 1.0) * (s - 1.0);
    area * (f(s1) + f(s2))
}

/// `K` of [`Slim::refer`]: the furthest a pattern triangle may be from
/// the reference of a step, as `max(σ1, 1/σ2)`. Measured on the fallback
/// runs of man.off and cheese.off at the default config whose descent
/// from Tutte's embedding stalled, worst edge_max of the result: at 100,
/// man's 22.9 → 1.32, 16.7 → 1.00, 59.6 → 3.41, 91.9 → 2.39, cheese's
/// 224 → 4.88, 244 → 9.05; at 16 and at 1000 every one of them ends
/// higher (16: 1.97, 1.22, 6.55, 3.77, 40.4, 14.1; 1000: cheese 116 and
/// 124), at 4 and 10⁴ higher still.
const PROGRESSIVE_BOUND: f64 = 100.0;

/// The progressive references end once this many in a row have not
/// brought the energy from the 3D shapes down by [`PROGRESSIVE_GAIN`]: a
/// pattern that cannot come within [`PROGRESSIVE_BOUND`] of its 3D shapes
/// everywhere (a tube closed at one end must shrink its rings) would
/// otherwise take every iteration left (dragon res3's 30k-vertex piece
/// kept `D` between 700 and 1100 from its 13th iteration to its 100th;
/// dragon res2's job 136 → 108 s with this, res3's 18.1 → 16.4 s, the
/// results of man's and cheese's fallbacks the same). Measured by `D`
/// instead, it ended runs whose edge_max was still falling (cheese's
/// pieces 4.9 and 9.0 → 21.7 and 29.3).
const PROGRESSIVE_PATIENCE: usize = 10;

/// See [`PROGRESSIVE_PATIENCE`].
const PROGRESSIVE_GAIN: f64 = 0.01;

/// The rule of [`PROGRESSIVE_PATIENCE`]: the lowest energy from the 3D
/// shapes seen at a progressive reference, and the references since.
struct Patience {
    lowest: f64,
    since: usize,
}

impl Default for Patience {
    fn default() -> Self {
        Self {
            lowest: f64::INFINITY,
            since: 0,
        }
    }
}

impl Patience {
    /// Whether the descent goes on at a reference where the energy from
    /// the 3D shapes is `e`.
    fn goes_on(&mut self, e: f64) -> bool {
        if e < (1.0 - PROGRESSIVE_GAIN) * self.lowest {
            (self.lowest, self.since) = (e, 0);
        } else if self.since >= PROGRESSIVE_PATIENCE {
            return false;
        } else {
            self.since += 1;
        }
        true
    }
}

/// A step of at most this share of the way to the global step's target
/// (cut short where a triangle would collapse) that also changes the
/// energy by less than the tolerance has stalled, not converged: the
/// descent goes on from progressive references ([`Slim::refer`]).
const STALLED_STEP: f64 = 1e-3;

/// Singular values below this are raised to it in the proxy's weights
/// (never in the energy or the line search, which stay exact). A weight
/// grows as σ⁻³: Tutte's embedding of a closed surface opened along one
/// short seam squashes triangles by 1e-30 and more, whose weights (1e90)
/// beside those of healthy triangles (about 4) leave the 2n × 2n system
/// without a positive pivot in double precision (man.off, cheese.off and
/// the dragons failed so). At 1e-3 the weights stay under 1e9; the step is
/// then a little short of Newton's on those triangles, which only makes
/// the proxy more cautious there: the line search still decides.
const WEIGHT_MIN_SIGMA: f64 = 1e-3;

/// The local step of one triangle: the proxy's isotropic weight `w̄²` (the
/// larger of SLIM's two) and the closest rotation `R` (as `(cos, sin)`).
#[inline]
fn local(j: [f64; 4]) -> (f64, [f64; 2]) {
    let [a, b, c, d] = j;
    let (s1, s2) = singular_values_2x2(a, b, c, d);
    let weight_sq = |s: f64| {
        let s = s.max(WEIGHT_MIN_SIGMA);
        (s + 1.0) * (s * s + 1.0) / (s * s * s) + ARAP_WEIGHT
    };
    let (x, y) = (a + d, c - b);
    let h = norm2(x, y);
    let r = if h > 0.0 { [x / h, y / h] } else { [1.0, 0.0] };
    (weight_sq(s1).max(weight_sq(s2)), r)
}

/// The SLIM solver of one mesh.
pub struct Slim<'a> {
    triangles: &'a [[u32; 3]],
    /// Per triangle, its map from the triangle laid flat (its 3D shape).
    rest: Vec<Gradients>,
    /// Per triangle, its map from the step's reference ([`Self::refer`]):
    /// `rest` once the pattern is within [`PROGRESSIVE_BOUND`] of it.
    grads: Vec<Gradients>,
    rim: Rim,
    /// The rim's targets at the last assembly.
    rim_targets: Vec<[f64; 2]>,
    system: Assembly,
    analysis: &'a Analysis,
    n: usize,
}

impl<'a> Slim<'a> {
    /// `neighbours` is the vertex adjacency (sorted rows), the pattern;
    /// `rim` the seams' term at its ARAP weight ([`Rim::none`]: plain SLIM);
    /// `analysis` the symbolic analysis of the pattern, shared with the
    /// piece's other solvers.
    pub fn new(
        neighbours: &Csr,
        triangles: &'a [[u32; 3]],
        frames: &[Frame],
        min_area: f64,
        rim: Rim,
        analysis: &'a Analysis,
    ) -> Self {
        let n = neighbours.rows();
        let system = Assembly::on_mesh(neighbours);
        let rest: Vec<Gradients> = frames.iter().map(|f| Gradients::of(f, min_area)).collect();
        Self {
            triangles,
            grads: rest.clone(),
            rest,
            rim_targets: rim.targets(),
            rim: rim.scaled(PER_ARAP),
            system,
            analysis,
            n,
        }
    }

    /// Sets the step's reference for the pattern `uv` (Liu, Ye, Ni, Fu
    /// 2018, "Progressive Parameterizations"): where some triangle is
    /// further than [`PROGRESSIVE_BOUND`] from its 3D shape
    /// (`D = max_t max(σ1, 1/σ2) > K`), each triangle's reference is its
    /// pattern triangle taken part of the way back to its 3D shape,
    /// `J_ref = U Σ^γ Vᵀ` for its map `J = U Σ Vᵀ`, with one
    /// `γ = 1 − ln K / ln D` for all, so the pattern is within `K` of the
    /// reference everywhere (`J J_ref⁻¹ = U Σ^(1−γ) Uᵀ`) and the step is
    /// taken on a well-posed problem; each triangle's reference area is
    /// its 3D area times `det J_ref`, so a squashed triangle's stiffness
    /// grows as `(σ1/σ2)^γ`, not `σ2^(−2γ)` (with the 3D area, Tutte's
    /// start of cheese.off left the system without a positive pivot).
    /// Otherwise the reference is the 3D shape. Whether the reference is
    /// not the 3D shape. [`Self::run`] takes its steps from here once a
    /// step from the 3D shapes has stalled.
    fn refer(&mut self, uv: &[[f64; 2]]) -> bool {
        let far = |t: usize| {
            let [a, b, c, d] = self.rest[t].jacobian(self.corners(t, uv));
            let (s1, s2) = singular_values_2x2(a, b, c, d);
            if s2 > 0.0 {
                s1.max(1.0 / s2)
            } else {
                f64::INFINITY
            }
        };
        let d = if self.triangles.len() >= PAR_MIN_TRIANGLES {
            (0..self.triangles.len())
                .into_par_iter()
                .map(far)
                .reduce(|| 1.0, f64::max)
        } else {
            (0..self.triangles.len()).map(far).fold(1.0, f64::max)
        };
        if d <= PROGRESSIVE_BOUND || !d.is_finite() {
            self.grads.copy_from_slice(&self.rest);
            return false;
        }
        let gamma = 1.0 - PROGRESSIVE_BOUND.ln() / d.ln();
        let refer = |t: usize| {
            let g = self.rest[t];
            let (u, s, v) = svd_2x2(g.jacobian(self.corners(t, uv)));
            // ∇φ' = J_ref⁻ᵀ ∇φ, J_ref⁻ᵀ = U Σ^(−γ) Vᵀ
            let scale = [s[0].powf(-gamma), s[1].powf(-gamma)];
            Gradients {
                g: g.g.map(|x| {
                    let y = rotate(v, x);
                    rotate(u, [scale[0] * y[0], scale[1] * y[1]])
                }),
                area: g.area * (s[0] * s[1]).powf(gamma),
            }
        };
        let referred: Vec<Gradients> = if self.triangles.len() >= PAR_MIN_TRIANGLES {
            (0..self.triangles.len())
                .into_par_iter()
                .map(refer)
                .collect()
        } else {
            (0..self.triangles.len()).map(refer).collect()
        };
        self.grads = referred;
        true
    }

    fn corners(&self, t: usize, uv: &[[f64; 2]]) -> [[f64; 2]; 3] {
        self.triangles[t].map(|v| uv[v as usize])
    }

    /// The energy of `uv` ([`energy_density`] summed), with the rim term.
    fn energy(&self, uv: &[[f64; 2]]) -> f64 {
        self.energy_from(&self.grads, uv)
    }

    /// The energy of `uv` with each triangle's map from `grads`.
    fn energy_from(&self, grads: &[Gradients], uv: &[[f64; 2]]) -> f64 {
        let term = |t: usize| {
            let g = &grads[t];
            energy_density(g.area, g.jacobian(self.corners(t, uv)))
        };
        let triangles: f64 = if self.triangles.len() >= PAR_MIN_TRIANGLES {
            (0..self.triangles.len()).into_par_iter().map(term).sum()
        } else {
            (0..self.triangles.len()).map(term).sum()
        };
        triangles + self.rim.energy(uv)
    }

    /// Assembles the global step's system at `uv` (the `frozen` vertices
    /// fixed where they are) into `self.system` and its right-hand side
    /// into `rhs` (n × 2: u, v).
    fn assemble(&mut self, uv: &[[f64; 2]], frozen: &[bool], rhs: &mut Mat<f64>) {
        self.system.clear();
        rhs.fill(0.0);
        for (t, tri) in self.triangles.iter().enumerate() {
            let g = self.grads[t];
            let (w, [cos, sin]) = local(g.jacobian(self.corners(t, uv)));
            let aw = g.area * w;
            for (c, &vc) in tri.iter().enumerate() {
                let gc = g.g[c];
                let rg = [cos * gc[0] - sin * gc[1], sin * gc[0] + cos * gc[1]];
                for (d, r) in rg.iter().enumerate() {
                    rhs[(vc as usize, d)] += aw * r;
                }
                for (c2, &vc2) in tri.iter().enumerate().skip(c) {
                    let k = aw * (gc[0] * g.g[c2][0] + gc[1] * g.g[c2][1]);
                    self.system.add(vc as usize, vc2 as usize, k);
                }
            }
        }
        self.rim.local_step(uv, &mut self.rim_targets);
        for (a, b, w) in self.rim.stencils() {
            self.system.add(a, a, w);
            self.system.add(b, b, w);
            self.system.add(a, b, -w);
        }
        self.rim
            .add_rhs(&self.rim_targets, |v, d, b| rhs[(v, d)] += b);
        for (v, _) in frozen.iter().enumerate().filter(|f| *f.1) {
            rhs[(v, 0)] = uv[v][0];
            rhs[(v, 1)] = uv[v][1];
        }
        for (row, fixed, c) in self.system.pin(frozen) {
            for d in 0..2 {
                let value = rhs[(fixed, d)];
                rhs[(row, d)] -= c * value;
            }
        }
    }

    /// The largest step `α ≤ 1` from `uv` towards `target` that keeps every
    /// triangle positively oriented, with a margin of 0.9.
    fn max_injective_step(&self, uv: &[[f64; 2]], target: &[[f64; 2]]) -> f64 {
        let root = |tri: &[u32; 3]| {
            let p = tri.map(|v| uv[v as usize]);
            let d = tri.map(|v| sub2(target[v as usize], uv[v as usize]));
            let (e1, e2) = (sub2(p[1], p[0]), sub2(p[2], p[0]));
            let (f1, f2) = (sub2(d[1], d[0]), sub2(d[2], d[0]));
            // twice the signed area along the step: a + b α + c α²; its
            // root worked out only where it may shorten the step (up to
            // twice as far, [`zero_within`])
            let (a, b, c) = (
                cross2(e1, e2),
                cross2(e1, f2) + cross2(f1, e2),
                cross2(f1, f2),
            );
            if zero_within(a, b, c, 2.0 / STEP_SHARE) {
                first_positive_root(a, b, c)
            } else {
                f64::INFINITY
            }
        };
        let first = if self.triangles.len() >= PAR_MIN_TRIANGLES {
            self.triangles
                .par_iter()
                .map(root)
                .reduce(|| f64::INFINITY, f64::min)
        } else {
            self.triangles
                .iter()
                .map(root)
                .fold(f64::INFINITY, f64::min)
        };
        (STEP_SHARE * first).min(1.0)
    }

    /// `next` = `uv` moved towards `target` by the largest injective step,
    /// halved while the energy rises above `energy` (and, with `apart`,
    /// while that boundary loop would cross itself); its energy, or `None`
    /// when no step will do.
    fn line_search(
        &self,
        uv: &[[f64; 2]],
        target: &[[f64; 2]],
        energy: f64,
        apart: Option<&[u32]>,
        next: &mut [[f64; 2]],
    ) -> Option<(f64, f64)> {
        let mut alpha = self.max_injective_step(uv, target);
        for _ in 0..MAX_HALVINGS {
            step(uv, target, alpha, next);
            let e = self.energy(next);
            if e <= energy && apart.is_none_or(|b| crossing_pairs(next, b) == 0) {
                return Some((e, alpha));
            }
            alpha *= 0.5;
        }
        None
    }

    /// Descends from `uv` (in place), which must have no flipped triangle
    /// and a `boundary` loop that does not cross itself, until the relative
    /// energy change is below `tolerance` from the 3D shapes (converged),
    /// `max_iterations` steps were made, or the progressive references a
    /// stall led to end ([`PROGRESSIVE_PATIENCE`], or a system they leave
    /// without a positive pivot). `uv` stays flip-free and free of
    /// boundary crossings; the run's energy is the one from the 3D shapes.
    pub fn run(
        &mut self,
        uv: &mut [[f64; 2]],
        boundary: &[u32],
        max_iterations: usize,
        tolerance: f64,
    ) -> Result<ArapRun, FlattenError> {
        let n = self.n;
        let mut rhs = Mat::<f64>::zeros(n, 2);
        let mut factor: Option<Factored> = None;
        let mut scratch = None;
        let mut target = vec![[0.0; 2]; n];
        let mut next = vec![[0.0; 2]; n];
        let mut run = ArapRun {
            iterations: 0,
            energy: self.energy(uv),
            converged: false,
        };
        if !run.energy.is_finite() {
            return Err(FlattenError::Solver(
                "the injective start has a flipped or collapsed triangle".into(),
            ));
        }
        // Vertex 0 is pinned (the translation); boundary vertices join it
        // where a step would make the boundary cross itself.
        let mut frozen = vec![false; n];
        frozen[0] = true;
        // Whether the steps are taken from a progressive reference
        // ([`Self::refer`]): once a step from the 3D shapes has stalled.
        let mut progressive = false;
        let mut patience = Patience::default();
        'descent: while run.iterations < max_iterations {
            let referred = progressive && self.refer(uv);
            if referred && !patience.goes_on(self.energy_from(&self.rest, uv)) {
                break;
            }
            if progressive {
                run.energy = self.energy(uv);
            }
            let mut accepted = None;
            for _ in 0..=MAX_FREEZES {
                if run.iterations >= max_iterations {
                    break 'descent;
                }
                self.assemble(uv, &frozen, &mut rhs);
                let factored = match factor.as_mut() {
                    Some(f) => f.refactor(&self.system),
                    None => Factored::analysed(self.analysis, &self.system).map(|f| {
                        factor = Some(f);
                    }),
                };
                match factored {
                    Ok(()) => {}
                    // a reference of squashed triangles can leave the
                    // system without a positive pivot; `uv` is injective
                    // as it is
                    Err(_) if progressive => break 'descent,
                    Err(e) => return Err(e),
                }
                let f = factor.as_ref().expect("factored above");
                let scratch = scratch.get_or_insert_with(|| f.scratch(2));
                f.solve_in_place(&mut rhs, scratch);
                for (v, p) in target.iter_mut().enumerate() {
                    *p = [rhs[(v, 0)], rhs[(v, 1)]];
                }
                run.iterations += 1;
                let Some(e) = self.line_search(uv, &target, run.energy, None, &mut next) else {
                    if progressive {
                        break 'descent;
                    }
                    // no step from the 3D shapes lowers the energy: stalled
                    progressive = true;
                    continue 'descent;
                };
                let crossings = crossing_edges(&next, boundary);
                if crossings.is_empty() {
                    accepted = Some(e);
                    break;
                }
                // Contact: the vertices of the edges that would cross stay
                // where they are, and the rest is solved again.
                for v in crossings.iter().flatten().flatten() {
                    frozen[*v as usize] = true;
                }
            }
            // Still crossing after the freezes: the shortened step of the
            // last solve that keeps the boundary apart, if there is one.
            let (e, alpha) = match accepted {
                Some(step) => step,
                None => {
                    match self.line_search(uv, &target, run.energy, Some(boundary), &mut next) {
                        Some(step) => step,
                        None => break,
                    }
                }
            };
            uv.copy_from_slice(&next);
            let change = (run.energy - e) / run.energy;
            run.energy = e;
            if change < tolerance {
                if !progressive && alpha < STALLED_STEP {
                    progressive = true;
                } else if !referred {
                    run.converged = true;
                    break;
                }
            }
        }
        if progressive {
            // the energy reported is the one from the 3D shapes
            self.grads.copy_from_slice(&self.rest);
            run.energy = self.energy(uv);
        }
        Ok(run)
    }
}

/// `next = uv + α (target − uv)`.
fn step(uv: &[[f64; 2]], target: &[[f64; 2]], alpha: f64, next: &mut [[f64; 2]]) {
    for ((q, p), t) in next.iter_mut().zip(uv).zip(target) {
        *q = [p[0] + alpha * (t[0] - p[0]), p[1] + alpha * (t[1] - p[1])];
    }
}

/// `J = U Σ Vᵀ` of a 2 × 2 `J` (`[[a, b], [c, d]]`), as the rotations
/// `U`, `Vᵀ` (`(cos, sin)`) and `Σ = (σ1, σ2)`, `σ2 < 0` where `det J < 0`
/// (Blinn 1996, "Consider the lowly 2×2 matrix").
fn svd_2x2([a, b, c, d]: [f64; 4]) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let (e, f, g, h) = (0.5 * (a + d), 0.5 * (a - d), 0.5 * (c + b), 0.5 * (c - b));
    let (q, r) = (norm2(e, h), norm2(f, g));
    let (a1, a2) = (g.atan2(f), h.atan2(e));
    let (theta, phi) = (0.5 * (a2 - a1), 0.5 * (a2 + a1));
    let u = phi.sin_cos();
    let v = theta.sin_cos();
    ([u.1, u.0], [q + r, q - r], [v.1, v.0])
}

/// `x` turned by the rotation `(cos, sin)`.
#[inline]
fn rotate([cos, sin]: [f64; 2], x: [f64; 2]) -> [f64; 2] {
    [cos * x[0] - sin * x[1], sin * x[0] + cos * x[1]]
}

/// The smallest positive root of `a + b α + c α²` (∞ when there is none),
/// for `a > 0` (a triangle's current doubled area).
fn first_positive_root(a: f64, b: f64, c: f64) -> f64 {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return f64::INFINITY;
    }
    let positive = |r: f64| if r > 0.0 { r } else { f64::INFINITY };
    if c.abs() <= 1e-12 * scale {
        return if b < 0.0 { -a / b } else { f64::INFINITY };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    // the two roots without cancellation: q / c and a / q
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let r2 = if q != 0.0 { a / q } else { f64::INFINITY };
    positive(q / c).min(positive(r2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Rot(φ) diag(σ1, σ2) Rot(θ)` as `[[a, b], [c, d]]`.
    fn compose(phi: f64, s: [f64; 2], theta: f64) -> [f64; 4] {
        let (u, v) = (phi.sin_cos(), theta.sin_cos());
        let (u, v) = ([u.1, u.0], [v.1, v.0]);
        // the columns of Rot(θ), scaled, then turned by Rot(φ)
        let c0 = rotate(u, [s[0] * v[0], s[1] * v[1]]);
        let c1 = rotate(u, [-s[0] * v[1], s[1] * v[0]]);
        [c0[0], c1[0], c0[1], c1[1]]
    }

    #[test]
    fn progressive_references_end_after_ten_without_a_percent_gained() {
        let mut p = Patience::default();
        assert!(p.goes_on(100.0));
        // 0.5 % lower each time: no gain of 1 % on 100 until 98.5 < 99
        let mut e = 100.0;
        let mut went = 0;
        while p.goes_on(e) {
            went += 1;
            e *= 0.9995;
        }
        assert_eq!(
            went, PROGRESSIVE_PATIENCE,
            "ten taken without a gain, then it ends"
        );
        // a gain of 1 % starts the count again
        let mut p = Patience::default();
        for k in 0..50 {
            assert!(p.goes_on(100.0 * 0.98f64.powi(k)), "step {k}");
        }
    }

    #[test]
    fn svd_2x2_takes_apart_what_was_put_together() {
        for (phi, s, theta) in [
            (0.3, [2.0, 0.5], -0.7),
            (2.5, [1.0, 1e-9], 1.1),
            (-1.0, [3.0, -0.25], 0.2),
        ] {
            let j = compose(phi, s, theta);
            let (u, got, v) = svd_2x2(j);
            assert!((got[0] - s[0]).abs() < 1e-12 && (got[1] - s[1]).abs() < 1e-12);
            let back = compose(u[1].atan2(u[0]), got, v[1].atan2(v[0]));
            for (x, y) in back.iter().zip(j) {
                assert!((x - y).abs() < 1e-12, "{back:?} against {j:?}");
            }
        }
    }

    /// Two triangles of the unit square, as a Slim's mesh.
    fn square() -> (crate::mesh::Mesh, crate::topology::Topology, Vec<Frame>) {
        let m = crate::mesh::Mesh::unit_square();
        let topo = crate::topology::Topology::build(&m);
        let frames = super::super::frames::of_mesh(&m);
        (m, topo, frames)
    }

    #[test]
    fn a_progressive_reference_is_within_its_bound_of_the_pattern() {
        let (m, topo, frames) = square();
        let analysis = Analysis::default();
        let mut slim = Slim::new(
            &topo.vertex_neighbors,
            &m.triangles,
            &frames,
            1e-12,
            Rim::none(),
            &analysis,
        );
        // within the bound of the 3D shapes (stretched 3× along x): the
        // reference is the 3D shapes
        let stretched = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0]];
        assert!(!slim.refer(&stretched));
        for (g, r) in slim.grads.iter().zip(&slim.rest) {
            assert_eq!((g.g, g.area), (r.g, r.area));
        }
        // vertex 2 pulled to (1e-7, 1e-7): triangle 0 squashed by about
        // 1e-7, triangle 1 by 1e-7 across its diagonal
        let squashed = [[0.0, 0.0], [1.0, 0.0], [1e-7, 1e-7], [0.0, 1.0]];
        assert!(slim.refer(&squashed));
        for t in 0..2 {
            let corners = slim.corners(t, &squashed);
            let [a, b, c, d] = slim.rest[t].jacobian(corners);
            let (s1, s2) = singular_values_2x2(a, b, c, d);
            assert!(s1.max(1.0 / s2) > 1e6, "triangle {t}: {s1}, {s2}");
            // J J_ref⁻¹ = U Σ^(1−γ) Uᵀ: symmetric, the furthest at the bound
            let [a, b, c, d] = slim.grads[t].jacobian(corners);
            assert!(
                (b - c).abs() < 1e-9 * a.abs().max(d.abs()),
                "{a} {b} {c} {d}"
            );
            let (s1, s2) = singular_values_2x2(a, b, c, d);
            assert!(
                s1.max(1.0 / s2) <= PROGRESSIVE_BOUND * (1.0 + 1e-9),
                "{s1}, {s2}"
            );
            // the reference's area: the 3D area times det J_ref
            assert!(slim.grads[t].area < slim.rest[t].area);
        }
    }

    #[test]
    fn first_positive_root_of_known_quadratics() {
        // 2 − 3α + α² = (1 − α)(2 − α): 1
        assert!((first_positive_root(2.0, -3.0, 1.0) - 1.0).abs() < 1e-15);
        // 1 − 2α: ½ (linear)
        assert!((first_positive_root(1.0, -2.0, 0.0) - 0.5).abs() < 1e-15);
        // 1 + α²: never zero; 1 + α: only a negative root
        assert_eq!(first_positive_root(1.0, 0.0, 1.0), f64::INFINITY);
        assert_eq!(first_positive_root(1.0, 1.0, 0.0), f64::INFINITY);
        // 1 − α²: roots ±1, the positive one
        assert!((first_positive_root(1.0, 0.0, -1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn the_weights_and_the_energy_of_an_isometry_and_of_a_stretch() {
        let k = ARAP_WEIGHT;
        // an isometry (rotation by 0.3): both weights w(1)² = 4 + κ, R the
        // rotation
        let (s, c) = 0.3f64.sin_cos();
        let (w, r) = local([c, -s, s, c]);
        assert!((w - (4.0 + k)).abs() < 1e-9, "{w}");
        assert!((r[0] - c).abs() < 1e-12 && (r[1] - s).abs() < 1e-12);
        // diag(2, 1): σ1 = 2 gets 3·5/8 + κ, σ2 = 1 gets 4 + κ, the larger
        let (w, r) = local([2.0, 0.0, 0.0, 1.0]);
        assert!((w - (4.0 + k)).abs() < 1e-9, "{w}");
        assert_eq!(r, [1.0, 0.0]);
        // diag(1, ½): the compressed direction's 1.5·1.25/0.125 + κ = 15 + κ
        let (w, _) = local([1.0, 0.0, 0.0, 0.5]);
        assert!((w - (15.0 + k)).abs() < 1e-9, "{w}");
        // the energy: 4 A at an isometry (ARAP's term is zero there);
        // diag(2, 1): A (4 + ¼ + κ + 1 + 1); infinite when flipped
        assert!((energy_density(0.5, [c, -s, s, c]) - 2.0).abs() < 1e-9);
        let stretched = 0.5 * (4.0 + 0.25 + k + 2.0);
        assert!((energy_density(0.5, [2.0, 0.0, 0.0, 1.0]) - stretched).abs() < 1e-9);
        assert_eq!(energy_density(0.5, [1.0, 0.0, 0.0, -1.0]), f64::INFINITY);
    }

    #[test]
    fn the_jacobian_of_a_triangle_laid_out_as_is_is_the_identity() {
        let f = Frame::new([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.5, 1.5, 0.0]]);
        let g = Gradients::of(&f, 1e-12);
        let j = g.jacobian(f.corners);
        for (x, y) in j.iter().zip([1.0, 0.0, 0.0, 1.0]) {
            assert!((x - y).abs() < 1e-12, "{j:?}");
        }
    }
}
