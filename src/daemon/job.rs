//! One attempt of one job, run on its own thread in a job slot ([`Slots`],
//! its parallel work on the slot's rayon pool):
//! journal the attempt and the input's sha256, apply the duplicate policy,
//! run the pipeline into a hidden build folder, write its manifest, then
//! publish or fail. A job whose journal is already past the pipeline
//! (publishing, published, failing: an earlier attempt or run stopped
//! there) is resumed at that step instead, so nothing is built or
//! published twice.
//!
//! The attempt shares a [`Gate`] with the task that waits for it. When the
//! time limit passes first, the waiter closes the gate: the attempt's result
//! is then discarded when it finally arrives (its build folder removed) and
//! the waiter decides what happens to the file. A thread cannot be killed, so
//! an overrunning attempt keeps its worker until it returns.
use std::fs;
use std::io;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};
use std::time::Instant;

use super::build::Build;
use super::fault::Faults;
use super::journal::{FailureRecord, JobDir, Journal, Step, now_rfc3339};
use super::manifest;
use super::outputs::{self, Folders};
use crate::config::{Config, Duplicates};
use crate::pipeline;
use crate::report::Verdict;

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
    /// Published to this job folder (`summary` when this attempt ran the
    /// pipeline, `None` when it finished publishing an earlier run's);
    /// `bytes`: the input's size.
    Done {
        dest: PathBuf,
        summary: Option<Box<pipeline::JobSummary>>,
        bytes: u64,
    },
    /// Moved to `failed/` with its error file (`verdict` when the pipeline
    /// ran and its verdict was below `jobs.accept`).
    Failed {
        reason: String,
        stage: Option<String>,
        verdict: Option<Verdict>,
    },
    /// Same content as an earlier input; not processed (duplicate policy `skip`).
    Skipped { duplicate_of: String },
    /// Could not finish for a reason outside the input (a full disk, an
    /// outbox that cannot be written): not counted as an attempt; the job
    /// stays in processing, its journal at the step reached, and is retried
    /// later from there.
    Retry { reason: String, trouble: Trouble },
    /// The waiter gave up on this attempt (time limit); nothing was moved.
    Abandoned,
}

/// What kind of service problem stopped a job, for `status.json`'s `degraded`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trouble {
    /// ENOSPC, EDQUOT.
    DiskFull,
    /// EROFS, EACCES, EPERM, or a folder gone (ENOENT).
    NotWritable,
    Other,
    /// The inbox cannot be listed (gone and not made again, unreadable,
    /// or not a folder): no file is taken until it can.
    InboxUnlisted,
}

impl Trouble {
    pub fn of(e: &io::Error) -> Self {
        use rustix::io::Errno;
        match Errno::from_io_error(e) {
            Some(Errno::NOSPC | Errno::DQUOT) => Trouble::DiskFull,
            Some(Errno::ROFS | Errno::ACCESS | Errno::PERM | Errno::NOENT) => Trouble::NotWritable,
            _ => Trouble::Other,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Trouble::DiskFull => "disk full",
            Trouble::NotWritable => "a folder cannot be written",
            Trouble::Other => "cannot move files",
            Trouble::InboxUnlisted => "the inbox cannot be listed",
        }
    }
}

/// A service problem as an [`Outcome`].
fn retry(what: &str, e: &io::Error) -> Outcome {
    Outcome::Retry {
        reason: format!("{what}: {e}"),
        trouble: Trouble::of(e),
    }
}

const RUNNING: u8 = 0;
const FINISHING: u8 = 1;
const ABANDONED: u8 = 2;

/// What an attempt is doing, for `status.json` (indices into `STAGES`).
const STAGES: [&str; 4] = ["starting", "pipeline", "publishing", "failing"];
const PIPELINE: u8 = 1;
const PUBLISHING: u8 = 2;
const FAILING: u8 = 3;

/// What an attempt shares with the task that waits for it: who decides,
/// once, whether its result is used (the attempt got to finish) or
/// discarded (the waiter abandoned it); and the attempt's stage.
#[derive(Default)]
pub struct Gate {
    state: AtomicU8,
    stage: AtomicU8,
}

