//! Feature vertices (end of section 4.2): the flags w1..w4 and the rule that
//! combines them.
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::topology::Topology;

/// One of the four flags, by the name the configuration and the report use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Flag {
    /// w1, eq. (4): the vertex-level concave region.
    Vertex,
    /// w2, eq. (6): the triangle-level concave region.
    Triangle,
    /// w3, eq. (9): the curvature-level concave region.
    Curvature,
    /// w4, eq. (12): non-flattenable vertices.
    Flatness,
}

impl Flag {
    pub const ALL: [Flag; 4] = [
        Flag::Vertex,
        Flag::Triangle,
        Flag::Curvature,
        Flag::Flatness,
    ];

    /// The name used in the configuration and the report.
    pub fn name(self) -> &'static str {
        match self {
            Flag::Vertex => "vertex",
            Flag::Triangle => "triangle",
            Flag::Curvature => "curvature",
            Flag::Flatness => "flatness",
        }
    }

    /// Position in `Features::w` and `Features::eps` (w1 is 0).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// w2, eq. (6): both vertices of every interior edge whose pair of faces
/// has T > ε2 (one sequential pass over the edges).
pub fn triangle_flags(mesh: &Mesh, topo: &Topology, t: &[f64], eps2: f64) -> Vec<bool> {
    let mut w = vec![false; mesh.positions.len()];
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        if t[e] > eps2 && topo.is_interior_edge(e) {
            w[a as usize] = true;
            w[b as usize] = true;
        }
    }
    w
}

/// `values[i] > eps` for every i where `keep(i)`.
pub fn above(values: &[f64], eps: f64, keep: impl Fn(usize) -> bool + Sync) -> Vec<bool> {
    values
        .par_iter()
        .enumerate()
        .map(|(i, &x)| keep(i) && x > eps)
        .collect()
}

/// The feature vertices: those with every flag of `rule` set.
pub fn conjunction(w: &[Vec<bool>; 4], rule: &[Flag]) -> Vec<bool> {
    (0..w[0].len())
        .into_par_iter()
        .map(|v| rule.iter().all(|f| w[f.index()][v]))
        .collect()
}
