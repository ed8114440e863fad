//! The projection plane P and the frame change of eqs. (15)-(19).
//!
//! The paper fits P as z = −(p1 x + p2 y + 1)/p3 (eqs. 15, 16), which breaks
//! down where the region stands vertical (p3 → 0), then rotates the input
//! frame onto P with two angles (eqs. 17-19). NOTES.md decision 9 keeps the
//! idea and drops the weakness: P is the total-least-squares plane of the
//! region being cut (principal components of its surface, area-weighted so the
//! mesh density does not tilt it), and the frame is any right-handed
//! orthonormal frame whose z' axis is P's normal. Decision 10 fixes the
//! in-plane x' axis along the principal direction of the cluster's projected
//! feature vertices, so the fitted curve y' = f(x') runs along the cluster.
use nalgebra::{Matrix2, Matrix3, SymmetricEigen, Vector2, Vector3};

use crate::mesh::Mesh;

/// An orthonormal right-handed frame: `origin` on P, `z` P's unit normal,
/// `x` and `y` spanning P (eq. 17's rotated axes x', y', z').
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Frame {
    pub origin: [f64; 3],
    pub x: [f64; 3],
    pub y: [f64; 3],
    pub z: [f64; 3],
}

impl Frame {
    /// Fits P to the surface of `mesh` (eqs. 15, 16 read as total least
    /// squares, decision 9) and aims x' along the principal direction of the
    /// `seeds` projected onto P (decision 10). `None` when the mesh has no
    /// area.
    pub fn fit(mesh: &Mesh, seeds: &[u32]) -> Option<Self> {
        let (centre, cov, mean_normal) = surface_moments(mesh)?;
        let eig = SymmetricEigen::new(cov);
        let order = ascending(&eig.eigenvalues.as_slice()[..3]);
        let mut z: Vector3<f64> = eig.eigenvectors.column(order[0]).into();
        if z.dot(&mean_normal) < 0.0 || (z.dot(&mean_normal) == 0.0 && !canonical_sign(&z)) {
            z = -z;
        }
        // Fallback in-plane axis: the region's own principal direction.
        let major: Vector3<f64> = eig.eigenvectors.column(order[2]).into();
        let x = seed_direction(mesh, seeds, &centre, &z).unwrap_or(major);
        let x = canonical(x - z * z.dot(&x)).try_normalize(1e-300)?;
        let y = z.cross(&x);
        Some(Self {
            origin: centre.into(),
            x: x.into(),
            y: y.into(),
            z: z.into(),
        })
    }

    /// Coordinates of `p` in this frame (eq. 17: v' = R(α)R(γ)(v − o)).
    #[inline]
    pub fn to_local(&self, p: [f64; 3]) -> [f64; 3] {
        let d = [
            p[0] - self.origin[0],
            p[1] - self.origin[1],
            p[2] - self.origin[2],
        ];
        [dot(&d, &self.x), dot(&d, &self.y), dot(&d, &self.z)]
    }
}

#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Area-weighted centre and covariance of the surface (each triangle as a
/// uniform area density: E[p pᵀ] = (Σ vᵢvᵢᵀ + s sᵀ)/12 with s = Σ vᵢ), and
/// the area-weighted mean normal.
fn surface_moments(mesh: &Mesh) -> Option<(Vector3<f64>, Matrix3<f64>, Vector3<f64>)> {
    // Positions are shifted by the first vertex so large coordinates do not
    // cancel in the covariance.
    let shift = Vector3::from(*mesh.positions.first()?);
    let mut area = 0.0;
    let mut first = Vector3::zeros();
    let mut second = Matrix3::zeros();
    let mut normal = Vector3::zeros();
    for f in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(f).map(|p| Vector3::from(p) - shift);
        let cross = (b - a).cross(&(c - a));
        let w = 0.5 * cross.norm();
        if w == 0.0 || !w.is_finite() {
            continue;
        }
        let s = a + b + c;
        area += w;
        first += s * (w / 3.0);
        second += (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose())
            * (w / 12.0);
        normal += cross * 0.5;
    }
    if area <= 0.0 {
        return None;
    }
    let mean = first / area;
    let cov = second / area - mean * mean.transpose();
    Some((mean + shift, cov, normal))
}

