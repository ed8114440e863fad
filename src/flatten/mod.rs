//! Flattening: every segment becomes a true-scale 2D pattern, with its
//! distortion measured honestly.
//!
//! A segment (a disk: one boundary loop, genus 0) is flattened by
//! [`lscm::lscm`] (free boundary, two far-apart pins, rescaled to the 3D
//! area) followed by [`arap::Arap`] local/global iterations, whose result is
//! kept at the scale it has. [`metrics::measure`] then reports the figures
//! of CONTRACT.md "Distortion". When that pattern folds (flipped triangles
//! or a boundary that crosses itself), it is flattened again from an
//! injective start, [`tutte::tutte`]'s embedding or the folded pattern
//! repaired ([`repair::unflip`]), by ARAP reweighted with SLIM's weights,
//! its steps kept injective by a symmetric Dirichlet barrier
//! ([`slim::Slim`]),
//! and the pattern with fewer flaws is kept; [`Pattern::start`] says which.
//!
//! [`flatten`] is a pure function of one mesh and [`FlattenParams`], so the
//! pipeline can call it again on the pieces of a segment it re-cuts. Once
//! the segments are final, [`hold_seams`] relaxes each pattern again with
//! the sides of its seams held to their 3D lengths ([`rim`]): only then
//! are a piece's seams known for good (a neighbour cut later splits them).
pub mod arap;
pub mod coarse;
pub mod frames;
pub(crate) mod hold;
pub mod lscm;
pub mod memo;
pub mod metrics;
pub mod minimax;
pub mod overlap;
pub mod repair;
pub mod rim;
pub mod slim;
mod solve;
pub use solve::Analysis;
pub mod tutte;

use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::topology::Topology;
pub use hold::hold_seams;
pub use memo::Memo;
pub use metrics::Distortion;
pub use minimax::minimax;

/// The `[flatten]` section of the configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlattenParams {
    /// Most ARAP local/global iterations per segment.
    pub arap_max_iterations: usize,
    /// ARAP stops when the energy changes by less than this, relatively.
    pub arap_tolerance: f64,
    /// A pattern that folds from the LSCM start is flattened again by the
    /// injective fallback (Tutte + SLIM, a factorisation per iteration)
    /// only up to this many triangles; larger ones are left to the
    /// refinement's cuts. 0 turns the fallback off.
    pub fallback_max_triangles: usize,
    /// The fallback stops when its energy ([`slim`]'s) changes by
    /// less than this, relatively (or after `arap_max_iterations`).
    pub fallback_tolerance: f64,
    /// Rounds of reweighted ARAP ([`arap::Arap::reweight`]) after plain
    /// ARAP, while `edge_max` misses the target ([`flatten`]'s `target`)
    /// and each round lowers it; and after a hold that misses it by less
    /// than 2× ([`hold_seams`]). 0 turns them off.
    pub reweight_rounds: usize,
    /// Weight of the rim term ([`rim`]) with which [`hold_seams`] holds
    /// the sides of every seam and dart to their 3D length, so they can
    /// be sewn; dimensionless, against the triangles' cotangent weights.
    /// 0 leaves the patterns as flattened.
    pub seam_weight: f64,
    /// Disks of this many triangles and more start ARAP from the pattern
    /// of a coarse copy ([`coarse`]: simplified, flattened, carried over)
    /// instead of LSCM. 0 turns it off.
    pub coarse_from_triangles: usize,
    /// L-BFGS iterations per stage of the minimax descent ([`minimax`]:
    /// the edge-length errors in the Lp norm, towards the worst), run on
    /// every published pattern that misses the target, its seams held.
    /// 0 turns it off.
    pub minimax_iterations: usize,
}

