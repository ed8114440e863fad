//! Each triangle in its own isometric 2D frame, and the cotangent weights
//! read off that frame.
//!
//! LSCM, ARAP and the distortion figures all compare a pattern triangle with
//! the same triangle laid flat without distortion. Laying every triangle out
//! once, as three 2D corners, gives all of them the same reference: the
//! corners' edge vectors are the 3D edge vectors in an orthonormal basis of
//! the triangle's plane, so lengths, angles and areas are exactly the 3D ones.

/// One triangle laid flat isometrically: corner 0 at the origin, corner 1 on
/// the +x axis, corner 2 in the upper half plane (the 3D orientation kept).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The corners in the triangle's own 2D frame.
    pub corners: [[f64; 2]; 3],
    /// The 3D area (exactly the 2D area of `corners`).
    pub area: f64,
}

impl Frame {
    /// Lay out the triangle `p` (three 3D corners).
    pub fn new(p: [[f64; 3]; 3]) -> Self {
        let e1 = sub3(p[1], p[0]);
        let e2 = sub3(p[2], p[0]);
        let l1 = norm3(e1);
        let n = cross3(e1, e2);
        let twice_area = norm3(n);
        if l1 == 0.0 || twice_area == 0.0 {
            // Degenerate: keep what is measurable (the edge along x) and a zero
            // area; callers floor the area where they divide by it.
            let x = if l1 > 0.0 { dot3(e2, e1) / l1 } else { 0.0 };
            return Self {
                corners: [[0.0, 0.0], [l1, 0.0], [x, 0.0]],
                area: 0.0,
            };
        }
        let x2 = dot3(e2, e1) / l1;
        // Height of corner 2 above the x axis: twice the area over the base.
        let y2 = twice_area / l1;
        Self {
            corners: [[0.0, 0.0], [l1, 0.0], [x2, y2]],
            area: 0.5 * twice_area,
        }
    }

    /// Edge vector `corners[j] - corners[i]`.
    #[inline]
    pub fn edge(&self, i: usize, j: usize) -> [f64; 2] {
        sub2(self.corners[j], self.corners[i])
    }

    /// Cotangent of the angle at each corner, `cot θ_k = (a·b) / (2A)` with
    /// `a`, `b` the two edges leaving corner `k` (the weights of the
    /// cotangent Laplacian, Pinkall-Polthier). The area is floored at
    /// `min_area` so a sliver gives large but finite weights.
    ///
    /// Obtuse corners give negative cotangents. The stiffness matrix these
    /// weights assemble into is still positive semi-definite: per triangle
    /// it is the Gram matrix of the three edge vectors divided by `4A`, so
    /// flooring `A` (never clamping one cotangent alone) keeps it so.
    #[inline]
    pub fn cotangents(&self, min_area: f64) -> [f64; 3] {
        let a2 = 2.0 * self.area.max(min_area);
        let mut cot = [0.0; 3];
        for (k, c) in cot.iter_mut().enumerate() {
            let a = self.edge(k, (k + 1) % 3);
            let b = self.edge(k, (k + 2) % 3);
            *c = dot2(a, b) / a2;
        }
        cot
    }
}

/// Every triangle of `mesh` laid flat.
pub fn of_mesh(mesh: &crate::mesh::Mesh) -> Vec<Frame> {
    mesh.triangles
        .iter()
        .map(|t| Frame::new(t.map(|v| mesh.positions[v as usize])))
        .collect()
}

/// A floor for triangle areas used as divisors: a tiny fraction of the mean
/// triangle area, so a sliver cannot make a weight infinite.
pub fn area_floor(frames: &[Frame]) -> f64 {
    let total: f64 = frames.iter().map(|f| f.area).sum();
    let mean = total / frames.len().max(1) as f64;
    (mean * 1e-10).max(f64::MIN_POSITIVE)
}

