//! One call runs a whole job: load, features, cut, flatten, write.
//!
//! The pipeline knows nothing of folders or queues: it reads one input and
//! writes the files of one job folder into a directory its caller made and
//! will publish. Each stage is timed and a failure names its stage.
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::error::{Error, InputProblem};

use crate::cut::{CutParams, Segment};
use crate::export;
use crate::features::{self, FeatureParams};
use crate::flatten::{Disk, FlattenParams, Pattern};
use crate::geometry::Geometry;
use crate::load::load;
use crate::mesh::ReadOptions;
use crate::refine::{self, Flat};
use crate::report::{FeatureReport, InputInfo, Report, SegmentReport, WholeReport};
use crate::topology::Topology;
use tracing::info;

/// Everything a job needs besides its input.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JobParams {
    pub read: ReadOptions,
    pub features: FeatureParams,
    pub cut: CutParams,
    pub flatten: FlattenParams,
}

/// The pipeline's stages, as named in logs and error files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Load,
    Features,
    Cut,
    Flatten,
    Write,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::Load => "load",
            Stage::Features => "features",
            Stage::Cut => "cut",
            Stage::Flatten => "flatten",
            Stage::Write => "write",
        })
    }
}

/// A job that failed, and in which stage.
#[derive(Debug)]
pub struct JobError {
    pub stage: Stage,
    pub error: Error,
}

impl fmt::Display for JobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.stage, self.error)
    }
}

impl std::error::Error for JobError {}

/// What a successful job produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobSummary {
    pub triangles: usize,
    pub segments: usize,
    pub timings_ms: BTreeMap<String, f64>,
}

/// Runs the whole pipeline on `input`, writing the job folder's files into `job_dir`
/// (an existing, empty, temporary directory). Pure apart from reading `input` and
/// writing inside `job_dir`: the caller publishes `job_dir` atomically.
pub fn run(input: &Path, params: &JobParams, job_dir: &Path) -> Result<JobSummary, JobError> {
    let stage = |stage| move |error| JobError { stage, error };
    let mut timings = Timings::new(input);

    let sha256 = crate::fsutil::sha256_file(input).map_err(|e| JobError {
        stage: Stage::Load,
        error: Error::Input {
            file: input.to_owned(),
            problem: InputProblem::Io(e),
        },
    })?;
    let loaded = load(input, &params.read).map_err(stage(Stage::Load))?;
    timings.lap(Stage::Load);

    let feats = features::compute(&loaded.mesh, &loaded.topo, &loaded.geo, &params.features);
    timings.lap(Stage::Features);

    // Beyond the paper: the segments are chosen by the patterns they give
    // (uncut if that meets the target, else the paper's cuts, refined).
    let plan = refine::plan(&loaded.mesh, &loaded.topo, &feats.feature, params)
        .map_err(stage(Stage::Flatten))?;
    timings.add(Stage::Cut, plan.cut_ms);
    timings.add(Stage::Flatten, plan.flatten_ms);
    timings.restart();
    plan.refused
        .iter()
        .for_each(|r| info!(file = %input.display(), stage = "cut", "{r}"));
    let patterns: Vec<SegmentPattern> = plan
        .segments
        .iter()
        .zip(plan.flats)
        .enumerate()
        .map(|(id, (s, flat))| SegmentPattern::of(id, s, flat))
        .collect();

    let segments = export::write_segments(job_dir, &plan.segments, &patterns, 1.0)
        .map_err(stage(Stage::Write))?;
    let report = Report {
        flatcut_version: env!("CARGO_PKG_VERSION"),
        input: InputInfo {
            file: input
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            sha256,
            bytes: loaded.whole.read.bytes,
        },
        whole: WholeReport {
            whole: &loaded.whole,
            sum_omega: feats.sum_omega,
            flv: feats.flv,
            angle_defect_sum: feats.angle_defect_sum,
        },
        features: FeatureReport {
            eps: feats.eps,
            rule: &feats.rule,
            counts: feats.counts,
        },
        cuts: &plan.cuts,
        refused_cuts: &plan.refused,
        segments: segments
            .into_iter()
            .zip(&patterns)
            .map(|(files, p)| p.report(files, &params.flatten))
            .collect(),
        components: &loaded.components,
        timings_ms: &timings.ms,
        params,
    };
    export::write_report(job_dir, &report).map_err(stage(Stage::Write))?;
    timings.lap(Stage::Write);
    Ok(JobSummary {
        triangles: loaded.mesh.triangle_count(),
        segments: plan.segments.len(),
        timings_ms: timings.ms,
    })
}

