//! One attempt of one job, run on a worker thread of the rayon pool:
//! journal the attempt and the input's sha256, apply the duplicate policy,
//! run the pipeline into a hidden build folder, then publish or fail.
//!
//! The attempt shares a [`Gate`] with the task that waits for it. When the
//! time limit passes first, the waiter closes the gate: the attempt's result
//! is then discarded when it finally arrives (its build folder removed) and
//! the waiter decides what happens to the file. A thread cannot be killed, so
//! an overrunning attempt keeps its worker until it returns.
use std::fs;
use std::io;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};
use std::time::Instant;

use super::fault::Faults;
use super::journal::{FailureRecord, JobDir, Journal, Step, now_rfc3339};
use super::outputs::{self, Folders};
use crate::config::{Config, Duplicates};
use crate::pipeline;

/// Everything an attempt needs, shared by all attempts until a reload.
pub struct JobContext {
    pub config: Config,
    pub params: pipeline::JobParams,
    pub folders: Folders,
    pub faults: Faults,
}

impl JobContext {
    pub fn new(config: Config, faults: Faults) -> Self {
        Self {
            params: config.job_params(),
            folders: Folders::new(&config),
            config,
            faults,
        }
    }
}

/// How an attempt ended.
#[derive(Debug)]
pub enum Outcome {
    /// Published to this job folder.
    Done {
        dest: PathBuf,
        triangles: usize,
        segments: usize,
    },
    /// Moved to `failed/` with its error file.
    Failed {
        reason: String,
        stage: Option<String>,
    },
    /// Same content as an earlier input; not processed (duplicate policy `skip`).
    Skipped { duplicate_of: String },
    /// Could not finish for a reason outside the input (e.g. a full disk):
    /// the job stays in processing, to be retried while attempts remain.
    Retry { reason: String },
    /// The waiter gave up on this attempt (time limit); nothing was moved.
    Abandoned,
}

const RUNNING: u8 = 0;
const FINISHING: u8 = 1;
const ABANDONED: u8 = 2;

/// Decides, once, whether an attempt's result is used (the attempt got to
/// finish) or discarded (the waiter abandoned it).
#[derive(Default)]
pub struct Gate(AtomicU8);

