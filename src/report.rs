//! `report.json`: a job's results as data (CONTRACT.md "report.json").
//!
//! The keys `vertices/edges/triangles/sum_omega/flv` of `whole` and of each
//! segment are the columns of the paper's Tables 1 and 2, so a user can set
//! flatcut's result beside them.
use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::cut::CutLine;
use crate::features::{FeatureCounts, Flag};
use crate::flatten::Distortion;
use crate::load::Whole;
use crate::mesh::Units;
use crate::params::JobParams;
use crate::refine::Refusal;
use crate::surface::SurfaceReport;
use crate::topology::Component;

/// How good a job's patterns are, worst first (the order `accept` uses).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// A piece is flipped, overlaps itself, could not be flattened, or is
    /// unusable (`[refine] unusable_edge_p99`: 1 % of its edge length off
    /// by more than that share, a pattern nobody can form back, which the
    /// refinement could not split away): it cannot be cut as it is.
    Defective,
    /// Every piece can be cut (no flips, no overlaps) and formed back (none
    /// unusable), but some miss `edge_max_target`, or some seam or dart has
    /// sides off its 3D length by more than `[refine] seam_tolerance`.
    Cuttable,
    /// Every piece meets `edge_max_target`, with no flips and no overlaps,
    /// and the sides of every seam and dart match their 3D length within
    /// `seam_tolerance`: pieces that cannot be sewn edge to edge are not
    /// what the target promises, however flat each is (head at
    /// `max_segments` 32, when the hold spared pieces within the target:
    /// 20 of 27 pieces within it, 27 of 78 seams off by up to 1.56 %; see
    /// [`crate::flatten::hold_seams`]).
    Target,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Defective => "defective",
            Verdict::Cuttable => "cuttable",
            Verdict::Target => "target",
        })
    }
}

/// The lowest verdict a job may have to be published (`[jobs] accept`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Accept {
    Target,
    #[default]
    Cuttable,
    Any,
}

/// As the configuration spells it (`jobs.accept = "cuttable"`).
impl std::fmt::Display for Accept {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Accept::Target => "\"target\"",
            Accept::Cuttable => "\"cuttable\"",
            Accept::Any => "\"any\"",
        })
    }
}

impl Accept {
    pub fn admits(self, verdict: Verdict) -> bool {
        match self {
            Accept::Target => verdict == Verdict::Target,
            Accept::Cuttable => verdict >= Verdict::Cuttable,
            Accept::Any => true,
        }
    }
}

/// A piece's figures as the summary needs them.
pub struct PieceFigures {
    pub id: usize,
    /// `None` for a piece that could not be flattened.
    pub distortion: Option<Distortion>,
    pub meets_target: bool,
    /// [`crate::params::RefineParams::unusable`].
    pub unusable: bool,
    pub edges: usize,
    pub area_3d: f64,
}

/// The job at a glance (report.json `summary`, and the log line of the
/// finished job). Lengths in millimetres.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub verdict: Verdict,
    pub pieces: usize,
    /// Pieces that meet the target.
    pub pieces_in_target: usize,
    /// Share of the segments' area in pieces that meet the target.
    pub area_in_target: f64,
    /// The largest `edge_max` of any piece, and which.
    pub worst_edge_max: f64,
    pub worst_piece: Option<usize>,
    /// The largest seam `mismatch` (0 without seams).
    pub worst_seam_mismatch: f64,
    /// Seams and darts whose `mismatch` is above `seam_tolerance`.
    pub seams_over_tolerance: usize,
    /// The largest `edge_p99` of any piece.
    pub worst_edge_p99: f64,
    /// RMS of the relative edge errors of all pieces' edges together.
    pub edge_rms: f64,
    pub flipped: usize,
    pub overlaps: usize,
    /// Pieces that could not be flattened.
    pub unflattened: usize,
    /// Pieces whose `edge_p99` is above `[refine] unusable_edge_p99`.
    pub unusable: usize,
    pub edge_max_target: f64,
    /// `[refine] seam_tolerance`, the mismatch a seam may have.
    pub seam_tolerance: f64,
    pub units: Units,
    pub mm_per_unit: f64,
    pub bbox_mm: [[f64; 3]; 2],
    pub size_mm: [f64; 3],
    pub debris: DebrisReport,
    /// Things a person should look at (units that look wrong, ...).
    pub warnings: Vec<String>,
}

