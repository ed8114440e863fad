//! A piece's grain direction in its pattern (`[pattern] grain`): the
//! pattern's principal axis, or a 3D axis of the scan carried onto the
//! piece by its flattening.
use super::svg::PatternView;
use crate::params::Grain;

/// The unit grain direction of `p` in its pattern's frame. A scan axis
/// that is (nearly) normal to the whole piece has no direction in it: the
/// principal axis is used then.
pub fn direction(p: &PatternView, grain: Grain) -> [f64; 2] {
    let axis = match grain {
        Grain::Principal => return principal(&p.pattern.uv),
        Grain::X => [1.0, 0.0, 0.0],
        Grain::Y => [0.0, 1.0, 0.0],
        Grain::Z => [0.0, 0.0, 1.0],
    };
    carried(p, axis).unwrap_or_else(|| principal(&p.pattern.uv))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The area-weighted mean image of `axis` under each triangle's map from
/// 3D to the pattern (of its part in the triangle's plane), normalised.
fn carried(p: &PatternView, axis: [f64; 3]) -> Option<[f64; 2]> {
    let (pos, uv) = (&p.mesh.positions, &p.pattern.uv);
    let (mut sum, mut area) = ([0.0f64; 2], 0.0);
    for t in &p.mesh.triangles {
        let [i, j, k] = t.map(|v| v as usize);
        let (e1, e2) = (sub(pos[j], pos[i]), sub(pos[k], pos[i]));
        let (g11, g12, g22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
        let det = g11 * g22 - g12 * g12;
        if det.is_nan() || det <= 0.0 {
            continue;
        }
        // the axis' part in the plane, as α e1 + β e2 (normal part drops)
        let (r1, r2) = (dot(axis, e1), dot(axis, e2));
        let (alpha, beta) = ((g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det);
        let a = 0.5 * det.sqrt();
        for c in 0..2 {
            let (f1, f2) = (uv[j][c] - uv[i][c], uv[k][c] - uv[i][c]);
            sum[c] += a * (alpha * f1 + beta * f2);
        }
        area += a;
    }
    let len = sum[0].hypot(sum[1]);
    // under 1 % of the piece's area along the axis: no direction to follow
    (len > 1e-2 * area).then(|| [sum[0] / len, sum[1] / len])
}

/// The principal axis of the points (their covariance's main eigenvector).
fn principal(uv: &[[f64; 2]]) -> [f64; 2] {
    let n = uv.len().max(1) as f64;
    let c = uv
        .iter()
        .fold([0.0; 2], |s, p| [s[0] + p[0] / n, s[1] + p[1] / n]);
    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
    for p in uv {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        xx += x * x;
        xy += x * y;
        yy += y * y;
    }
    let angle = 0.5 * (2.0 * xy).atan2(xx - yy);
    [angle.cos(), angle.sin()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn principal_axis_of_a_long_diagonal_cloud() {
        let pts: Vec<[f64; 2]> = (0..20)
            .map(|i| [i as f64, i as f64 + 0.1 * (i % 2) as f64])
            .collect();
        let d = principal(&pts);
        assert!((d[0].abs() - d[1].abs()).abs() < 0.01, "{d:?}");
    }
}
