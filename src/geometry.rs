//! Per-element geometry of a mesh (section 3 of the paper): face normals
//! (eq. 1), area-weighted vertex normals (eq. 2), areas, centroids, corner
//! angles, edge lengths and signed dihedral angles.
//!
//! Everything is computed once into flat arrays, in parallel over faces,
//! vertices and edges, so the feature equations (3)-(14) are cheap lookups.
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::mesh::Mesh;
use crate::topology::{NONE, Topology, face_of, head, tail};

/// Geometry of a mesh with its topology; see the module documentation.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// N(f), eq. (1): unit normal of each face; zero for a degenerate face.
    pub face_normal: Vec<Vector3<f64>>,
    /// |f|: area of each face.
    pub face_area: Vec<f64>,
    /// c: centroid of each face.
    pub face_centroid: Vec<Vector3<f64>>,
    /// Inner angle at each corner, indexed like the face's vertices.
    pub corner_angle: Vec<[f64; 3]>,
    /// N(v), eq. (2): area-weighted unit normal of each vertex.
    pub vertex_normal: Vec<Vector3<f64>>,
    /// ‖e‖: length of each edge.
    pub edge_length: Vec<f64>,
    /// Signed dihedral angle β of each edge between its two face normals:
    /// positive across a concave edge (a valley seen from the normal side),
    /// negative across a convex one, 0 on boundary and non-manifold edges
    /// (NOTES.md decision 4).
    pub dihedral: Vec<f64>,
}

impl Geometry {
    pub fn compute(mesh: &Mesh, topo: &Topology) -> Self {
        // Straight into the four arrays (a list of tuples first was 80
        // bytes a face, allocated and copied over).
        type Faces = (
            (Vec<Vector3<f64>>, Vec<f64>),
            (Vec<Vector3<f64>>, Vec<[f64; 3]>),
        );
        let ((face_normal, face_area), (face_centroid, corner_angle)): Faces =
            (0..mesh.triangles.len())
                .into_par_iter()
                .map(|f| {
                    let (n, a, c, ang) = face_geometry(mesh, f);
                    ((n, a), (c, ang))
                })
                .unzip();

        let vertex_normal = (0..mesh.positions.len())
            .into_par_iter()
            .map(|v| {
                let s: Vector3<f64> = topo
                    .vertex_faces
                    .row(v)
                    .iter()
                    .map(|&f| face_normal[f as usize] * face_area[f as usize])
                    .sum();
                s.try_normalize(0.0).unwrap_or_else(Vector3::zeros)
            })
            .collect();

        let p = |v: u32| Vector3::from(mesh.positions[v as usize]);
        let edge_length = topo
            .edges
            .par_iter()
            .map(|&[a, b]| (p(a) - p(b)).norm())
            .collect();
        let dihedral = (0..topo.edges.len())
            .into_par_iter()
            .map(|e| {
                let h = topo.edge_half_edge[e];
                let t = topo.twin[h as usize];
                if t == NONE {
                    return 0.0;
                }
                let dir = p(head(&mesh.triangles, h)) - p(tail(&mesh.triangles, h));
                signed_dihedral(
                    &face_normal[face_of(h) as usize],
                    &face_normal[face_of(t) as usize],
                    &dir,
                )
            })
            .collect();

        Self {
            face_normal,
            face_area,
            face_centroid,
            corner_angle,
            vertex_normal,
            edge_length,
            dihedral,
        }
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.face_area.par_iter().sum()
    }
}

/// Normal (eq. 1), area, centroid and corner angles of face `f`.
fn face_geometry(mesh: &Mesh, f: usize) -> (Vector3<f64>, f64, Vector3<f64>, [f64; 3]) {
    let [a, b, c] = mesh.corners(f).map(Vector3::from);
    let cross = (b - a).cross(&(c - a));
    let len = cross.norm();
    let normal = if len > 0.0 {
        cross / len
    } else {
        Vector3::zeros()
    };
    let angles = [
        angle_between(&(b - a), &(c - a)),
        angle_between(&(c - b), &(a - b)),
        angle_between(&(a - c), &(b - c)),
    ];
    (normal, 0.5 * len, (a + b + c) / 3.0, angles)
}

/// The distance between two points.
#[inline]
pub fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The angle between two vectors, by atan2 so it stays accurate near 0 and π.
#[inline]
pub fn angle_between(u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    u.cross(v).norm().atan2(u.dot(v))
}