/// What a seam is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeamKind {
    /// Between two pieces (a cut).
    Seam,
    /// A slit from the boundary to a cone point, within one piece.
    Dart,
    /// A seam that opens a piece into a disk (joins holes, cuts handles or
    /// opens a closed piece), within one piece.
    DiskSeam,
}

/// One seam and how well its sides match (lengths in mm).
#[derive(Clone, Debug, Serialize)]
pub struct SeamReport {
    pub kind: SeamKind,
    /// The two pieces it joins, or the one piece of a dart or disk seam.
    pub pieces: Vec<usize>,
    pub length_3d: f64,
    /// The 2D length of each side.
    pub sides_2d: [f64; 2],
    /// The largest difference among the two sides and the 3D length,
    /// relative to the 3D length.
    pub mismatch: f64,
}

impl SeamReport {
    pub fn new(kind: SeamKind, pieces: Vec<usize>, length_3d: f64, sides_2d: [f64; 2]) -> Self {
        let [a, b] = sides_2d;
        let spread = (a - b)
            .abs()
            .max((a - length_3d).abs())
            .max((b - length_3d).abs());
        Self {
            kind,
            pieces,
            length_3d,
            sides_2d,
            mismatch: if length_3d > 0.0 {
                spread / length_3d
            } else {
                0.0
            },
        }
    }
}

/// Debris left out of the segments, in mm².
#[derive(Clone, Debug, Serialize)]
pub struct DebrisReport {
    pub components: usize,
    pub triangles: usize,
    pub area_mm2: f64,
}

/// Above this share of the input's area left out as debris the summary
/// warns: the pieces are not the whole scan.
pub const DEBRIS_WARN_SHARE: f64 = 0.05;

/// Above this share left out as debris the job is `defective`: most of
/// the input is in components each under `[mesh] min_component_share`
/// (a triangle soup, a scan shattered by a bad export), and the pieces
/// are the largest shard of it, not the scan. 200,000 loose triangles
/// were published as one triangle, `target`, with 99.998 % of the area
/// left out (adversarial run).
pub const MAX_DEBRIS_SHARE: f64 = 0.5;

