//! Section 4 of the paper: the features that say where to cut.
//!
//! Per vertex the vertex-level concavity P (eq. 3), the curvature H (eq. 8)
//! and the flattenability ϖ (eq. 11); per interior edge the triangle-level
//! concavity T (eqs. 5-7); over the model Σϖ (eq. 13) and FLV (eq. 14). Each
//! feature becomes a flag w1..w4 by a threshold εk (eqs. 4, 6, 9, 12), and the
//! feature vertices are those whose flags satisfy a configurable rule, by
//! default the paper's explicit w1 ∧ w2 ∧ w4 (NOTES.md decision 7).
//!
//! Sign convention (NOTES.md decisions 1-4): faces are consistently oriented
//! and every concavity measure is positive across a valley seen from the side
//! the normals point to. T and H use the corrected direction and the signed
//! dihedral angle; P is as printed.
//!
//! Everything here is a pure function of the mesh, its topology and geometry:
//! per element in parallel (rayon) over flat arrays, sums in a fixed order so
//! that results do not depend on the thread count.
mod concavity;
mod curvature;
mod flattenability;
mod select;
mod thresholds;

use std::f64::consts::TAU;

use serde::{Deserialize, Deserializer, Serialize};

pub use concavity::{edge_p, face_pair_t, triangle_concavity, vertex_concavity};
pub use curvature::mean_curvature;
pub use flattenability::{angle_sums, flv, omega_of, sum_omega};
pub use select::Flag;
pub use thresholds::{NOISE, Threshold, quantile};

use crate::geometry::Geometry;
use crate::mesh::Mesh;
use crate::topology::Topology;

/// The `[features]` section of the configuration.
///
/// Each εk is a number, `"positive"` (the sign test: above rounding noise)
/// or `{ quantile = q }` (the q-quantile of that feature over the model, never
/// below the `"positive"` floor). Defaults: ε1 = ε2 = ε3 = `"positive"` (a
/// vertex is concave when any neighbour, face pair or the sum of its dihedral
/// angles says so), ε4 = `{ quantile = 0.9 }` of the interior ϖ, so the
/// flatness flag picks the tenth of the vertices that are least flattenable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureParams {
    /// ε1 for P, eq. (4).
    pub eps1: Threshold,
    /// ε2 for T, eq. (6).
    pub eps2: Threshold,
    /// ε3 for H, eq. (9).
    pub eps3: Threshold,
    /// ε4 for ϖ, eq. (12).
    pub eps4: Threshold,
    /// The flags a feature vertex must have, all of them (non-empty, no
    /// repeats): "vertex" = w1, "triangle" = w2, "curvature" = w3,
    /// "flatness" = w4.
    #[serde(deserialize_with = "deserialize_rule")]
    pub rule: Vec<Flag>,
}

impl Default for FeatureParams {
    fn default() -> Self {
        Self {
            eps1: Threshold::Positive,
            eps2: Threshold::Positive,
            eps3: Threshold::Positive,
            eps4: Threshold::Quantile(0.9),
            rule: vec![Flag::Vertex, Flag::Triangle, Flag::Flatness],
        }
    }
}

fn deserialize_rule<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Flag>, D::Error> {
    let rule = Vec::<Flag>::deserialize(d)?;
    if rule.is_empty() {
        return Err(serde::de::Error::custom(
            "the rule needs at least one of \"vertex\", \"triangle\", \"curvature\", \"flatness\"",
        ));
    }
    for (i, f) in rule.iter().enumerate() {
        if rule[..i].contains(f) {
            return Err(serde::de::Error::custom(format!(
                "{f:?} appears twice in the rule"
            )));
        }
    }
    Ok(rule)
}

/// How many vertices carry each flag, and how many are feature vertices
/// (report.json's `features.counts`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FeatureCounts {
    pub w1: usize,
    pub w2: usize,
    pub w3: usize,
    pub w4: usize,
    pub feature: usize,
}

