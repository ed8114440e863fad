//! Benchmark of `flatcut watch` as a whole (the real binary, real folders):
//! - throughput: 100 copies of mannequin-devil.off (25,888 triangles) dropped
//!   at once, 2 workers: files per minute from the drop to the last publish,
//!   and in steady state (first to last publish, without the settle time);
//! - latency: one file renamed into the inbox → its job folder in the outbox.
//!
//! `cargo bench --bench daemon`. The figures include `settle_ms` (printed),
//! fsyncs and the pipeline as it is on this commit. Skips when the shared
//! meshes are missing. A plain binary rather than criterion: one run of 100
//! files is the measurement, and criterion's repetition would take minutes.
use std::fs;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SETTLE_MS: u64 = 100;
const COPIES: usize = 100;
/// How long the drop may take to be published.
const LIMIT: Duration = Duration::from_secs(600);
const LATENCY_RUNS: usize = 7;

fn count_jobs(outbox: &Path) -> usize {
    fs::read_dir(outbox)
        .map(|r| {
            r.filter_map(Result::ok)
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .count()
        })
        .unwrap_or(0)
}

fn wait_until(limit: Duration, poll: Duration, mut cond: impl FnMut() -> bool) -> Option<Instant> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if cond() {
            return Some(Instant::now());
        }
        std::thread::sleep(poll);
    }
    None
}

struct Service(Child);

impl Drop for Service {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.0.id().to_string())
            .status();
        let _ = self.0.wait();
    }
}

fn main() {
    let Some(meshes) = flatcut::testing::shared_meshes() else {
        return;
    };
    let mesh = meshes.join("mannequin-devil.off");
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let config = r.join("flatcut.toml");
    // accept = "any": mannequin-devil's job keeps an unusable piece and is
    // defective; the throughput counts published jobs

    fs::write(
        &config,
        format!(
            "[paths]\ninbox = {:?}\noutbox = {:?}\nstate = {:?}\nfailed = {:?}\nlogs = {:?}\nstatus = {:?}\n\
             [watch]\nsettle_ms = {SETTLE_MS}\nrescan_s = 5\n[jobs]\nworkers = 2\nqueue = 4\naccept = \"any\"\n[log]\nlevel = \"warn\"\n",
            r.join("inbox"),
            r.join("outbox"),
            r.join("state"),
            r.join("failed"),
            r.join("logs"),
            r.join("status.json"),
        ),
    )
    .unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("watch")
        .arg("--config")
        .arg(&config)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let _service = Service(child);
    // A busy shared machine can take a while to start a process.
    wait_until(Duration::from_secs(30), Duration::from_millis(20), || {
        r.join("status.json").exists()
    })
    .expect("service ready");
    let (inbox, outbox) = (r.join("inbox"), r.join("outbox"));

    // Staged on the same file system, so dropping is one rename per file.
    let staging = r.join("staging");
    fs::create_dir(&staging).unwrap();
    for i in 0..COPIES {
        fs::copy(&mesh, staging.join(format!("devil-{i:03}.off"))).unwrap();
    }
    let t0 = Instant::now();
    for i in 0..COPIES {
        let n = format!("devil-{i:03}.off");
        fs::rename(staging.join(&n), inbox.join(&n)).unwrap();
    }
    let first = wait_until(Duration::from_secs(600), Duration::from_millis(5), || {
        count_jobs(&outbox) >= 1
    })
    .expect("first job published");
    // the rate over what was published, when the limit comes first
    let (published, last) = match wait_until(LIMIT, Duration::from_millis(20), || {
        count_jobs(&outbox) >= COPIES
    }) {
        Some(last) => (COPIES, last),
        None => {
            let published = count_jobs(&outbox);
            println!(
                "  only {published} of {COPIES} published within the {} s limit",
                LIMIT.as_secs()
            );
            (published, Instant::now())
        }
    };
    let total = last - t0;
    let steady = last - first;
    let failed = fs::read_dir(r.join("failed")).unwrap().count();
    let reports: Vec<serde_json::Value> = fs::read_dir(&outbox)
        .unwrap()
        .filter_map(Result::ok)
        .filter_map(|e| serde_json::from_slice(&fs::read(e.path().join("report.json")).ok()?).ok())
        .collect();
    let mut pipeline_ms: Vec<f64> = reports
        .iter()
        .filter_map(|v| {
            Some(
                v["timings_ms"]
                    .as_object()?
                    .iter()
                    .filter(|(k, _)| !k.ends_with("_cpu") && *k != "total")
                    .filter_map(|(_, t)| t.as_f64())
                    .sum(),
            )
        })
        .collect();
    pipeline_ms.sort_by(f64::total_cmp);
    // the nest's own time (report nest.ms) against its limit
    let mut nest_ms: Vec<f64> = reports
        .iter()
        .filter_map(|v| v["nest"]["ms"].as_f64())
        .collect();
    nest_ms.sort_by(f64::total_cmp);
    println!(
        "daemon throughput: {COPIES} x mannequin-devil.off (25,888 triangles), 2 workers, settle_ms = {SETTLE_MS}"
    );
    println!(
        "  drop to last publish: {:.2} s = {:.0} files/min; first to last publish: {:.2} s = {:.0} files/min; failed: {failed}",
        total.as_secs_f64(),
        published as f64 / total.as_secs_f64() * 60.0,
        steady.as_secs_f64(),
        published.saturating_sub(1) as f64 / steady.as_secs_f64() * 60.0,
    );
    if !pipeline_ms.is_empty() {
        println!(
            "  pipeline time per job (report.json timings_ms, sum of stages): median {:.1} ms",
            pipeline_ms[pipeline_ms.len() / 2]
        );
    }
    if !nest_ms.is_empty() {
        println!(
            "  nest per job (report.json nest.ms, [nest] time_limit_ms = {}): median {:.1} ms, max {:.1} ms, {} of {} over the limit",
            flatcut::nest::NestParams::default().time_limit_ms,
            nest_ms[nest_ms.len() / 2],
            nest_ms[nest_ms.len() - 1],
            nest_ms
                .iter()
                .filter(|&&ms| ms > flatcut::nest::NestParams::default().time_limit_ms as f64)
                .count(),
            nest_ms.len()
        );
    }

    let mut latencies = Vec::new();
    for k in 0..LATENCY_RUNS {
        let n = format!("single-{k}.off");
        fs::copy(&mesh, staging.join(&n)).unwrap();
        let before = count_jobs(&outbox);
        let t = Instant::now();
        fs::rename(staging.join(&n), inbox.join(&n)).unwrap();
        let done = wait_until(Duration::from_secs(60), Duration::from_millis(1), || {
            count_jobs(&outbox) > before
        })
        .expect("single job published");
        latencies.push((done - t).as_secs_f64() * 1e3);
        std::thread::sleep(Duration::from_millis(200));
    }
    latencies.sort_by(f64::total_cmp);
    println!(
        "daemon latency, drop (rename into inbox) to published job folder, {LATENCY_RUNS} runs: median {:.0} ms, min {:.0}, max {:.0} (settle_ms = {SETTLE_MS} of it)",
        latencies[LATENCY_RUNS / 2],
        latencies[0],
        latencies[LATENCY_RUNS - 1]
    );
}
