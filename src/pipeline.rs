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
use crate::nest;
pub use crate::params::JobParams;
use crate::refine;
use crate::report::{
    Compute, FeatureReport, InputInfo, PatternReport, PieceFigures, RefusalRecord, Report, Summary,
    WholeReport,
};
use crate::surface::{SurfaceReport, offset_to_mid};
use tracing::info;

/// The pipeline's stages, as named in logs and error files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Load,
    Features,
    Cut,
    Flatten,
    Nest,
    Write,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::Load => "load",
            Stage::Features => "features",
            Stage::Cut => "cut",
            Stage::Flatten => "flatten",
            Stage::Nest => "nest",
            Stage::Write => "write",
        })
    }
}

/// A job that failed, in which stage, on which input.
#[derive(Debug)]
pub struct JobError {
    pub stage: Stage,
    pub error: Error,
    pub file: std::path::PathBuf,
}

impl fmt::Display for JobError {
    /// One line naming the file (input errors name it themselves).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.error {
            Error::Input { .. } => write!(f, "{}: {}", self.stage, self.error),
            _ => write!(f, "{}: {}: {}", self.file.display(), self.stage, self.error),
        }
    }
}

impl std::error::Error for JobError {}

/// What a successful job produced.
#[derive(Clone, Debug)]
pub struct JobSummary {
    pub triangles: usize,
    pub segments: usize,
    pub timings_ms: BTreeMap<String, f64>,
    /// Wall time of the whole job (ms).
    pub wall_ms: f64,
    /// The report's `summary`: verdict, worst piece, ...
    pub summary: Summary,
}

