//! `paths.metrics`: the service's figures in Prometheus' text format, for
//! node_exporter's textfile collector (which reads `*.prom` files from a
//! folder; the file is rewritten atomically, with `status.json`). No
//! network listener: the collector already has one.
//!
//! The job totals are `status.json`'s (carried over across restarts); the
//! duration histogram and the bytes and triangles count from this
//! process's start (a counter reset, which Prometheus' `rate()` expects).
use std::fmt::Write;

use super::status::Status;

/// Upper bounds (seconds) of the job duration histogram's buckets.
const BUCKETS: [f64; 10] = [0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0];

/// What the metrics file counts beyond `status.json`.
#[derive(Debug, Default)]
pub struct Metrics {
    /// Published jobs per bucket of `BUCKETS` (not cumulative), and beyond the last.
    durations: [u64; BUCKETS.len() + 1],
    duration_sum_s: f64,
    bytes: u64,
    triangles: u64,
}

impl Metrics {
    /// Counts a published job: its duration, input size and triangles.
    pub fn published(&mut self, seconds: f64, bytes: u64, triangles: u64) {
        let i = BUCKETS
            .iter()
            .position(|b| seconds <= *b)
            .unwrap_or(BUCKETS.len());
        self.durations[i] += 1;
        self.duration_sum_s += seconds;
        self.bytes += bytes;
        self.triangles += triangles;
    }

    /// The text-format exposition of `status` and these counts.
    pub fn render(&self, status: &Status, last_success_unix: Option<f64>) -> String {
        let mut out = String::new();
        let mut metric = |name: &str, kind: &str, help: &str, samples: &[(String, f64)]| {
            let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} {kind}");
            for (labels, value) in samples {
                let _ = writeln!(out, "{name}{labels} {value}");
            }
        };
        let one = |v: f64| vec![(String::new(), v)];
        metric(
            "flatcut_jobs_total",
            "counter",
            "Jobs finished, by outcome (done: published; failed: moved to failed/; skipped: duplicate).",
            &[
                ("done", status.done_total),
                ("failed", status.failed_total),
                ("skipped", status.skipped_total),
            ]
            .map(|(o, n)| (format!("{{outcome=\"{o}\"}}"), n as f64)),
        );
        metric(
            "flatcut_jobs_verdict_total",
            "counter",
            "Jobs whose pipeline ran, by the verdict of their patterns (target, cuttable, defective).",
            &[
                ("target", status.verdicts.target),
                ("cuttable", status.verdicts.cuttable),
                ("defective", status.verdicts.defective),
            ]
            .map(|(v, n)| (format!("{{verdict=\"{v}\"}}"), n as f64)),
        );
        metric(
            "flatcut_queue_depth",
            "gauge",
            "Inputs waiting: in the inbox, claimed, or waiting for a retry.",
            &one(status.queue_depth as f64),
        );
        metric(
            "flatcut_in_flight",
            "gauge",
            "Jobs running on a worker.",
            &one(status.in_flight as f64),
        );
        metric(
            "flatcut_degraded",
            "gauge",
            "1 while a service problem (disk full, folder not writable) holds jobs back.",
            &one(f64::from(u8::from(status.degraded.is_some()))),
        );
        metric(
            "flatcut_input_bytes_total",
            "counter",
            "Bytes of the inputs published since the start.",
            &one(self.bytes as f64),
        );
        metric(
            "flatcut_triangles_total",
            "counter",
            "Triangles of the inputs published since the start.",
            &one(self.triangles as f64),
        );
        if let Some(t) = last_success_unix {
            metric(
                "flatcut_last_success_timestamp_seconds",
                "gauge",
                "When a job was last published (Unix time).",
                &one(t),
            );
        }
        let mut samples = Vec::new();
        let mut cumulative = 0;
        for (i, n) in self.durations.iter().enumerate() {
            cumulative += n;
            let le = BUCKETS.get(i).map_or("+Inf".to_owned(), |b| b.to_string());
            samples.push((format!("_bucket{{le=\"{le}\"}}"), cumulative as f64));
        }
        samples.push(("_sum".to_owned(), self.duration_sum_s));
        samples.push(("_count".to_owned(), cumulative as f64));
        let _ = writeln!(
            out,
            "# HELP flatcut_job_duration_seconds Time from a job's start to its publication, since the start.\n# TYPE flatcut_job_duration_seconds histogram"
        );
        for (suffix, value) in samples {
            let _ = writeln!(out, "flatcut_job_duration_seconds{suffix} {value}");
        }
        out
    }
}
