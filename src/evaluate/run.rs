//! One `flatcut segment` run of the evaluation, read back from the files
//! it wrote: its stdout line (job folder, peak memory) and `report.json`.
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use super::{Failure, Options};

/// Which segmentation a run makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// flatcut as configured (`[cut] method = "refined"`).
    Flatcut,
    /// The paper's cuts alone.
    Paper,
    /// The feature-blind baseline with this many pieces.
    Blind(usize),
    /// flatcut with `max_segments` = this (a point of the curve).
    Curve(usize),
}

impl Variant {
    /// The row's name on the page.
    pub fn label(self) -> String {
        match self {
            Variant::Flatcut => "flatcut".into(),
            Variant::Paper => "paper's cuts alone".into(),
            Variant::Blind(n) => format!("feature-blind, at most {n} pieces"),
            Variant::Curve(n) => format!("flatcut, max_segments {n}"),
        }
    }

    /// The job folder's name.
    fn folder(self) -> String {
        match self {
            Variant::Flatcut => "flatcut".into(),
            Variant::Paper => "paper".into(),
            Variant::Blind(n) => format!("blind-{n}"),
            Variant::Curve(n) => format!("flatcut-{n}"),
        }
    }

    /// The command-line overrides of the configuration.
    fn args(self) -> Vec<String> {
        let owned = |a: &[&str]| a.iter().map(|s| s.to_string()).collect();
        match self {
            Variant::Flatcut => Vec::new(),
            Variant::Paper => owned(&["--method", "paper"]),
            Variant::Blind(n) => {
                vec![
                    "--method".into(),
                    "blind".into(),
                    "--max-segments".into(),
                    n.to_string(),
                ]
            }
            Variant::Curve(n) => vec!["--max-segments".into(), n.to_string()],
        }
    }
}

/// A finished run: its job folder, report and peak memory.
#[derive(Debug)]
pub struct Job {
    pub dir: PathBuf,
    pub report: Value,
    pub peak_rss_mb: f64,
}

impl Job {
    pub fn f(&self, path: &[&str]) -> f64 {
        get(&self.report, path).as_f64().unwrap_or(f64::NAN)
    }

    pub fn pieces(&self) -> usize {
        self.f(&["summary", "pieces"]) as usize
    }

    pub fn triangles(&self) -> u64 {
        self.f(&["whole", "triangles"]) as u64
    }

    pub fn worst_edge_max(&self) -> f64 {
        self.f(&["summary", "worst_edge_max"])
    }

    /// Σ of the cut lines' lengths, mm.
    pub fn cut_length(&self) -> f64 {
        sum(&self.report["cuts"], "length")
    }

    /// Σ over seams, darts and disk seams of their 3D length, mm: what is
    /// sewn or joined.
    pub fn seam_length(&self) -> f64 {
        sum(&self.report["seams"], "length_3d")
    }
}

/// `value[path[0]][path[1]]...`, `Null` where missing.
pub fn get<'v>(value: &'v Value, path: &[&str]) -> &'v Value {
    path.iter().fold(value, |v, k| &v[*k])
}

fn sum(list: &Value, key: &str) -> f64 {
    list.as_array()
        .map_or(0.0, |a| a.iter().filter_map(|x| x[key].as_f64()).sum())
}

/// The run of `variant` an earlier evaluation left in `dir/<variant>/`,
/// if its report is there (its peak memory is not kept: NaN).
pub fn earlier(mesh: &Path, dir: &Path, variant: Variant) -> Option<Job> {
    let stem = mesh.file_stem()?;
    let job = dir.join(variant.folder()).join(stem);
    let report = serde_json::from_slice(&std::fs::read(job.join("report.json")).ok()?).ok()?;
    Some(Job {
        dir: job,
        report,
        peak_rss_mb: f64::NAN,
    })
}

/// Runs `variant` on `mesh` into `dir/<variant>/`, or says why it failed.
pub fn job(o: &Options, mesh: &Path, dir: &Path, variant: Variant) -> Result<Job, Failure> {
    let out = dir.join(variant.folder());
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(&o.exe);
    cmd.arg("segment").arg(mesh).arg("--out").arg(&out);
    if let Some(c) = &o.config {
        cmd.arg("--config").arg(c);
    }
    cmd.args(variant.args()).env("RUST_LOG", "warn");
    let output = cmd.output().map_err(|source| Failure::Spawn {
        program: o.exe.clone(),
        source,
    })?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let field = |key: &str| {
        stdout
            .split(['\t', '\n'])
            .find_map(|f| f.strip_prefix(key)?.strip_prefix('='))
            .map(str::to_owned)
    };
    let Some(job_dir) = field("out") else {
        let err = String::from_utf8_lossy(&output.stderr);
        let last = err
            .lines()
            .rfind(|l| l.starts_with("flatcut:"))
            .unwrap_or("no output");
        return Err(Failure::Job(last.to_owned()));
    };
    let dir = PathBuf::from(job_dir);
    let file = dir.join("report.json");
    let text = std::fs::read(&file).map_err(|source| Failure::Read {
        file: file.clone(),
        source,
    })?;
    let report = serde_json::from_slice(&text).map_err(|source| Failure::Json { file, source })?;
    let peak_rss_mb = field("peak_rss_mb")
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN);
    Ok(Job {
        dir,
        report,
        peak_rss_mb,
    })
}