impl Default for FlattenParams {
    fn default() -> Self {
        Self {
            arap_max_iterations: 100,
            arap_tolerance: 1e-5,
            fallback_max_triangles: 200_000,
            fallback_tolerance: 1e-3,
            reweight_rounds: 3,
            seam_weight: 100.0,
            coarse_from_triangles: 50_000,
            minimax_iterations: 300,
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

/// The caller's conversion into the crate's error (the `?` in `refine`): the
/// error module stays below every stage and does not know this type.
impl From<FlattenError> for crate::error::Error {
    fn from(e: FlattenError) -> Self {
        Self::Flatten(Box::new(e))
    }
}

/// Where ARAP started from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// LSCM, free boundary, then ARAP (the default).
    Lscm,
    /// The pattern of a coarse copy of the disk carried over to it
    /// ([`coarse`]), then ARAP: large disks.
    Coarse,
    /// Tutte's embedding, then SLIM's injective descent of the symmetric
    /// Dirichlet energy (the fallback for a pattern that folds from the
    /// LSCM start).
    Tutte,
    /// The folded ARAP pattern with its flips laid out again
    /// ([`repair::unflip`]), then SLIM's descent: the fallback where the
    /// pattern folds in a few places only.
    Repair,
}

impl Start {
    /// Whether ARAP made the pattern from this start (not the injective
    /// fallback's SLIM).
    pub fn by_arap(self) -> bool {
        matches!(self, Self::Lscm | Self::Coarse)
    }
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
    /// Where ARAP started from.
    pub start: Start,
    /// The pattern's outline: the boundary loop's vertices, the interior on
    /// the left (counter-clockwise in the pattern).
    pub outline: Vec<u32>,
    /// Surface area of the segment (input units²).
    pub area_3d: f64,
    /// Area of the pattern (input units²).
    pub area_2d: f64,
}

impl Pattern {
    /// Edges of the pattern's mesh, by Euler's formula for a disk
    /// (V − E + F = 1), seam edges counted once per side.
    pub fn edge_count(&self) -> usize {
        (self.uv.len() + self.stretch.len()).saturating_sub(1)
    }

    /// Flipped triangles plus boundary overlaps: what makes a pattern
    /// impossible to cut as it is.
    pub fn flaws(&self) -> usize {
        self.distortion.flipped + self.distortion.overlaps
    }

    /// The pattern `uv` of the disk `mesh` (with its `topo` and `frames`),
    /// placed ([`place`]) and measured.
    fn measured(
        mesh: &Mesh,
        topo: &Topology,
        frames: &[frames::Frame],
        mut uv: Vec<[f64; 2]>,
        run: arap::ArapRun,
        start: Start,
    ) -> Self {
        place(&mut uv);
        let outline = topo.boundary_loops[0].clone();
        let (distortion, stretch) = metrics::measure(
            &mesh.positions,
            &mesh.triangles,
            frames,
            &topo.edges,
            &outline,
            &uv,
        );
        let area_3d: f64 = frames.iter().map(|f| f.area).sum();
        Pattern {
            uv,
            distortion,
            stretch,
            arap_iterations: run.iterations,
            arap_converged: run.converged,
            start,
            outline,
            area_3d,
            area_2d: area_3d * distortion.area_ratio,
        }
    }
}

/// When [`Prepared::reweighted`] reweights a pattern, and what a round
/// must keep.
enum Reweigh<'a> {
    /// While `edge_max` is above this target.
    Below(f64),
    /// While `edge_max` is above `target` but within `reach` times it, each
    /// round kept only where `keeps` holds for it (a held pattern: its
    /// sides no further from their lengths).
    Near {
        target: f64,
        reach: f64,
        keeps: &'a dyn Fn(&Pattern) -> bool,
    },
}

impl Reweigh<'_> {
    fn worth(&self, edge_max: f64) -> bool {
        match *self {
            Reweigh::Below(target) => edge_max > target,
            Reweigh::Near { target, reach, .. } => edge_max > target && edge_max <= reach * target,
        }
    }

    fn keeps(&self, p: &Pattern) -> bool {
        match self {
            Reweigh::Below(_) => true,
            Reweigh::Near { keeps, .. } => keeps(p),
        }
    }
}

