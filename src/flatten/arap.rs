//! As-rigid-as-possible flattening (Liu, Zhang, Xu, Gotsman, Gortler 2008,
//! "A Local/Global Approach to Mesh Parameterization"), the ARAP variant.
//!
//! Energy: `E(u, R) = Σ_t Σ_{ij ∈ t} w_ij |(u_i − u_j) − R_t (x_i − x_j)|²`
//! with `x` the triangle laid flat isometrically ([`Frame`]), `R_t` a 2D
//! rotation and `w_ij = ½ cot θ_ij` (the angle opposite the edge in `t`).
//! - Local step: `R_t` maximises `tr(R_tᵀ S_t)` with the cross-covariance
//!   `S_t = Σ w_ij (u_i − u_j)(x_i − x_j)ᵀ`. For 2×2 matrices the SVD
//!   solution with the reflection fix (`U diag(1, det UVᵀ) Vᵀ`) is the
//!   rotation by `θ = atan2(S₁₀ − S₀₁, S₀₀ + S₁₁)` (taken by normalising that vector): closed form, and never a
//!   reflection, so the local step cannot introduce a flip.
//! - Global step: `L u = b`, `b_i = Σ_t Σ_j w_ij R_t (x_i − x_j)`, with `L`
//!   the cotangent Laplacian of the 3D metric. `L` does not depend on `u` or
//!   `R`, so it is factored once (one vertex pinned to remove the
//!   translation) and every iteration is two triangular solves, u and v
//!   side by side.
//!
//! - With a [`Rim`], its term (the sides of seams held to their 3D length)
//!   joins the energy: its targets in the local step, its edge stencils in
//!   `L`, its targets in `b`.
//!
//! The pattern stays at the scale ARAP gives: nothing is rescaled afterwards.
use faer::Mat;
use rayon::prelude::*;

use super::frames::{Frame, norm2, sub2};
use super::rim::Rim;
use super::solve::{Analysis, Assembly, Factored, Scratch};
use super::{FlattenError, PAR_MIN_TRIANGLES};
use crate::topology::Csr;

/// The ARAP solver of one mesh: weights and the factored Laplacian, reusable
/// for any number of runs from different starts.
pub struct Arap<'a> {
    triangles: &'a [[u32; 3]],
    frames: &'a [Frame],
    /// `½ cot` of the angle opposite edge k (k = corner index) per triangle.
    weights: Vec<[f64; 3]>,
    rim: Rim,
    /// The pinned vertex (its row of `L` is the identity)...
    pin: usize,
    /// ...and the entries of `L` its pinning took out, `(row, coefficient)`.
    pin_terms: Vec<(usize, f64)>,
    laplacian: Factored,
}

/// The RMS relative strain (`√(E / scale)`, [`Arap::scale`]) below which a
/// pattern is exact and ARAP stops: at that level the energy's relative
/// change is rounding noise and never falls below the tolerance, so a
/// developable piece (a flat plate with 4096 holes, exact to edge_rms
/// 1.8e-10 from its start) ran all of `arap_max_iterations` for nothing.
/// 1e-9 is a nanometre per metre, nine orders below any target.
pub const EXACT_STRAIN: f64 = 1e-9;

/// What a run did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArapRun {
    /// Global solves performed.
    pub iterations: usize,
    /// `E` at the last local step (input units²).
    pub energy: f64,
    /// Whether the relative energy change fell below the tolerance.
    pub converged: bool,
}

impl<'a> Arap<'a> {
    /// Assemble and factor the cotangent Laplacian on the pattern of
    /// `neighbours` (the vertex adjacency, sorted rows). `min_area` floors
    /// the triangle areas in the cotangents (see [`Frame::cotangents`]);
    /// `rim` is the seams' term ([`Rim::none`] for plain ARAP); `analysis`
    /// the symbolic analysis of the pattern, shared with the piece's other
    /// solvers.
    pub fn new(
        neighbours: &Csr,
        triangles: &'a [[u32; 3]],
        frames: &'a [Frame],
        min_area: f64,
        rim: Rim,
        analysis: &Analysis,
    ) -> Result<Self, FlattenError> {
        let weights = cotangent_weights(frames, min_area);
        let pin = 0;
        let (assembly, pin_terms) = assemble(neighbours, triangles, &weights, &rim, &[pin]);
        let laplacian = Factored::analysed(analysis, &assembly)?;
        Ok(Self {
            triangles,
            frames,
            weights,
            rim,
            pin,
            pin_terms,
            laplacian,
        })
    }

