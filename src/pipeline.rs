//! One call runs a whole job: read, (later: features, cut, flatten), write.
//!
//! PLACEHOLDER written by the daemon engineer so that `flatcut watch` can run
//! before the lead's pipeline lands: it has the agreed API, but the body only
//! reads the mesh (`crate::mesh::read`, which enforces the limits) and writes
//! a `report.json` with `flatcut_version`, `input`, `whole` and `timings_ms`. The lead's
//! `pipeline.rs` replaces this file whole.
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::error::{Error, InputProblem};
use crate::mesh::ReadOptions;

/// Everything a job needs besides its input.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobParams {
    pub read: ReadOptions,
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
    let start = Instant::now();
    let (mesh, read) = crate::mesh::read(input, &params.read).map_err(|error| JobError {
        stage: Stage::Load,
        error,
    })?;
    let sha256 = crate::fsutil::sha256_file(input).map_err(|e| JobError {
        stage: Stage::Load,
        error: Error::Input {
            file: input.to_owned(),
            problem: InputProblem::Io(e),
        },
    })?;
    let mut timings_ms = BTreeMap::new();
    timings_ms.insert("load".to_owned(), start.elapsed().as_secs_f64() * 1e3);

    let report = serde_json::json!({
        "flatcut_version": env!("CARGO_PKG_VERSION"),
        "input": {
            "file": input.file_name().map(|n| n.to_string_lossy()),
            "sha256": sha256,
            "bytes": read.bytes,
        },
        "whole": {"vertices": mesh.vertex_count(), "triangles": mesh.triangle_count()},
        "timings_ms": timings_ms,
    });
    let file = job_dir.join("report.json");
    let text = serde_json::to_vec_pretty(&report).unwrap_or_default();
    std::fs::write(&file, text).map_err(|source| JobError {
        stage: Stage::Write,
        error: Error::Output { file, source },
    })?;
    Ok(JobSummary {
        triangles: mesh.triangle_count(),
        segments: 0,
        timings_ms,
    })
}
