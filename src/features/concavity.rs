//! The vertex- and triangle-level concave regions of section 4.1: P (eq. 3)
//! per vertex and T (eqs. 5-7) per interior edge.
//!
//! Both are signed so that a valley seen from the normal side is positive
//! (NOTES.md decisions 1-3); both compare neighbouring normals with the
//! direction between the elements, so neither depends on the mesh's scale.
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::{NONE, Topology, face_of};

/// P(v_i, v_j), eq. (3): ⟨(v_i − v_j)/‖v_i − v_j‖, N(v_j) − N(v_i)⟩.
///
/// Positive when the normals turn towards each other along the edge (a
/// valley), negative when they turn apart (a ridge). Symmetric in i and j, so
/// it is really a quantity of the edge. 0 for coincident positions.
#[inline]
pub fn edge_p(pi: &Vector3<f64>, pj: &Vector3<f64>, ni: &Vector3<f64>, nj: &Vector3<f64>) -> f64 {
    let d = pi - pj;
    let len = d.norm();
    if len > 0.0 {
        d.dot(&(nj - ni)) / len
    } else {
        0.0
    }
}

/// p(v_i) = max over v_j ∈ N^i of P(v_i, v_j), eq. (3), so that eq. (4)'s
/// "at least one adjacent vertex satisfies P > ε1" reads p(v_i) > ε1.
///
/// Because P is symmetric, both ends of a concave edge get the flag: on a
/// V-groove the vertex-level region is the crease and its one-ring. P is
/// computed once per edge (in parallel), then each edge's value is taken into
/// the max of both its ends in one sequential pass. A vertex without
/// neighbours (never produced by the readers) gets 0.
pub fn vertex_concavity(mesh: &Mesh, topo: &Topology, geo: &Geometry) -> Vec<f64> {
    let pos = |v: u32| Vector3::from(mesh.positions[v as usize]);
    let per_edge: Vec<f64> = topo
        .edges
        .par_iter()
        .map(|&[a, b]| {
            edge_p(
                &pos(a),
                &pos(b),
                &geo.vertex_normal[a as usize],
                &geo.vertex_normal[b as usize],
            )
        })
        .collect();
    let mut p = vec![f64::NEG_INFINITY; mesh.positions.len()];
    for (&[a, b], &x) in topo.edges.iter().zip(&per_edge) {
        p[a as usize] = p[a as usize].max(x);
        p[b as usize] = p[b as usize].max(x);
    }
    for x in &mut p {
        if *x == f64::NEG_INFINITY {
            *x = 0.0;
        }
    }
    p
}

/// T(f_i f_j), eqs. (5) and (7) with the direction corrected (NOTES.md
/// decision 3): cos α_i = ⟨N(f_i), c_j − c_i⟩/‖c_j − c_i‖ and
/// cos α_j = ⟨N(f_j), c_i − c_j⟩/‖c_i − c_j‖, each face looking towards the
/// other's centroid, so that T > 0 across a valley and T < 0 across a ridge.
/// (As printed, with c_i − c_j in both, the sign is the opposite.)
#[inline]
pub fn face_pair_t(
    ni: &Vector3<f64>,
    nj: &Vector3<f64>,
    ci: &Vector3<f64>,
    cj: &Vector3<f64>,
) -> f64 {
    let d = cj - ci;
    let len = d.norm();
    if len > 0.0 {
        0.5 * (ni.dot(&d) - nj.dot(&d)) / len
    } else {
        0.0
    }
}

/// T per edge (indexed like [`Topology::edges`]) for the two faces joined
/// across it; 0 on boundary and non-manifold edges, which join no pair.
pub fn triangle_concavity(topo: &Topology, geo: &Geometry) -> Vec<f64> {
    (0..topo.edges.len())
        .into_par_iter()
        .map(|e| {
            let h = topo.edge_half_edge[e];
            let t = topo.twin[h as usize];
            if t == NONE {
                return 0.0;
            }
            let (fi, fj) = (face_of(h) as usize, face_of(t) as usize);
            face_pair_t(
                &geo.face_normal[fi],
                &geo.face_normal[fj],
                &geo.face_centroid[fi],
                &geo.face_centroid[fj],
            )
        })
        .collect()
}
