//! `status.json`: what an operator (or a monitoring probe) needs to know
//! without reading logs, rewritten atomically so a reader never sees half.
//! The totals and the last success and failure carry over from the file a
//! previous run left.
use std::path::Path;

use super::job::Trouble;
use crate::report::Verdict;
use serde::{Deserialize, Serialize, Serializer};

/// A trouble as the words status.json shows.
fn described<S: Serializer>(trouble: &Trouble, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(trouble.describe())
}

/// The last job that succeeded.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LastSuccess {
    pub file: String,
    pub job: String,
    pub outbox: String,
    pub time: String,
}

/// Why the service cannot do its work right now (jobs wait and are retried).
#[derive(Clone, Debug, Serialize)]
pub struct Degraded {
    /// `reason` in the file: `disk full`, `a folder cannot be written`,
    /// `cannot move files`, `the inbox cannot be listed` ([`Trouble::describe`]).
    #[serde(rename = "reason", serialize_with = "described")]
    pub trouble: Trouble,
    /// The error that showed it.
    pub detail: String,
    pub since: String,
}

/// The last job that failed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LastFailure {
    pub file: String,
    pub job: String,
    pub reason: String,
    pub time: String,
}

/// A job on a worker now.
#[derive(Clone, Debug, Serialize)]
pub struct RunningJob {
    pub file: String,
    pub job: String,
    /// `starting`, `pipeline`, `publishing`, `failing`.
    pub stage: &'static str,
    pub started: String,
    pub elapsed_s: f64,
}

/// The status file's content. Totals count across runs (see [`Status::carry_over`]).
#[derive(Clone, Debug, Serialize)]
pub struct Status {
    pub version: &'static str,
    pub pid: u32,
    pub started_at: String,
    pub updated_at: String,
    /// `starting`, `running`, `stopping`.
    pub state: &'static str,
    /// `inotify`, `poll`, or `poll (inotify failed: ...)`.
    pub watcher: String,
    pub workers: usize,
    /// Inputs waiting: seen in the inbox but not yet claimed, plus claimed
    /// ones waiting for a worker.
    pub queue_depth: usize,
    pub in_flight: usize,
    /// Attempts that overran their time limit and still hold a worker.
    pub overrunning: usize,
    pub done_total: u64,
    pub failed_total: u64,
    pub skipped_total: u64,
    /// Jobs whose pipeline ran, by the verdict of their patterns (those
    /// below `jobs.accept` are in `failed_total` too).
    pub verdicts: Verdicts,
    /// Age in seconds of the input waiting longest (0 when none waits).
    pub oldest_waiting_s: f64,
    pub last_success: Option<LastSuccess>,
    pub last_failure: Option<LastFailure>,
    pub last_rescan: Option<String>,
    /// The jobs running now, longest running first.
    pub running: Vec<RunningJob>,
    /// Set while a service problem holds jobs back; `null` when all is well.
    pub degraded: Option<Degraded>,
    /// Jobs waiting for a retry after a service problem (also in `queue_depth`).
    pub retrying: usize,
}

/// Jobs by verdict ([`crate::report::Verdict`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Verdicts {
    pub target: u64,
    pub cuttable: u64,
    pub defective: u64,
}

impl Verdicts {
    pub fn count(&mut self, verdict: Verdict) {
        *match verdict {
            Verdict::Target => &mut self.target,
            Verdict::Cuttable => &mut self.cuttable,
            Verdict::Defective => &mut self.defective,
        } += 1;
    }
}

/// What carries over from an earlier run's status file.
#[derive(Deserialize)]
struct Earlier {
    done_total: u64,
    failed_total: u64,
    skipped_total: u64,
    #[serde(default)]
    verdicts: Verdicts,
    last_success: Option<LastSuccess>,
    last_failure: Option<LastFailure>,
}

impl Status {
    /// Takes the totals and the last success and failure from the status
    /// file `path` an earlier run left (nothing when there is none; a WARN
    /// when there is one that cannot be read: the totals start again from 0,
    /// which went unsaid).
    pub fn carry_over(&mut self, path: &Path) {
        let text = match std::fs::read(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return,
            Err(e) => {
                tracing::warn!(status = %path.display(), error = %e,
                    "the previous run's status file cannot be read: the totals start again from 0");
                return;
            }
        };
        let e = match serde_json::from_slice::<Earlier>(&text) {
            Ok(e) => e,
            Err(e) => {
                tracing::warn!(status = %path.display(), error = %e,
                    "the previous run's status file is damaged: the totals start again from 0");
                return;
            }
        };
        self.done_total = e.done_total;
        self.failed_total = e.failed_total;
        self.skipped_total = e.skipped_total;
        self.verdicts = e.verdicts;
        self.last_success = e.last_success;
        self.last_failure = e.last_failure;
    }
}
