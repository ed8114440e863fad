//! The worst edge driven down directly (issue 12 item 2): a pattern's
//! edge-length errors `s_e = |u_i − u_j| / L_e − 1` (the figures
//! [`super::metrics::measure`] reports) minimised in the Lp norm,
//! `N_q = (mean_e |s_e|^q)^(1/q)`, with `q` raised towards L∞ in
//! [`STAGES`], by L-BFGS (Nocedal & Wright, Algorithm 7.4; its initial
//! matrix the inverse of the energy's Gauss-Newton diagonal per vertex,
//! floored: at the default config head's worst 0.069 → 0.049, mushroom's
//! 0.234 → 0.146, against 0.055 and 0.141 unpreconditioned at 1000
//! iterations a stage instead of 300) whose every step keeps each
//! triangle's orientation: no step goes past the first
//! root of a triangle's signed area along it (Smith & Schaefer 2015, §4),
//! so an unfolded start stays unfolded.
//!
//! ARAP and SLIM measure a triangle by its Jacobian's distance from a
//! rotation, summed in squares; the report measures edges, by the worst.
//! Their minima are far from that one's: holes at 3 pieces, its worst
//! piece 0.204 held by ARAP came to 0.078 here, flip-free, its edge_rms
//! lower too (0.052 → 0.044). Two terms keep the descent honest:
//! - each held side of a seam or dart ([`rim::Chain`]) gets
//!   `λ (ℓ_c / L_c − 1)²`, so the sides still match;
//! - a triangle shrunk below half its 3D area gets `μ ω_t (A3_t / A_t − 2)²`
//!   (`ω_t` its share of the area): edge lengths alone cannot tell a
//!   triangle from its mirror image, and the orientation guard alone lets
//!   a triangle approach zero area until every step is a sliver.
use super::arap::ArapRun;
use super::frames::{Frame, STEP_SHARE, cross2, sub2, zero_within};
use super::hold::worst;
use super::{FlattenError, FlattenParams, Pattern, Prepared, REWEIGHT_RMS_COST, overlap, rim};
use crate::mesh::Mesh;

/// The exponents `q` of the stages, each started where the one before
/// ended: a low `q` first spreads the error (in a prototype of this
/// descent, from ARAP's pattern of holes' worst piece at 3, `q` = 32 at
/// once stalled at 0.146, against 0.082 after `q` = 8). The third, 128,
/// took fandisk at `--max-segments 64` from 87.3 to 99.6 % of its area
/// in target, and every default job's worst lower or the same (horizons'
/// worst piece only through [`minimax`] keeping the best stage: its
/// third cost 1.26× the `edge_rms`).
const STAGES: [i32; 3] = [8, 32, 128];

/// Pairs of steps L-BFGS keeps.
const MEMORY: usize = 8;

/// The weight `λ` of a held side's squared relative miss, against `N_q`
/// (of the order of `edge_max`).
const SIDE_WEIGHT: f64 = 1e4;

/// The weight `μ` of the area barrier.
const BARRIER_WEIGHT: f64 = 1.0;

/// The floor of the preconditioner's diagonal, as a share of its largest
/// entry: at q = 32 only the edges near the worst have weight, and a
/// vertex with none would take an unbounded step (head, mushroom, fandisk,
/// holes at the default: 1e-1, 1e-2, 1e-3 and 1e-6 measured, 1e-3 the
/// lowest worst edge but on head).
const PRECONDITION_FLOOR: f64 = 1e-3;

/// A stage ends when a step lowers the energy by less than this share.
const STALL: f64 = 1e-9;

/// What the descent measures on one disk: its edges with their 3D
/// lengths, its triangles with their 3D areas, the held sides.
pub struct Minimax<'a> {
    triangles: &'a [[u32; 3]],
    edges: &'a [[u32; 2]],
    boundary: &'a [u32],
    /// The unit the descent works in: the mean 3D edge length (so its
    /// steps, and the result, do not depend on the file's units).
    unit: f64,
    /// Per edge its 3D length, in `unit`s.
    length: Vec<f64>,
    /// Per triangle its 3D area, in `unit`²s.
    area: Vec<f64>,
    /// Per triangle its share of the 3D area.
    share: Vec<f64>,
    sides: Vec<rim::Chain>,
    /// L-BFGS iterations per stage at most.
    iterations: usize,
}

