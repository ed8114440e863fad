//! The jobs claimed and not finished: ready for a job slot (oldest first),
//! delayed by the backoff after a service problem, or running.
use std::collections::{HashMap, VecDeque};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::job::Gate;
use super::journal::{JobDir, now_rfc3339};
use super::status::RunningJob;

/// The first backoff of a job the service could not finish (full disk,
/// outbox not writable); it doubles with each retry in a row up to `RETRY_MAX`.
const RETRY_FIRST: Duration = Duration::from_millis(250);
const RETRY_MAX: Duration = Duration::from_secs(10);

struct Running {
    started: Instant,
    started_at: String,
    file: String,
    gate: Arc<Gate>,
}

#[derive(Default)]
pub struct Queue {
    /// Jobs waiting for a slot, with the moment they began to wait.
    ready: VecDeque<(JobDir, Instant)>,
    /// Jobs waiting for their backoff to pass, with the moment it does.
    delayed: Vec<(Instant, JobDir)>,
    /// Service retries in a row per job (for the backoff).
    retries: HashMap<String, u32>,
    running: HashMap<String, Running>,
}

impl Queue {
    /// Queues `job` behind the others.
    pub fn push(&mut self, job: JobDir) {
        self.ready.push_back((job, Instant::now()));
    }

    /// Moves the delayed jobs whose backoff passed to the front.
    pub fn promote_due(&mut self) {
        let now = Instant::now();
        let (due, wait): (Vec<_>, Vec<_>) = self.delayed.drain(..).partition(|(t, _)| *t <= now);
        self.delayed = wait;
        for (_, job) in due {
            self.ready.push_front((job, now));
        }
    }

    /// The next job to start.
    pub fn pop(&mut self) -> Option<JobDir> {
        self.ready.pop_front().map(|(job, _)| job)
    }

    /// Puts back a job that could not start, first in line.
    pub fn put_back(&mut self, job: JobDir) {
        self.ready.push_front((job, Instant::now()));
    }

    /// Records `job` as running its attempt behind `gate`.
    pub fn start(&mut self, job: &JobDir, gate: Arc<Gate>) {
        self.running.insert(
            job.id.clone(),
            Running {
                started: Instant::now(),
                started_at: now_rfc3339(),
                file: job.name.clone(),
                gate,
            },
        );
    }

    /// Takes job `id` off the running ones and returns how long it ran
    /// (ms). Unless the attempt ends in a service retry, the job's retries
    /// in a row are forgotten.
    pub fn finish(&mut self, id: &str, retrying: bool) -> f64 {
        if !retrying {
            self.retries.remove(id);
        }
        self.running
            .remove(id)
            .map_or(0.0, |r| r.started.elapsed().as_secs_f64() * 1e3)
    }

    /// Queues `job` again after a backoff that doubles with each retry in a
    /// row (from `RETRY_FIRST` up to `RETRY_MAX`).
    pub fn retry_later(&mut self, job: JobDir, reason: &str) {
        let n = self.retries.entry(job.id.clone()).or_insert(0);
        *n += 1;
        let delay = RETRY_FIRST
            .saturating_mul(1 << (*n - 1).min(16))
            .min(RETRY_MAX);
        tracing::info!(job = %job.id, file = %job.name, stage = "work", outcome = "retry", retries = *n,
            delay_ms = delay.as_millis() as u64, reason, "the service cannot finish the job now; retrying later (not counted as an attempt)");
        self.delayed.push((Instant::now() + delay, job));
    }

    /// Jobs waiting: ready or delayed.
    pub fn waiting(&self) -> usize {
        self.ready.len() + self.delayed.len()
    }

    pub fn ready(&self) -> usize {
        self.ready.len()
    }

    pub fn delayed(&self) -> usize {
        self.delayed.len()
    }

    pub fn running(&self) -> usize {
        self.running.len()
    }

    /// Nothing claimed is waiting or running.
    pub fn is_empty(&self) -> bool {
        self.running.is_empty() && self.waiting() == 0
    }

    /// When the first delayed job's backoff passes.
    pub fn next_backoff(&self) -> Option<Instant> {
        self.delayed.iter().map(|(t, _)| *t).min()
    }

    /// How long the ready job waiting longest has waited.
    pub fn oldest_ready(&self, now: Instant) -> Option<Duration> {
        self.ready.iter().map(|(_, t)| now - *t).max()
    }

    /// The running jobs for `status.json`, longest running first.
    pub fn running_jobs(&self, now: Instant) -> Vec<RunningJob> {
        let mut running: Vec<_> = self.running.iter().collect();
        running.sort_by_key(|(_, r)| r.started);
        running
            .into_iter()
            .map(|(id, r)| RunningJob {
                file: r.file.clone(),
                job: id.clone(),
                stage: r.gate.stage(),
                started: r.started_at.clone(),
                elapsed_s: (now - r.started).as_secs_f64(),
            })
            .collect()
    }

    /// The running jobs' ids and gates.
    pub fn gates(&self) -> impl Iterator<Item = (&String, &Gate)> {
        self.running.iter().map(|(id, r)| (id, &*r.gate))
    }
}
