//! Flattenability (section 4.2): the angle sum θ per vertex, ϖ = |θ − 2π|
//! (eq. 11), Σϖ (eq. 13) and FLV (eq. 14).
//!
//! A vertex whose angle sum is 2π unfolds without distortion; θ < 2π leaves a
//! gap (a cap, positive Gaussian curvature), θ > 2π an overlap (a saddle). A
//! boundary vertex has no closing condition, so ϖ = 0 there (NOTES.md
//! decision 5); Σϖ therefore only moves around, never vanishes, when a cut runs
//! through triangles (decisions 5 and 6).
use std::f64::consts::TAU;

use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// θ(v_i) = Σ_j θ_j, the sum of the inner angles at v_i of its triangles
/// F^i, for every vertex: one sequential pass over the faces, each adding its
/// three corner angles to its corners (streaming, in a fixed order).
pub fn angle_sums(mesh: &Mesh, geo: &Geometry) -> Vec<f64> {
    let mut theta = vec![0.0; mesh.positions.len()];
    for (t, a) in mesh.triangles.iter().zip(&geo.corner_angle) {
        for k in 0..3 {
            theta[t[k] as usize] += a[k];
        }
    }
    theta
}

/// ϖ(v_i) = |θ(v_i) − 2π|, eq. (11), for an interior vertex; 0 on the
/// boundary.
#[inline]
pub fn omega_of(theta: f64, boundary: bool) -> f64 {
    if boundary { 0.0 } else { (theta - TAU).abs() }
}

/// Σϖ, eq. (13), over the interior vertices of a mesh: the cheap call for
/// per-segment reports.
pub fn sum_omega(mesh: &Mesh, topo: &Topology, geo: &Geometry) -> f64 {
    let theta = angle_sums(mesh, geo);
    ordered_sum(theta.len(), |v| omega_of(theta[v], topo.boundary_vertex[v]))
}

/// FLV = 10 × 0.5^Σϖ, eq. (14): 10 for a developable surface, falling by half
/// per radian of total angle defect (it underflows to 0 past Σϖ ≈ 1077).
pub fn flv(sum_omega: f64) -> f64 {
    10.0 * 0.5f64.powf(sum_omega)
}

/// Σ_{i<n} f(i) in parallel, summed in a fixed order (fixed-size chunks, then
/// the chunk sums in sequence), so the result does not depend on the number
/// of threads or on scheduling: a report's Σϖ is reproducible to the bit.
pub(crate) fn ordered_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    const CHUNK: usize = 4096;
    let chunks: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..n.min((c + 1) * CHUNK)).map(&f).sum())
        .collect();
    chunks.iter().sum()
}