impl<'a> Minimax<'a> {
    /// The descent on the disk with these `triangles` (laid flat in
    /// `frames`), undirected `edges`, `boundary` loop and 3D `positions`,
    /// holding `sides` at their lengths, in up to `iterations` per stage.
    pub fn new(
        positions: &[[f64; 3]],
        triangles: &'a [[u32; 3]],
        frames: &[Frame],
        edges: &'a [[u32; 2]],
        boundary: &'a [u32],
        sides: &[rim::Chain],
        iterations: usize,
    ) -> Self {
        let mut length: Vec<f64> = edges
            .iter()
            .map(|&[i, j]| crate::geometry::dist3(positions[i as usize], positions[j as usize]))
            .collect();
        let unit = length.iter().sum::<f64>() / length.len().max(1) as f64;
        let unit = if unit > 0.0 && unit.is_finite() {
            unit
        } else {
            1.0
        };
        length.iter_mut().for_each(|l| *l /= unit);
        let area: Vec<f64> = frames.iter().map(|f| f.area / (unit * unit)).collect();
        let total = area.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        let share = area.iter().map(|a| a / total).collect();
        let sides = sides
            .iter()
            .filter(|c| !c.edges.is_empty() && c.length > 0.0 && c.length.is_finite())
            .map(|c| rim::Chain {
                edges: c.edges.clone(),
                length: c.length / unit,
            })
            .collect();
        Self {
            triangles,
            edges,
            boundary,
            unit,
            length,
            area,
            share,
            sides,
            iterations,
        }
    }

    /// Descends from `uv`, which must be unfolded (every triangle's signed
    /// area positive, the outline crossing itself nowhere) and is left
    /// with no triangle folded. With `uncrossed`, a step that would make
    /// the outline cross itself is shortened like one that fails Armijo's
    /// test, so the outline stays uncrossed too; without, it may cross on
    /// the way and uncross later ([`minimax`] tries that first: man's
    /// piece 1 at the default 0.958 → 0.434 unguarded, 0.956 guarded).
    /// Returns, after each stage that moved, the L-BFGS iterations spent
    /// so far and the pattern ([`minimax`] keeps the best acceptable one:
    /// a higher `q` may lower `edge_max` at more `edge_rms` than the rule
    /// allows); none for degenerate input (a zero-length edge, a triangle
    /// of zero 3D area or zero pattern area).
    pub fn descend(&self, uv: &[[f64; 2]], uncrossed: bool) -> Vec<(usize, Vec<[f64; 2]>)> {
        if self.length.iter().any(|&l| l <= 0.0 || !l.is_finite())
            || self.area.iter().any(|&a| a <= 0.0)
            || !self.unfolded(uv)
            || overlap::crossing_pairs(uv, self.boundary) > 0
        {
            return Vec::new();
        }
        let mut x: Vec<f64> = uv.iter().flatten().map(|c| c / self.unit).collect();
        let mut work = Work::new(self.edges.len());
        let mut spent = 0;
        let mut stages = Vec::with_capacity(STAGES.len());
        for q in STAGES {
            let it = self.stage(q, &mut x, &mut work, uncrossed);
            if it > 0 {
                spent += it;
                let uv = x
                    .chunks_exact(2)
                    .map(|c| [c[0] * self.unit, c[1] * self.unit]);
                stages.push((spent, uv.collect()));
            }
        }
        stages
    }

    fn unfolded(&self, uv: &[[f64; 2]]) -> bool {
        self.triangles.iter().all(|t| {
            let [a, b, c] = t.map(|v| uv[v as usize]);
            cross2(sub2(b, a), sub2(c, a)) > 0.0
        })
    }