impl Summary {
    /// The verdict and figures of `pieces` and `seams`; `whole` gives the
    /// bounding box and the debris, `units` the conversion to mm.
    pub fn of(
        pieces: &[PieceFigures],
        seams: &[SeamReport],
        whole: &Whole,
        units: Units,
        edge_max_target: f64,
        seam_tolerance: f64,
    ) -> Self {
        let k = units.mm_per_unit();
        let (mut worst_edge_max, mut worst_piece, mut worst_edge_p99) = (0.0f64, None, 0.0f64);
        let (mut sum_sq, mut edges, mut flipped, mut overlaps, mut unflattened) = (0.0, 0, 0, 0, 0);
        let (mut in_target, mut area_in, mut area) = (0, 0.0, 0.0);
        let unusable = pieces.iter().filter(|p| p.unusable).count();
        let seams_over_tolerance = seams.iter().filter(|s| s.mismatch > seam_tolerance).count();
        for p in pieces {
            area += p.area_3d;
            if p.meets_target {
                in_target += 1;
                area_in += p.area_3d;
            }
            let Some(d) = p.distortion else {
                unflattened += 1;
                continue;
            };
            if worst_piece.is_none() || d.edge_max > worst_edge_max || d.edge_max.is_nan() {
                worst_edge_max = d.edge_max;
                worst_piece = Some(p.id);
            }
            worst_edge_p99 = worst_edge_p99.max(d.edge_p99);
            sum_sq += d.edge_rms * d.edge_rms * p.edges as f64;
            edges += p.edges;
            flipped += d.flipped;
            overlaps += d.overlaps;
        }
        let debris_share = if whole.area > 0.0 {
            whole.debris.area / whole.area
        } else {
            0.0
        };
        let verdict = if unflattened > 0
            || flipped > 0
            || overlaps > 0
            || unusable > 0
            || pieces.is_empty()
            || debris_share > MAX_DEBRIS_SHARE
        {
            Verdict::Defective
        } else if in_target == pieces.len() && seams_over_tolerance == 0 {
            Verdict::Target
        } else {
            Verdict::Cuttable
        };
        let (lo, hi) = (whole.bbox_min.map(|c| c * k), whole.bbox_max.map(|c| c * k));
        let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let largest = size.iter().copied().fold(0.0, f64::max) / k;
        Self {
            verdict,
            pieces: pieces.len(),
            pieces_in_target: in_target,
            area_in_target: if area > 0.0 { area_in / area } else { 0.0 },
            worst_edge_max,
            worst_piece,
            worst_seam_mismatch: seams.iter().map(|s| s.mismatch).fold(0.0, f64::max),
            seams_over_tolerance,
            worst_edge_p99,
            edge_rms: (sum_sq / edges.max(1) as f64).sqrt(),
            flipped,
            overlaps,
            unflattened,
            unusable,
            edge_max_target,
            seam_tolerance,
            units,
            mm_per_unit: k,
            bbox_mm: [lo, hi],
            size_mm: size,
            debris: DebrisReport {
                components: whole.debris.components,
                triangles: whole.debris.triangles,
                area_mm2: whole.debris.area * k * k,
            },
            warnings: units
                .implausible(largest)
                .into_iter()
                .chain((whole.non_orientable_components > 0).then(|| {
                    format!(
                        "{} component(s) of the input cannot be oriented (one-sided, like a Möbius band): each was cut open where its triangles disagree, a cut the scan does not have and `seams` does not list",
                        whole.non_orientable_components
                    )
                }))
                .chain((debris_share > DEBRIS_WARN_SHARE).then(|| {
                    format!(
                        "{:.1} % of the input's area ({} components, {} triangles, each under [mesh] min_component_share) is left out as debris: the pieces are not the whole scan{}",
                        100.0 * debris_share,
                        whole.debris.components,
                        whole.debris.triangles,
                        if debris_share > MAX_DEBRIS_SHARE {
                            ", so the job is defective (a triangle soup, or a scan in shards?)"
                        } else {
                            ""
                        }
                    )
                }))
                .collect(),
        }
    }
}

/// The whole report.
#[derive(Debug, Serialize)]
pub struct Report<'a> {
    pub flatcut_version: &'static str,
    pub input: InputInfo,
    pub summary: &'a Summary,
    pub whole: WholeReport<'a>,
    pub features: FeatureReport<'a>,
    /// The surface flattened: the scan, or a sheet's mid-surface.
    pub surface: &'a SurfaceReport,
    pub cuts: &'a [CutLine],
    /// Every seam, dart and disk seam with the 2D length of its sides.
    pub seams: &'a [SeamReport],
    /// Cuts not made and segments left missing the target: each a typed
    /// [`Refusal`] (`kind` and its fields) with its sentence as `message`.
    pub refused_cuts: Vec<RefusalRecord<'a>>,
    /// What the cut files carry.
    pub pattern: PatternReport<'a>,
    pub segments: Vec<SegmentReport>,
    /// The pieces laid out on the sheet (`status`: off, nested, refused).
    pub nest: &'a crate::nest::Outcome,
    pub components: &'a [Component],
    pub timings_ms: &'a BTreeMap<String, f64>,
    /// The job's compute pool: its threads, and how many flattened pieces.
    pub compute: Compute,
    pub params: &'a JobParams,
}

/// What the cut files (`patterns/*.dxf`, `*.svg`) carry: the `[pattern]`
/// settings they were made with, and per segment its notches.
#[derive(Debug, Serialize)]
pub struct PatternReport<'a> {
    #[serde(flatten)]
    pub params: &'a crate::params::PatternParams,
    /// Notches (match marks) on each segment's cut file, by segment id.
    pub notches: Vec<usize>,
}