/// Triangles below which the per-triangle loops of ARAP's local step and
/// of SLIM run serially: smaller pieces are flattened side by side
/// already, and the pool's hand-off costs more than the loop.
const PAR_MIN_TRIANGLES: usize = 4096;

/// A reweighted round may raise `edge_rms` to at most this times plain
/// ARAP's: the worst edge is bought down at a bounded price in the mean
/// (on the developable cylinder an unbounded round traded edge_max 0.077
/// → 0.067 for edge_rms 0.0016 → 0.0040).
const REWEIGHT_RMS_COST: f64 = 1.25;

/// Flatten one segment, which must be a topological disk. `target` is the
/// `edge_max` the reweighted rounds stop at (the refinement's target:
/// flattening does not decide what is good enough, it is told). A pattern
/// that folds goes through the injective fallback ([`unfold`]).
pub fn flatten(mesh: &Mesh, params: &FlattenParams, target: f64) -> Result<Pattern, FlattenError> {
    let disk = Prepared::of(mesh)?;
    let pattern = disk.arap(mesh, params, target)?;
    Ok(disk.unfold(mesh, params, pattern))
}

/// [`flatten`] without the injective fallback: the pattern ARAP makes, which
/// may fold. For a caller that may not need the pattern to be injective
/// (the uncut surface beside the segmentation, `refine::plan`), and that
/// calls [`unfold`] on it only when it does.
pub fn flatten_folding(
    mesh: &Mesh,
    params: &FlattenParams,
    target: f64,
) -> Result<Pattern, FlattenError> {
    Prepared::of(mesh)?.arap(mesh, params, target)
}

/// `pattern` of `mesh` (from [`flatten_folding`]) made injective where it
/// folds: flattened again from Tutte's embedding by SLIM, the pattern with
/// fewer flaws kept: what [`flatten`] would have given.
pub fn unfold(
    mesh: &Mesh,
    params: &FlattenParams,
    pattern: Pattern,
) -> Result<Pattern, FlattenError> {
    // the disk is checked and its frames built again only when the
    // fallback runs (a whole scan above the size limit is left as it is)
    if !falls_back(mesh, params, &pattern) {
        return Ok(pattern);
    }
    Ok(Prepared::of(mesh)?.unfold(mesh, params, pattern))
}

/// Whether `pattern` of `mesh` goes through the injective fallback: it
/// folds, and `mesh` is within `fallback_max_triangles`.
fn falls_back(mesh: &Mesh, params: &FlattenParams, pattern: &Pattern) -> bool {
    pattern.flaws() > 0 && mesh.triangle_count() <= params.fallback_max_triangles
}

/// A disk checked, with what every step of the flattening reads.
struct Prepared {
    topo: Topology,
    frames: Vec<frames::Frame>,
    min_area: f64,
    /// Of the mesh Laplacian's pattern: ARAP's, Tutte's and SLIM's.
    analysis: Analysis,
}

impl Prepared {
    fn of(mesh: &Mesh) -> Result<Self, FlattenError> {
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
        let frames = frames::of_mesh(mesh);
        let min_area = frames::area_floor(&frames);
        Ok(Self {
            topo,
            frames,
            min_area,
            analysis: Analysis::default(),
        })
    }