/// Principal direction of the seeds projected onto the plane through
/// `centre` with normal `z`; `None` when they do not spread.
fn seed_direction(
    mesh: &Mesh,
    seeds: &[u32],
    centre: &Vector3<f64>,
    z: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    if seeds.len() < 2 {
        return None;
    }
    // Any in-plane basis (u, w) to do the 2D analysis in.
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = z.cross(&helper).normalize();
    let w = z.cross(&u);
    let pts: Vec<Vector2<f64>> = seeds
        .iter()
        .filter_map(|&s| mesh.positions.get(s as usize))
        .map(|&p| {
            let d = Vector3::from(p) - centre;
            Vector2::new(d.dot(&u), d.dot(&w))
        })
        .collect();
    let n = pts.len() as f64;
    let mean = pts.iter().sum::<Vector2<f64>>() / n;
    let cov: Matrix2<f64> = pts
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum::<Matrix2<f64>>()
        / n;
    if cov.trace() <= 0.0 {
        return None;
    }
    let eig = SymmetricEigen::new(cov);
    let order = ascending(eig.eigenvalues.as_slice());
    let d: Vector2<f64> = eig.eigenvectors.column(order[1]).into();
    Some(u * d.x + w * d.y)
}

/// Indices sorting `values` ascending.
fn ascending(values: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    idx
}

/// Whether the component of largest magnitude is positive (a deterministic
/// sign for an eigenvector, which has none of its own).
fn canonical_sign(v: &Vector3<f64>) -> bool {
    let i = v.iamax();
    v[i] >= 0.0
}

fn canonical(v: Vector3<f64>) -> Vector3<f64> {
    if canonical_sign(&v) { v } else { -v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::grid;

    fn assert_orthonormal(f: &Frame) {
        let (x, y, z) = (Vector3::from(f.x), Vector3::from(f.y), Vector3::from(f.z));
        for (a, b) in [(x, y), (y, z), (z, x)] {
            assert!(a.dot(&b).abs() < 1e-12);
        }
        for a in [x, y, z] {
            assert!((a.norm() - 1.0).abs() < 1e-12);
        }
        assert!((x.cross(&y) - z).norm() < 1e-12, "right-handed");
    }

    #[test]
    fn tilted_plane_is_recovered_with_its_normal_up() {
        // z = 0.3 x + 0.2 y + 1 (eq. 15 with p = (0.3, 0.2, −1)/−1).
        let mut m = grid(6, 4);
        for p in &mut m.positions {
            p[2] = 0.3 * p[0] + 0.2 * p[1] + 1.0;
        }
        let f = Frame::fit(&m, &[]).unwrap();
        assert_orthonormal(&f);
        let n = Vector3::new(-0.3, -0.2, 1.0).normalize();
        assert!((Vector3::from(f.z) - n).norm() < 1e-12);
        // Every vertex lies on P: z' = 0.
        for &p in &m.positions {
            assert!(f.to_local(p)[2].abs() < 1e-12);
        }
    }

    #[test]
    fn vertical_plane_works_where_eq_15_divides_by_zero() {
        // The plane x = 2 (p3 = 0): the least-squares fit of z over (x, y)
        // is undefined, the total-least-squares fit is not.
        let mut m = grid(5, 3);
        for p in &mut m.positions {
            *p = [2.0, p[0], p[1]];
        }
        let f = Frame::fit(&m, &[]).unwrap();
        assert_orthonormal(&f);
        assert!((Vector3::from(f.z).x.abs() - 1.0).abs() < 1e-12);
        for &p in &m.positions {
            assert!(f.to_local(p)[2].abs() < 1e-12);
        }
    }

    #[test]
    fn x_axis_follows_the_seeds_not_the_region() {
        // Region long along x, seeds along the line y = x.
        let m = grid(20, 20);
        let seeds: Vec<u32> = (0..=20).map(|i| (i * 21 + i) as u32).collect();
        let f = Frame::fit(&m, &seeds).unwrap();
        assert_orthonormal(&f);
        let x = Vector3::from(f.x);
        assert!((x - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-12);
        // The seeds then all have y' equal (on one line y' = const).
        let y0 = f.to_local(m.positions[seeds[0] as usize])[1];
        for &s in &seeds {
            assert!((f.to_local(m.positions[s as usize])[1] - y0).abs() < 1e-12);
        }
    }

    #[test]
    fn degenerate_mesh_has_no_frame() {
        let m = Mesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 2]]);
        assert!(Frame::fit(&m, &[]).is_none());
    }
}