/// Stage timings, each logged as it ends (a repeated stage adds up).
struct Timings<'a> {
    input: &'a Path,
    clock: Instant,
    ms: BTreeMap<String, f64>,
}

impl<'a> Timings<'a> {
    fn new(input: &'a Path) -> Self {
        Self {
            input,
            clock: Instant::now(),
            ms: BTreeMap::new(),
        }
    }

    fn lap(&mut self, stage: Stage) {
        let ms = self.clock.elapsed().as_secs_f64() * 1e3;
        self.clock = Instant::now();
        info!(file = %self.input.display(), stage = %stage, ms, "stage done");
        *self.ms.entry(stage.to_string()).or_default() += ms;
    }

    /// Adds `ms` measured elsewhere to `stage`, logged.
    fn add(&mut self, stage: Stage, ms: f64) {
        info!(file = %self.input.display(), stage = %stage, ms, "stage done");
        *self.ms.entry(stage.to_string()).or_default() += ms;
    }

    /// Starts the next lap now (the time since was counted by `add`).
    fn restart(&mut self) {
        self.clock = Instant::now();
    }
}

/// One segment opened into a disk and flattened, with its own Σϖ and FLV.
pub struct SegmentPattern {
    pub id: usize,
    pub disk: Disk,
    pub pattern: Pattern,
    pub vertices: usize,
    pub edges: usize,
    pub triangles: usize,
    pub sum_omega: f64,
    pub neighbours: Vec<u32>,
    /// The cut seams on the pattern's outline, as edges of `disk.mesh`
    /// with the id of the segment across.
    pub seams: Vec<(u32, u32, u32)>,
}

impl SegmentPattern {
    fn of(id: usize, s: &Segment, flat: Flat) -> Self {
        let topo = Topology::build(&s.mesh);
        let geo = Geometry::compute(&s.mesh, &topo);
        let Flat { disk, pattern } = flat;
        let across: std::collections::HashMap<(u32, u32), u32> =
            s.seam_edges.iter().map(|&(a, b, o)| ((a, b), o)).collect();
        let outline = &pattern.outline;
        let seams = (0..outline.len())
            .filter_map(|i| {
                let (u, v) = (outline[i], outline[(i + 1) % outline.len()]);
                let key = (disk.origin[u as usize], disk.origin[v as usize]);
                across.get(&key).map(|&o| (u, v, o))
            })
            .collect();
        let mut neighbours: Vec<u32> = s.seam_edges.iter().map(|e| e.2).collect();
        neighbours.sort_unstable();
        neighbours.dedup();
        Self {
            id,
            vertices: s.mesh.vertex_count(),
            edges: topo.edges.len(),
            triangles: s.mesh.triangle_count(),
            sum_omega: features::sum_omega(&s.mesh, &topo, &geo),
            neighbours,
            seams,
            disk,
            pattern,
        }
    }

    fn report(
        &self,
        files: BTreeMap<&'static str, String>,
        params: &FlattenParams,
    ) -> SegmentReport {
        SegmentReport {
            id: self.id,
            vertices: self.vertices,
            edges: self.edges,
            triangles: self.triangles,
            sum_omega: self.sum_omega,
            flv: features::flv(self.sum_omega),
            area_3d: self.pattern.area_3d,
            area_2d: self.pattern.area_2d,
            distortion: self.pattern.distortion,
            meets_target: self.pattern.meets_target(params),
            edge_max_excess: (self.pattern.distortion.edge_max - params.edge_max_target).max(0.0),
            neighbours: self.neighbours.clone(),
            disk_seams: self.disk.seams.iter().map(|s| s.length).collect(),
            darts: self.disk.seams.iter().filter(|s| s.dart).count(),
            arap_iterations: self.pattern.arap_iterations,
            start: self.pattern.start,
            files,
        }
    }
}
