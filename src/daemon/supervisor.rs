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
use super::job::{self, Gate, JobContext, Outcome, Trouble};
use super::journal::{self, JobDir, JobIds, Step, now_rfc3339};
use super::logging::FilterHandle;
use super::metrics::Metrics;
use super::outputs;
use super::status::{Degraded, LastFailure, LastSuccess, RunningJob, Status};
use super::systemd::{self, Watchdog};
use super::watcher::{Hint, InboxWatcher};
use crate::config::Config;
use crate::report::Verdict;

/// Minimum time between two rewrites of status.json.
const STATUS_EVERY: Duration = Duration::from_millis(200);
/// The first backoff of a job the service could not finish (full disk,
/// outbox not writable); it doubles with each retry in a row up to `RETRY_MAX`.
const RETRY_FIRST: Duration = Duration::from_millis(250);
const RETRY_MAX: Duration = Duration::from_secs(10);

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
    started_at: String,
    file: String,
    gate: Arc<Gate>,
}

/// Whether a job lost its input before anything was moved on (its journal
/// not yet past the pipeline).
fn vanished(job: &JobDir) -> bool {
    std::fs::symlink_metadata(job.input()).is_err()
        && job
            .load()
            .is_ok_and(|j| matches!(j.step, Step::Claimed | Step::Running | Step::Interrupted))
}