    /// ARAP on this disk, with the seam term `rim`.
    fn arap_with<'a>(
        &'a self,
        mesh: &'a Mesh,
        rim: rim::Rim,
    ) -> Result<arap::Arap<'a>, FlattenError> {
        arap::Arap::new(
            &self.topo.vertex_neighbors,
            &mesh.triangles,
            &self.frames,
            self.min_area,
            rim,
            &self.analysis,
        )
    }

    /// SLIM on this disk, with the seam term `rim`.
    fn slim_with<'a>(&'a self, mesh: &'a Mesh, rim: rim::Rim) -> slim::Slim<'a> {
        slim::Slim::new(
            &self.topo.vertex_neighbors,
            &mesh.triangles,
            &self.frames,
            self.min_area,
            rim,
            &self.analysis,
        )
    }

    /// The pattern `uv` of this disk, placed and measured.
    fn measure(&self, mesh: &Mesh, uv: Vec<[f64; 2]>, run: arap::ArapRun, start: Start) -> Pattern {
        Pattern::measured(mesh, &self.topo, &self.frames, uv, run, start)
    }

    /// LSCM, ARAP and its reweighted rounds: the pattern before the fallback.
    fn arap(
        &self,
        mesh: &Mesh,
        params: &FlattenParams,
        target: f64,
    ) -> Result<Pattern, FlattenError> {
        let (topo, frames, min_area) = (&self.topo, &self.frames[..], self.min_area);
        let boundary = &topo.boundary_loops[0];
        // The LSCM start and ARAP's factored Laplacian do not depend on each
        // other: built side by side, one's sequential ordering overlaps the
        // other's parallel factorisation (1M-triangle disk: 2.6 s instead of
        // 4.7 s, at the price of both factors in memory at once).
        // A large disk starts from its coarse copy's pattern instead.
        let (uv, arap) = rayon::join(
            || match coarse::start(mesh, self, params) {
                Some(uv) => Ok((uv, Start::Coarse)),
                None => lscm::lscm(
                    &mesh.positions,
                    &mesh.triangles,
                    frames,
                    min_area,
                    boundary,
                    &topo.vertex_neighbors,
                )
                .map(|uv| (uv, Start::Lscm)),
            },
            || self.arap_with(mesh, rim::Rim::none()),
        );
        let ((mut uv, start), arap) = (uv?, arap?);
        let mut arap = arap;
        let run = arap.run(&mut uv, params.arap_max_iterations, params.arap_tolerance);
        let pattern = self.measure(mesh, uv, run, start);
        // beyond plain ARAP: reweighted rounds while the worst edge misses
        // the target
        Ok(self.reweighted(mesh, &mut arap, pattern, params, Reweigh::Below(target)))
    }

    /// Rounds of reweighted ARAP ([`arap::Arap::reweight`], at most
    /// `params.reweight_rounds`, within what is left of
    /// `params.arap_max_iterations`) from `arap`'s own `pattern`, while
    /// `reweigh` says its `edge_max` is worth reweighting; a round's pattern
    /// is kept only when it lowers `edge_max` without adding a flaw, without
    /// raising `edge_rms` by more than [`REWEIGHT_RMS_COST`] over
    /// `pattern`'s, and where `reweigh` has `keeps`, while that holds.
    fn reweighted(
        &self,
        mesh: &Mesh,
        arap: &mut arap::Arap,
        mut pattern: Pattern,
        params: &FlattenParams,
        reweigh: Reweigh<'_>,
    ) -> Pattern {
        let plain_rms = pattern.distortion.edge_rms;
        for _ in 0..params.reweight_rounds {
            let left = params
                .arap_max_iterations
                .saturating_sub(pattern.arap_iterations);
            if !reweigh.worth(pattern.distortion.edge_max) || left == 0 {
                break;
            }
            let mut uv = pattern.uv.clone();
            if arap.reweight(&self.topo.vertex_neighbors, &uv).is_err() {
                break;
            }
            let run = arap.run(&mut uv, left, params.arap_tolerance);
            let next = self.measure(mesh, uv, run, pattern.start);
            if next.flaws() > pattern.flaws()
                || next.distortion.edge_max >= pattern.distortion.edge_max
                || next.distortion.edge_rms > REWEIGHT_RMS_COST * plain_rms
                || !reweigh.keeps(&next)
            {
                break;
            }
            pattern = Pattern {
                arap_iterations: pattern.arap_iterations + next.arap_iterations,
                ..next
            };
        }
        pattern
    }

    /// The injective fallback of a `pattern` that folds (within
    /// `fallback_max_triangles`), logged; `pattern` itself otherwise.
    fn unfold(&self, mesh: &Mesh, params: &FlattenParams, pattern: Pattern) -> Pattern {
        let pattern = if falls_back(mesh, params, &pattern) {
            self.fallback(mesh, params, pattern)
        } else {
            pattern
        };
        tracing::debug!(
            triangles = mesh.triangle_count(),
            iterations = pattern.arap_iterations,
            converged = pattern.arap_converged,
            edge_rms = pattern.distortion.edge_rms,
            start = ?pattern.start,
            "flattened segment"
        );
        pattern
    }

    /// [`Self::unfold`]'s fallback proper, for a pattern that folds.
    ///
    /// SLIM runs from two injective starts side by side: Tutte's embedding
    /// of the piece, and, where [`repair::unflip`] can make one, the folded
    /// pattern with its flips laid out again. The one with fewer flaws is
    /// kept, then the lower `edge_max`: neither start wins everywhere. On
    /// the shared meshes at the default config the repaired start won on
    /// 7 of pig's 8 folding parts where both ran, 6 of mannequin-devil's
    /// 10, 4 of elephant's 10 and 1 of man's 3; without it pig's worst
    /// piece is 1.48 instead of 1.33.
    fn fallback(&self, mesh: &Mesh, params: &FlattenParams, pattern: Pattern) -> Pattern {
        let topo = &self.topo;
        let boundary = &topo.boundary_loops[0];
        let clock = std::time::Instant::now();
        let descend = |mut uv: Vec<[f64; 2]>, start| {
            let run = self.slim_with(mesh, rim::Rim::none()).run(
                &mut uv,
                boundary,
                params.arap_max_iterations,
                params.fallback_tolerance,
            )?;
            Ok::<_, FlattenError>(self.measure(mesh, uv, run, start))
        };
        let (tutte, repaired) = rayon::join(
            || {
                tutte::tutte(
                    &mesh.positions,
                    boundary,
                    &topo.vertex_neighbors,
                    pattern.area_3d,
                    &self.analysis,
                )
                .and_then(|uv| descend(uv, Start::Tutte))
            },
            || {
                repair::unflip(&mesh.triangles, topo, &pattern.uv)
                    .map(|uv| descend(uv, Start::Repair))
            },
        );
        let figures = |p: &Result<Pattern, FlattenError>| {
            p.as_ref()
                .map(|p| (p.flaws(), p.distortion.edge_max, p.distortion.edge_rms))
                .ok()
        };
        tracing::debug!(
            triangles = mesh.triangle_count(),
            folded = ?(pattern.flaws(), pattern.distortion.edge_max, pattern.distortion.edge_rms),
            tutte = ?figures(&tutte),
            repaired = ?repaired.as_ref().and_then(figures),
            ms = clock.elapsed().as_secs_f64() * 1e3,
            "pattern folded from the LSCM start; flattened again from injective starts (flaws, edge_max, edge_rms)"
        );
        let better = |a: &Pattern, b: &Pattern| {
            (a.flaws(), a.distortion.edge_max) < (b.flaws(), b.distortion.edge_max)
        };
        let injective = match (tutte, repaired) {
            (Ok(t), Some(Ok(r))) => Ok(if better(&r, &t) { r } else { t }),
            (Ok(p), _) | (Err(_), Some(Ok(p))) => Ok(p),
            (Err(e), _) => Err(e),
        };
        // The fallback only ever replaces a pattern that folds: when it
        // cannot run, the folded pattern is kept, and measured as it is.
        match injective {
            Ok(injective) if injective.flaws() < pattern.flaws() => injective,
            Ok(_) => pattern,
            Err(e) => {
                tracing::warn!(
                    triangles = mesh.triangle_count(),
                    error = %e,
                    "the injective fallback failed; the folded pattern is kept"
                );
                pattern
            }
        }
    }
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