impl Gate {
    /// The attempt claims the right to publish; false when abandoned.
    fn finish(&self) -> bool {
        self.0
            .compare_exchange(RUNNING, FINISHING, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }

    /// The waiter abandons the attempt; false when it is already finishing.
    pub fn abandon(&self) -> bool {
        self.0
            .compare_exchange(RUNNING, ABANDONED, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }
}

/// Marks the start of an attempt in the journal (attempts + 1, sha256 on the
/// first one). Returns the journal, or why the input cannot be worked on.
fn begin(job: &JobDir) -> io::Result<Result<Journal, String>> {
    let mut journal = job.load()?;
    let meta = fs::symlink_metadata(job.input())?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_symlink() {
            "a symbolic link"
        } else if kind.is_dir() {
            "a folder"
        } else {
            "a special file (FIFO, socket or device)"
        };
        return Ok(Err(format!("not a regular file: {what}; refused")));
    }
    if journal.sha256.is_none() {
        journal.sha256 = Some(crate::fsutil::sha256_file(&job.input())?);
        journal.bytes = Some(meta.len());
    }
    journal.attempts += 1;
    journal.step = Step::Running;
    job.save(&journal)?;
    Ok(Ok(journal))
}

/// A failure record for `journal`'s job.
pub fn record(
    job: &JobDir,
    journal: &Journal,
    reason: String,
    stage: Option<String>,
) -> FailureRecord {
    FailureRecord {
        file: job.name.clone(),
        job: job.id.clone(),
        reason,
        stage,
        attempts: journal.attempts,
        sha256: journal.sha256.clone(),
        time: now_rfc3339(),
        flatcut_version: env!("CARGO_PKG_VERSION").to_owned(),
    }
}

/// Fails the job into `failed/`, as an [`Outcome`].
pub fn fail(
    ctx: &JobContext,
    job: &JobDir,
    journal: &mut Journal,
    reason: String,
    stage: Option<String>,
) -> Outcome {
    let rec = record(job, journal, reason.clone(), stage.clone());
    match outputs::fail(&ctx.folders, job, journal, rec) {
        Ok(_) => Outcome::Failed { reason, stage },
        Err(e) => Outcome::Retry {
            reason: format!("cannot move the input to failed/: {e}"),
        },
    }
}

/// Runs one attempt. Never panics on a pipeline panic (caught and failed).
pub fn attempt(ctx: &JobContext, job: &JobDir, gate: &Gate) -> Outcome {
    let mut journal = match begin(job) {
        Ok(Ok(j)) => j,
        Ok(Err(refused)) => {
            let mut j = match job.load() {
                Ok(j) => j,
                Err(e) => {
                    return Outcome::Retry {
                        reason: format!("journal: {e}"),
                    };
                }
            };
            return if gate.finish() {
                fail(ctx, job, &mut j, refused, None)
            } else {
                Outcome::Abandoned
            };
        }
        Err(e) => {
            return Outcome::Retry {
                reason: format!("cannot start the job: {e}"),
            };
        }
    };
    let sha = journal.sha256.clone().unwrap_or_default();
    if let Some(earlier) = outputs::seen(&ctx.folders, &sha) {
        let of = format!(
            "{} (job {}, {})",
            earlier.file,
            earlier.job,
            earlier.outbox.display()
        );
        match ctx.config.jobs.duplicates {
            Duplicates::Skip => {
                tracing::info!(job = %job.id, file = %job.name, stage = "claim", outcome = "duplicate",
                    duplicate_of = %of, "same content as an earlier input: skipped (jobs.duplicates = \"skip\")");
                if !gate.finish() {
                    return Outcome::Abandoned;
                }
                return match outputs::finish_input(&ctx.folders, &ctx.config, job) {
                    Ok(()) => Outcome::Skipped { duplicate_of: of },
                    Err(e) => Outcome::Retry {
                        reason: format!("cannot archive the input: {e}"),
                    },
                };
            }
            Duplicates::Reprocess => {
                tracing::info!(job = %job.id, file = %job.name, stage = "claim", outcome = "duplicate",
                    duplicate_of = %of, "same content as an earlier input: processing it again (jobs.duplicates = \"reprocess\")");
            }
        }
    }

    let built = ctx.folders.build_dir(&job.id, journal.attempts);
    let _ = fs::remove_dir_all(&built);
    if let Err(e) = fs::create_dir(&built) {
        return Outcome::Retry {
            reason: format!("cannot create {}: {e}", built.display()),
        };
    }
    let start = Instant::now();
    let input = job.input();
    let result = catch_unwind(AssertUnwindSafe(|| {
        ctx.faults.apply(&job.name);
        pipeline::run(&input, &ctx.params, &built)
    }));
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if !gate.finish() {
        let _ = fs::remove_dir_all(&built);
        tracing::warn!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "discarded",
            "an attempt that overran its time limit returned; its result is discarded");
        return Outcome::Abandoned;
    }
    match result {
        Ok(Ok(summary)) => {
            match outputs::publish(&ctx.folders, &ctx.config, job, &mut journal, &built) {
                Ok(dest) => Outcome::Done {
                    dest,
                    triangles: summary.triangles,
                    segments: summary.segments,
                },
                Err(e) => {
                    let _ = fs::remove_dir_all(&built);
                    Outcome::Retry {
                        reason: format!("cannot publish the job folder: {e}"),
                    }
                }
            }
        }
        Ok(Err(job_error)) => {
            let _ = fs::remove_dir_all(&built);
            // Name the input as dropped, not its place in processing/.
            let reason = job_error
                .to_string()
                .replace(&input.display().to_string(), &job.name);
            fail(
                ctx,
                job,
                &mut journal,
                reason,
                Some(job_error.stage.to_string()),
            )
        }
        Err(panic) => {
            let _ = fs::remove_dir_all(&built);
            let msg = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            fail(
                ctx,
                job,
                &mut journal,
                format!("the job panicked: {msg}"),
                None,
            )
        }
    }
}

/// Runs `attempt` on `pool`, answering on a oneshot channel (the tokio side
/// awaits it without blocking the runtime). `overrunning` is decremented
/// when an abandoned attempt finally returns.
pub fn spawn(
    pool: &rayon::ThreadPool,
    ctx: Arc<JobContext>,
    job: JobDir,
    gate: Arc<Gate>,
    overrunning: Arc<AtomicUsize>,
) -> tokio::sync::oneshot::Receiver<Outcome> {
    let (tx, rx) = tokio::sync::oneshot::channel();
    pool.spawn(move || {
        // The pipeline's own events carry the job and file through this span.
        let span = tracing::info_span!("job", job = %job.id, file = %job.name);
        let outcome = span.in_scope(|| attempt(&ctx, &job, &gate));
        if matches!(outcome, Outcome::Abandoned) {
            // The waiter counted this attempt as overrunning; its worker is free again.
            overrunning.fetch_sub(1, Ordering::AcqRel);
        }
        let _ = tx.send(outcome);
    });
    rx
}