impl Gate {
    /// The attempt claims the right to publish; false when abandoned.
    fn finish(&self) -> bool {
        self.state
            .compare_exchange(RUNNING, FINISHING, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }

    /// The waiter abandons the attempt; false when it is already finishing.
    pub fn abandon(&self) -> bool {
        self.state
            .compare_exchange(RUNNING, ABANDONED, Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }

    fn set_stage(&self, stage: u8) {
        self.stage.store(stage, Ordering::Relaxed);
    }

    /// The attempt's stage: one of `starting`, `pipeline`, `publishing`, `failing`.
    pub fn stage(&self) -> &'static str {
        STAGES[usize::from(self.stage.load(Ordering::Relaxed)).min(STAGES.len() - 1)]
    }
}

/// Why an input cannot be worked on at all (it fails at once).
#[derive(Debug, thiserror::Error)]
enum Unworkable {
    #[error("not a regular file: {0}; refused")]
    NotRegular(&'static str),
    #[error("{file}: cannot read: {error}")]
    Unreadable { file: String, error: io::Error },
    /// Over `[mesh] max_bytes`: refused before it is hashed (the reader's
    /// refusal, which a sparse file of 64 GiB reached after minutes).
    #[error("{file}: file size in bytes is {bytes}, over the configured limit of {limit}")]
    TooLarge {
        file: String,
        bytes: u64,
        limit: u64,
    },
}

/// Marks the start of an attempt in the journal (attempts + 1, sha256 on the
/// first one). `Ok(Err(why))` when the input itself cannot be worked on.
fn begin(
    job: &JobDir,
    mut journal: Journal,
    max_bytes: u64,
) -> io::Result<Result<Journal, Unworkable>> {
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
        return Ok(Err(Unworkable::NotRegular(what)));
    }
    if meta.len() > max_bytes {
        return Ok(Err(Unworkable::TooLarge {
            file: job.name.clone(),
            bytes: meta.len(),
            limit: max_bytes,
        }));
    }
    if journal.sha256.is_none() {
        match crate::fsutil::sha256_file(&job.input()) {
            Ok(sha) => journal.sha256 = Some(sha),
            Err(error) => {
                return Ok(Err(Unworkable::Unreadable {
                    file: job.name.clone(),
                    error,
                }));
            }
        }
        journal.bytes = Some(meta.len());
    }
    journal.attempts += 1;
    journal.step = Step::Running;
    job.save(&journal)?;
    Ok(Ok(journal))
}

/// An attempt stopped by a service problem does not count: the journal's
/// attempts go back down (best effort: a crash before counts it, as any).
fn uncounted(job: &JobDir, journal: &mut Journal, what: &str, e: &io::Error) -> Outcome {
    journal.attempts = journal.attempts.saturating_sub(1);
    let _ = job.save(journal);
    retry(what, e)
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
        Ok(_) => Outcome::Failed {
            reason,
            stage,
            verdict: None,
        },
        Err(e) => retry("cannot move the input to failed/", &e),
    }
}

/// Runs one attempt: resumes a job whose journal is past the pipeline
/// (publishing, published, failing), else runs the pipeline. Never panics
/// on a pipeline panic (caught and failed).
pub fn attempt(ctx: &JobContext, job: &JobDir, gate: &Gate) -> Outcome {
    let mut journal = match job.load() {
        Ok(j) => j,
        Err(e) => return retry("cannot read the journal", &e),
    };
    let folders = &ctx.folders;
    let bytes = journal.bytes.unwrap_or(0);
    let published = |dest: PathBuf| Outcome::Done {
        dest,
        summary: None,
        bytes,
    };
    match journal.step.clone() {
        Step::Publishing { built, dest } => match publishing(ctx, job, &built, &dest) {
            None => run(ctx, job, gate, journal),
            Some(_) if !gate.finish() => Outcome::Abandoned,
            Some(Resume::Published) => {
                match outputs::finish_success(folders, &ctx.config, job, &mut journal, &dest) {
                    Ok(()) => published(dest),
                    Err(e) => retry("cannot archive the input", &e),
                }
            }
            Some(Resume::Built(build)) => {
                match outputs::publish(folders, &ctx.config, job, &mut journal, &build) {
                    Ok(dest) => published(dest),
                    Err(e) => retry("cannot publish the job folder", &e),
                }
            }
        },
        Step::Published { .. } | Step::Failing { .. } if !gate.finish() => Outcome::Abandoned,
        Step::Published { dest, .. } => {
            match outputs::finish_success(folders, &ctx.config, job, &mut journal, &dest) {
                Ok(()) => published(dest),
                Err(e) => retry("cannot archive the input", &e),
            }
        }
        Step::Failing { record, .. } => {
            match outputs::fail(folders, job, &mut journal, record.clone()) {
                Ok(_) => Outcome::Failed {
                    reason: record.reason,
                    stage: record.stage,
                    verdict: None,
                },
                Err(e) => retry("cannot move the input to failed/", &e),
            }
        }
        _ => run(ctx, job, gate, journal),
    }
}