/// A refusal as the report writes it: its fields, and the sentence.
#[derive(Debug, Serialize)]
pub struct RefusalRecord<'a> {
    #[serde(flatten)]
    pub refusal: &'a Refusal,
    pub message: String,
}

impl<'a> RefusalRecord<'a> {
    pub fn of(refusal: &'a Refusal) -> Self {
        Self {
            refusal,
            message: refusal.to_string(),
        }
    }
}

/// The threads a job ran on.
#[derive(Debug, Serialize)]
pub struct Compute {
    pub threads: usize,
    pub flatten_threads: u32,
}

/// The input file.
#[derive(Debug, Serialize)]
pub struct InputInfo {
    pub file: String,
    pub sha256: String,
    pub bytes: u64,
}

/// The input mesh with its flattenability (eqs. 13, 14).
#[derive(Debug, Serialize)]
pub struct WholeReport<'a> {
    #[serde(flatten)]
    pub whole: &'a Whole,
    pub sum_omega: f64,
    pub flv: f64,
    /// Σ(2π − θ) over interior vertices (total Gaussian curvature).
    pub angle_defect_sum: f64,
}

/// Thresholds, rule and counts of the feature selection.
#[derive(Debug, Serialize)]
pub struct FeatureReport<'a> {
    pub eps: [f64; 4],
    pub rule: &'a [Flag],
    pub counts: FeatureCounts,
}

/// The paper's table columns of a mesh: counts and Σϖ (eq. 13).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PieceCounts {
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    pub flv: f64,
}

impl PieceCounts {
    pub fn of(mesh: &crate::mesh::Mesh) -> Self {
        let topo = crate::topology::Topology::build(mesh);
        let geo = crate::geometry::Geometry::compute(mesh, &topo);
        let sum_omega = crate::features::sum_omega(mesh, &topo, &geo);
        Self {
            vertices: mesh.vertex_count(),
            edges: topo.edges.len(),
            triangles: mesh.triangle_count(),
            sum_omega,
            flv: crate::features::flv(sum_omega),
        }
    }
}

/// One segment: the paper's table columns (of the mesh in its OBJ, opened
/// into a disk), then its pattern. Areas in mm².
#[derive(Debug, Serialize)]
pub struct SegmentReport {
    pub id: usize,
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    pub flv: f64,
    /// The same columns for the segment as cut, before the seams that open
    /// it into a disk and the darts (equal to the above when there are none).
    pub piece: PieceCounts,
    pub area_3d: f64,
    pub area_2d: f64,
    pub distortion: Distortion,
    /// `edge_max` within the target, no flips, no overlaps.
    pub meets_target: bool,
    /// How far `edge_max` is over the target (0 when within it).
    pub edge_max_excess: f64,
    /// Segments across this one's cut seams.
    pub neighbours: Vec<u32>,
    /// Extra seams cut to open the segment into a disk, with their lengths (mm).
    pub disk_seams: Vec<f64>,
    /// How many of the disk seams are darts (slits to a cone point, made by
    /// the refinement).
    pub darts: usize,
    /// Global solves of the pattern kept: ARAP's (with its reweighted
    /// rounds) from the LSCM or coarse start, SLIM's from the Tutte or
    /// repaired start.
    pub arap_iterations: usize,
    /// Where ARAP started: "lscm", "coarse" (a large piece, from its
    /// coarse copy's pattern), or "tutte" / "repair" when that start folded
    /// the pattern and the injective fallback did better.
    pub start: crate::flatten::Start,
    pub files: BTreeMap<&'static str, String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::ReadReport;

    /// A unit square of two triangles, as the job's whole input.
    fn whole() -> Whole {
        let mesh = crate::mesh::Mesh::unit_square();
        crate::load::prepare(mesh, ReadReport::default(), 0.0).whole
    }