/// All features of one mesh; see the module documentation.
#[derive(Clone, Debug)]
pub struct Features {
    /// Per vertex, max over its neighbours of P (eq. 3), so w1 = p > ε1 is
    /// eq. (4)'s "some neighbour satisfies P > ε1".
    pub p: Vec<f64>,
    /// Per edge, T (eqs. 5-7, corrected direction); 0 on boundary edges.
    pub t: Vec<f64>,
    /// Per vertex, H (eq. 8) with signed dihedral angles; a length.
    pub h: Vec<f64>,
    /// Per vertex, the angle sum θ.
    pub theta: Vec<f64>,
    /// Per vertex, ϖ = |θ − 2π| (eq. 11); 0 on boundary vertices.
    pub omega: Vec<f64>,
    /// w1..w4 per vertex (eqs. 4, 6, 9, 12).
    pub w: [Vec<bool>; 4],
    /// Per vertex, whether it satisfies the rule.
    pub feature: Vec<bool>,
    /// ε1..ε4 as used.
    pub eps: [f64; 4],
    /// The rule used.
    pub rule: Vec<Flag>,
    /// Σϖ over interior vertices, eq. (13).
    pub sum_omega: f64,
    /// FLV, eq. (14).
    pub flv: f64,
    /// Σ(2π − θ) over interior vertices: the total Gaussian curvature of the
    /// interior, signed (positive for caps, negative for saddles).
    pub angle_defect_sum: f64,
    pub counts: FeatureCounts,
}

impl Features {
    /// Per-vertex colours for looking at the selection the way the paper's
    /// Figures 7(f) and 8(f) show it: feature vertices red, the rest light
    /// grey.
    pub fn vertex_colors(&self) -> Vec<[u8; 3]> {
        self.feature
            .iter()
            .map(|&f| if f { [220, 30, 30] } else { [200, 200, 200] })
            .collect()
    }
}

/// Computes every feature of section 4 and selects the feature vertices.
pub fn compute(mesh: &Mesh, topo: &Topology, geo: &Geometry, params: &FeatureParams) -> Features {
    let nv = mesh.positions.len();
    let p = vertex_concavity(mesh, topo, geo);
    let t = triangle_concavity(topo, geo);
    let h = mean_curvature(mesh, topo, geo);
    let theta = angle_sums(mesh, geo);
    let interior = |v: usize| !topo.boundary_vertex[v];
    let omega: Vec<f64> = theta
        .iter()
        .zip(&topo.boundary_vertex)
        .map(|(&th, &b)| omega_of(th, b))
        .collect();

    let mean_edge = if topo.edges.is_empty() {
        0.0
    } else {
        geo.edge_length.iter().sum::<f64>() / topo.edges.len() as f64
    };
    let eps = [
        params.eps1.resolve(NOISE, || p.clone()),
        params.eps2.resolve(NOISE, || {
            (0..t.len())
                .filter(|&e| topo.is_interior_edge(e))
                .map(|e| t[e])
                .collect()
        }),
        params.eps3.resolve(NOISE * mean_edge, || h.clone()),
        params.eps4.resolve(NOISE, || {
            (0..nv).filter(|&v| interior(v)).map(|v| omega[v]).collect()
        }),
    ];

    let w = [
        select::above(&p, eps[0], |v| !topo.vertex_neighbors.row(v).is_empty()),
        select::triangle_flags(mesh, topo, &t, eps[1]),
        select::above(&h, eps[2], |_| true),
        select::above(&omega, eps[3], interior),
    ];
    let feature = select::conjunction(&w, &params.rule);

    let sum_omega = flattenability::ordered_sum(nv, |v| omega[v]);
    let angle_defect_sum =
        flattenability::ordered_sum(nv, |v| if interior(v) { TAU - theta[v] } else { 0.0 });
    let count = |f: &[bool]| f.iter().filter(|&&b| b).count();
    let counts = FeatureCounts {
        w1: count(&w[0]),
        w2: count(&w[1]),
        w3: count(&w[2]),
        w4: count(&w[3]),
        feature: count(&feature),
    };
    tracing::debug!(?eps, ?counts, sum_omega, "features");
    Features {
        p,
        t,
        h,
        theta,
        omega,
        w,
        feature,
        eps,
        rule: params.rule.clone(),
        sum_omega,
        flv: flv(sum_omega),
        angle_defect_sum,
        counts,
    }
}

#[cfg(test)]
mod tests;