/// Runs the whole pipeline on `input`, writing the job folder's files into `job_dir`
/// (an existing, empty, temporary directory). Pure apart from reading `input` and
/// writing inside `job_dir`: the caller publishes `job_dir` atomically.
pub fn run(input: &Path, params: &JobParams, job_dir: &Path) -> Result<JobSummary, JobError> {
    let stage = |stage| {
        move |error| JobError {
            stage,
            error,
            file: input.to_owned(),
        }
    };
    let mut timings = Timings::new(input);

    // (read first: the reader refuses a file over `max_bytes` before it
    // reads it, where hashing a 32 GB sparse file took 73 s)
    let mut loaded = load(input, &params.read).map_err(stage(Stage::Load))?;
    let sha256 = crate::fsutil::sha256_file(input).map_err(|e| JobError {
        stage: Stage::Load,
        file: input.to_owned(),
        error: Error::Input {
            file: input.to_owned(),
            problem: InputProblem::Io(e),
        },
    })?;
    let k = params.read.units.mm_per_unit();
    let surface = match params.pattern.mid_offset(k) {
        Some(offset) => {
            let (geo, report) = offset_to_mid(
                &mut loaded.mesh,
                &loaded.topo,
                &loaded.geo,
                offset,
                params.pattern.side,
                k,
                params.pattern.thickness_mm,
            );
            loaded.geo = geo;
            report
        }
        None => SurfaceReport::scan(loaded.geo.area() * k * k),
    };
    timings.lap(Stage::Load);

    let feats = features::compute(&loaded.mesh, &loaded.topo, &loaded.geo, &params.features);
    timings.lap(Stage::Features);

    // Beyond the paper: the segments are chosen by the patterns they give
    // (uncut if that meets the target, else the paper's cuts, refined).
    let judge = export::seams::Held::new(params);
    let mut plan = refine::plan(&loaded.mesh, &loaded.topo, &feats.feature, params, &judge)
        .map_err(stage(Stage::Flatten))?;
    // Cutting and flattening interleave on several threads: their wall
    // time is shared between the two in proportion to their CPU time, so
    // the stages add up to the job's wall time; the CPU times are reported
    // beside.
    timings.split_lap([(Stage::Cut, plan.cut_ms), (Stage::Flatten, plan.flatten_ms)]);
    let mut patterns: Vec<SegmentPattern> = plan
        .segments
        .iter()
        .zip(plan.flats)
        .enumerate()
        .map(|(id, (s, flat))| SegmentPattern::of(id, s, flat))
        .collect();
    // The segments are final, and so are their seams: every pattern is
    // relaxed again with its seams' sides held to their 3D lengths (by
    // refinement already, where it judged segmentations so).
    let seam_sides = export::seams::sides(&patterns);
    let held = match plan.held.take() {
        Some(held) => held,
        None => export::seams::hold(&patterns, &seam_sides, params, &judge.holds)
            .map_err(|e| stage(Stage::Flatten)(e.into()))?,
    };
    // (the holds of every segmentation weighed are not needed any more)
    let holds = judge.holds.pieces();
    drop(judge);
    let held = patterns
        .iter_mut()
        .zip(held)
        .filter_map(|(p, h)| h.map(|h| p.pattern = h))
        .count();
    info!(file = %input.display(), stage = "flatten", held, pieces = patterns.len(),
        holds, "seams held to their 3D length (holds: the pieces held in the job, every segmentation weighed)");
    let finals: Vec<&crate::flatten::Pattern> = patterns.iter().map(|p| &p.pattern).collect();
    refine::restate_misses(&mut plan.refused, &finals, &params.refine);
    timings.lap(Stage::Flatten);
    if !plan.refused.is_empty() {
        info!(file = %input.display(), stage = "cut", refusals = plan.refused.len(),
            "cuts refused or pieces left over target (listed in report.json refused_cuts)");
        plan.refused
            .iter()
            .for_each(|r| tracing::debug!(file = %input.display(), stage = "cut", "{r}"));
    }
    let units = params.read.units;
    let figures: Vec<PieceFigures> = patterns
        .iter()
        .map(|p| PieceFigures {
            id: p.id,
            distortion: Some(p.pattern.distortion),
            meets_target: params.refine.meets_target(&p.pattern),
            unusable: params.refine.unusable(&p.pattern),
            edges: p.edges,
            area_3d: p.pattern.area_3d,
        })
        .collect();
    let seams = export::seams::measure(&patterns, &seam_sides, k);
    let mut summary = Summary::of(
        &figures,
        &seams,
        &loaded.whole,
        units,
        params.refine.edge_max_target,
        params.refine.seam_tolerance,
    );
    let unusable: Vec<String> = figures
        .iter()
        .filter(|f| f.unusable)
        .map(|f| {
            let p99 = f.distortion.map_or(f64::NAN, |d| d.edge_p99);
            format!("{} (edge_p99 {p99:.3})", f.id)
        })
        .collect();
    if !unusable.is_empty() {
        summary.warnings.push(format!(
            "{} of {} pieces are unusable, over [refine] unusable_edge_p99 = {}: {}; refinement could not split them within max_segments + extra_segments, so the job is defective",
            unusable.len(),
            figures.len(),
            params.refine.unusable_edge_p99,
            unusable.join(", ")
        ));
    }
    let worst_seam = seams
        .iter()
        .max_by(|a, b| a.mismatch.total_cmp(&b.mismatch));
    if let Some(worst) = worst_seam.filter(|_| summary.seams_over_tolerance > 0) {
        summary.warnings.push(format!(
            "{} of {} seams and darts differ from their 3D length by more than seam_tolerance ({:.2} %), so the job is not `target`: worst {:.2} % ({:?} of pieces {:?}, {:.1} mm)",
            summary.seams_over_tolerance,
            seams.len(),
            100.0 * params.refine.seam_tolerance,
            100.0 * worst.mismatch,
            worst.kind,
            worst.pieces,
            worst.length_3d
        ));
    }
    if surface.folded_triangles > 0 {
        summary.warnings.push(format!(
            "the mid-surface folds over on {} triangles: the sheet ({} mm) is thicker than twice the scan's radius of curvature there",
            surface.folded_triangles, surface.thickness_mm
        ));
    }
    for w in &summary.warnings {
        tracing::warn!(file = %input.display(), "{w}");
    }

    let job = input
        .file_stem()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let written = export::write_segments(
        job_dir,
        &plan.segments,
        &patterns,
        &export::CutFiles {
            seams: &seam_sides,
            params: &params.pattern,
            job: &job,
            scale: export::colour::Scale {
                target: params.refine.edge_max_target,
            },
        },
        k,
    )
    .map_err(stage(Stage::Write))?;
    timings.lap(Stage::Write);
    // the cut lines (seam allowance included) are what is nested
    let pieces = export::nest::pieces_of(&written.pieces);
    let nest = nest::Outcome::of(&pieces, &params.nest);
    if let nest::Outcome::Refused { message, .. } = &nest {
        tracing::warn!(file = %input.display(), stage = "nest", "not nested: {message}");
    }
    if let nest::Outcome::Nested(n) = &nest {
        if let Some(why) = &n.fallback {
            tracing::warn!(file = %input.display(), stage = "nest", "nested on shelves: {why}");
        }
        export::nest::write_nest(job_dir, &pieces, n).map_err(stage(Stage::Nest))?;
    }
    timings.lap(Stage::Nest);
    let whole = loaded.whole.in_mm(k);
    let cuts: Vec<_> = plan.cuts.iter().map(|c| c.in_mm(k)).collect();
    let wall_ms = timings.total();
    let mut timings_ms = timings.ms.clone();
    timings_ms.insert("total".into(), wall_ms);
    for (stage, ms) in [(Stage::Cut, plan.cut_ms), (Stage::Flatten, plan.flatten_ms)] {
        timings_ms.insert(format!("{stage}_cpu"), ms);
    }
    let report = Report {
        flatcut_version: env!("CARGO_PKG_VERSION"),
        input: InputInfo {
            file: input
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            sha256,
            bytes: loaded.whole.read.bytes,
        },
        summary: &summary,
        whole: WholeReport {
            whole: &whole,
            sum_omega: feats.sum_omega,
            flv: feats.flv,
            angle_defect_sum: feats.angle_defect_sum,
        },
        features: FeatureReport {
            eps: feats.eps,
            rule: &feats.rule,
            counts: feats.counts,
        },
        surface: &surface,
        cuts: &cuts,
        seams: &seams,
        refused_cuts: plan.refused.iter().map(RefusalRecord::of).collect(),
        pattern: PatternReport {
            params: &params.pattern,
            notches: written.notches,
        },
        segments: written
            .files
            .into_iter()
            .zip(&patterns)
            .map(|(files, p)| p.report(files, &params.refine, k))
            .collect(),
        nest: &nest,
        components: &loaded.components,
        timings_ms: &timings_ms,
        compute: Compute {
            threads: rayon::current_num_threads(),
            flatten_threads: plan.flatten_threads.count_ones(),
        },
        params,
    };
    export::write_report(job_dir, &report).map_err(stage(Stage::Write))?;
    Ok(JobSummary {
        triangles: loaded.mesh.triangle_count(),
        segments: plan.segments.len(),
        timings_ms,
        wall_ms,
        summary,
    })
}