/// Signed dihedral angle across an edge between face `i` (normal `ni`, in
/// which the edge runs along `dir`) and face `j` (normal `nj`). Its magnitude
/// is eq. (10)'s β = ∠(N(f_i), N(f_j)); its sign is positive when the edge is
/// concave: for a ridge, N_i × N_j points along the edge as f_i runs it.
#[inline]
pub fn signed_dihedral(ni: &Vector3<f64>, nj: &Vector3<f64>, dir: &Vector3<f64>) -> f64 {
    let c = ni.cross(nj);
    let sin = c.norm();
    let sign = if c.dot(dir) > 0.0 { -1.0 } else { 1.0 };
    sign * sin.atan2(ni.dot(nj))
}

/// Axis-aligned bounding box `(min, max)`; `None` for a mesh without vertices.
pub fn bounding_box(mesh: &Mesh) -> Option<([f64; 3], [f64; 3])> {
    let first = *mesh.positions.first()?;
    Some(mesh.positions.iter().fold((first, first), |(lo, hi), p| {
        (
            [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
            [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
        )
    }))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::topology::tests::{grid, octahedron};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// A V-groove (`depth` > 0) or ridge (`depth` < 0) along y: two planes
    /// meeting at x = 0, gridded `2n × m`, normals up.
    pub fn vgroove(n: usize, m: usize, depth: f64) -> Mesh {
        let mut g = grid(2 * n, m);
        for p in &mut g.positions {
            p[0] -= n as f64;
            p[2] = depth * p[0].abs() / n as f64;
        }
        g
    }

    fn geo(m: &Mesh) -> Geometry {
        Geometry::compute(m, &Topology::build(m))
    }

    #[test]
    fn plane_normals_point_up_and_dihedrals_vanish() {
        let m = grid(3, 3);
        let g = geo(&m);
        assert!(
            g.face_normal
                .iter()
                .all(|n| (n - Vector3::z()).norm() < 1e-15)
        );
        assert!(
            g.vertex_normal
                .iter()
                .all(|n| (n - Vector3::z()).norm() < 1e-15)
        );
        assert!(g.dihedral.iter().all(|&b| b.abs() < 1e-15));
        assert!((g.area() - 9.0).abs() < 1e-12);
        for a in &g.corner_angle {
            assert!((a.iter().sum::<f64>() - PI).abs() < 1e-12);
        }
    }

    #[test]
    fn groove_is_positive_and_ridge_negative() {
        // Slopes of 45°: the normals differ by 90° across the crease.
        for (depth, sign) in [(2.0, 1.0), (-2.0, -1.0)] {
            let m = vgroove(2, 2, depth);
            let t = Topology::build(&m);
            let g = Geometry::compute(&m, &t);
            for (e, &[a, b]) in t.edges.iter().enumerate() {
                let on_crease =
                    m.positions[a as usize][0] == 0.0 && m.positions[b as usize][0] == 0.0;
                if on_crease && t.is_interior_edge(e) {
                    assert!(
                        (g.dihedral[e] - sign * FRAC_PI_2).abs() < 1e-12,
                        "{}",
                        g.dihedral[e]
                    );
                } else {
                    assert!(g.dihedral[e].abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn convex_closed_surface_has_only_negative_dihedrals() {
        let m = octahedron();
        let g = geo(&m);
        // Octahedron dihedral angle is π − arccos(1/3) between the faces,
        // so the normals differ by arccos(1/3).
        let beta = (1.0f64 / 3.0).acos();
        assert!(g.dihedral.iter().all(|&b| (b + beta).abs() < 1e-12));
        let v = g.vertex_normal[4];
        assert!((v - Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn area_weighted_vertex_normal_follows_eq_2() {
        // Two faces of areas 1/2 and 2 meeting at vertex 0 with normals z and x.
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -2.0],
        ];
        let m = Mesh::new(p, vec![[0, 1, 2], [0, 2, 3]]);
        let g = geo(&m);
        let expect = (Vector3::z() * 0.5 + Vector3::new(-1.0, 0.0, 0.0) * 1.0).normalize();
        assert!((g.vertex_normal[0] - expect).norm() < 1e-12);
    }

    #[test]
    fn bounding_box_spans_the_grid() {
        assert_eq!(bounding_box(&grid(2, 3)), Some(([0.0; 3], [2.0, 3.0, 0.0])));
        assert_eq!(bounding_box(&Mesh::default()), None);
    }
}
