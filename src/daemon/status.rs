//! `status.json`: what an operator (or a monitoring probe) needs to know
//! without reading logs, rewritten atomically so a reader never sees half.
use serde::Serialize;

/// The last job that succeeded.
#[derive(Clone, Debug, Serialize)]
pub struct LastSuccess {
    pub file: String,
    pub job: String,
    pub outbox: String,
    pub time: String,
}

/// The status file's content. Totals count since this process started.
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
    /// Age in seconds of the input waiting longest (0 when none waits).
    pub oldest_waiting_s: f64,
    pub last_success: Option<LastSuccess>,
    pub last_rescan: Option<String>,
}
