//! The supervisor: one tokio task that owns all of the service's state and
//! reacts to watcher hints, job completions, timers and signals. Jobs run on
//! the rayon pool; each has a small tokio task that awaits its result under
//! the time limit and reports back here.
//!
//! Order of a start: recover `state/processing/`, start the watcher, list
//! the inbox, and only then tell systemd READY.
use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::mpsc;
use tokio::time::sleep_until;

use super::Error;
use super::fault::Faults;
use super::inbox::Tracker;
use super::job::{self, Gate, JobContext, Outcome};
use super::journal::{self, JobDir, JobIds, Step, now_rfc3339};
use super::logging::FilterHandle;
use super::outputs;
use super::status::{LastSuccess, Status};
use super::systemd::{self, Watchdog};
use super::watcher::{self, Hint};
use crate::config::Config;

/// Minimum time between two rewrites of status.json.
const STATUS_EVERY: Duration = Duration::from_millis(200);

/// How a job's waiter saw it end.
enum Completion {
    Outcome(Outcome),
    /// The time limit passed; the attempt was abandoned.
    TimedOut,
    /// The worker dropped its answer (a bug outside the caught pipeline call).
    Lost,
}

struct Finished {
    job: JobDir,
    completion: Completion,
}

struct Running {
    started: Instant,
    gate: Arc<Gate>,
}

pub struct Supervisor {
    config: Config,
    config_path: PathBuf,
    ctx: Arc<JobContext>,
    faults: Faults,
    filter: FilterHandle,
    pool: rayon::ThreadPool,
    workers: usize,
    ids: JobIds,
    tracker: Tracker,
    ready: VecDeque<(JobDir, Instant)>,
    running: HashMap<String, Running>,
    /// Attempts per job that ended in `Outcome::Retry` or a timeout, in this process.
    retries: HashMap<String, u32>,
    /// Abandoned attempts still holding a worker.
    overrunning: Arc<AtomicUsize>,
    done_tx: mpsc::UnboundedSender<Finished>,
    done_rx: mpsc::UnboundedReceiver<Finished>,
    status: Status,
    status_dirty: bool,
    status_written: Instant,
    settled_left: usize,
    inbox_oldest: Option<Duration>,
    next_settle: Option<Instant>,
    next_rescan: Instant,
    stopping: Option<Instant>,
    watchdog: Watchdog,
}

impl Supervisor {
    pub fn new(
        config: Config,
        config_path: PathBuf,
        filter: FilterHandle,
        faults: Faults,
    ) -> Result<Self, Error> {
        let workers = config.jobs.worker_count();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(workers)
            .thread_name(|i| format!("flatcut-worker-{i}"))
            .build()
            .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        let (done_tx, done_rx) = mpsc::unbounded_channel();
        let now = now_rfc3339();
        Ok(Self {
            ctx: Arc::new(JobContext::new(config.clone(), faults.clone())),
            status: Status {
                version: env!("CARGO_PKG_VERSION"),
                pid: std::process::id(),
                started_at: now.clone(),
                updated_at: now,
                state: "starting",
                watcher: String::new(),
                workers,
                queue_depth: 0,
                in_flight: 0,
                overrunning: 0,
                done_total: 0,
                failed_total: 0,
                skipped_total: 0,
                oldest_waiting_s: 0.0,
                last_success: None,
                last_rescan: None,
            },
            next_rescan: Instant::now(),
            config,
            config_path,
            faults,
            filter,
            pool,
            workers,
            ids: JobIds::default(),
            tracker: Tracker::default(),
            ready: VecDeque::new(),
            running: HashMap::new(),
            retries: HashMap::new(),
            overrunning: Arc::new(AtomicUsize::new(0)),
            done_tx,
            done_rx,
            status_dirty: true,
            status_written: Instant::now(),
            settled_left: 0,
            inbox_oldest: None,
            next_settle: None,
            stopping: None,
            watchdog: Watchdog::from_env(),
        })
    }

    fn folders(&self) -> &outputs::Folders {
        &self.ctx.folders
    }

