//! The distortion figures of a pattern, exactly as CONTRACT.md "Distortion"
//! defines them (and as `shared/bench/peer_flatten.py`'s `metrics()`
//! computes them, so flatcut and its peers are measured by one ruler).
//!
//! The pattern is at true scale: none of these figures is taken after a
//! rescaling, so shrinking or growing a pattern cannot improve them.
use serde::{Deserialize, Serialize};

use super::frames::{Frame, cross2, norm2, sub2};
use super::overlap;
use crate::geometry::dist3;

/// The distortion of one flattened segment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Distortion {
    /// RMS over the edges of `(l2d − l3d) / l3d`.
    pub edge_rms: f64,
    /// Max over the edges of `|l2d − l3d| / l3d`.
    pub edge_max: f64,
    /// The smallest `e` such that the edges with `|l2d − l3d| / l3d ≤ e`
    /// hold 99 % of the 3D edge length: the worst error of the pattern
    /// with one sliver triangle of a scan (whose edges can dominate
    /// `edge_max`) left out. The target stays `edge_max`.
    pub edge_p99: f64,
    /// Total 2D area / total 3D area.
    pub area_ratio: f64,
    /// Max over the triangles of `max(σ1, 1/σ2)`, `σ1 ≥ σ2` the singular
    /// values of the triangle's 3D→2D linear map (infinite for a triangle
    /// collapsed in 2D; JSON writes that as `null`).
    pub stretch_max: f64,
    /// Triangles whose 2D orientation is reversed.
    pub flipped: usize,
    /// Pairs of non-adjacent boundary edges of the pattern that cross.
    pub overlaps: usize,
}

/// The singular values `σ1 ≥ σ2` of the 2×2 matrix `[[a, b], [c, d]]`:
/// `σ = (|(a+d, c−b)| ± |(a−d, c+b)|) / 2` (the rotation and reflection parts
/// of the matrix), which stays accurate for a near-isometry where the
/// textbook `√(E ± √(E² − det²))` loses half the digits.
#[inline]
pub fn singular_values_2x2(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let p = norm2(a + d, c - b);
    let q = norm2(a - d, c + b);
    (0.5 * (p + q), 0.5 * (p - q).abs())
}

/// Per triangle: `max(σ1, 1/σ2)` of its 3D→2D map `J = Q P⁻¹` (`P` the
/// edge vectors of the triangle laid flat, `Q` those of the pattern), and
/// whether `det J < 0`.
#[inline]
pub fn triangle_stretch(frame: &Frame, uv: [[f64; 2]; 3]) -> (f64, bool) {
    let q1 = sub2(uv[1], uv[0]);
    let q2 = sub2(uv[2], uv[0]);
    let det_q = cross2(q1, q2);
    let [_, [p1x, _], [p2x, p2y]] = frame.corners;
    // P = [[p1x, p2x], [0, p2y]]; P⁻¹ = [[1/p1x, −p2x/(p1x p2y)], [0, 1/p2y]]
    let det_p = p1x * p2y;
    if det_p == 0.0 {
        return (f64::INFINITY, false);
    }
    let a = q1[0] / p1x;
    let c = q1[1] / p1x;
    let b = (q2[0] - a * p2x) / p2y;
    let d = (q2[1] - c * p2x) / p2y;
    let (s1, s2) = singular_values_2x2(a, b, c, d);
    let stretch = if s2 > 0.0 {
        s1.max(1.0 / s2)
    } else {
        f64::INFINITY
    };
    (stretch, det_q * det_p < 0.0)
}