/// Where a job journalled as publishing stands.
enum Resume {
    /// Its folder is at the journal's `dest` (the rename happened).
    Published,
    /// Its build folder is complete: to be published.
    Built(Build),
}

/// Looks at a publish an earlier attempt began: the job folder already at
/// `dest` (its manifest names this job), or the complete build folder
/// `built`. `None` when neither is complete: the job is built again (an
/// incomplete folder is never published) and its build folder removed.
fn publishing(ctx: &JobContext, job: &JobDir, built: &Path, dest: &Path) -> Option<Resume> {
    if manifest::check(dest, &job.id).is_ok() {
        return Some(Resume::Published);
    }
    let build = built
        .file_name()
        .and_then(|n| Build::open(&ctx.folders.outbox, &n.to_string_lossy()).ok());
    let why = match build.as_ref().map(|b| manifest::check(b.dir(), &job.id)) {
        Some(Ok(())) => return build.map(Resume::Built),
        Some(Err(why)) => why.to_string(),
        None => "no build folder".to_owned(),
    };
    tracing::warn!(job = %job.id, file = %job.name, stage = "publish", built = %built.display(),
        why, "the build folder is not complete: the job is built again");
    if let Some(b) = build {
        b.remove();
    }
    None
}

/// Runs the pipeline into a new build folder and publishes it (or fails
/// the input).
fn run(ctx: &JobContext, job: &JobDir, gate: &Gate, journal: Journal) -> Outcome {
    let mut journal = match begin(job, journal, ctx.params.read.max_bytes) {
        Ok(Ok(j)) => j,
        Ok(Err(refused)) => {
            let mut j = match job.load() {
                Ok(j) => j,
                Err(e) => return retry("cannot read the journal", &e),
            };
            // (the size refusal is the reader's, at the load stage as in
            // `flatcut segment`)
            let stage = matches!(refused, Unworkable::TooLarge { .. }).then(|| "load".to_owned());
            return if gate.finish() {
                fail(ctx, job, &mut j, refused.to_string(), stage)
            } else {
                Outcome::Abandoned
            };
        }
        Err(e) => return retry("cannot start the job", &e),
    };
    if let Some(skipped) = duplicate(ctx, job, gate, &mut journal) {
        return skipped;
    }

    let name = Folders::build_name(&job.id, journal.attempts);
    let build = match Build::create(&ctx.folders.outbox, &name) {
        Ok(b) => b,
        Err(e) => return uncounted(job, &mut journal, "cannot create the build folder", &e),
    };
    let start = Instant::now();
    let input = job.input();
    gate.set_stage(PIPELINE);
    let result = catch_unwind(AssertUnwindSafe(|| {
        ctx.faults.apply(&job.name);
        pipeline::run(&input, &ctx.params, build.dir())
    }));
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if !gate.finish() {
        build.remove();
        tracing::warn!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "discarded",
            "an attempt that overran its time limit returned; its result is discarded");
        return Outcome::Abandoned;
    }
    gate.set_stage(if matches!(result, Ok(Ok(_))) {
        PUBLISHING
    } else {
        FAILING
    });
    match result {
        Ok(Ok(summary)) if !ctx.config.jobs.accept.admits(summary.summary.verdict) => {
            below_accept(ctx, job, &mut journal, build, &summary.summary)
        }
        Ok(Ok(summary)) => publish_new(ctx, job, &mut journal, build, summary),
        Ok(Err(job_error)) => {
            // Name the input as dropped, not its place in processing/, and
            // a file of the job folder by the build folder's name.
            let reason = build
                .shown(&job_error.to_string())
                .replace(&input.display().to_string(), &job.name);
            // (an output that cannot be written, the job folder's files
            // or the nest's written after them: the outbox removed while
            // the job ran sent a good input to failed/ from the nest stage)
            if let crate::error::Error::Output { file, source } = &job_error.error
                && Trouble::of(source) != Trouble::Other
            {
                let what = format!("cannot write {}", build.shown(&file.display().to_string()));
                build.remove();
                return uncounted(job, &mut journal, &what, source);
            }
            build.remove();
            fail(
                ctx,
                job,
                &mut journal,
                reason,
                Some(job_error.stage.to_string()),
            )
        }
        Err(panic) => {
            build.remove();
            let reason = format!("the job panicked: {}", panic_message(&*panic));
            fail(ctx, job, &mut journal, reason, None)
        }
    }
}