    fn piece(id: usize, edge_max: f64, flipped: usize, target: f64) -> PieceFigures {
        PieceFigures {
            id,
            distortion: Some(Distortion {
                edge_rms: edge_max / 4.0,
                edge_max,
                edge_p99: edge_max / 2.0,
                area_ratio: 1.0,
                stretch_max: 1.0 + edge_max,
                flipped,
                overlaps: 0,
            }),
            meets_target: edge_max <= target && flipped == 0,
            unusable: false,
            edges: 5,
            area_3d: 0.5,
        }
    }

    /// A seam of 3D length 10 between pieces 0 and 1, one side `off`
    /// (relative) longer.
    fn seam(off: f64) -> SeamReport {
        SeamReport::new(SeamKind::Seam, vec![0, 1], 10.0, [10.0, 10.0 * (1.0 + off)])
    }

    #[test]
    fn the_target_verdict_needs_every_piece_within_the_target_and_every_seam_within_its_tolerance()
    {
        let (target, tolerance) = (0.02, 0.005);
        let summary = |pieces: &[PieceFigures], seams: &[SeamReport]| {
            Summary::of(pieces, seams, &whole(), Units::Mm, target, tolerance)
        };
        let flat = [piece(0, 0.01, 0, target), piece(1, 0.019, 0, target)];
        // every seam within the tolerance: target
        let s = summary(&flat, &[seam(0.001), seam(0.004)]);
        assert_eq!((s.verdict, s.seams_over_tolerance), (Verdict::Target, 0));
        // one seam 0.6 % off: both pieces are flat enough, the job is not
        // `target`, and says how many seams are off
        let s = summary(&flat, &[seam(0.001), seam(0.006), seam(0.0049)]);
        assert_eq!((s.verdict, s.seams_over_tolerance), (Verdict::Cuttable, 1));
        assert_eq!(s.pieces_in_target, 2);
        assert!((s.worst_seam_mismatch - 0.006).abs() < 1e-12);
        // a piece over the target with matching seams: cuttable
        let over = [piece(0, 0.01, 0, target), piece(1, 0.03, 0, target)];
        assert_eq!(summary(&over, &[seam(0.001)]).verdict, Verdict::Cuttable);
        // a flipped triangle: defective, whatever the seams
        let flipped = [piece(0, 0.01, 1, target), piece(1, 0.01, 0, target)];
        assert_eq!(summary(&flipped, &[seam(0.0)]).verdict, Verdict::Defective);
        // no seams (one uncut piece within the target): target
        let one = [piece(0, 0.01, 0, target)];
        assert_eq!(summary(&one, &[]).verdict, Verdict::Target);
    }

    /// The unit square with `left_out` times its area more in debris.
    fn with_debris(left_out: f64) -> Whole {
        let mut w = whole();
        w.debris = crate::load::Debris {
            components: 3,
            triangles: 7,
            area: left_out * w.area,
        };
        w.area += w.debris.area;
        w
    }

    #[test]
    fn a_job_that_leaves_most_of_its_input_out_as_debris_is_defective() {
        let one = [piece(0, 0.01, 0, 0.02)];
        let summary = |w: &Whole| Summary::of(&one, &[], w, Units::Mm, 0.02, 0.005);
        // (the unit square is also warned of as implausibly small)
        let debris = |s: &Summary| s.warnings.iter().find(|w| w.contains("debris")).cloned();
        // 1 % of the area in specks: target, no word
        let s = summary(&with_debris(1.0 / 99.0));
        assert_eq!((s.verdict, debris(&s)), (Verdict::Target, None));
        // 10 %: still target, with a warning that says how much
        let s = summary(&with_debris(1.0 / 9.0));
        assert_eq!(s.verdict, Verdict::Target);
        let w = debris(&s).unwrap();
        assert!(
            w.starts_with("10.0 % of the input's area (3 components"),
            "{w}"
        );
        assert!(!w.contains("defective"), "{w}");
        // 60 %: the piece is not the scan
        let s = summary(&with_debris(1.5));
        assert_eq!(s.verdict, Verdict::Defective);
        assert!(debris(&s).unwrap().contains("defective"));
    }
}
