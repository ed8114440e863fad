//! The multilevel start of a large disk (issue 14 item 3).
//!
//! ARAP's local/global iterations remove a pattern's local error in a few
//! steps but its large-scale error (a bend across the whole piece) only
//! slowly: on the 1M-triangle open scan every piece of 100k triangles and
//! more stopped at the 100-iteration cap unconverged, and those runs were
//! most of the job. A coarse copy of the piece has the same large-scale
//! shape at a fraction of the unknowns, so:
//! 1. the disk is simplified to about `1 / COARSE_RATIO` of its triangles
//!    (meshoptimizer's edge collapses, `meshopt::simplify_decoder`, the
//!    outline locked so the copy stays a disk with the same rim, shapes
//!    regularised so the copy has no slivers). A collapse keeps one of its
//!    two vertices where it was, so the copy's vertices are a subset of
//!    the piece's, at their 3D positions;
//! 2. the copy is flattened like any piece (LSCM and ARAP; a copy that is
//!    itself large starts from its own coarse copy);
//! 3. its pattern is carried over to the piece by the discrete harmonic
//!    map ([`harmonic`]) that keeps the copy's vertices where the copy's
//!    pattern put them: the vertices between them, a few edges apart,
//!    take the smoothest positions. The error left is local, which ARAP
//!    removes in few iterations.
//!
//! The 2n × 2n LSCM system of the piece is not built at all. A copy that
//! is not a disk (a collapse the simplifier allowed that pinched it) or
//! that saves too little leaves the piece to the LSCM start.
use meshopt::{SimplifyOptions, simplify_decoder};

use super::arap::{assemble_pinned, cotangent_weights};
use super::frames::Frame;
use super::rim::Rim;
use super::solve::{Analysis, solve_pinned};
use super::{FlattenError, FlattenParams, Prepared};
use crate::geometry::bounding_box;
use crate::mesh::Mesh;
use crate::topology::{Csr, NONE};
use faer::Mat;

/// The coarse copy has about this share (one in `COARSE_RATIO`) of the
/// piece's triangles. Measured on benches/flatten's wavy disks against the
/// LSCM start (same run): 100k triangles 1.38 -> 0.93 s at 16 (1.32 s at
/// 8, 1.31 s at 32, another run), 1M 18.1 -> 10.7 s at 16 (12.5 s at 8,
/// 12.8 s at 32); edge_rms the same to 5 digits, edge_max 0.2 % higher.
const COARSE_RATIO: usize = 16;

/// A copy that keeps more than this share of the triangles saves too
/// little to be worth its flattening.
const MAX_KEPT_SHARE: f64 = 0.5;

/// The start of `prepared`'s ARAP (the disk `mesh`), from its coarse
/// copy's pattern; `None` where there is no usable copy (see the module
/// documentation) or `mesh` is under `params.coarse_from_triangles`.
pub(super) fn start(
    mesh: &Mesh,
    prepared: &Prepared,
    params: &FlattenParams,
) -> Option<Vec<[f64; 2]>> {
    let triangles = mesh.triangle_count();
    if params.coarse_from_triangles == 0 || triangles < params.coarse_from_triangles {
        return None;
    }
    let clock = std::time::Instant::now();
    let (coarse, kept) = copy(mesh)?;
    if coarse.triangle_count() as f64 > MAX_KEPT_SHARE * triangles as f64 {
        tracing::debug!(
            triangles,
            coarse = coarse.triangle_count(),
            "coarse copy saves too little: LSCM start"
        );
        return None;
    }
    let disk = match Prepared::of(&coarse) {
        Ok(disk) => disk,
        Err(e) => {
            tracing::debug!(triangles, error = %e, "coarse copy is not a disk: LSCM start");
            return None;
        }
    };
    // plain ARAP: the piece's own run does the reweighted rounds
    let pattern = disk.arap(&coarse, params, f64::INFINITY).ok()?;
    let uv = harmonic(
        &prepared.topo.vertex_neighbors,
        &mesh.triangles,
        &prepared.frames,
        prepared.min_area,
        &kept,
        &pattern.uv,
        &prepared.analysis,
    )
    .ok()?;
    tracing::debug!(
        triangles,
        coarse = coarse.triangle_count(),
        coarse_edge_max = pattern.distortion.edge_max,
        coarse_flaws = pattern.flaws(),
        ms = clock.elapsed().as_secs_f64() * 1e3,
        "coarse start"
    );
    Some(uv)
}

/// The coarse copy of the disk `mesh` and, per vertex of the copy, the
/// vertex of `mesh` it is; `None` where the simplifier returns nothing.
fn copy(mesh: &Mesh) -> Option<(Mesh, Vec<usize>)> {
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    // positions in f32 for the simplifier's error metric only (the copy
    // takes its vertices' f64 positions from `mesh`), moved and scaled
    // into the unit cube first: coordinates read as far as ±1e75 would
    // be infinite in f32, and far from the origin they would lose their
    // digits
    let (lo, hi) = bounding_box(mesh)?;
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    if !(extent.is_finite() && extent > 0.0) {
        return None;
    }
    let positions: Vec<[f32; 3]> = mesh
        .positions
        .iter()
        .map(|p| [0, 1, 2].map(|k| ((p[k] - lo[k]) / extent) as f32))
        .collect();
    let simplified = simplify_decoder(
        &indices,
        &positions,
        indices.len() / COARSE_RATIO,
        // relative to the mesh's extent: no bound, the count decides
        1.0,
        SimplifyOptions::LockBorder | SimplifyOptions::Regularize,
        None,
    );
    if simplified.is_empty() {
        return None;
    }
    let mut index = vec![NONE; mesh.vertex_count()];
    let mut kept = Vec::new();
    let triangles = simplified
        .chunks_exact(3)
        .map(|t| {
            [0, 1, 2].map(|k| {
                let v = t[k] as usize;
                if index[v] == NONE {
                    index[v] = kept.len() as u32;
                    kept.push(v);
                }
                index[v]
            })
        })
        .collect();
    let positions = kept.iter().map(|&v| mesh.positions[v]).collect();
    Some((Mesh::new(positions, triangles), kept))
}

/// The discrete harmonic map (cotangent weights, the triangle areas
/// floored by `min_area`) that takes the vertices `pins` to `at` (one
/// position each): every other vertex where the map's Dirichlet energy is
/// least. A linear map of a flat mesh is harmonic, so it is reproduced
/// exactly. `analysis`: of the mesh's pattern, shared with the piece's
/// other solvers.
pub fn harmonic(
    neighbours: &Csr,
    triangles: &[[u32; 3]],
    frames: &[Frame],
    min_area: f64,
    pins: &[usize],
    at: &[[f64; 2]],
    analysis: &Analysis,
) -> Result<Vec<[f64; 2]>, FlattenError> {
    let weights = cotangent_weights(frames, min_area);
    let (assembly, taken) = assemble_pinned(neighbours, triangles, &weights, &Rim::none(), pins);
    let mut x = Mat::<f64>::zeros(neighbours.rows(), 2);
    for (&v, p) in pins.iter().zip(at) {
        x[(v, 0)] = p[0];
        x[(v, 1)] = p[1];
    }
    solve_pinned(analysis, &assembly, &taken, x)
}