/// Publishes the folder this attempt built: its manifest written, then
/// renamed into place (see [`outputs::publish`]).
fn publish_new(
    ctx: &JobContext,
    job: &JobDir,
    journal: &mut Journal,
    build: Build,
    summary: pipeline::JobSummary,
) -> Outcome {
    if let Err(e) = manifest::write(build.dir(), &job.id) {
        build.remove();
        return uncounted(job, journal, "cannot write the manifest", &e);
    }
    match outputs::publish(&ctx.folders, &ctx.config, job, journal, &build) {
        Ok(dest) => Outcome::Done {
            dest,
            summary: Some(Box::new(summary)),
            bytes: journal.bytes.unwrap_or(0),
        },
        // Journalled at publishing or published: a retry resumes there.
        Err(e) if !matches!(journal.step, Step::Running) => {
            retry("cannot publish the job folder", &e)
        }
        Err(e) => {
            build.remove();
            uncounted(job, journal, "cannot publish the job folder", &e)
        }
    }
}

/// The duplicate policy: an input with the same content as an earlier one
/// is logged, and with `jobs.duplicates = "skip"` archived unprocessed (the
/// outcome returned); `None` when the attempt goes on.
fn duplicate(
    ctx: &JobContext,
    job: &JobDir,
    gate: &Gate,
    journal: &mut Journal,
) -> Option<Outcome> {
    let sha = journal.sha256.clone().unwrap_or_default();
    let earlier = outputs::seen(&ctx.folders, &sha)?;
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
                return Some(Outcome::Abandoned);
            }
            Some(
                match outputs::finish_input(&ctx.folders, &ctx.config, job, journal) {
                    Ok(()) => Outcome::Skipped { duplicate_of: of },
                    Err(e) => retry("cannot archive the input", &e),
                },
            )
        }
        Duplicates::Reprocess => {
            tracing::info!(job = %job.id, file = %job.name, stage = "claim", outcome = "duplicate",
                duplicate_of = %of, "same content as an earlier input: processing it again (jobs.duplicates = \"reprocess\")");
            None
        }
    }
}

/// The message of a caught panic.
fn panic_message(panic: &(dyn std::any::Any + Send)) -> &str {
    panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)")
}

/// A job whose verdict is below `jobs.accept`: not published; its report
/// is kept in the job's folder (so a retry after a crash still has it) and
/// goes to `failed/` beside the input, before the error file.
fn below_accept(
    ctx: &JobContext,
    job: &JobDir,
    journal: &mut Journal,
    build: Build,
    summary: &crate::report::Summary,
) -> Outcome {
    let kept = fs::copy(
        build.dir().join("report.json"),
        job.dir.join(outputs::KEPT_REPORT),
    );
    build.remove();
    if let Err(e) = kept {
        return uncounted(job, journal, "cannot keep the report", &e);
    }
    let reason = format!(
        "verdict {} is below jobs.accept = {}: worst edge_max {:.4} (piece {}), {} flipped, {} overlaps, {} of {} pieces within the target; the report is beside this file",
        summary.verdict,
        ctx.config.jobs.accept,
        summary.worst_edge_max,
        summary
            .worst_piece
            .map_or("-".to_owned(), |p| p.to_string()),
        summary.flipped,
        summary.overlaps,
        summary.pieces_in_target,
        summary.pieces,
    );
    match fail(ctx, job, journal, reason, Some("verdict".into())) {
        Outcome::Failed { reason, stage, .. } => Outcome::Failed {
            reason,
            stage,
            verdict: Some(summary.verdict),
        },
        other => other,
    }
}

/// The job slots: one compute pool (`jobs.threads` threads) per slot, so
/// a job's parallel work runs on its own slot's threads only. In one pool
/// shared by all jobs, a thread waiting in a `join` of one job steals any
/// queued work, a whole other job included, and that job's time then
/// counts in the first one's limit; and with `jobs.workers = 1` a pool of
/// one thread left a job no parallelism at all.
pub struct Slots {
    pools: Vec<Arc<rayon::ThreadPool>>,
    free: Arc<std::sync::Mutex<Vec<usize>>>,
}

impl Slots {
    pub fn new(slots: usize, threads: usize) -> Result<Self, rayon::ThreadPoolBuildError> {
        let pools = (0..slots)
            .map(|s| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(move |i| format!("flatcut-{s}-{i}"))
                    .build()
                    .map(Arc::new)
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            pools,
            free: Arc::new(std::sync::Mutex::new((0..slots).rev().collect())),
        })
    }

    /// How many slots there are (`jobs.workers`).
    pub fn count(&self) -> usize {
        self.pools.len()
    }

    /// A free slot, taken until the attempt that runs in it returns.
    fn take(&self) -> Option<usize> {
        self.free.lock().ok()?.pop()
    }
}