    /// Iteratively reweighted ARAP, a step towards minimising the worst
    /// edge error rather than the sum of squares (Lp towards L∞): each
    /// triangle's weights are multiplied by `(e_t / e_rms)²` clamped to
    /// [1, 100], `e_t` its largest relative edge error in `uv`, then the
    /// Laplacian is refactored (same pattern: numeric only). A triangle
    /// far from isometric pulls harder in the next run, at a small price in
    /// the others' error.
    pub fn reweight(&mut self, neighbours: &Csr, uv: &[[f64; 2]]) -> Result<(), FlattenError> {
        let error: Vec<f64> = self
            .triangles
            .iter()
            .zip(self.frames)
            .map(|(t, f)| {
                (0..3)
                    .map(|k| {
                        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                        let d = sub2(uv[t[i] as usize], uv[t[j] as usize]);
                        let e = sub2(f.corners[i], f.corners[j]);
                        let (l2, l3) = (norm2(d[0], d[1]), norm2(e[0], e[1]));
                        ((l2 - l3) / l3).abs()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let rms = (error.iter().map(|e| e * e).sum::<f64>() / error.len().max(1) as f64).sqrt();
        if rms.is_nan() || rms <= 0.0 {
            return Ok(());
        }
        for (w, e) in self.weights.iter_mut().zip(&error) {
            let alpha = (e / rms).powi(2).clamp(1.0, 100.0);
            *w = w.map(|c| c * alpha);
        }
        let (assembly, pin_terms) = assemble(
            neighbours,
            self.triangles,
            &self.weights,
            &self.rim,
            &[self.pin],
        );
        self.laplacian.refactor(&assembly)?;
        self.pin_terms = pin_terms;
        Ok(())
    }

    /// `Σ_t Σ_k |w_k| |e_k|²`: the energy of a pattern whose every edge is
    /// off by its whole length, so that `E / scale` is a squared relative
    /// strain.
    fn scale(&self) -> f64 {
        self.frames
            .iter()
            .zip(&self.weights)
            .map(|(f, w)| {
                (0..3)
                    .map(|k| {
                        let e = sub2(f.corners[(k + 1) % 3], f.corners[(k + 2) % 3]);
                        w[k].abs() * (e[0] * e[0] + e[1] * e[1])
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// Local step for every triangle: its best rotation `(cos θ, sin θ)` for
    /// the current `uv`; the rim's targets; and the energy `E(uv, R)`.
    fn local_step(&self, uv: &[[f64; 2]], rot: &mut [[f64; 2]], rim: &mut [[f64; 2]]) -> f64 {
        self.rim.local_step(uv, rim) + self.rotations(uv, rot)
    }

    /// The triangles' part of the local step.
    fn rotations(&self, uv: &[[f64; 2]], rot: &mut [[f64; 2]]) -> f64 {
        if self.triangles.len() >= PAR_MIN_TRIANGLES {
            rot.par_iter_mut()
                .enumerate()
                .map(|(t, r)| self.best_rotation(t, uv, r))
                .sum()
        } else {
            rot.iter_mut()
                .enumerate()
                .map(|(t, r)| self.best_rotation(t, uv, r))
                .sum()
        }
    }

    /// The local step of triangle `t`: stores its rotation in `r`, returns
    /// its energy term.
    #[inline]
    fn best_rotation(&self, t: usize, uv: &[[f64; 2]], r: &mut [f64; 2]) -> f64 {
        let (tri, f, w) = (&self.triangles[t], &self.frames[t], &self.weights[t]);
        let mut s = [0.0f64; 4];
        let mut d = [[0.0f64; 2]; 3];
        let mut e = [[0.0f64; 2]; 3];
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            d[k] = sub2(uv[tri[i] as usize], uv[tri[j] as usize]);
            e[k] = sub2(f.corners[i], f.corners[j]);
            s[0] += w[k] * d[k][0] * e[k][0];
            s[1] += w[k] * d[k][0] * e[k][1];
            s[2] += w[k] * d[k][1] * e[k][0];
            s[3] += w[k] * d[k][1] * e[k][1];
        }
        // (cos θ, sin θ) ∝ (S₀₀ + S₁₁, S₁₀ − S₀₁); identity when S has no
        // rotational part (a collapsed triangle)
        let (x, y) = (s[0] + s[3], s[2] - s[1]);
        let h = norm2(x, y);
        let (cos, sin) = if h > 0.0 { (x / h, y / h) } else { (1.0, 0.0) };
        *r = [cos, sin];
        let mut energy = 0.0;
        for k in 0..3 {
            let rx = [cos * e[k][0] - sin * e[k][1], sin * e[k][0] + cos * e[k][1]];
            let (a, b) = (d[k][0] - rx[0], d[k][1] - rx[1]);
            energy += w[k] * (a * a + b * b);
        }
        energy
    }

    /// Global step: solve `L u = b(R)` with the pinned vertex kept in place.
    fn global_step(
        &self,
        uv: &mut [[f64; 2]],
        rot: &[[f64; 2]],
        rim: &[[f64; 2]],
        rhs: &mut Mat<f64>,
        scratch: &mut Scratch,
    ) {
        rhs.fill(0.0);
        for ((t, f), (w, r)) in self
            .triangles
            .iter()
            .zip(self.frames)
            .zip(self.weights.iter().zip(rot))
        {
            let [cos, sin] = *r;
            for k in 0..3 {
                let (i, j) = (t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize);
                let e = f.edge((k + 2) % 3, (k + 1) % 3); // x_i − x_j
                let b = [
                    w[k] * (cos * e[0] - sin * e[1]),
                    w[k] * (sin * e[0] + cos * e[1]),
                ];
                rhs[(i, 0)] += b[0];
                rhs[(i, 1)] += b[1];
                rhs[(j, 0)] -= b[0];
                rhs[(j, 1)] -= b[1];
            }
        }
        self.rim.add_rhs(rim, |v, d, b| rhs[(v, d)] += b);
        let fixed = uv[self.pin];
        for d in 0..2 {
            rhs[(self.pin, d)] = fixed[d];
        }
        for &(row, c) in &self.pin_terms {
            for d in 0..2 {
                rhs[(row, d)] -= c * fixed[d];
            }
        }
        self.laplacian.solve_in_place(rhs, scratch);
        for (v, p) in uv.iter_mut().enumerate() {
            if v != self.pin {
                *p = [rhs[(v, 0)], rhs[(v, 1)]];
            }
        }
    }

    /// Iterate from `uv` (in place) until the relative energy change is below
    /// `tolerance`, the pattern is exact ([`EXACT_STRAIN`]), or
    /// `max_iterations` global solves were made.
    pub fn run(&self, uv: &mut [[f64; 2]], max_iterations: usize, tolerance: f64) -> ArapRun {
        let exact = EXACT_STRAIN * EXACT_STRAIN * self.scale();
        let mut rot = vec![[1.0, 0.0]; self.triangles.len()];
        let mut rim = self.rim.targets();
        let mut rhs = Mat::<f64>::zeros(uv.len(), 2);
        let mut scratch = self.laplacian.scratch(2);
        let mut previous = f64::INFINITY;
        let mut run = ArapRun {
            iterations: 0,
            energy: f64::INFINITY,
            converged: false,
        };
        loop {
            let energy = self.local_step(uv, &mut rot, &mut rim);
            run.energy = energy;
            let change = (previous - energy).abs() / previous.max(f64::MIN_POSITIVE);
            if energy <= exact || change < tolerance {
                run.converged = true;
                break;
            }
            if run.iterations >= max_iterations {
                break;
            }
            previous = energy;
            self.global_step(uv, &rot, &rim, &mut rhs, &mut scratch);
            run.iterations += 1;
        }
        run
    }
}

/// The Laplacian `Σ_t w ⊗ (edge stencil)` plus the rim's edge stencils on
/// the pattern of `neighbours`, with the rows and columns of the vertices
/// `pins` made the identity; the couplings the pinning took out, `(row,
/// coefficient)` (the pinned vertex is implied when there is one, as in
/// ARAP; the coarse start's harmonic map takes many).
fn assemble(
    neighbours: &Csr,
    triangles: &[[u32; 3]],
    weights: &[[f64; 3]],
    rim: &Rim,
    pins: &[usize],
) -> (Assembly, Vec<(usize, f64)>) {
    let (laplacian, taken) = assemble_pinned(neighbours, triangles, weights, rim, pins);
    (
        laplacian,
        taken.into_iter().map(|(row, _, c)| (row, c)).collect(),
    )
}

/// [`assemble`] keeping, per coupling taken out, which pinned vertex it
/// couples to: `(free row, pinned vertex, coefficient)`.
pub(super) fn assemble_pinned(
    neighbours: &Csr,
    triangles: &[[u32; 3]],
    weights: &[[f64; 3]],
    rim: &Rim,
    pins: &[usize],
) -> (Assembly, Vec<(usize, usize, f64)>) {
    let mut laplacian = Assembly::on_mesh(neighbours);
    let mut stencil = |i: usize, j: usize, w: f64| {
        laplacian.add(i, i, w);
        laplacian.add(j, j, w);
        laplacian.add(i, j, -w);
    };
    for (t, w) in triangles.iter().zip(weights) {
        for k in 0..3 {
            stencil(t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize, w[k]);
        }
    }
    for (i, j, w) in rim.stencils() {
        stencil(i, j, w);
    }
    let mut pinned = vec![false; neighbours.rows()];
    pins.iter().for_each(|&v| pinned[v] = true);
    let taken = laplacian.pin(&pinned);
    (laplacian, taken)
}

/// Per triangle `½ cot` of the angle opposite each edge (k = corner index),
/// the areas floored by `min_area`: the weights of ARAP's energy and of
/// the Dirichlet energy.
pub(super) fn cotangent_weights(frames: &[Frame], min_area: f64) -> Vec<[f64; 3]> {
    frames
        .iter()
        .map(|f| f.cotangents(min_area).map(|c| 0.5 * c))
        .collect()
}