#[inline]
pub(crate) fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn norm3(a: [f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}
#[inline]
pub(crate) fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub(crate) fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// `|(x, y)|`. Not libm's `hypot`: it guards against an overflow and
/// underflow that lengths, Jacobian entries and rotation sums of a pattern
/// cannot reach, at a cost measured at 8 % of a mannequin-devil job (SLIM's
/// and ARAP's local steps call it per triangle per iteration).
#[inline]
pub(crate) fn norm2(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}
/// z component of the 2D cross product: twice the signed area of (0, a, b).
#[inline]
pub(crate) fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The share of the step to the nearest fold (a triangle's area zero)
/// at which the line searches of `minimax` and `slim` start, where that is
/// shorter than the full step (Smith & Schaefer 2015, §4).
pub(crate) const STEP_SHARE: f64 = 0.9;

/// Whether `a0 + a1 t + a2 t²` may have a root in `(0, reach]`: it is not
/// positive at 0 or at `reach`, or it dips below zero between (a minimum
/// inside, below zero). A few products, where the root itself
/// takes a square root and a division: the line searches of
/// `minimax` and `slim` work out the roots only where this holds, and
/// look up to twice the farthest root that could shorten their step, so
/// that rounding here cannot change it.
pub(crate) fn zero_within(a0: f64, a1: f64, a2: f64, reach: f64) -> bool {
    a0 <= 0.0
        || a0 + reach * (a1 + reach * a2) <= 0.0
        || (a2 > 0.0 && a1 < 0.0 && -a1 < 2.0 * a2 * reach && a1 * a1 >= 4.0 * a2 * a0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_within_reach_of_known_quadratics() {
        // 2 − 3t + t² = (1 − t)(2 − t): first zero at 1
        assert!(zero_within(2.0, -3.0, 1.0, 1.0));
        assert!(!zero_within(2.0, -3.0, 1.0, 0.9));
        // (1 − t)²: touches zero at 1, positive at 2 (the minimum inside)
        assert!(zero_within(1.0, -2.0, 1.0, 2.0));
        assert!(!zero_within(1.0, -2.0, 1.0, 0.5));
        // 1 − 2t, linear: zero at ½
        assert!(zero_within(1.0, -2.0, 0.0, 0.5));
        assert!(!zero_within(1.0, -2.0, 0.0, 0.4));
        // 1 + t², 1 + t and 1 − t + t² (minimum ¾ at ½) never reach zero
        assert!(!zero_within(1.0, 0.0, 1.0, 10.0));
        assert!(!zero_within(1.0, 1.0, 0.0, 10.0));
        assert!(!zero_within(1.0, -1.0, 1.0, 10.0));
        // 1 + t − 2t² = (1 − t)(1 + 2t): zero at 1 only
        assert!(zero_within(1.0, 1.0, -2.0, 1.0));
        assert!(!zero_within(1.0, 1.0, -2.0, 0.99));
        // a triangle already flat or folded at the start
        assert!(zero_within(0.0, 1.0, 1.0, 1.0));
        assert!(zero_within(-1.0, 3.0, 0.0, 1.0));
    }

    #[test]
    fn frame_keeps_lengths_and_area_of_a_3d_triangle() {
        let p = [[1.0, 2.0, 3.0], [4.0, 2.0, 7.0], [1.0, 5.0, 3.0]];
        let f = Frame::new(p);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            let l3 = norm3(sub3(p[j], p[i]));
            let e = f.edge(i, j);
            assert!((dot2(e, e).sqrt() - l3).abs() < 1e-12);
        }
        // legs 5 and 3, perpendicular: area 7.5
        assert!((f.area - 7.5).abs() < 1e-12);
        assert!((0.5 * cross2(f.edge(0, 1), f.edge(0, 2)) - 7.5).abs() < 1e-12);
    }

    #[test]
    fn cotangents_of_known_triangles() {
        // right isosceles: 90° at corner 0 (cot 0), 45° at the others (cot 1)
        let f = Frame::new([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let c = f.cotangents(0.0);
        assert!(c[0].abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12 && (c[2] - 1.0).abs() < 1e-12);
        // obtuse: 120° at corner 0 gives cot = -1/sqrt(3)
        let s = 3f64.sqrt() / 2.0;
        let f = Frame::new([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-0.5, s, 0.0]]);
        assert!((f.cotangents(0.0)[0] + 1.0 / 3f64.sqrt()).abs() < 1e-12);
    }
}
