//! Consistent orientation per connected component (NOTES.md decision 1).
//!
//! Concavity (eqs. 3-10) only means something when every face's normal points
//! to the same side. Faces are flipped to agree with their neighbours across
//! every two-face edge; then a closed component is turned outward (positive
//! signed volume) and an open one keeps the orientation most of its input
//! faces had (scanners write outward normals).
use nalgebra::Vector3;

use super::{HalfEdgeOrder, NONE, face_of, tail};
use crate::mesh::Mesh;

/// What [`orient`] changed.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OrientReport {
    /// Faces whose vertex order was reversed.
    pub flipped_faces: usize,
    /// Components that cannot be oriented (a Möbius band, say); they keep
    /// the orientation the walk gave them.
    pub non_orientable_components: usize,
}

/// Makes the orientation of `mesh` consistent per component; see the module
/// documentation. Also gives the half-edge order of the mesh it leaves,
/// for [`super::Topology::build_ordered`].
pub fn orient(mesh: &mut Mesh) -> (OrientReport, HalfEdgeOrder) {
    let tris = &mesh.triangles;
    let nf = tris.len();
    let order = HalfEdgeOrder::of(tris, mesh.positions.len());
    // The other half-edge of each two-face edge, whatever its direction.
    let mut mate = vec![NONE; 3 * nf];
    for run in order.runs(tris) {
        if let [a, b] = run {
            mate[*a as usize] = *b;
            mate[*b as usize] = *a;
        }
    }

    let mut flip = vec![false; nf];
    let mut seen = vec![false; nf];
    let mut members = Vec::new();
    let mut stack = Vec::new();
    let mut report = OrientReport::default();
    for seed in 0..nf {
        if seen[seed] {
            continue;
        }
        members.clear();
        seen[seed] = true;
        stack.push(seed as u32);
        let (mut closed, mut orientable) = (true, true);
        while let Some(f) = stack.pop() {
            members.push(f);
            for h in 3 * f..3 * f + 3 {
                let m = mate[h as usize];
                if m == NONE {
                    closed = false;
                    continue;
                }
                let g = face_of(m) as usize;
                // Two half-edges of one edge running the same way mean the
                // faces disagree; the neighbour must then flip relative to f.
                let same_way = tail(tris, h) == tail(tris, m);
                let want = flip[f as usize] ^ same_way;
                if !seen[g] {
                    seen[g] = true;
                    flip[g] = want;
                    stack.push(g as u32);
                } else if flip[g] != want {
                    orientable = false;
                }
            }
        }
        if !orientable {
            report.non_orientable_components += 1;
            continue;
        }
        let reverse = if closed {
            signed_volume(mesh, &members, &flip) < 0.0
        } else {
            2 * members.iter().filter(|&&f| flip[f as usize]).count() > members.len()
        };
        if reverse {
            for &f in &members {
                flip[f as usize] ^= true;
            }
        }
    }
    for (t, &fl) in mesh.triangles.iter_mut().zip(&flip) {
        if fl {
            t.swap(1, 2);
            report.flipped_faces += 1;
        }
    }
    let order = if report.flipped_faces > 0 {
        order.flipped(&mesh.triangles, &flip)
    } else {
        order
    };
    (report, order)
}

/// Signed volume enclosed by `faces`, each taken flipped where `flip` says.
fn signed_volume(mesh: &Mesh, faces: &[u32], flip: &[bool]) -> f64 {
    faces
        .iter()
        .map(|&f| {
            let [a, b, c] = mesh.corners(f as usize).map(Vector3::from);
            let v = a.dot(&b.cross(&c)) / 6.0;
            if flip[f as usize] { -v } else { v }
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::Topology;
    use crate::topology::tests::{grid, octahedron};

    #[test]
    fn inverted_closed_surface_is_turned_outward() {
        let mut m = octahedron();
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        let (r, _) = orient(&mut m);
        assert_eq!(r.flipped_faces, 8);
        assert_eq!(m, octahedron());
    }

    #[test]
    fn a_few_flipped_faces_of_an_open_sheet_follow_the_majority() {
        let mut m = grid(4, 4);
        for f in [3, 10, 17] {
            m.triangles[f].swap(1, 2);
        }
        let (r, _) = orient(&mut m);
        assert_eq!(r.flipped_faces, 3);
        assert_eq!(m, grid(4, 4));
        let t = Topology::build(&m);
        assert_eq!(t.boundary_loops.len(), 1);
    }

    /// The order orient hands on, renamed for its flips, is the one made
    /// afresh on the mesh it leaves: on faces flipped in an open sheet, in
    /// an inverted closed one, and beside an edge of three faces.
    #[test]
    fn the_half_edge_order_handed_on_is_that_of_the_oriented_mesh() {
        let mut sheet = grid(4, 4);
        for f in [3, 10, 17] {
            sheet.triangles[f].swap(1, 2);
        }
        let mut closed = octahedron();
        for t in &mut closed.triangles {
            t.swap(1, 2);
        }
        let fin = Mesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.5, 1.0, 0.0],
                [0.5, -1.0, 0.0],
                [0.5, 0.0, 1.0],
                [1.5, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 3, 1], [1, 0, 4], [2, 5, 1]],
        );
        for mut m in [sheet, closed, fin] {
            let (r, order) = orient(&mut m);
            assert!(r.flipped_faces > 0, "the case flips faces");
            let fresh = HalfEdgeOrder::of(&m.triangles, m.positions.len());
            assert_eq!(order, fresh);
            let (a, b) = (Topology::build_ordered(&m, &order), Topology::build(&m));
            assert_eq!(
                (a.twin, a.edge_half_edge, a.edge_faces),
                (b.twin, b.edge_half_edge, b.edge_faces)
            );
        }
    }

    #[test]
    fn mobius_band_is_reported_non_orientable() {
        let n = 10;
        let mut p = Vec::new();
        for i in 0..n {
            let u = i as f64 / n as f64 * std::f64::consts::TAU;
            for s in [-0.3, 0.3] {
                let (c, sn) = ((u / 2.0).cos(), (u / 2.0).sin());
                let r = 2.0 + s * c;
                p.push([r * u.cos(), r * u.sin(), s * sn]);
            }
        }
        let mut t = Vec::new();
        for i in 0..n {
            let (a, b) = (2 * i as u32, 2 * i as u32 + 1);
            let (c, d) = if i + 1 < n {
                (2 * (i + 1) as u32, 2 * (i + 1) as u32 + 1)
            } else {
                (1, 0) // the half twist joins the strip's ends swapped
            };
            t.push([a, c, d]);
            t.push([a, d, b]);
        }
        let mut m = Mesh::new(p, t);
        assert_eq!(orient(&mut m).0.non_orientable_components, 1);
    }
}
