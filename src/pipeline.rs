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
use crate::features::{self, FeatureParams};
use crate::load::load;
use crate::mesh::ReadOptions;
use tracing::info;

/// Everything a job needs besides its input.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JobParams {
    pub read: ReadOptions,
    pub features: FeatureParams,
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
    let mut timings_ms = BTreeMap::new();
    let mut clock = Instant::now();
    let mut lap = |name: &str, timings: &mut BTreeMap<String, f64>| {
        timings.insert(name.to_owned(), clock.elapsed().as_secs_f64() * 1e3);
        clock = Instant::now();
    };

    let sha256 = crate::fsutil::sha256_file(input).map_err(|e| JobError {
        stage: Stage::Load,
        error: Error::Input {
            file: input.to_owned(),
            problem: InputProblem::Io(e),
        },
    })?;
    let loaded = load(input, &params.read).map_err(stage(Stage::Load))?;
    lap("load", &mut timings_ms);
    info!(
        file = %input.display(),
        stage = "load",
        triangles = loaded.mesh.triangle_count(),
        ms = timings_ms["load"],
        "loaded"
    );

    let feats = features::compute(&loaded.mesh, &loaded.topo, &loaded.geo, &params.features);
    lap("features", &mut timings_ms);
    info!(
        file = %input.display(),
        stage = "features",
        feature_vertices = feats.counts.feature,
        sum_omega = feats.sum_omega,
        ms = timings_ms["features"],
        "features"
    );

    let mut whole = serde_json::to_value(&loaded.whole).unwrap_or_default();
    whole["sum_omega"] = feats.sum_omega.into();
    whole["flv"] = feats.flv.into();
    whole["angle_defect_sum"] = feats.angle_defect_sum.into();
    let report = serde_json::json!({
        "flatcut_version": env!("CARGO_PKG_VERSION"),
        "input": {
            "file": input.file_name().map(|n| n.to_string_lossy()),
            "sha256": sha256,
            "bytes": loaded.whole.read.bytes,
        },
        "whole": whole,
        "features": {
            "eps": feats.eps,
            "rule": feats.rule,
            "counts": feats.counts,
        },
        "components": loaded.components,
        "timings_ms": timings_ms,
        "params": params,
    });
    let file = job_dir.join("report.json");
    let text = serde_json::to_vec_pretty(&report).map_err(|e| JobError {
        stage: Stage::Write,
        error: Error::Output {
            file: file.clone(),
            source: e.into(),
        },
    })?;
    std::fs::write(&file, text)
        .map_err(|source| Error::Output { file, source })
        .map_err(stage(Stage::Write))?;
    lap("write", &mut timings_ms);
    Ok(JobSummary {
        triangles: loaded.mesh.triangle_count(),
        segments: 0,
        timings_ms,
    })
}