pub struct Supervisor {
    config: Config,
    config_path: PathBuf,
    ctx: Arc<JobContext>,
    faults: Faults,
    filter: FilterHandle,
    slots: job::Slots,
    workers: usize,
    ids: JobIds,
    tracker: Tracker,
    ready: VecDeque<(JobDir, Instant)>,
    running: HashMap<String, Running>,
    /// Service retries in a row per job (for the backoff).
    retries: HashMap<String, u32>,
    /// Jobs waiting for their backoff to pass, with the moment it does.
    delayed: Vec<(Instant, JobDir)>,
    /// Abandoned attempts still holding a worker.
    overrunning: Arc<AtomicUsize>,
    done_tx: mpsc::UnboundedSender<Finished>,
    done_rx: mpsc::UnboundedReceiver<Finished>,
    status: Status,
    metrics: Metrics,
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
        let slots = job::Slots::new(workers, config.jobs.thread_count())
            .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        let (done_tx, done_rx) = mpsc::unbounded_channel();
        let now = now_rfc3339();
        let status_file = config.paths.status.clone();
        let mut supervisor = Self {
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
                verdicts: Default::default(),
                oldest_waiting_s: 0.0,
                last_success: None,
                last_failure: None,
                last_rescan: None,
                running: Vec::new(),
                degraded: None,
                retrying: 0,
            },
            next_rescan: Instant::now(),
            config,
            config_path,
            faults,
            filter,
            slots,
            workers,
            ids: JobIds::default(),
            tracker: Tracker::default(),
            ready: VecDeque::new(),
            running: HashMap::new(),
            retries: HashMap::new(),
            delayed: Vec::new(),
            overrunning: Arc::new(AtomicUsize::new(0)),
            done_tx,
            done_rx,
            metrics: Metrics::default(),
            status_dirty: true,
            status_written: Instant::now(),
            settled_left: 0,
            inbox_oldest: None,
            next_settle: None,
            stopping: None,
            watchdog: Watchdog::from_env(),
        };
        supervisor.status.carry_over(&status_file);
        Ok(supervisor)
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

    /// A job left in processing: requeued (its attempt resumes from the
    /// journal's step), failed when its attempts were used up by crashes,
    /// or dropped when its input is gone before anything was published.
    fn recover_job(&mut self, job: JobDir, journal: &mut journal::Journal) {
        let max = self.config.jobs.max_attempts;
        let input_present = std::fs::symlink_metadata(job.input()).is_ok();
        match journal.step {
            Step::Claimed | Step::Interrupted | Step::Running if !input_present => {
                tracing::warn!(job = %job.id, file = %job.name, stage = "recover", outcome = "gone",
                    "a job in processing has lost its input; its folder is removed");
                if let Err(e) = job.remove() {
                    tracing::error!(job = %job.id, error = %e, stage = "recover", "cannot remove the job's folder");
                }
            }
            Step::Running if journal.attempts >= max => {
                let reason = format!(
                    "gave up after {} attempts: the service stopped (crash, kill or power loss) during each",
                    journal.attempts
                );
                self.fail_now(&job, journal, reason, "recover");
            }
            Step::Running => {
                let note = format!(
                    "requeued after an unfinished attempt ({} of {max})",
                    journal.attempts
                );
                self.requeue(job, &note);
            }
            Step::Claimed | Step::Interrupted => {
                self.requeue(job, "requeued: claimed by a previous run, not finished")
            }
            Step::Publishing { .. } | Step::Published { .. } | Step::Failing { .. } => self
                .requeue(
                    job,
                    "requeued: its move to the outbox, archive or failed/ is to be finished",
                ),
        }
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
                self.count_failure(job, reason);
            }
            Outcome::Retry { reason, trouble } => {
                self.degrade(trouble, &reason);
                self.retry_later(job.clone(), &reason);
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
            .saturating_sub(self.running.len() + self.ready.len() + self.delayed.len());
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

    /// Starts ready jobs on free workers (delayed ones whose backoff passed first).
    fn start_ready(&mut self) {
        let now = Instant::now();
        let (due, wait): (Vec<_>, Vec<_>) = self.delayed.drain(..).partition(|(t, _)| *t <= now);
        self.delayed = wait;
        for (_, job) in due {
            self.ready.push_front((job, now));
        }
        while self.stopping.is_none() && self.running.len() < self.effective_workers() {
            let Some((job, _)) = self.ready.pop_front() else {
                break;
            };
            let gate = Arc::new(Gate::default());
            let Some(rx) = job::spawn(
                &self.slots,
                self.ctx.clone(),
                job.clone(),
                gate.clone(),
                self.overrunning.clone(),
            ) else {
                // every slot is held (by attempts past their limit that have
                // not returned yet): the job waits for one
                self.ready.push_front((job, Instant::now()));
                break;
            };
            self.running.insert(
                job.id.clone(),
                Running {
                    started: Instant::now(),
                    started_at: now_rfc3339(),
                    file: job.name.clone(),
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
        if !matches!(completion, Completion::Outcome(Outcome::Retry { .. })) {
            self.retries.remove(&job.id);
        }
        let reason = match completion {
            Completion::Outcome(Outcome::Done {
                dest,
                summary,
                bytes,
            }) => {
                let triangles = summary.as_ref().map_or(0, |s| s.triangles as u64);
                self.metrics.published(ms / 1e3, bytes, triangles);
                match summary {
                    Some(s) => {
                        let v = &s.summary;
                        self.status.verdicts.count(v.verdict);
                        if v.verdict == Verdict::Target {
                            tracing::info!(job = %job.id, file = %job.name, stage = "publish", ms, outcome = "done",
                                verdict = %v.verdict, triangles = s.triangles, pieces = v.pieces,
                                worst_edge_max = v.worst_edge_max, outbox = %dest.display(), "published")
                        } else {
                            tracing::warn!(job = %job.id, file = %job.name, stage = "publish", ms, outcome = "done",
                                verdict = %v.verdict, triangles = s.triangles, pieces = v.pieces,
                                pieces_in_target = v.pieces_in_target, worst_edge_max = v.worst_edge_max,
                                worst_piece = v.worst_piece, outbox = %dest.display(),
                                "published, with pieces over the target")
                        }
                    }
                    None => {
                        tracing::info!(job = %job.id, file = %job.name, stage = "publish", ms, outcome = "done",
                        outbox = %dest.display(), "published (finished what an earlier attempt built)")
                    }
                }
                self.recovered();
                self.status.done_total += 1;
                self.status.last_success = Some(LastSuccess {
                    file: job.name.clone(),
                    job: job.id.clone(),
                    outbox: dest.display().to_string(),
                    time: now_rfc3339(),
                });
                return;
            }
            Completion::Outcome(Outcome::Failed {
                reason,
                stage,
                verdict,
            }) => {
                if let Some(v) = verdict {
                    self.status.verdicts.count(v);
                }
                let stage = stage.unwrap_or_else(|| "work".to_owned());
                tracing::warn!(job = %job.id, file = %job.name, stage, ms, outcome = "failed", reason, "moved to failed/");
                self.count_failure(&job, reason);
                return;
            }
            Completion::Outcome(Outcome::Skipped { duplicate_of }) => {
                tracing::info!(job = %job.id, file = %job.name, stage = "claim", ms, outcome = "skipped",
                    duplicate_of, "duplicate skipped");
                self.status.skipped_total += 1;
                return;
            }
            Completion::Outcome(Outcome::Abandoned) => return,
            Completion::Outcome(Outcome::Retry { reason, trouble }) => {
                if vanished(&job) {
                    tracing::error!(job = %job.id, file = %job.name, stage = "work", outcome = "gone",
                        reason, "the input vanished from processing; its job is dropped");
                    let _ = job.remove();
                    return;
                }
                // The service's problem, not the input's: never counted.
                self.degrade(trouble, &reason);
                self.retry_later(job, &reason);
                return;
            }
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
        if vanished(&job) {
            tracing::error!(job = %job.id, file = %job.name, stage = "work", outcome = "gone",
                reason, "the input vanished from processing; its job is dropped");
            let _ = job.remove();
            return;
        }
        // The attempt counted itself in the journal when it began.
        if journal.attempts >= self.config.jobs.max_attempts {
            let reason = format!("gave up after {} attempts: {reason}", journal.attempts);
            self.fail_now(&job, &mut journal, reason, "work");
        } else {
            tracing::warn!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "retry",
                attempts = journal.attempts, reason, "attempt failed; will retry");
            self.ready.push_back((job, Instant::now()));
        }
    }

    /// Queues `job` again after a backoff that doubles with each retry in a
    /// row (from `RETRY_FIRST` up to `RETRY_MAX`).
    fn retry_later(&mut self, job: JobDir, reason: &str) {
        let n = self.retries.entry(job.id.clone()).or_insert(0);
        *n += 1;
        let delay = RETRY_FIRST
            .saturating_mul(1 << (*n - 1).min(16))
            .min(RETRY_MAX);
        tracing::info!(job = %job.id, file = %job.name, stage = "work", outcome = "retry", retries = *n,
            delay_ms = delay.as_millis() as u64, reason, "the service cannot finish the job now; retrying later (not counted as an attempt)");
        self.delayed.push((Instant::now() + delay, job));
    }

    /// Marks the service degraded (WARN once per kind of trouble).
    fn degrade(&mut self, trouble: Trouble, detail: &str) {
        let reason = trouble.describe();
        if self
            .status
            .degraded
            .as_ref()
            .is_none_or(|d| d.reason != reason)
        {
            tracing::warn!(
                reason,
                detail,
                "degraded: jobs wait and are retried until this is fixed"
            );
            self.status.degraded = Some(Degraded {
                reason,
                detail: detail.to_owned(),
                since: now_rfc3339(),
            });
        }
    }

    fn count_failure(&mut self, job: &JobDir, reason: String) {
        self.status.failed_total += 1;
        self.status.last_failure = Some(LastFailure {
            file: job.name.clone(),
            job: job.id.clone(),
            reason,
            time: now_rfc3339(),
        });
    }

    /// A job got through: the service is no longer degraded.
    fn recovered(&mut self) {
        if let Some(d) = self.status.degraded.take() {
            tracing::info!(reason = d.reason, since = d.since, "no longer degraded");
        }
    }

    fn reload(&mut self) {
        systemd::reloading();
        let checked = Config::load(&self.config_path)
            .and_then(|c| super::preflight::check(&c, &self.config_path, false).map(|()| c));
        match checked {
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
                let changed = self.config.changed_keys(&new).join(", ");
                self.ctx = Arc::new(JobContext::new(new.clone(), self.faults.clone()));
                self.config = new;
                tracing::info!(changed, "SIGHUP: configuration reloaded");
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
        self.status.retrying = self.delayed.len();
        let mut running: Vec<_> = self.running.iter().collect();
        running.sort_by_key(|(_, r)| r.started);
        self.status.running = running
            .into_iter()
            .map(|(id, r)| RunningJob {
                file: r.file.clone(),
                job: id.clone(),
                stage: r.gate.stage(),
                started: r.started_at.clone(),
                elapsed_s: (now - r.started).as_secs_f64(),
            })
            .collect();
        self.status.oldest_waiting_s = ready_oldest
            .max(self.inbox_oldest)
            .map_or(0.0, |d| d.as_secs_f64());
        self.status.in_flight = self.running.len();
        self.status.overrunning = self.overrunning.load(Ordering::Acquire);
        self.status.updated_at = now_rfc3339();
        let depth = self.status.queue_depth;
        self.status.queue_depth = depth + self.ready.len() + self.delayed.len();
        let text = serde_json::to_vec_pretty(&self.status).unwrap_or_default();
        let metrics = self.config.paths.metrics.as_ref().map(|path| {
            let last_success = self.status.last_success.as_ref().and_then(|l| {
                let t = humantime::parse_rfc3339(&l.time).ok()?;
                Some(t.duration_since(std::time::UNIX_EPOCH).ok()?.as_secs_f64())
            });
            (path, self.metrics.render(&self.status, last_success))
        });
        self.status.queue_depth = depth;
        if let Err(e) = crate::fsutil::write_atomic(&self.folders().status, &text) {
            tracing::warn!(error = %e, "cannot write status.json");
        }
        if let Some((path, text)) = metrics
            && let Err(e) = crate::fsutil::write_atomic(path, text.as_bytes())
        {
            tracing::warn!(error = %e, metrics = %path.display(), "cannot write the metrics file");
        }
        self.status_dirty = false;
        self.status_written = Instant::now();
    }

    /// The next moment something is due without an event.
    fn next_wake(&self) -> Instant {
        let mut wake = self.next_rescan;
        let backoff = self.delayed.iter().map(|(t, _)| *t).min();
        for t in [self.next_settle, self.watchdog.due(), backoff]
            .into_iter()
            .flatten()
        {
            wake = wake.min(t);
        }
        if self.status_dirty {
            wake = wake.min(self.status_written + STATUS_EVERY);
        }
        if !self.running.is_empty()
            || !self.ready.is_empty()
            || !self.delayed.is_empty()
            || self.status.queue_depth > 0
        {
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
        let mut watcher =
            InboxWatcher::start(&self.folders().inbox.clone(), &self.config.watch, hint_tx)
                .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        let mode = watcher.mode.clone();
        self.status.watcher = mode.clone();
        self.scan();
        self.status.state = "running";
        self.write_status(true);
        systemd::ready("running");
        tracing::info!(watcher = %mode, workers = self.workers, recovered = self.ready.len(),
            inbox = %self.folders().inbox.display(), "flatcut watch is ready");

        let mut want_scan = false;
        let result = loop {
            if watcher.check() {
                self.status.watcher = watcher.mode.clone();
                want_scan = true;
            }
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
            let wake = self.next_wake().min(watcher.due());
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
