//! The supervisor: one tokio task that owns all of the service's state and
//! reacts to watcher hints, job completions, timers and signals. Each
//! attempt runs in a job slot (its own thread, its parallel work on the
//! slot's rayon pool); a small tokio task awaits its result under the time
//! limit and reports back here.
//!
//! The state is in parts, each with one job: the [`Intake`] lists the inbox
//! and claims, the [`Queue`] holds the claimed jobs (ready, delayed by a
//! backoff, running), the [`StatusWriter`] counts and writes `status.json`
//! and the metrics file, the [`Schedule`] keeps the timers the loop waits
//! on; the configuration is the [`JobContext`]'s, replaced on a reload.
//!
//! Order of a start: recover `state/processing/`, start the watcher, list
//! the inbox, and only then tell systemd READY.
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::mpsc;
use tokio::time::sleep_until;

use super::Error;
use super::fault::Faults;
use super::intake::Intake;
use super::job::{self, Gate, JobContext, Outcome, Trouble};
use super::journal::{self, JobDir, Step};
use super::logging::{self, FilterHandle};
use super::outputs::Folders;
use super::queue::Queue;
use super::schedule::Schedule;
use super::status_writer::{Live, StatusWriter};
use super::systemd;
use super::watcher::{Hint, InboxWatcher};
use crate::config::Config;
use crate::report::Verdict;

/// Beyond `jobs.timeout_s`, how old a build folder no job in processing
/// owns must be to be removed on start ([`Supervisor::recover`]).
const ORPHAN_MARGIN: Duration = Duration::from_secs(60);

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

/// Whether a job lost its input before anything was moved on (its journal
/// not yet past the pipeline).
fn vanished(job: &JobDir) -> bool {
    std::fs::symlink_metadata(job.input()).is_err()
        && job
            .load()
            .is_ok_and(|j| matches!(j.step, Step::Claimed | Step::Running | Step::Interrupted))
}

pub struct Supervisor {
    /// The configuration (and what is made of it), replaced on a reload.
    ctx: Arc<JobContext>,
    config_path: PathBuf,
    faults: Faults,
    filter: FilterHandle,
    slots: job::Slots,
    /// Abandoned attempts still holding a job slot.
    overrunning: Arc<AtomicUsize>,
    intake: Intake,
    queue: Queue,
    status: StatusWriter,
    schedule: Schedule,
    done_tx: mpsc::UnboundedSender<Finished>,
    done_rx: mpsc::UnboundedReceiver<Finished>,
    /// The jobs a service problem holds (their last attempt was a retry):
    /// the service is degraded while one is, and no longer once none is.
    /// (Cleared at the next publish instead, `degraded` stayed on an idle
    /// line after a fixed `failed/`, and flapped off while another job was
    /// still held by a full disk.)
    held: std::collections::HashSet<String>,
}

impl Supervisor {
    pub fn new(
        config: Config,
        config_path: PathBuf,
        filter: FilterHandle,
        faults: Faults,
    ) -> Result<Self, Error> {
        let slots = job::Slots::new(config.jobs.worker_count(), config.jobs.thread_count())
            .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        let (done_tx, done_rx) = mpsc::unbounded_channel();
        let ctx = JobContext::new(config, faults.clone());
        Ok(Self {
            status: StatusWriter::new(
                slots.count(),
                ctx.folders.status.clone(),
                ctx.config.paths.metrics.clone(),
            ),
            ctx: Arc::new(ctx),
            config_path,
            faults,
            filter,
            slots,
            overrunning: Arc::new(AtomicUsize::new(0)),
            held: std::collections::HashSet::new(),
            intake: Intake::default(),
            queue: Queue::default(),
            schedule: Schedule::new(),
            done_tx,
            done_rx,
        })
    }

    fn config(&self) -> &Config {
        &self.ctx.config
    }

