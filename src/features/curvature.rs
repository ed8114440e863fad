//! The curvature-level concave region of section 4.1: H per vertex (eq. 8).
use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// H(v_i) = ¼ Σ_j ‖e_ij‖ β_j, eq. (8), over the edges e_ij at v_i, with β_j
/// the *signed* dihedral angle across e_ij (NOTES.md decision 4: positive
/// across a concave edge; eq. (10) alone gives only its magnitude).
///
/// As printed H is integrated, not divided by an area: it has the unit of
/// length and halves when the mesh is scaled by ½. Boundary and non-manifold
/// edges contribute nothing (β = 0 there). One sequential pass over the
/// edges, each adding to both its ends: streaming through the edge arrays is
/// faster than gathering each vertex's edges from scattered memory.
pub fn mean_curvature(mesh: &Mesh, topo: &Topology, geo: &Geometry) -> Vec<f64> {
    let mut h = vec![0.0; mesh.positions.len()];
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        let x = 0.25 * geo.edge_length[e] * geo.dihedral[e];
        h[a as usize] += x;
        h[b as usize] += x;
    }
    h
}
