//! The curvature-level concave region of section 4.1: H per vertex (eq. 8).
use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// H(v_i) = ¼ Σ_j ‖e_ij‖ β_j, eq. (8), over the edges e_ij at v_i, with β_j
/// the *signed* dihedral angle across e_ij (NOTES.md decision 4: positive
/// across a concave edge; eq. (10) alone gives only its magnitude).
///
/// As printed H is integrated, not divided by an area: it has the unit of
/// length and halves when the mesh is scaled by ½. Boundary and non-manifold
/// edges contribute nothing (β = 0 there).
pub fn mean_curvature(mesh: &Mesh, topo: &Topology, geo: &Geometry) -> Vec<f64> {
    (0..mesh.positions.len())
        .into_par_iter()
        .map(|v| {
            // Each interior edge at v is the outgoing half-edge of exactly one
            // face around v (its twin comes in); only boundary edges, whose β
            // is 0, can be missed.
            let sum: f64 = topo
                .vertex_faces
                .row(v)
                .iter()
                .map(|&f| {
                    let tri = &mesh.triangles[f as usize];
                    let k = corner_of(tri, v as u32);
                    let e = topo.half_edge_edge[3 * f as usize + k] as usize;
                    geo.edge_length[e] * geo.dihedral[e]
                })
                .sum();
            0.25 * sum
        })
        .collect()
}

/// The corner of `tri` holding vertex `v` (which must be one of its corners).
#[inline]
pub(crate) fn corner_of(tri: &[u32; 3], v: u32) -> usize {
    if tri[0] == v {
        0
    } else if tri[1] == v {
        1
    } else {
        2
    }
}