    /// Finishes or requeues whatever a previous run left in processing.
    fn recover(&mut self) -> Result<(), Error> {
        let processing = self.ctx.folders.processing.clone();
        let found = journal::list(&processing).map_err(|source| Error::Folder {
            path: processing.clone(),
            source,
        })?;
        let stale_builds: Vec<_> = std::fs::read_dir(&self.ctx.folders.outbox)
            .map(|r| r.filter_map(Result::ok).map(|e| e.path()).collect())
            .unwrap_or_default();
        // A build whose job is no longer in processing (it was failed
        // after its attempts overran, before the service stopped) belongs
        // to nothing: an overrun attempt's thread left it. Another
        // instance sharing the outbox may be building one now, so only
        // those older than any attempt may last are removed.
        let prefixes: Vec<String> = found
            .iter()
            .map(|(job, _)| format!(".flatcut-{}-", job.id))
            .collect();
        let lasts = Duration::from_secs(self.config().jobs.timeout_s) + ORPHAN_MARGIN;
        for p in &stale_builds {
            let Some(name) = p.file_name().map(|n| n.to_string_lossy().into_owned()) else {
                continue;
            };
            // (the name first: a long-running outbox holds many job
            // folders, each not worth a stat)
            let orphan =
                Folders::is_build_name(&name) && !prefixes.iter().any(|pre| name.starts_with(pre));
            let old = || {
                std::fs::symlink_metadata(p)
                    .and_then(|m| m.modified())
                    .ok()
                    .and_then(|t| t.elapsed().ok())
                    .is_some_and(|age| age > lasts)
            };
            if orphan && old() {
                tracing::warn!(folder = %p.display(), stage = "recover",
                    "a build folder no job in processing owns (an attempt that overran); removed");
                let _ = std::fs::remove_dir_all(p);
            }
        }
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
        let max = self.config().jobs.max_attempts;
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
        self.queue.push(job);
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
                self.status.failed(job, reason, None);
                self.got_through(&job.id);
            }
            Outcome::Retry { reason, trouble } => self.retry_later(job.clone(), trouble, &reason),
            other => tracing::error!(job = %job.id, file = %job.name, stage, ?other,
                "cannot move a failed job to failed/; left in processing for the next start"),
        }
    }

    /// The service's problem, not the input's: never counted; the job is
    /// queued again after its backoff.
    fn retry_later(&mut self, job: JobDir, trouble: Trouble, reason: &str) {
        self.status.degrade(trouble, reason);
        self.held.insert(job.id.clone());
        self.queue.retry_later(job, reason);
    }

    /// Job `id` is no longer held by a service problem (done, failed,
    /// skipped or dropped): once no job is, the service is not degraded.
    fn got_through(&mut self, id: &str) {
        self.held.remove(id);
        if self.held.is_empty() {
            self.status.jobs_through();
        }
    }

    /// The job slots not held by an abandoned attempt.
    fn effective_workers(&self) -> usize {
        self.slots
            .count()
            .saturating_sub(self.overrunning.load(Ordering::Acquire))
    }

    /// Lists the inbox and claims settled inputs while the queue has room.
    fn scan(&mut self) {
        if !self.schedule.may_list(Instant::now()) {
            return;
        }
        let watch = &self.ctx.config.watch;
        let room = if self.schedule.stopping() {
            0
        } else {
            (self.effective_workers() + self.config().jobs.queue)
                .saturating_sub(self.queue.running() + self.queue.waiting())
        };
        match self.intake.scan(&self.ctx.folders, watch, room) {
            Ok(scanned) => {
                self.status.rescanned();
                let failed = self.schedule.listed(watch.rescan_s, scanned.next_settle);
                if failed > 0 {
                    tracing::info!(inbox = %self.ctx.folders.inbox.display(), failed,
                        "the inbox can be listed again");
                    self.status.inbox_listed();
                }
                for job in scanned.claimed {
                    self.queue.push(job);
                }
                self.status.touch();
            }
            Err(e) => {
                let failures = self.schedule.listing_failed(watch.rescan_s);
                let inbox = self.ctx.folders.inbox.display();
                // logged once, then once every 64 tries (every rescan_s by then)
                if failures % 64 == 1 {
                    tracing::error!(error = %e, %inbox, failures,
                        "cannot list the inbox: tried again after a backoff up to watch.rescan_s");
                } else {
                    tracing::debug!(error = %e, %inbox, failures, "cannot list the inbox");
                }
                self.status
                    .degrade(Trouble::InboxUnlisted, &format!("{inbox}: {e}"));
                self.status.touch();
            }
        }
    }

    /// Starts ready jobs on free workers (delayed ones whose backoff passed first).
    fn start_ready(&mut self) {
        self.queue.promote_due();
        while !self.schedule.stopping() && self.queue.running() < self.effective_workers() {
            let Some(job) = self.queue.pop() else {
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
                self.queue.put_back(job);
                break;
            };
            self.queue.start(&job, gate.clone());
            let (tx, overrunning) = (self.done_tx.clone(), self.overrunning.clone());
            let limit = Duration::from_secs(self.config().jobs.timeout_s);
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
            self.status.touch();
        }
    }

    fn finished(&mut self, f: Finished) {
        let Finished { job, completion } = f;
        let retrying = matches!(completion, Completion::Outcome(Outcome::Retry { .. }));
        let ms = self.queue.finish(&job.id, retrying);
        if !retrying {
            self.got_through(&job.id);
        }
        self.status.touch();
        let reason = match completion {
            Completion::Outcome(Outcome::Done {
                dest,
                summary,
                bytes,
            }) => {
                match &summary {
                    Some(s) => {
                        let v = &s.summary;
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
                let verdict = summary.as_ref().map(|s| s.summary.verdict);
                let triangles = summary.as_ref().map_or(0, |s| s.triangles as u64);
                self.status
                    .published(&job, &dest, verdict, ms / 1e3, bytes, triangles);
                return;
            }
            Completion::Outcome(Outcome::Failed {
                reason,
                stage,
                verdict,
            }) => {
                let stage = stage.unwrap_or_else(|| "work".to_owned());
                tracing::warn!(job = %job.id, file = %job.name, stage, ms, outcome = "failed", reason, "moved to failed/");
                self.status.failed(&job, reason, verdict);
                return;
            }
            Completion::Outcome(Outcome::Skipped { duplicate_of }) => {
                tracing::info!(job = %job.id, file = %job.name, stage = "claim", ms, outcome = "skipped",
                    duplicate_of, "duplicate skipped");
                self.status.skipped();
                return;
            }
            Completion::Outcome(Outcome::Abandoned) => return,
            Completion::Outcome(Outcome::Retry { reason, trouble }) => {
                if vanished(&job) {
                    tracing::error!(job = %job.id, file = %job.name, stage = "work", outcome = "gone",
                        reason, "the input vanished from processing; its job is dropped");
                    let _ = job.remove();
                    self.got_through(&job.id);
                    return;
                }
                self.retry_later(job, trouble, &reason);
                return;
            }
            Completion::Lost => "the worker lost the job's result".to_owned(),
            Completion::TimedOut => {
                let limit_s = self.config().jobs.timeout_s;
                tracing::error!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "timeout",
                    limit_s, "the job overran its time limit; its worker stays busy until it returns");
                format!("timed out after {limit_s} s")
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
        if journal.attempts >= self.config().jobs.max_attempts {
            let reason = format!("gave up after {} attempts: {reason}", journal.attempts);
            self.fail_now(&job, &mut journal, reason, "work");
        } else {
            tracing::warn!(job = %job.id, file = %job.name, stage = "work", ms, outcome = "retry",
                attempts = journal.attempts, reason, "attempt failed; will retry");
            self.queue.push(job);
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
                new.log_moved(&self.config_path);
                let old = &self.ctx.config;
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
                if let Ok(f) = logging::parse_filter(&new.log.level) {
                    let _ = logging::reload(&self.filter, f);
                }
                let changed = old.changed_keys(&new).join(", ");
                self.ctx = Arc::new(JobContext::new(new, self.faults.clone()));
                tracing::info!(changed, "SIGHUP: configuration reloaded");
            }
        }
        systemd::reloaded("running");
    }

    /// Rewrites the status files when due (always when `force`d).
    fn write_status(&mut self, force: bool) {
        let now = Instant::now();
        if !self.status.due(force, self.busy(), now) {
            return;
        }
        let live = Live {
            running: self.queue.running_jobs(now),
            queue_depth: self.intake.waiting() + self.queue.waiting(),
            retrying: self.queue.delayed(),
            oldest_waiting: self.queue.oldest_ready(now).max(self.intake.oldest()),
            overrunning: self.overrunning.load(Ordering::Acquire),
        };
        self.status.write(live);
    }

    /// The next moment something is due without an event.
    fn next_wake(&self) -> Instant {
        self.schedule.next_wake([
            self.queue.next_backoff(),
            self.status.next_write(self.busy()),
        ])
    }

    /// Whether jobs wait or run (the status file's waiting age is then kept
    /// fresh).
    fn busy(&self) -> bool {
        !self.queue.is_empty() || self.intake.waiting() > 0
    }

    /// Leaves the attempts still running for the next start, uncounted.
    fn interrupt_running(&mut self) {
        for (id, gate) in self.queue.gates() {
            self.overrunning.fetch_add(1, Ordering::AcqRel);
            if !gate.abandon() {
                self.overrunning.fetch_sub(1, Ordering::AcqRel);
                continue; // publishing right now: the journal tells the next start
            }
            let job = JobDir {
                id: id.clone(),
                dir: self.ctx.folders.processing.join(id),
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
            InboxWatcher::start(&self.ctx.folders.inbox, &self.ctx.config.watch, hint_tx)
                .map_err(|e| Error::Runtime(std::io::Error::other(e)))?;
        let mode = watcher.mode.clone();
        self.status.set_watcher(mode.clone());
        self.scan();
        self.status.set_state("running");
        self.write_status(true);
        systemd::ready("running");
        let workers = self.slots.count();
        tracing::info!(watcher = %mode, workers, recovered = self.queue.ready(),
            inbox = %self.ctx.folders.inbox.display(), "flatcut watch is ready");

        let mut want_scan = false;
        let result = loop {
            if watcher.check() {
                self.status.set_watcher(watcher.mode.clone());
                want_scan = true;
            }
            if want_scan {
                self.scan();
                want_scan = false;
            }
            self.start_ready();
            self.write_status(false);
            let overrunning = self.overrunning.load(Ordering::Acquire);
            self.schedule.ping(overrunning < workers);
            if self.schedule.stopping() && self.queue.running() == 0 {
                break Ok(());
            }
            if overrunning >= workers {
                tracing::error!(
                    overrunning,
                    "every worker is held by a job that overran its time limit: exiting so the service manager restarts a fresh process"
                );
                break Err(Error::WorkersStuck(overrunning));
            }
            let wake = self.next_wake().min(watcher.due());
            let grace_end = self.schedule.grace_end();
            tokio::select! {
                Some(hint) = hints.recv() => {
                    if let Hint::Rescan(why) = hint {
                        tracing::info!(why, "full rescan");
                    }
                    want_scan = true;
                }
                Some(f) = self.done_rx.recv() => {
                    self.finished(f);
                    want_scan = self.intake.settled_left();
                }
                _ = sleep_until(wake.into()) => {
                    want_scan = self.schedule.scan_due(Instant::now());
                }
                _ = sigterm.recv() => self.begin_stop("SIGTERM"),
                _ = sigint.recv() => self.begin_stop("SIGINT"),
                _ = sighup.recv() => self.reload(),
                _ = sleep_until(grace_end.unwrap_or(wake).into()), if grace_end.is_some() => {
                    self.interrupt_running();
                    break Ok(());
                }
            }
        };
        self.status.set_state("stopped");
        self.write_status(true);
        let (done, failed) = self.status.totals();
        tracing::info!(done, failed, "flatcut watch stopped");
        result
    }

    fn begin_stop(&mut self, signal: &str) {
        let grace = Duration::from_secs(self.config().jobs.shutdown_grace_s);
        if !self.schedule.stop(grace) {
            return;
        }
        systemd::stopping();
        self.status.set_state("stopping");
        self.status.touch();
        tracing::info!(
            signal,
            running = self.queue.running(),
            grace_s = grace.as_secs(),
            "stopping: no new files are taken; running jobs may finish within the grace period"
        );
    }
}
