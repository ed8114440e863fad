//! Flattening: every segment becomes a true-scale 2D pattern, with its
//! distortion measured honestly.
//!
//! A segment (a disk: one boundary loop, genus 0) is flattened by
//! [`lscm::lscm`] (free boundary, two far-apart pins, rescaled to the 3D
//! area) followed by [`arap::Arap`] local/global iterations, whose result is
//! kept at the scale it has. [`metrics::measure`] then reports the figures
//! of CONTRACT.md "Distortion".
//!
//! [`flatten`] is a pure function of one mesh and [`FlattenParams`], so the
//! pipeline can call it again on the pieces of a segment it re-cuts.
pub mod arap;
pub mod disk;
pub mod frames;
pub mod lscm;
pub mod metrics;
pub mod overlap;
mod solve;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::topology::Topology;
pub use disk::{Disk, Seam, dart, make_disk};
pub use metrics::Distortion;

/// The `[flatten]` section of the configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlattenParams {
    /// Most ARAP local/global iterations per segment.
    pub arap_max_iterations: usize,
    /// ARAP stops when the energy changes by less than this, relatively.
    pub arap_tolerance: f64,
    /// A segment meets the target when its `edge_max` is at most this (and
    /// it has no flips and no overlaps); others are candidates for re-cutting.
    pub edge_max_target: f64,
    /// A cut made to refine a segment that misses the target (and the
    /// segmentation as a whole, against leaving the input uncut) is kept
    /// only if it removes the flips/overlaps or lowers the worst `edge_max`
    /// by at least this share.
    pub refine_min_gain: f64,
    /// Most darts (slits from the boundary to a cone point) the refinement
    /// cuts into one segment.
    pub max_darts: usize,
}

impl Default for FlattenParams {
    fn default() -> Self {
        Self {
            arap_max_iterations: 100,
            arap_tolerance: 1e-5,
            edge_max_target: 0.02,
            refine_min_gain: 0.1,
            max_darts: 4,
        }
    }
}

/// Why a segment could not be flattened.
#[derive(Debug, thiserror::Error)]
pub enum FlattenError {
    #[error("the segment has no triangles")]
    Empty,
    #[error(
        "triangle {triangle} refers to vertex {vertex}, but the segment has {vertices} vertices"
    )]
    BadIndex {
        triangle: usize,
        vertex: u32,
        vertices: usize,
    },
    #[error("the segment has no boundary (a closed surface must be cut open first)")]
    NoBoundary,
    #[error("the segment is not a disk: {0}")]
    NotADisk(String),
    #[error("linear solve failed: {0}")]
    Solver(String),
}

/// A flattened segment.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// One 2D position per mesh vertex, in input units (true scale).
    pub uv: Vec<[f64; 2]>,
    /// The figures of CONTRACT.md "Distortion".
    pub distortion: Distortion,
    /// Per triangle `max(σ1, 1/σ2)`, for colouring the exports.
    pub stretch: Vec<f64>,
    /// ARAP global solves performed.
    pub arap_iterations: usize,
    /// Whether ARAP stopped on the energy tolerance (not the iteration cap).
    pub arap_converged: bool,
    /// The pattern's outline: the boundary loop's vertices, the interior on
    /// the left (counter-clockwise in the pattern).
    pub outline: Vec<u32>,
    /// Surface area of the segment (input units²).
    pub area_3d: f64,
    /// Area of the pattern (input units²).
    pub area_2d: f64,
}

impl Pattern {
    /// Whether the pattern is usable as is: `edge_max` within the target, no
    /// flipped triangle, no boundary overlap.
    pub fn meets_target(&self, params: &FlattenParams) -> bool {
        let d = &self.distortion;
        d.edge_max <= params.edge_max_target && d.flipped == 0 && d.overlaps == 0
    }
}

/// Flatten one segment, which must be a topological disk.
pub fn flatten(mesh: &Mesh, params: &FlattenParams) -> crate::error::Result<Pattern> {
    Ok(flatten_disk(mesh, params)?)
}