/// Stage timings in wall-clock milliseconds, each logged as it ends; the
/// laps add up to the job's wall time.
struct Timings<'a> {
    input: &'a Path,
    start: Instant,
    clock: Instant,
    ms: BTreeMap<String, f64>,
}

impl<'a> Timings<'a> {
    fn new(input: &'a Path) -> Self {
        let now = Instant::now();
        Self {
            input,
            start: now,
            clock: now,
            ms: BTreeMap::new(),
        }
    }

    /// Ends the lap of `stage`.
    fn lap(&mut self, stage: Stage) {
        let ms = self.clock.elapsed().as_secs_f64() * 1e3;
        self.clock = Instant::now();
        self.record(stage, ms);
    }

    /// Ends a lap shared by stages that ran interleaved, splitting it in
    /// proportion to their `cpu` times.
    fn split_lap(&mut self, cpu: [(Stage, f64); 2]) {
        let ms = self.clock.elapsed().as_secs_f64() * 1e3;
        self.clock = Instant::now();
        let sum: f64 = cpu.iter().map(|c| c.1).sum();
        for (stage, c) in cpu {
            let share = if sum > 0.0 { c / sum } else { 0.5 };
            self.record(stage, ms * share);
        }
    }

    fn record(&mut self, stage: Stage, ms: f64) {
        info!(file = %self.input.display(), stage = %stage, ms, "stage done");
        *self.ms.entry(stage.to_string()).or_default() += ms;
    }

    /// Wall time since the job started.
    fn total(&self) -> f64 {
        self.start.elapsed().as_secs_f64() * 1e3
    }
}