    /// Finishes or requeues whatever a previous run left in processing.
    fn recover(&mut self) -> Result<(), Error> {
        let processing = self.folders().processing.clone();
        let found = journal::list(&processing).map_err(|source| Error::Folder {
            path: processing.clone(),
            source,
        })?;
        let stale_builds: Vec<_> = std::fs::read_dir(&self.folders().outbox)
            .map(|r| r.filter_map(Result::ok).map(|e| e.path()).collect())
            .unwrap_or_default();
        for (job, mut journal) in found {
            let keep = match &journal.step {
                Step::Publishing { built, .. } => Some(built.clone()),
                _ => None,
            };
            let prefix = format!(".flatcut-{}-", job.id);
            for p in &stale_builds {
                let ours = p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with(&prefix));
                if ours && keep.as_ref() != Some(p) {
                    let _ = std::fs::remove_dir_all(p);
                }
            }
            self.recover_job(job, &mut journal);
        }
        Ok(())
    }

    fn recover_job(&mut self, job: JobDir, journal: &mut journal::Journal) {
        let ctx = self.ctx.clone();
        let (folders, config) = (&ctx.folders, &ctx.config);
        let max = config.jobs.max_attempts;
        let input_present = std::fs::symlink_metadata(job.input()).is_ok();
        let result = match journal.step.clone() {
            Step::Claimed | Step::Interrupted | Step::Running if !input_present => {
                tracing::warn!(job = %job.id, file = %job.name, stage = "recover", outcome = "gone",
                    "a job in processing has lost its input; its folder is removed");
                job.remove()
            }
            Step::Claimed | Step::Interrupted => {
                self.requeue(job, "requeued: claimed by a previous run, not finished");
                Ok(())
            }
            Step::Running if journal.attempts >= max => {
                let reason = format!(
                    "gave up after {} attempts: the service stopped (crash, kill or power loss) during each",
                    journal.attempts
                );
                self.fail_now(&job, journal, reason, "recover");
                Ok(())
            }
            Step::Running => {
                let note = format!(
                    "requeued after an unfinished attempt ({} of {max})",
                    journal.attempts
                );
                self.requeue(job, &note);
                Ok(())
            }
            Step::Publishing { built, dest } => {
                if built.is_dir() {
                    outputs::publish(folders, config, &job, journal, &built)
                        .map(|d| self.recovered_done(&job, &d))
                } else if dest.is_dir() {
                    outputs::finish_success(folders, config, &job, journal, &dest)
                        .map(|()| self.recovered_done(&job, &dest))
                } else {
                    self.requeue(job, "requeued: its job folder was lost while publishing");
                    Ok(())
                }
            }
            Step::Published { dest } => {
                outputs::finish_success(folders, config, &job, journal, &dest)
                    .map(|()| self.recovered_done(&job, &dest))
            }
            Step::Failing { dest, record } => {
                let r = if std::fs::symlink_metadata(&dest).is_ok() {
                    outputs::finish_failure(folders, &job, &dest, &record)
                } else {
                    outputs::fail(folders, &job, journal, record.clone()).map(|_| ())
                };
                if r.is_ok() {
                    self.status.failed_total += 1;
                }
                r
            }
        };
        if let Err(e) = result {
            tracing::error!(error = %e, stage = "recover", "cannot recover a job in processing; left there");
        }
    }

    fn recovered_done(&mut self, job: &JobDir, dest: &std::path::Path) {
        tracing::info!(job = %job.id, file = %job.name, stage = "recover", outcome = "done",
            outbox = %dest.display(), "finished publishing a job interrupted by the previous run");
        self.status.done_total += 1;
    }

    fn requeue(&mut self, job: JobDir, why: &str) {
        tracing::info!(job = %job.id, file = %job.name, stage = "queue", outcome = "requeued", "{why}");
        self.ready.push_back((job, Instant::now()));
    }

    /// Fails a job from the supervisor (not from its attempt).
    fn fail_now(
        &mut self,
        job: &JobDir,
        journal: &mut journal::Journal,
        reason: String,
        stage: &str,
    ) {
        match job::fail(&self.ctx, job, journal, reason.clone(), None) {
            Outcome::Failed { .. } => {
                tracing::warn!(job = %job.id, file = %job.name, stage, outcome = "failed", reason, "moved to failed/");
                self.status.failed_total += 1;
            }
            other => tracing::error!(job = %job.id, file = %job.name, stage, ?other,
                "cannot move a failed job to failed/; left in processing for the next start"),
        }
    }

    fn effective_workers(&self) -> usize {
        self.workers
            .saturating_sub(self.overrunning.load(Ordering::Acquire))
    }

    /// Lists the inbox and claims settled inputs while the queue has room.
    fn scan(&mut self) {
        let watch = self.config.watch.clone();
        let folders = self.ctx.folders.clone();
        let listing = match self.tracker.scan(&folders.inbox, &watch) {
            Ok(l) => l,
            Err(e) => {
                tracing::error!(error = %e, inbox = %folders.inbox.display(), "cannot list the inbox");
                return;
            }
        };
        self.status.last_rescan = Some(now_rfc3339());
        self.next_rescan = Instant::now() + Duration::from_secs(watch.rescan_s);
        let room = (self.effective_workers() + self.config.jobs.queue)
            .saturating_sub(self.running.len() + self.ready.len());
        let mut claimed = 0;
        if self.stopping.is_none() {
            for name in listing.settled.iter().take(room) {
                self.tracker.forget(name);
                match journal::claim(&folders.inbox, &folders.processing, name, self.ids.next()) {
                    Ok(Some(job)) => {
                        claimed += 1;
                        if watch.require_done_marker {
                            let _ =
                                std::fs::remove_file(folders.inbox.join(format!("{name}.done")));
                        }
                        tracing::info!(job = %job.id, file = %job.name, stage = "claim", outcome = "claimed", "claimed");
                        self.ready.push_back((job, Instant::now()));
                    }
                    Ok(None) => {
                        tracing::debug!(file = %name, "gone before the claim (another instance took it?)")
                    }
                    Err(e) => {
                        tracing::error!(file = %name, error = %e, stage = "claim", "cannot claim")
                    }
                }
            }
        }
        self.settled_left = listing.settled.len().saturating_sub(claimed);
        self.status.queue_depth = listing.waiting.saturating_sub(claimed);
        self.inbox_oldest = listing.oldest_wait;
        self.next_settle = listing.next_due;
        self.status_dirty = true;
    }

    /// Starts ready jobs on free workers.
    fn start_ready(&mut self) {
        while self.stopping.is_none() && self.running.len() < self.effective_workers() {
            let Some((job, _)) = self.ready.pop_front() else {
                break;
            };
            let gate = Arc::new(Gate::default());
            let rx = job::spawn(
                &self.pool,
                self.ctx.clone(),
                job.clone(),
                gate.clone(),
                self.overrunning.clone(),
            );
            self.running.insert(
                job.id.clone(),
                Running {
                    started: Instant::now(),
                    gate: gate.clone(),
                },
            );
            let (tx, overrunning) = (self.done_tx.clone(), self.overrunning.clone());
            let limit = Duration::from_secs(self.config.jobs.timeout_s);
            tokio::spawn(async move {
                let mut rx = rx;
                let completion = match tokio::time::timeout(limit, &mut rx).await {
                    Ok(Ok(o)) => Completion::Outcome(o),
                    Ok(Err(_)) => Completion::Lost,
                    Err(_) => {
                        // Counted before the gate closes, so the attempt's
                        // own decrement can never come first.
                        overrunning.fetch_add(1, Ordering::AcqRel);
                        if gate.abandon() {
                            Completion::TimedOut
                        } else {
                            overrunning.fetch_sub(1, Ordering::AcqRel);
                            rx.await.map_or(Completion::Lost, Completion::Outcome)
                        }
                    }
                };
                let _ = tx.send(Finished { job, completion });
            });
            self.status_dirty = true;
        }
    }

    fn finished(&mut self, f: Finished) {
        let Finished { job, completion } = f;
        let ms = self
            .running
            .remove(&job.id)
            .map_or(0.0, |r| r.started.elapsed().as_secs_f64() * 1e3);
        self.status_dirty = true;
        if !matches!(
            completion,
            Completion::Outcome(Outcome::Retry { .. }) | Completion::Lost | Completion::TimedOut
        ) {
            self.retries.remove(&job.id);
        }
        let retry_reason = match completion {
            Completion::Outcome(Outcome::Done {
                dest,
                triangles,
                segments,
            }) => {
                tracing::info!(job = %job.id, file = %job.name, stage = "publish", ms, outcome = "done",
                    triangles, segments, outbox = %dest.display(), "published");
                self.status.done_total += 1;
                self.status.last_success = Some(LastSuccess {
                    file: job.name.clone(),
                    job: job.id.clone(),
                    outbox: dest.display().to_string(),
                    time: now_rfc3339(),
                });
                return;
            }
            Completion::Outcome(Outcome::Failed { reason, stage }) => {
                let stage = stage.unwrap_or_else(|| "work".to_owned());
                tracing::warn!(job = %job.id, file = %job.name, stage, ms, outcome = "failed", reason, "moved to failed/");
                self.status.failed_total += 1;
                return;
            }
            Completion::Outcome(Outcome::Skipped { duplicate_of }) => {
                tracing::info!(job = %job.id, file = %job.name, stage = "claim", ms, outcome = "skipped",
                    duplicate_of, "duplicate skipped");
                self.status.skipped_total += 1;
                return;
            }
            Completion::Outcome(Outcome::Abandoned) => return,
            Completion::Outcome(Outcome::Retry { reason }) => reason,
            Completion::Lost => "the worker lost the job's result".to_owned(),
            Completion::TimedOut => {
                tracing::error!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "timeout",
                    limit_s = self.config.jobs.timeout_s, "the job overran its time limit; its worker stays busy until it returns");
                format!("timed out after {} s", self.config.jobs.timeout_s)
            }
        };
        let mut journal = match job.load() {
            Ok(j) => j,
            Err(e) => {
                tracing::error!(job = %job.id, file = %job.name, error = %e, "cannot read the journal; job left in processing");
                return;
            }
        };
        if std::fs::symlink_metadata(job.input()).is_err() {
            tracing::error!(job = %job.id, file = %job.name, stage = "work", outcome = "gone",
                reason = retry_reason, "the input vanished from processing; its job is dropped");
            let _ = job.remove();
            return;
        }
        // An attempt that could not even start (e.g. the disk is full) does
        // not raise the journal's count: count retries here too.
        let retries = self.retries.entry(job.id.clone()).or_insert(0);
        *retries += 1;
        let tries = journal.attempts.max(*retries);
        if tries >= self.config.jobs.max_attempts {
            self.retries.remove(&job.id);
            let reason = format!("gave up after {tries} attempts: {retry_reason}");
            self.fail_now(&job, &mut journal, reason, "work");
        } else {
            tracing::warn!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "retry",
                attempts = journal.attempts, reason = retry_reason, "attempt failed; will retry");
            self.ready.push_back((job, Instant::now()));
        }
    }

    fn reload(&mut self) {
        systemd::reloading();
        match Config::load(&self.config_path) {
            Err(e) => {
                tracing::error!(error = %e, "SIGHUP: the new configuration is refused; keeping the running one")
            }
            Ok(mut new) => {
                let old = &self.config;
                let mut restart_only = Vec::new();
                macro_rules! keep {
                    ($($field:ident).+) => {
                        if new.$($field).+ != old.$($field).+ {
                            restart_only.push(stringify!($($field).+));
                            new.$($field).+ = old.$($field).+.clone();
                        }
                    };
                }
                keep!(paths);
                keep!(jobs.workers);
                keep!(watch.poll);
                keep!(watch.poll_interval_ms);
                keep!(log.format);
                keep!(log.max_file_bytes);
                keep!(log.max_files);
                if !restart_only.is_empty() {
                    tracing::warn!(keys = ?restart_only, "SIGHUP: these keys change only on restart; keeping their running values");
                }
                if let Ok(f) = tracing_subscriber::EnvFilter::try_new(&new.log.level) {
                    let _ = self.filter.reload(f);
                }
                self.ctx = Arc::new(JobContext::new(new.clone(), self.faults.clone()));
                self.config = new;
                tracing::info!("SIGHUP: configuration reloaded");
            }
        }
        systemd::reloaded("running");
    }

    fn write_status(&mut self, force: bool) {
        if !(force || self.status_dirty && self.status_written.elapsed() >= STATUS_EVERY) {
            return;
        }
        let now = Instant::now();
        let ready_oldest = self.ready.iter().map(|(_, t)| now - *t).max();
        self.status.oldest_waiting_s = ready_oldest
            .max(self.inbox_oldest)
            .map_or(0.0, |d| d.as_secs_f64());
        self.status.in_flight = self.running.len();
        self.status.overrunning = self.overrunning.load(Ordering::Acquire);
        self.status.updated_at = now_rfc3339();
        let depth = self.status.queue_depth;
        self.status.queue_depth = depth + self.ready.len();
        let text = serde_json::to_vec_pretty(&self.status).unwrap_or_default();
        self.status.queue_depth = depth;
        if let Err(e) = crate::fsutil::write_atomic(&self.folders().status, &text) {
            tracing::warn!(error = %e, "cannot write status.json");
        }
        self.status_dirty = false;
        self.status_written = Instant::now();
    }

    /// The next moment something is due without an event.
    fn next_wake(&self) -> Instant {
        let mut wake = self.next_rescan;
        for t in [self.next_settle, self.watchdog.due()]
            .into_iter()
            .flatten()
        {
            wake = wake.min(t);
        }
        if self.status_dirty {
            wake = wake.min(self.status_written + STATUS_EVERY);
        }
        if !self.running.is_empty() || !self.ready.is_empty() || self.status.queue_depth > 0 {
            // Keep the waiting age in status.json fresh.
            wake = wake.min(self.status_written + Duration::from_secs(1));
        }
        wake
    }

    /// Leaves the attempts still running for the next start, uncounted.
    fn interrupt_running(&mut self) {
        for (id, r) in &self.running {
            self.overrunning.fetch_add(1, Ordering::AcqRel);
            if !r.gate.abandon() {
                self.overrunning.fetch_sub(1, Ordering::AcqRel);
                continue; // publishing right now: the journal tells the next start
            }
            let job = JobDir {
                id: id.clone(),
                dir: self.folders().processing.join(id),
                name: String::new(),
            };
            if let Ok(mut j) = job.load() {
                j.attempts = j.attempts.saturating_sub(1);
                j.step = Step::Interrupted;
                let _ = job.save(&j);
            }
            tracing::warn!(job = %id, stage = "shutdown", outcome = "interrupted",
                "grace period over: the job is left in processing for the next start");
        }
    }

    pub async fn run(mut self) -> Result<(), Error> {
        let signal_err = |e| Error::Runtime(e);
        let mut sigterm = signal(SignalKind::terminate()).map_err(signal_err)?;
        let mut sigint = signal(SignalKind::interrupt()).map_err(signal_err)?;
        let mut sighup = signal(SignalKind::hangup()).map_err(signal_err)?;

        self.recover()?;
        let (hint_tx, mut hints) = mpsc::unbounded_channel();
        let (_watcher, mode) =
            watcher::start(&self.folders().inbox.clone(), &self.config.watch, hint_tx)
                .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        self.status.watcher = mode.clone();
        self.scan();
        self.status.state = "running";
        self.write_status(true);
        systemd::ready("running");
        tracing::info!(watcher = %mode, workers = self.workers, recovered = self.ready.len(),
            inbox = %self.folders().inbox.display(), "flatcut watch is ready");

        let mut want_scan = false;
        let result = loop {
            if want_scan {
                self.scan();
                want_scan = false;
            }
            self.start_ready();
            self.write_status(false);
            let overrunning = self.overrunning.load(Ordering::Acquire);
            self.watchdog.progress(overrunning < self.workers);
            if self.stopping.is_some() && self.running.is_empty() {
                break Ok(());
            }
            if overrunning >= self.workers {
                tracing::error!(
                    overrunning,
                    "every worker is held by a job that overran its time limit: exiting so the service manager restarts a fresh process"
                );
                break Err(Error::WorkersStuck(overrunning));
            }
            let wake = self.next_wake();
            let grace_end = self
                .stopping
                .unwrap_or_else(|| Instant::now() + Duration::from_secs(3600));
            tokio::select! {
                Some(hint) = hints.recv() => {
                    if let Hint::Rescan(why) = hint {
                        tracing::info!(why, "full rescan");
                    }
                    want_scan = true;
                }
                Some(f) = self.done_rx.recv() => {
                    self.finished(f);
                    want_scan = self.settled_left > 0;
                }
                _ = sleep_until(wake.into()) => {
                    let now = Instant::now();
                    want_scan = now >= self.next_rescan || self.next_settle.is_some_and(|t| now >= t);
                }
                _ = sigterm.recv() => self.begin_stop("SIGTERM"),
                _ = sigint.recv() => self.begin_stop("SIGINT"),
                _ = sighup.recv() => self.reload(),
                _ = sleep_until(grace_end.into()), if self.stopping.is_some() => {
                    self.interrupt_running();
                    break Ok(());
                }
            }
        };
        self.status.state = "stopped";
        self.write_status(true);
        tracing::info!(
            done = self.status.done_total,
            failed = self.status.failed_total,
            "flatcut watch stopped"
        );
        result
    }

    fn begin_stop(&mut self, signal: &str) {
        if self.stopping.is_some() {
            return;
        }
        systemd::stopping();
        let grace = Duration::from_secs(self.config.jobs.shutdown_grace_s);
        self.stopping = Some(Instant::now() + grace);
        self.status.state = "stopping";
        self.status_dirty = true;
        tracing::info!(
            signal,
            running = self.running.len(),
            grace_s = grace.as_secs(),
            "stopping: no new files are taken; running jobs may finish within the grace period"
        );
    }
}