    /// One L-BFGS run at exponent `q`: its iterations.
    fn stage(&self, q: i32, x: &mut Vec<f64>, w: &mut Work, uncrossed: bool) -> usize {
        let n = x.len();
        let mut g = vec![0.0; n];
        let (mut h, mut hn) = (vec![0.0; n / 2], vec![0.0; n / 2]);
        let mut f = self.energy(q, x, &mut g, &mut w.edges, &mut h);
        if !f.is_finite() {
            return 0;
        }
        w.clear();
        let (mut d, mut xn, mut gn) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for it in 0..self.iterations {
            w.direction(&g, &mut d, &h);
            let mut slope = dot(&d, &g);
            if slope >= 0.0 {
                // not a descent direction: start the memory again
                w.clear();
                d.iter_mut().zip(&g).for_each(|(d, g)| *d = -g);
                slope = dot(&d, &g);
            }
            // (roots past 1 / STEP_SHARE give the full step: looked for
            // up to twice that, so rounding cannot change the step)
            let mut t = (STEP_SHARE * self.step_bound(x, &d, 2.0 / STEP_SHARE)).min(1.0);
            let fn_ = loop {
                xn.iter_mut()
                    .zip(x.iter().zip(&d))
                    .for_each(|(xn, (x, d))| *xn = x + t * d);
                let fn_ = self.energy(q, &xn, &mut gn, &mut w.edges, &mut hn);
                // Armijo's sufficient decrease, the outline uncrossed
                if fn_ <= f + 1e-4 * t * slope && (!uncrossed || self.uncrossed(&xn, &mut w.placed))
                {
                    break Some(fn_);
                }
                t *= 0.5;
                if t < 1e-20 {
                    break None;
                }
            };
            let Some(fn_) = fn_ else {
                return it;
            };
            w.push(&xn, x, &gn, &g);
            let gained = f - fn_;
            std::mem::swap(x, &mut xn);
            std::mem::swap(&mut g, &mut gn);
            std::mem::swap(&mut h, &mut hn);
            f = fn_;
            if gained <= STALL * f.abs() {
                return it + 1;
            }
        }
        self.iterations
    }

    /// Whether the outline at `x` crosses itself nowhere, tested as
    /// [`super::metrics::measure`] will test the pattern: in the file's
    /// units, placed (in `placed`). Tested at `x` as it is, a step could
    /// end with two outline edges in contact within the test's tolerance,
    /// which the scaled and turned pattern then counted as crossing (a
    /// piece of pig at the default, 2 overlaps).
    fn uncrossed(&self, x: &[f64], placed: &mut Vec<[f64; 2]>) -> bool {
        placed.clear();
        placed.extend(
            x.chunks_exact(2)
                .map(|c| [c[0] * self.unit, c[1] * self.unit]),
        );
        super::place(placed);
        overlap::crossing_pairs(placed, self.boundary) == 0
    }

