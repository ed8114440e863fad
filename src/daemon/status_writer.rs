//! Keeps `status.json` and the metrics file: counts what happened to the
//! jobs and rewrites both files, at most every `STATUS_EVERY` when
//! something changed (and every second while jobs wait, so the waiting age
//! stays fresh).
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::job::Trouble;
use super::journal::{JobDir, now_rfc3339};
use super::metrics::Metrics;
use super::status::{Degraded, LastFailure, LastSuccess, RunningJob, Status};
use crate::report::Verdict;

/// Minimum time between two rewrites of status.json.
const STATUS_EVERY: Duration = Duration::from_millis(200);
/// How often the waiting age is refreshed while jobs wait or run.
const WAITING_EVERY: Duration = Duration::from_secs(1);

/// The moment's figures the status file shows beside its totals.
pub struct Live {
    pub running: Vec<RunningJob>,
    /// Inputs waiting: in the inbox, ready or delayed.
    pub queue_depth: usize,
    /// Jobs waiting for a retry after a service problem.
    pub retrying: usize,
    pub oldest_waiting: Option<Duration>,
    pub overrunning: usize,
}

pub struct StatusWriter {
    status: Status,
    metrics: Metrics,
    /// `status.json` and the metrics file (`paths` change only on restart).
    status_file: PathBuf,
    metrics_file: Option<PathBuf>,
    dirty: bool,
    written: Instant,
}

impl StatusWriter {
    /// A status of `workers` job slots, with the totals the status file an
    /// earlier run left carried over.
    pub fn new(workers: usize, status_file: PathBuf, metrics_file: Option<PathBuf>) -> Self {
        let now = now_rfc3339();
        let mut status = Status {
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
        };
        status.carry_over(&status_file);
        Self {
            status,
            metrics: Metrics::default(),
            status_file,
            metrics_file,
            dirty: true,
            written: Instant::now(),
        }
    }

    /// Something shown changed: the next write is due.
    pub fn touch(&mut self) {
        self.dirty = true;
    }

    pub fn set_state(&mut self, state: &'static str) {
        self.status.state = state;
    }

    pub fn set_watcher(&mut self, mode: String) {
        self.status.watcher = mode;
    }

    pub fn rescanned(&mut self) {
        self.status.last_rescan = Some(now_rfc3339());
    }

    /// (done, failed) totals.
    pub fn totals(&self) -> (u64, u64) {
        (self.status.done_total, self.status.failed_total)
    }

    /// Counts a job published to `dest` after `seconds`; `verdict` when its
    /// pipeline ran in this attempt (`triangles` its size).
    pub fn published(
        &mut self,
        job: &JobDir,
        dest: &Path,
        verdict: Option<Verdict>,
        seconds: f64,
        bytes: u64,
        triangles: u64,
    ) {
        self.metrics.published(seconds, bytes, triangles);
        if let Some(v) = verdict {
            self.status.verdicts.count(v);
        }
        self.status.done_total += 1;
        self.status.last_success = Some(LastSuccess {
            file: job.name.clone(),
            job: job.id.clone(),
            outbox: dest.display().to_string(),
            time: now_rfc3339(),
        });
    }

    /// Counts a job moved to failed/ (`verdict` when its pipeline ran and
    /// its verdict was below `jobs.accept`).
    pub fn failed(&mut self, job: &JobDir, reason: String, verdict: Option<Verdict>) {
        if let Some(v) = verdict {
            self.status.verdicts.count(v);
        }
        self.status.failed_total += 1;
        self.status.last_failure = Some(LastFailure {
            file: job.name.clone(),
            job: job.id.clone(),
            reason,
            time: now_rfc3339(),
        });
    }

    pub fn skipped(&mut self) {
        self.status.skipped_total += 1;
    }

    /// Marks the service degraded (WARN once per kind of trouble).
    pub fn degrade(&mut self, trouble: Trouble, detail: &str) {
        if self
            .status
            .degraded
            .as_ref()
            .is_none_or(|d| d.trouble != trouble)
        {
            tracing::warn!(
                reason = trouble.describe(),
                detail,
                "degraded: jobs wait and are retried until this is fixed"
            );
            self.status.degraded = Some(Degraded {
                trouble,
                detail: detail.to_owned(),
                since: now_rfc3339(),
            });
        }
    }