impl Slots {
    /// Runs `work` on its own thread in a free slot, its parallel work on
    /// the slot's pool, answering on a oneshot channel (the tokio side
    /// awaits it without blocking the runtime); `None` when no slot is
    /// free. The slot is freed when `work` returns.
    pub fn run<T: Send + 'static>(
        &self,
        work: impl FnOnce() -> T + Send + 'static,
    ) -> Option<tokio::sync::oneshot::Receiver<T>> {
        let slot = self.take()?;
        let (pool, free) = (self.pools[slot].clone(), self.free.clone());
        let release = move || {
            if let Ok(mut f) = free.lock() {
                f.push(slot);
            }
        };
        let (tx, rx) = tokio::sync::oneshot::channel();
        let thread = std::thread::Builder::new()
            .name(format!("flatcut-job-{slot}"))
            .spawn({
                let release = release.clone();
                move || {
                    let answer = pool.install(work);
                    release();
                    let _ = tx.send(answer);
                }
            });
        if let Err(e) = thread {
            // The closure (and the sender) is dropped: the waiter sees a lost job.
            tracing::error!(error = %e, "cannot start a job thread");
            release();
        }
        Some(rx)
    }
}

/// Runs `attempt` in a free job slot ([`Slots::run`]); `None` when no slot
/// is free. `overrunning` is decremented when an abandoned attempt finally
/// returns.
pub fn spawn(
    slots: &Slots,
    ctx: Arc<JobContext>,
    job: JobDir,
    gate: Arc<Gate>,
    overrunning: Arc<AtomicUsize>,
) -> Option<tokio::sync::oneshot::Receiver<Outcome>> {
    slots.run(move || {
        // The pipeline's own events carry the job and file through this span.
        let span = tracing::info_span!("job", job = %job.id, file = %job.name);
        let outcome = span.in_scope(|| attempt(&ctx, &job, &gate));
        if matches!(outcome, Outcome::Abandoned) {
            // The waiter counted this attempt as overrunning; its slot is free again.
            overrunning.fetch_sub(1, Ordering::AcqRel);
        }
        outcome
    })
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::time::{Duration, Instant};

    use rayon::prelude::*;

    use super::Slots;

    /// `n` parallel tasks sleeping `ms` each; the names of the threads they ran on.
    fn parallel_tasks(n: usize, ms: u64) -> Vec<String> {
        (0..n)
            .into_par_iter()
            .map(|_| {
                std::thread::sleep(Duration::from_millis(ms));
                std::thread::current().name().unwrap_or("?").to_owned()
            })
            .collect()
    }

    /// The pools (`flatcut-<slot>`) that thread names `flatcut-<slot>-<i>` belong to.
    fn pools(names: &[String]) -> BTreeSet<&str> {
        names
            .iter()
            .map(|n| n.rsplit_once('-').map_or(n.as_str(), |(pool, _)| pool))
            .collect()
    }

    #[test]
    fn a_slot_runs_only_its_own_jobs_work_so_a_job_is_timed_by_its_own() {
        let slots = Slots::new(2, 2).unwrap();
        // A heavy job: 8 tasks of 300 ms on its slot's 2 threads.
        let heavy = slots.run(|| parallel_tasks(8, 300)).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        // A light one meanwhile: 4 tasks of 20 ms, split in joins whose
        // other half its second thread steals. Waiting for that half, a
        // thread of a pool shared with the heavy job would take one of the
        // heavy job's 300 ms tasks.
        let light = slots
            .run(|| {
                let start = Instant::now();
                (parallel_tasks(4, 20), start.elapsed())
            })
            .unwrap();
        let (light_threads, light_time) = light.blocking_recv().unwrap();
        let heavy_threads = heavy.blocking_recv().unwrap();
        let (light_pools, heavy_pools) = (pools(&light_threads), pools(&heavy_threads));
        assert_eq!(light_pools.len(), 1, "{light_threads:?}");
        assert_eq!(heavy_pools.len(), 1, "{heavy_threads:?}");
        assert_ne!(light_pools, heavy_pools, "both jobs ran on one pool");
        assert!(
            light_time < Duration::from_millis(250),
            "the light job took {light_time:?}: more than its own 2 × 20 ms"
        );
    }
}