fn flatten_disk(mesh: &Mesh, params: &FlattenParams) -> Result<Pattern, FlattenError> {
    let n = mesh.vertex_count();
    if mesh.triangles.is_empty() {
        return Err(FlattenError::Empty);
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
            return Err(FlattenError::BadIndex {
                triangle: t,
                vertex: v,
                vertices: n,
            });
        }
    }
    let topo = Topology::build(mesh);
    let disk = topo.components.len() == 1
        && topo.components[0].genus == 0
        && topo.boundary_loops.len() == 1
        && topo.non_manifold_edges.is_empty()
        && topo.non_manifold_vertices.is_empty();
    if topo.boundary_loops.is_empty() && topo.components.len() == 1 {
        return Err(FlattenError::NoBoundary);
    }
    if !disk {
        return Err(FlattenError::NotADisk(format!(
            "{} components, {} boundary loops, genus {}, {} non-manifold vertices (use make_disk first)",
            topo.components.len(),
            topo.boundary_loops.len(),
            topo.genus(),
            topo.non_manifold_vertices.len()
        )));
    }
    let boundary = &topo.boundary_loops[0];
    let outline = boundary.clone();
    let frames: Vec<frames::Frame> = mesh
        .triangles
        .iter()
        .map(|t| frames::Frame::new([0, 1, 2].map(|k| mesh.positions[t[k] as usize])))
        .collect();
    let min_area = frames::area_floor(&frames);
    // The LSCM start and ARAP's factored Laplacian do not depend on each
    // other: built side by side, one's sequential ordering overlaps the
    // other's parallel factorisation (1M-triangle disk: 2.6 s instead of
    // 4.7 s, at the price of both factors in memory at once).
    let (uv, arap) = rayon::join(
        || {
            lscm::lscm(
                &mesh.positions,
                &mesh.triangles,
                &frames,
                min_area,
                boundary,
                &topo.vertex_neighbors,
            )
        },
        || arap::Arap::new(&topo.vertex_neighbors, &mesh.triangles, &frames, min_area),
    );
    let (mut uv, arap) = (uv?, arap?);
    let run = arap.run(&mut uv, params.arap_max_iterations, params.arap_tolerance);
    place(&mut uv);
    let (distortion, stretch) = metrics::measure(
        &mesh.positions,
        &mesh.triangles,
        &frames,
        &topo.edges,
        boundary,
        &uv,
    );
    let area_3d: f64 = frames.iter().map(|f| f.area).sum();
    tracing::debug!(
        triangles = mesh.triangle_count(),
        iterations = run.iterations,
        converged = run.converged,
        edge_rms = distortion.edge_rms,
        "flattened segment"
    );
    Ok(Pattern {
        uv,
        distortion,
        stretch,
        arap_iterations: run.iterations,
        arap_converged: run.converged,
        outline,
        area_3d,
        area_2d: area_3d * distortion.area_ratio,
    })
}

/// Move the pattern rigidly (no reflection, no scaling: the figures do not
/// change) so its principal axis runs along x and its bounding box starts
/// at the origin: patterns come out lying flat and comparable.
fn place(uv: &mut [[f64; 2]]) {
    let n = uv.len().max(1) as f64;
    let c = uv
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in uv.iter() {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (sin, cos) = (-theta).sin_cos();
    let mut lo = [f64::INFINITY; 2];
    for p in uv.iter_mut() {
        let (x, y) = (p[0] - c[0], p[1] - c[1]);
        *p = [cos * x - sin * y, sin * x + cos * y];
        lo = [lo[0].min(p[0]), lo[1].min(p[1])];
    }
    for p in uv.iter_mut() {
        *p = [p[0] - lo[0], p[1] - lo[1]];
    }
}

/// Flatten every segment, in parallel.
pub fn flatten_all(
    segments: &[Mesh],
    params: &FlattenParams,
) -> Vec<crate::error::Result<Pattern>> {
    segments.par_iter().map(|m| flatten(m, params)).collect()
}
