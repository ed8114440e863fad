//! `report.json`: a job's results as data (CONTRACT.md "report.json").
//!
//! The keys `vertices/edges/triangles/sum_omega/flv` of `whole` and of each
//! segment are the columns of the paper's Tables 1 and 2, so a user can set
//! flatcut's result beside them.
use std::collections::BTreeMap;

use serde::Serialize;

use crate::cut::CutLine;
use crate::features::{FeatureCounts, Flag};
use crate::flatten::Distortion;
use crate::load::Whole;
use crate::params::JobParams;
use crate::topology::Component;

/// The whole report.
#[derive(Debug, Serialize)]
pub struct Report<'a> {
    pub flatcut_version: &'static str,
    pub input: InputInfo,
    pub whole: WholeReport<'a>,
    pub features: FeatureReport<'a>,
    pub cuts: &'a [CutLine],
    /// Clusters that were not cut, each with the reason.
    pub refused_cuts: &'a [String],
    pub segments: Vec<SegmentReport>,
    pub components: &'a [Component],
    pub timings_ms: &'a BTreeMap<String, f64>,
    pub params: &'a JobParams,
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

/// One segment: the paper's table columns, then its pattern.
#[derive(Debug, Serialize)]
pub struct SegmentReport {
    pub id: usize,
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    pub flv: f64,
    pub area_3d: f64,
    pub area_2d: f64,
    pub distortion: Distortion,
    /// `edge_max` within the target, no flips, no overlaps.
    pub meets_target: bool,
    /// How far `edge_max` is over the target (0 when within it).
    pub edge_max_excess: f64,
    /// Segments across this one's cut seams.
    pub neighbours: Vec<u32>,
    /// Extra seams cut to open the segment into a disk, with their lengths.
    pub disk_seams: Vec<f64>,
    /// How many of the disk seams are darts (slits to a cone point, made by
    /// the refinement).
    pub darts: usize,
    pub arap_iterations: usize,
    /// Where ARAP started: "lscm", or "tutte" when the LSCM start folded
    /// the pattern and the injective fallback did better.
    pub start: crate::flatten::Start,
    pub files: BTreeMap<&'static str, String>,
}