    /// The largest step along `d` from `x` before a triangle's signed area
    /// reaches zero: the first positive root of the area's quadratic in
    /// the step, where it is at most `reach` (∞ where none is: the caller
    /// takes no longer step). Only a triangle whose area may reach zero
    /// within `reach` ([`zero_within`]) has its root worked out: the
    /// same steps, and the descent's own share of mannequin-devil's job
    /// (CPU samples, default config) 17.6 → 13.6 %.
    fn step_bound(&self, x: &[f64], d: &[f64], reach: f64) -> f64 {
        let at = |v: &[f64], i: u32| [v[2 * i as usize], v[2 * i as usize + 1]];
        self.triangles
            .iter()
            .map(|&[a, b, c]| {
                let (e1, e2) = (sub2(at(x, b), at(x, a)), sub2(at(x, c), at(x, a)));
                let (f1, f2) = (sub2(at(d, b), at(d, a)), sub2(at(d, c), at(d, a)));
                let a0 = cross2(e1, e2);
                let a1 = cross2(e1, f2) + cross2(f1, e2);
                let a2 = cross2(f1, f2);
                if zero_within(a0, a1, a2, reach) {
                    first_root(a0, a1, a2)
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The energy at `x` (interleaved u, v per vertex) and its gradient in
    /// `g`: `N_q` of the edge errors, the held sides' misses, the area
    /// barrier; in `diag`, per vertex, the Gauss-Newton diagonal of the
    /// three (each term's second derivative in its own measure times the
    /// square of that measure's gradient, the edge directions left out),
    /// for [`Work::direction`]. ∞ where a triangle is folded or
    /// degenerate.
    fn energy(
        &self,
        q: i32,
        x: &[f64],
        g: &mut [f64],
        edges: &mut EdgeScratch,
        diag: &mut [f64],
    ) -> f64 {
        g.iter_mut().for_each(|g| *g = 0.0);
        diag.iter_mut().for_each(|h| *h = 0.0);
        let at = |i: u32| [x[2 * i as usize], x[2 * i as usize + 1]];
        let e = edges;
        let mut worst = 0.0f64;
        for (k, (&[i, j], &l)) in self.edges.iter().zip(&self.length).enumerate() {
            let d = sub2(at(i), at(j));
            e.len[k] = (d[0] * d[0] + d[1] * d[1]).sqrt();
            e.error[k] = e.len[k] / l - 1.0;
            worst = worst.max(e.error[k].abs());
        }
        let m = self.edges.len() as f64;
        let mut energy = 0.0;
        if worst > 0.0 {
            // N_q = worst · M^(1/q), M the mean of r^q, r = |s| / worst: no
            // underflow at high q; r^(q−2) once per edge gives r^q and the
            // derivatives
            let mut sum = 0.0;
            for (p, s) in e.power.iter_mut().zip(&e.error) {
                let r = s.abs() / worst;
                *p = r.powi(q - 2);
                sum += *p * r * r;
            }
            let mean = sum / m;
            energy += worst * mean.powf(1.0 / q as f64);
            let scale = mean.powf((1 - q) as f64 / q as f64) / m;
            for (k, (&[i, j], &l)) in self.edges.iter().zip(&self.length).enumerate() {
                let (r, p) = (e.error[k] / worst, e.power[k]);
                let h = scale * (q - 1) as f64 * p / (worst * l * l);
                diag[i as usize] += h;
                diag[j as usize] += h;
                if e.len[k] > 0.0 {
                    let d = sub2(at(i), at(j));
                    add(g, i, j, scale * p * r / (l * e.len[k]), d);
                }
            }
        }
        for side in &self.sides {
            let held: f64 = side
                .edges
                .iter()
                .map(|&[i, j]| {
                    let d = sub2(at(i), at(j));
                    (d[0] * d[0] + d[1] * d[1]).sqrt()
                })
                .sum();
            let miss = held / side.length - 1.0;
            energy += SIDE_WEIGHT * miss * miss;
            let dm = 2.0 * SIDE_WEIGHT * miss / side.length;
            let h = 2.0 * SIDE_WEIGHT / (side.length * side.length);
            for &[i, j] in &side.edges {
                let d = sub2(at(i), at(j));
                let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if len > 0.0 {
                    add(g, i, j, dm / len, d);
                }
                diag[i as usize] += h;
                diag[j as usize] += h;
            }
        }
        for ((&[a, b, c], &a3), &share) in self.triangles.iter().zip(&self.area).zip(&self.share) {
            let (pa, pb, pc) = (at(a), at(b), at(c));
            let twice = cross2(sub2(pb, pa), sub2(pc, pa));
            if twice <= 0.0 || !twice.is_finite() {
                return f64::INFINITY;
            }
            let rho = 2.0 * a3 / twice;
            if rho > 2.0 {
                let k = BARRIER_WEIGHT * share;
                energy += k * (rho - 2.0) * (rho - 2.0);
                // d/d(twice) of k (ρ − 2)², ρ = 2 A3 / twice
                let dt = -2.0 * k * (rho - 2.0) * rho / twice;
                let h = 2.0 * k * (rho / twice).powi(2);
                for (v, [p, r]) in [(a, [pb, pc]), (b, [pc, pa]), (c, [pa, pb])] {
                    let e = sub2(p, r);
                    diag[v as usize] += h * (e[0] * e[0] + e[1] * e[1]);
                }
                // d twice / d corner: the opposite edge turned by −90°
                for (v, [p, r]) in [(a, [pb, pc]), (b, [pc, pa]), (c, [pa, pb])] {
                    let v = 2 * v as usize;
                    g[v] += dt * (p[1] - r[1]);
                    g[v + 1] += dt * (r[0] - p[0]);
                }
            }
        }
        energy
    }
}

/// `g_i += k d`, `g_j −= k d`.
fn add(g: &mut [f64], i: u32, j: u32, k: f64, d: [f64; 2]) {
    let (i, j) = (2 * i as usize, 2 * j as usize);
    g[i] += k * d[0];
    g[i + 1] += k * d[1];
    g[j] -= k * d[0];
    g[j + 1] -= k * d[1];
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// The smallest positive root of `a0 + a1 t + a2 t²` with `a0 > 0` (∞ if
/// none).
fn first_root(a0: f64, a1: f64, a2: f64) -> f64 {
    let scale = a0.abs().max(f64::MIN_POSITIVE);
    if a2.abs() <= 1e-14 * scale {
        return if a1 < 0.0 { -a0 / a1 } else { f64::INFINITY };
    }
    let disc = a1 * a1 - 4.0 * a2 * a0;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    // the two roots without cancellation
    let s = -0.5 * (a1 + a1.signum() * disc.sqrt());
    [s / a2, a0 / s]
        .into_iter()
        .filter(|t| *t > 0.0 && t.is_finite())
        .fold(f64::INFINITY, f64::min)
}

/// Per edge, at one evaluation of [`Minimax::energy`]: its relative
/// error, its 2D length, and `(|s| / worst)^(q − 2)`.
struct EdgeScratch {
    error: Vec<f64>,
    len: Vec<f64>,
    power: Vec<f64>,
}

impl EdgeScratch {
    fn new(edges: usize) -> Self {
        Self {
            error: vec![0.0; edges],
            len: vec![0.0; edges],
            power: vec![0.0; edges],
        }
    }
}

/// L-BFGS's memory and the descent's scratch, allocated once.
struct Work {
    s: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    rho: Vec<f64>,
    alpha: Vec<f64>,
    /// Per vertex, the initial matrix's inverse diagonal ([`Self::direction`]).
    inverse: Vec<f64>,
    edges: EdgeScratch,
    /// The pattern at a trial step, in the file's units and placed, for
    /// [`Minimax::uncrossed`].
    placed: Vec<[f64; 2]>,
}

impl Work {
    fn new(edges: usize) -> Self {
        Self {
            s: Vec::with_capacity(MEMORY),
            y: Vec::with_capacity(MEMORY),
            rho: Vec::with_capacity(MEMORY),
            alpha: vec![0.0; MEMORY],
            inverse: Vec::new(),
            edges: EdgeScratch::new(edges),
            placed: Vec::new(),
        }
    }

    fn clear(&mut self) {
        self.s.clear();
        self.y.clear();
        self.rho.clear();
    }

    /// Keeps the step `xn − x` and the change of gradient `gn − g` (the
    /// oldest pair dropped beyond [`MEMORY`], its vectors reused); a pair
    /// with no positive curvature is not kept.
    fn push(&mut self, xn: &[f64], x: &[f64], gn: &[f64], g: &[f64]) {
        let sy: f64 = xn
            .iter()
            .zip(x)
            .zip(gn.iter().zip(g))
            .map(|((a, b), (c, d))| (a - b) * (c - d))
            .sum();
        if sy <= 0.0 || !sy.is_finite() {
            return;
        }
        let (mut s, mut y) = if self.s.len() == MEMORY {
            self.rho.remove(0);
            (self.s.remove(0), self.y.remove(0))
        } else {
            (vec![0.0; x.len()], vec![0.0; x.len()])
        };
        s.iter_mut()
            .zip(xn.iter().zip(x))
            .for_each(|(s, (a, b))| *s = a - b);
        y.iter_mut()
            .zip(gn.iter().zip(g))
            .for_each(|(y, (a, b))| *y = a - b);
        self.s.push(s);
        self.y.push(y);
        self.rho.push(1.0 / sy);
    }

    /// `d = −H g`, L-BFGS's two-loop recursion, its initial matrix the
    /// inverse of `h` (per vertex, the energy's Gauss-Newton diagonal,
    /// floored), scaled to the last pair's curvature.
    fn direction(&mut self, g: &[f64], d: &mut [f64], h: &[f64]) {
        d.iter_mut().zip(g).for_each(|(d, g)| *d = -g);
        let k = self.s.len();
        for i in (0..k).rev() {
            let a = self.rho[i] * dot(&self.s[i], d);
            self.alpha[i] = a;
            d.iter_mut().zip(&self.y[i]).for_each(|(d, y)| *d -= a * y);
        }
        let top = h.iter().copied().fold(0.0f64, f64::max);
        let floor = PRECONDITION_FLOOR * top;
        // (once per vertex, not per coordinate and use)
        self.inverse.clear();
        self.inverse.extend(
            h.iter()
                .map(|&h| if top > 0.0 { 1.0 / h.max(floor) } else { 1.0 }),
        );
        let inv = &self.inverse;
        if k > 0 {
            let (s, y) = (&self.s[k - 1], &self.y[k - 1]);
            let yhy: f64 = y.iter().enumerate().map(|(c, y)| y * y * inv[c / 2]).sum();
            let gamma = dot(s, y) / yhy;
            d.iter_mut()
                .enumerate()
                .for_each(|(c, d)| *d *= gamma * inv[c / 2]);
        } else {
            d.iter_mut().enumerate().for_each(|(c, d)| *d *= inv[c / 2]);
        }
        for i in 0..k {
            let b = self.rho[i] * dot(&self.y[i], d);
            let a = self.alpha[i];
            d.iter_mut()
                .zip(&self.s[i])
                .for_each(|(d, s)| *d += (a - b) * s);
        }
    }
}

/// `pattern` of the disk `mesh`, where it misses `target`, after
/// [`Minimax::descend`], the sides of its seams and darts (`sides`) held
/// (a pattern within the target is left: the descent would cost time for
/// a figure that already passes): taken where it lowers `edge_max`
/// without a flaw more, at most [`REWEIGHT_RMS_COST`] times the
/// `edge_rms` (the reweighted rounds' rule), and with no side further from
/// its length than half of `tolerance` or than it was. `None`: the
/// pattern stays as it is (it folds, or the descent does not lower it).
pub fn minimax(
    mesh: &Mesh,
    pattern: &Pattern,
    sides: &[rim::Chain],
    params: &FlattenParams,
    target: f64,
    tolerance: f64,
) -> Result<Option<Pattern>, FlattenError> {
    if params.minimax_iterations == 0
        || pattern.distortion.edge_max <= target
        || pattern.flaws() > 0
        || pattern.uv.len() != mesh.vertex_count()
    {
        return Ok(None);
    }
    let disk = Prepared::of(mesh)?;
    let descent = Minimax::new(
        &mesh.positions,
        &mesh.triangles,
        &disk.frames,
        &disk.topo.edges,
        &disk.topo.boundary_loops[0],
        sides,
        params.minimax_iterations,
    );
    let held = rim::Rim::new(sides, 1.0, &mesh.positions);
    let worst = |uv: &[[f64; 2]]| worst(&held, uv);
    let was = &pattern.distortion;
    let keeps = |p: &Pattern| {
        let d = &p.distortion;
        p.flaws() <= pattern.flaws()
            && d.edge_max < was.edge_max
            && d.edge_rms <= REWEIGHT_RMS_COST * was.edge_rms
            && worst(&p.uv) <= (0.5 * tolerance).max(worst(&pattern.uv))
    };
    let run = ArapRun {
        iterations: pattern.arap_iterations,
        energy: 0.0,
        converged: pattern.arap_converged,
    };
    let descended = |uncrossed: bool| {
        descent
            .descend(&pattern.uv, uncrossed)
            .into_iter()
            .map(|(iterations, uv)| (iterations, disk.measure(mesh, uv, run, pattern.start)))
            .collect::<Vec<_>>()
    };
    let mut stages = descended(false);
    if stages
        .last()
        .is_some_and(|(_, p)| p.distortion.overlaps > pattern.distortion.overlaps)
    {
        stages.extend(descended(true));
    }
    let best = stages
        .into_iter()
        .filter(|(_, p)| keeps(p))
        .min_by(|a, b| a.1.distortion.edge_max.total_cmp(&b.1.distortion.edge_max));
    let Some((iterations, p)) = best else {
        tracing::debug!(
            triangles = mesh.triangles.len(),
            was = was.edge_max,
            "minimax: no stage kept"
        );
        return Ok(None);
    };
    let d = &p.distortion;
    tracing::debug!(
        triangles = mesh.triangles.len(),
        iterations,
        edge_max = d.edge_max,
        was = was.edge_max,
        edge_rms = d.edge_rms,
        rms_was = was.edge_rms,
        flipped = d.flipped,
        overlaps = d.overlaps,
        sides = worst(&p.uv),
        "minimax"
    );
    Ok(Some(p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::topology::Topology;

    /// A V-groove: a 4 × 3 grid over x ∈ [−1.5, 1.5], y ∈ [0, 2], lifted
    /// to z = |x| (two planes at 90° to each other, meeting at x = 0).
    fn groove() -> Mesh {
        let (nx, ny) = (4, 3);
        let mut positions = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                let x = -1.5 + 3.0 * i as f64 / nx as f64;
                positions.push([x, 2.0 * j as f64 / ny as f64, x.abs()]);
            }
        }
        let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::new(positions, triangles)
    }

    /// The energy's gradient against central differences, at every
    /// coordinate, on the V-groove's plan view (its xy projection: edges
    /// across the groove too short by a factor cos 45°) with one triangle
    /// squashed into the barrier and a held side: all three terms.
    #[test]
    fn the_gradient_is_the_energy_s_derivative() {
        let m = groove();
        let topo = Topology::build(&m);
        let frames = super::super::frames::of_mesh(&m);
        let outline = &topo.boundary_loops[0];
        let side = rim::Chain {
            edges: (0..4).map(|i| [outline[i], outline[i + 1]]).collect(),
            length: 3.0,
        };
        let descent = Minimax::new(
            &m.positions,
            &m.triangles,
            &frames,
            &topo.edges,
            outline,
            &[side],
            300,
        );
        let u = descent.unit;
        let mut x: Vec<f64> = m
            .positions
            .iter()
            .flat_map(|p| [p[0] / u, p[1] / u])
            .collect();
        // vertex 6 (an interior one) pushed towards 7: its triangles shrink
        x[12] += 0.3 / u;
        let mut errors = EdgeScratch::new(topo.edges.len());
        let mut g = vec![0.0; x.len()];
        for q in STAGES {
            let mut hd = vec![0.0; x.len() / 2];
            let f = descent.energy(q, &x, &mut g, &mut errors, &mut hd);
            assert!(f.is_finite() && f > 0.0);
            let barrier = descent
                .triangles
                .iter()
                .zip(&descent.area)
                .any(|(&[a, b, c], &a3)| {
                    let at = |v: u32| [x[2 * v as usize], x[2 * v as usize + 1]];
                    2.0 * a3 / cross2(sub2(at(b), at(a)), sub2(at(c), at(a))) > 2.0
                });
            assert!(
                barrier,
                "no triangle in the barrier: the test misses a term"
            );
            let h = 1e-6;
            let mut scratch = vec![0.0; x.len()];
            for k in 0..x.len() {
                let mut y = x.clone();
                y[k] += h;
                let up = descent.energy(q, &y, &mut scratch, &mut errors, &mut hd);
                y[k] -= 2.0 * h;
                let down = descent.energy(q, &y, &mut scratch, &mut errors, &mut hd);
                let numeric = (up - down) / (2.0 * h);
                assert!(
                    (numeric - g[k]).abs() <= 1e-5 * (1.0 + g[k].abs()),
                    "q {q}, coordinate {k}: gradient {} against {numeric}",
                    g[k]
                );
            }
        }
    }

    /// The V-groove is developable: from its plan view (edges across the
    /// groove cos 45° ≈ 0.707 of their length, so `edge_max` ≈ 0.29) the
    /// descent finds its unrolling, every edge at its 3D length.
    #[test]
    fn a_v_groove_is_unrolled_to_its_3d_lengths() {
        let m = groove();
        let topo = Topology::build(&m);
        let frames = super::super::frames::of_mesh(&m);
        let descent = Minimax::new(
            &m.positions,
            &m.triangles,
            &frames,
            &topo.edges,
            &topo.boundary_loops[0],
            &[],
            300,
        );
        let uv: Vec<[f64; 2]> = m.positions.iter().map(|p| [p[0], p[1]]).collect();
        let worst = |uv: &[[f64; 2]]| {
            topo.edges
                .iter()
                .map(|&[i, j]| {
                    let d = sub2(uv[i as usize], uv[j as usize]);
                    let l =
                        crate::geometry::dist3(m.positions[i as usize], m.positions[j as usize]);
                    (d[0].hypot(d[1]) / l - 1.0).abs()
                })
                .fold(0.0, f64::max)
        };
        let before = worst(&uv);
        assert!((before - (1.0 - 0.5f64.sqrt())).abs() < 1e-12, "{before}");
        let (_, uv) = descent.descend(&uv, true).pop().expect("the descent moves");
        assert!(worst(&uv) < 1e-4, "edge_max {} after", worst(&uv));
        assert!(descent.unfolded(&uv));
    }

    #[test]
    fn first_roots_by_hand() {
        // 1 − 3t + 2t² = (1 − t)(1 − 2t)
        assert!((first_root(1.0, -3.0, 2.0) - 0.5).abs() < 1e-15);
        // 1 − t, linear
        assert_eq!(first_root(1.0, -1.0, 0.0), 1.0);
        // 1 + t + t² never reaches zero, nor 1 + t for t > 0
        assert_eq!(first_root(1.0, 1.0, 1.0), f64::INFINITY);
        assert_eq!(first_root(1.0, 1.0, 0.0), f64::INFINITY);
        // 1 + t − 2t² = (1 − t)(1 + 2t): only t = 1 is ahead
        assert!((first_root(1.0, 1.0, -2.0) - 1.0).abs() < 1e-15);
    }

    /// The filter of [`Minimax::step_bound`] drops no root the step
    /// depends on: wherever [`zero_within`] says no, the first root is
    /// past the reach, over quadratics of every sign pattern.
    #[test]
    fn no_root_within_reach_is_dropped() {
        let mut seed = 0x2545F4914F6CDD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        let mut dropped = 0;
        for _ in 0..200_000 {
            let (a0, a1, a2) = (next().abs() + 1e-3, next() * 3.0, next());
            let reach = 2.0 / STEP_SHARE;
            if !zero_within(a0, a1, a2, reach) {
                dropped += 1;
                assert!(first_root(a0, a1, a2) > reach, "{a0} {a1} {a2}");
            }
        }
        // (most quadratics are dropped: the filter does its job)
        assert!(dropped > 50_000, "{dropped}");
    }
}