/// All six figures of the pattern `uv` of the mesh (`positions`,
/// `triangles`), plus the per-triangle stretch (for colouring exports).
/// `edges` are the mesh's undirected edges, `boundary` its boundary loop.
pub fn measure(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    frames: &[Frame],
    edges: &[[u32; 2]],
    boundary: &[u32],
    uv: &[[f64; 2]],
) -> (Distortion, Vec<f64>) {
    let (mut sum_sq, mut edge_max) = (0.0, 0.0f64);
    let mut errors = Vec::with_capacity(edges.len());
    for &[i, j] in edges {
        let (i, j) = (i as usize, j as usize);
        let l3 = dist3(positions[i], positions[j]);
        let d = sub2(uv[i], uv[j]);
        let l2 = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let rel = (l2 - l3) / l3;
        sum_sq += rel * rel;
        edge_max = edge_max.max(rel.abs());
        errors.push((rel.abs(), l3));
    }
    let mut stretch = Vec::with_capacity(triangles.len());
    let (mut area2, mut area3, mut flipped) = (0.0, 0.0, 0);
    let mut stretch_max = 0.0f64;
    for (t, f) in triangles.iter().zip(frames) {
        let c = [uv[t[0] as usize], uv[t[1] as usize], uv[t[2] as usize]];
        let (s, flip) = triangle_stretch(f, c);
        stretch.push(s);
        stretch_max = stretch_max.max(s);
        flipped += usize::from(flip);
        area2 += 0.5 * cross2(sub2(c[1], c[0]), sub2(c[2], c[0])).abs();
        area3 += f.area;
    }
    let distortion = Distortion {
        edge_rms: (sum_sq / edges.len().max(1) as f64).sqrt(),
        edge_max,
        edge_p99: weighted_quantile(&mut errors, 0.99),
        area_ratio: area2 / area3,
        stretch_max,
        flipped,
        overlaps: overlap::crossing_pairs(uv, boundary),
    };
    (distortion, stretch)
}

/// The smallest value `e` of `(value, weight)` pairs such that the pairs
/// with value ≤ `e` hold at least the share `q` of the total weight (0 for
/// no pairs). Sorts `pairs`.
pub fn weighted_quantile(pairs: &mut [(f64, f64)], q: f64) -> f64 {
    pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    let mut held = 0.0;
    for &(value, weight) in pairs.iter() {
        held += weight;
        if held >= q * total {
            return value;
        }
    }
    pairs.last().map_or(0.0, |p| p.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_quantile_by_hand() {
        // one short edge with a huge error holds 0.5 % of the length: the
        // 99th percentile does not see it, the 99.6th does
        let mut e = vec![(0.01, 50.0), (5.0, 0.5), (0.02, 49.5)];
        assert_eq!(weighted_quantile(&mut e, 0.99), 0.02);
        assert_eq!(weighted_quantile(&mut e, 0.996), 5.0);
        // equal weights: the plain quantile
        let mut e: Vec<(f64, f64)> = (1..=100).map(|i| (i as f64, 1.0)).collect();
        assert_eq!(weighted_quantile(&mut e, 0.99), 99.0);
        assert_eq!(weighted_quantile(&mut [], 0.99), 0.0);
    }

    #[test]
    fn singular_values_of_known_maps() {
        let (s1, s2) = singular_values_2x2(2.0, 0.0, 0.0, 0.5);
        assert!((s1 - 2.0).abs() < 1e-15 && (s2 - 0.5).abs() < 1e-15);
        // rotation by 30° times 3: both singular values 3
        let (s, c) = (0.5f64, 3f64.sqrt() / 2.0);
        let (s1, s2) = singular_values_2x2(3.0 * c, -3.0 * s, 3.0 * s, 3.0 * c);
        assert!((s1 - 3.0).abs() < 1e-14 && (s2 - 3.0).abs() < 1e-14);
        // shear [[1,1],[0,1]]: σ = golden ratio and its inverse
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        let (s1, s2) = singular_values_2x2(1.0, 1.0, 0.0, 1.0);
        assert!((s1 - phi).abs() < 1e-14 && (s2 - 1.0 / phi).abs() < 1e-14);
    }

    #[test]
    fn stretch_and_flip_of_a_triangle() {
        let f = Frame::new([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        // stretched 2× along x
        let (s, flip) = triangle_stretch(&f, [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]);
        assert!((s - 2.0).abs() < 1e-14 && !flip);
        // squashed to half along y: 1/σ2 = 2
        let (s, _) = triangle_stretch(&f, [[0.0, 0.0], [1.0, 0.0], [0.0, 0.5]]);
        assert!((s - 2.0).abs() < 1e-14);
        // mirrored: an isometry with det −1 is a flip with stretch 1
        let (s, flip) = triangle_stretch(&f, [[0.0, 0.0], [1.0, 0.0], [0.0, -1.0]]);
        assert!((s - 1.0).abs() < 1e-14 && flip);
    }
}
