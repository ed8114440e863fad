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

use crate::export::{self, SegmentPattern};
use crate::features;
use crate::load::load;
pub use crate::params::JobParams;
use crate::refine;
use crate::report::{FeatureReport, InputInfo, Report, WholeReport};
use tracing::info;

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