    /// The inbox was listed: no longer degraded by a failed listing (a
    /// trouble of jobs stays until no job is held).
    pub fn inbox_listed(&mut self) {
        self.recovered_if(|t| t == Trouble::InboxUnlisted);
    }

    /// No job is held by a service problem any more: no longer degraded
    /// by one (a failed listing of the inbox clears when it lists).
    pub fn jobs_through(&mut self) {
        self.recovered_if(|t| t != Trouble::InboxUnlisted);
    }

    /// No longer degraded, where the trouble is one `fixed` says is.
    fn recovered_if(&mut self, fixed: impl Fn(Trouble) -> bool) {
        if let Some(d) = self.status.degraded.take_if(|d| fixed(d.trouble)) {
            tracing::info!(
                reason = d.trouble.describe(),
                since = d.since,
                "no longer degraded"
            );
        }
    }

    /// Whether a write is due at `now`: `force`d, or the moment
    /// [`Self::next_write`] names for `busy` has come. One rule for both, so
    /// the supervisor never wakes for a write this then refuses (it woke
    /// again at once and spun a core while jobs ran).
    pub fn due(&self, force: bool, busy: bool, now: Instant) -> bool {
        force || self.next_write(busy).is_some_and(|t| now >= t)
    }

    /// When the next write is due without an event; `busy` while jobs wait
    /// or run (their waiting age is kept fresh).
    pub fn next_write(&self, busy: bool) -> Option<Instant> {
        let changed = self.dirty.then_some(self.written + STATUS_EVERY);
        let waiting = busy.then_some(self.written + WAITING_EVERY);
        changed.into_iter().chain(waiting).min()
    }

    /// Rewrites the metrics file, then status.json, with `live`: in that
    /// order, so whatever status.json shows the metrics file shows too (a
    /// reader that saw a job counted in status.json and read the metrics
    /// file at once found it not yet counted there).
    pub fn write(&mut self, live: Live) {
        let s = &mut self.status;
        s.in_flight = live.running.len();
        s.running = live.running;
        s.retrying = live.retrying;
        s.oldest_waiting_s = live.oldest_waiting.map_or(0.0, |d| d.as_secs_f64());
        s.overrunning = live.overrunning;
        s.queue_depth = live.queue_depth;
        s.updated_at = now_rfc3339();
        if let Some(path) = &self.metrics_file {
            let last_success = self.status.last_success.as_ref().and_then(|l| {
                let t = humantime::parse_rfc3339(&l.time).ok()?;
                Some(t.duration_since(std::time::UNIX_EPOCH).ok()?.as_secs_f64())
            });
            let text = self.metrics.render(&self.status, last_success);
            if let Err(e) = crate::fsutil::write_atomic(path, text.as_bytes()) {
                tracing::warn!(error = %e, metrics = %path.display(), "cannot write the metrics file");
            }
        }
        let text = serde_json::to_vec_pretty(&self.status).unwrap_or_default();
        if let Err(e) = crate::fsutil::write_atomic(&self.status_file, &text) {
            tracing::warn!(error = %e, "cannot write status.json");
        }
        self.dirty = false;
        self.written = Instant::now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever the writer's state, a write is due at the moment
    /// `next_write` names (the supervisor sleeps until then; a refusal
    /// there woke it again at once, and it spun a core while jobs ran),
    /// and not before.
    #[test]
    fn a_write_is_due_when_next_write_says() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mut w = StatusWriter::new(1, dir.path().join("status.json"), None);
        for dirty in [false, true] {
            w.dirty = dirty;
            for busy in [false, true] {
                match w.next_write(busy) {
                    Some(t) => {
                        assert!(w.due(false, busy, t), "dirty {dirty}, busy {busy}");
                        let before = t - Duration::from_millis(1);
                        assert!(!w.due(false, busy, before), "dirty {dirty}, busy {busy}");
                    }
                    None => assert!(!w.due(false, busy, Instant::now() + WAITING_EVERY)),
                }
                assert!(w.due(true, busy, w.written));
            }
        }
        assert!(w.next_write(true).is_some(), "the waiting age stays fresh");
    }
}
