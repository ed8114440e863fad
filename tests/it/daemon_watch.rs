//! `flatcut watch` end to end: the real binary on temporary folders, with
//! short settle/rescan times. Slow and panicking jobs come from the
//! documented test-only `FLATCUT_FAULT_INJECT` (see `src/daemon/fault.rs`).

use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::time::{Duration, Instant};

use crate::support;
use crate::support::daemon::{self, Site, wait_for};

/// Triangle limit of the tests: head.off (2918 triangles) is over it,
/// patch-01.off (1396) and ALSTOM_TEST4.off (2033) are under.
const JOBS: &str = "workers = 2\nmax_triangles = 2500";
/// [`JOBS`] with each nest capped at 50 ms: the floods are about where
/// files end, not about the nest (ALSTOM_TEST4's runs to its 500 ms
/// limit, two thirds of its job), and must end within their bound on a
/// loaded 2-core CI machine.
const FLOOD_JOBS: &str = "workers = 2\nmax_triangles = 2500\n[nest]\ntime_limit_ms = 50";

/// A one-triangle ASCII STL.
const TINY_STL: &[u8] = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

fn sorted(v: impl IntoIterator<Item = String>) -> Vec<String> {
    let mut v: Vec<_> = v.into_iter().collect();
    v.sort();
    v
}

/// Every input ends in exactly one place, and nothing is in between.
fn assert_settled(site: &Site, valid: &[String], bad: &[String]) {
    // A job's folder is removed from processing just after it is published.
    wait_for(Duration::from_secs(5), || site.processing_count() == 0);
    assert_eq!(
        site.published_inputs(),
        sorted(valid.iter().cloned()),
        "outbox"
    );
    assert_eq!(
        site.jobs().len(),
        valid.len(),
        "one job folder per valid input"
    );
    assert_eq!(site.failed_inputs(), sorted(bad.iter().cloned()), "failed/");
    assert_eq!(
        site.failed_all().len(),
        2 * bad.len(),
        "each failed input has its error file, nothing else"
    );
    assert_eq!(site.processing_count(), 0, "nothing left in processing");
    assert!(
        site.hidden_in_outbox().is_empty(),
        "no build folder left: {:?}",
        site.hidden_in_outbox()
    );
}

#[test]
fn two_hundred_mixed_files_dropped_at_once_each_end_in_one_place() {
    // all 200 within 240 s: a deadline for "each ends in one place", not
    // the throughput figure (the daemon benchmark's). 75 small panels, 25
    // each of patch-01 and ALSTOM_TEST4 (1.5 s a job: its parts fold):
    // 16 s alone on this 2-core machine. With 75 of patch-01 and 50 of
    // ALSTOM_TEST4 here, and patch-01 in two_instances, the integration
    // tests took 144 s instead of 125 (207 s of CPU instead of 170)
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let alstom = shared_mesh!("ALSTOM_TEST4.off");
    let head = shared_mesh!("head.off");
    let pig = shared_mesh!("pig.stl");
    let tmp = tempfile::tempdir().unwrap();
    let small = support::small_panel(tmp.path());
    let site = Site::new(tmp.path(), "a");
    site.write_config(FLOOD_JOBS, "");
    let mut service = site.start(None);

    let truncated = fs::read(&pig).unwrap()[..20_000].to_vec();
    let (mut valid, mut bad) = (Vec::new(), Vec::new());
    let mut problems = Vec::new();
    for i in 0..200 {
        match i % 8 {
            // most of the valid files small, so that the flood is of files,
            // not of pipeline time
            0 | 1 | 4 => {
                let name = format!("small-{i:03}.stl");
                site.drop_file(&small, &name);
                valid.push(name);
            }
            2 => {
                let name = format!("patch-{i:03}.off");
                site.drop_file(&patch, &name);
                valid.push(name);
            }
            3 => {
                let name = format!("panel-{i:03}.OFF");
                site.drop_file(&alstom, &name);
                valid.push(name);
            }
            5 => {
                let name = format!("empty-{i:03}.off");
                site.drop_bytes(b"", &name);
                problems.push((name.clone(), "empty"));
                bad.push(name);
            }
            6 => {
                let name = if i % 16 == 6 {
                    format!("garbage-{i:03}.stl")
                } else {
                    format!("truncated-{i:03}.stl")
                };
                if name.starts_with("garbage") {
                    site.drop_bytes(&[0xA5; 3000], &name);
                } else {
                    site.drop_bytes(&truncated, &name);
                }
                bad.push(name);
            }
            _ => {
                let name = format!("head-{i:03}.off");
                site.drop_file(&head, &name);
                problems.push((name.clone(), "limit"));
                bad.push(name);
            }
        }
    }
    let total = valid.len() + bad.len();
    assert!(
        wait_for(Duration::from_secs(240), || site.jobs().len()
            + site.failed_inputs().len()
            >= total
            && site.processing_count() == 0),
        "only {} published and {} failed of {total}; stderr:\n{}",
        site.jobs().len(),
        site.failed_inputs().len(),
        site.stderr()
    );
    assert_settled(&site, &valid, &bad);
    assert!(
        fs::read_dir(site.inbox()).unwrap().next().is_none(),
        "inbox emptied"
    );
    assert_eq!(
        daemon::visible(&site.archive()).len(),
        valid.len(),
        "inputs archived"
    );

    for name in &bad {
        let e = site.error_json(name);
        let reason = e["reason"].as_str().unwrap();
        assert!(
            reason.contains(name.as_str()),
            "{name}: the reason names the file: {reason}"
        );
        assert!(
            !reason.contains("processing"),
            "{name}: names the input, not its claim: {reason}"
        );
        assert_eq!(e["stage"], "load", "{name}");
        assert_eq!(e["attempts"], 1, "{name}");
        assert_eq!(e["sha256"].as_str().map(str::len), Some(64), "{name}");
        assert!(
            e["time"].as_str().is_some_and(|t| t.starts_with("20")),
            "{name}"
        );
    }
    for (name, word) in &problems {
        let reason = site.failure_reason(name);
        assert!(
            reason.contains(word),
            "{name}: expected {word:?} in {reason}"
        );
    }
    assert!(wait_for(Duration::from_secs(3), || {
        let s = site.status();
        s["done_total"] == valid.len()
            && s["failed_total"] == bad.len()
            && s["queue_depth"] == 0
            && s["in_flight"] == 0
    }));
    let s = site.status();
    assert_eq!(
        s["last_success"]["file"]
            .as_str()
            .map(|f| valid.iter().any(|v| v == f)),
        Some(true)
    );
    assert_eq!(s["watcher"], "inotify");
    assert!(s["last_rescan"].is_string());
    assert_eq!(service.stop().code(), Some(0));

    // Each job's log events carry job, file, stage, ms and outcome.
    let log = fs::read_to_string(site.log_file()).unwrap();
    let published: Vec<serde_json::Value> = log
        .lines()
        .map(|l| serde_json::from_str(l).expect("each log line is one JSON object"))
        .filter(|e: &serde_json::Value| e["outcome"] == "done")
        .collect();
    assert_eq!(published.len(), valid.len());
    for e in &published {
        for key in ["job", "file", "stage", "ms"] {
            assert!(!e[key].is_null(), "{key} missing in {e}");
        }
    }
}

#[test]
fn a_slowly_written_file_is_processed_once_and_complete() {
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "settle_ms = 400");
    let _service = site.start(None);
    let bytes = fs::read(&patch).unwrap();
    // Written in place, in 6 pieces, with pauses of 300 ms (over half the
    // settle time): never quiet long enough to be taken half-written.
    let mut f = fs::File::create(site.inbox().join("slow.off")).unwrap();
    for piece in bytes.chunks(bytes.len().div_ceil(6)) {
        f.write_all(piece).unwrap();
        f.flush().unwrap();
        std::thread::sleep(Duration::from_millis(300));
    }
    drop(f);
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs().len() == 1),
        "{}",
        site.stderr()
    );
    std::thread::sleep(Duration::from_millis(1500)); // a second job would show by now
    assert_settled(&site, &["slow.off".into()], &[]);
    let report = daemon::read_json(&site.outbox().join("slow/report.json")).unwrap();
    assert_eq!(report["input"]["bytes"], bytes.len());
    assert_eq!(report["whole"]["triangles"], 1396);
}

#[test]
fn kill_9_while_jobs_run_then_restart_loses_and_duplicates_nothing() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(Some("delay:3000:slow"));
    let names: Vec<String> = (0..6).map(|i| format!("slow-{i}.off")).collect();
    for n in &names {
        site.drop_file(&patch, n);
    }
    assert!(wait_for(
        Duration::from_secs(10),
        || site.status()["in_flight"] == 2
    ));
    service.kill9();
    assert!(
        site.processing_count() >= 2,
        "claimed jobs were interrupted"
    );

    let mut service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(20), || site.jobs().len() == names.len()
            && site.processing_count() == 0),
        "{}",
        site.stderr()
    );
    assert_settled(&site, &names, &[]);
    let log = fs::read_to_string(site.log_file()).unwrap();
    assert!(
        log.contains("requeued after an unfinished attempt"),
        "the attempt was counted"
    );
    assert_eq!(service.stop().code(), Some(0));
}

#[test]
fn files_that_arrive_while_the_service_is_down_are_processed_after_start() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    site.create_inbox();
    let names: Vec<String> = (0..5).map(|i| format!("early-{i}.off")).collect();
    for n in &names {
        site.drop_file(&patch, n);
    }
    let _service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs().len() == names.len()),
        "{}",
        site.stderr()
    );
    assert_settled(&site, &names, &[]);
}

#[test]
fn two_instances_on_one_inbox_process_each_file_exactly_once() {
    // all 60 within 60 s: a deadline, not the throughput figure (the
    // daemon benchmark's). Small panels: 3 s alone on this 2-core machine
    let _timed = support::timed();
    let tmp = tempfile::tempdir().unwrap();
    let panel = support::small_panel(tmp.path());
    let (a, b) = (Site::new(tmp.path(), "a"), Site::new(tmp.path(), "b"));
    a.write_config(FLOOD_JOBS, "settle_ms = 100");
    b.write_config(FLOOD_JOBS, "settle_ms = 100");
    let _sa = a.start(None);
    let _sb = b.start(None);
    let names: Vec<String> = (0..60).map(|i| format!("shared-{i:02}.stl")).collect();
    for n in &names {
        a.drop_file(&panel, n);
    }
    assert!(
        wait_for(Duration::from_secs(60), || a.jobs().len() >= names.len()
            && a.processing_count() + b.processing_count() == 0),
        "{}\n{}",
        a.stderr(),
        b.stderr()
    );
    std::thread::sleep(Duration::from_millis(500));
    assert_settled(&a, &names, &[]);
    assert!(
        a.jobs().iter().all(|j| !j.ends_with("-2")),
        "no input published twice"
    );
    let archived: BTreeSet<String> = daemon::visible(&a.archive())
        .into_iter()
        .chain(daemon::visible(&b.archive()))
        .collect();
    let (na, nb) = (
        daemon::visible(&a.archive()).len(),
        daemon::visible(&b.archive()).len(),
    );
    assert_eq!(
        na + nb,
        names.len(),
        "each input archived by exactly one instance"
    );
    assert_eq!(archived.len(), names.len());
    let (da, db) = (
        a.status()["done_total"].as_u64().unwrap(),
        b.status()["done_total"].as_u64().unwrap(),
    );
    assert_eq!((da, db), (na as u64, nb as u64));
}

#[test]
fn a_second_instance_on_the_same_state_folder_is_refused_with_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let _first = site.start(None);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("watch")
        .arg("--config")
        .arg(site.config_file())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another flatcut instance"));
}

#[test]
fn sigterm_lets_running_jobs_finish_within_the_grace_period() {
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(&format!("{JOBS}\nshutdown_grace_s = 10"), "");
    let mut service = site.start(Some("delay:1000:slow"));
    let names: Vec<String> = (0..4).map(|i| format!("slow-{i}.off")).collect();
    for n in &names {
        site.drop_file(&patch, n);
    }
    assert!(wait_for(
        Duration::from_secs(10),
        || site.status()["in_flight"] == 2
    ));
    let t = Instant::now();
    service.signal("TERM");
    let exit = service
        .wait_exit(Duration::from_secs(10))
        .expect("exits within the grace period");
    assert_eq!(exit.code(), Some(0));
    assert!(
        t.elapsed() < Duration::from_secs(3),
        "waited only for the running jobs"
    );
    assert_eq!(site.jobs().len(), 2, "the two running jobs finished");
    assert_eq!(site.status()["state"], "stopped");
    // The two claimed but not started are still there, and are done after a restart.
    let _service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs().len() == 4),
        "{}",
        site.stderr()
    );
    assert_settled(&site, &names, &[]);
}

#[test]
fn sigterm_past_the_grace_period_exits_and_leaves_jobs_for_the_next_start() {
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(
        &format!("{JOBS}\nshutdown_grace_s = 1\nmax_attempts = 1"),
        "",
    );
    let mut service = site.start(Some("delay:5000:slow"));
    let names: Vec<String> = (0..3).map(|i| format!("slow-{i}.off")).collect();
    for n in &names {
        site.drop_file(&patch, n);
    }
    assert!(wait_for(
        Duration::from_secs(10),
        || site.status()["in_flight"] == 2
    ));
    let t = Instant::now();
    service.signal("TERM");
    let exit = service
        .wait_exit(Duration::from_secs(4))
        .expect("exits soon after the grace period");
    assert_eq!(exit.code(), Some(0));
    let took = t.elapsed();
    assert!(
        took >= Duration::from_millis(900) && took < Duration::from_secs(3),
        "took {took:?}"
    );
    assert!(site.jobs().is_empty());
    assert_eq!(
        site.processing_count(),
        3,
        "nothing lost: all three wait in processing"
    );
    // An interrupted attempt does not count: with max_attempts = 1 they still run.
    let _service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs().len() == 3),
        "{}",
        site.stderr()
    );
    assert_settled(&site, &names, &[]);
}

#[test]
fn a_panicking_job_and_an_over_limit_input_fail_with_reason_and_service_keeps_serving() {
    let patch = shared_mesh!("patch-01.off");
    let head = shared_mesh!("head.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(Some("panic:boom"));
    site.drop_file(&patch, "boom.off");
    site.drop_file(&head, "big.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.failed_inputs().len() == 2),
        "{}",
        site.stderr()
    );
    let panic = site.error_json("boom.off");
    assert!(
        panic["reason"].as_str().unwrap().contains("panicked"),
        "{panic}"
    );
    assert!(panic["stage"].is_null());
    let big = site.error_json("big.off");
    let reason = big["reason"].as_str().unwrap();
    assert!(
        reason.contains("2918") && reason.contains("2500"),
        "{reason}"
    );
    assert_eq!(big["stage"], "load");

    site.drop_file(&patch, "after.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs() == ["after"]),
        "{}",
        site.stderr()
    );
    assert!(service.is_running());
    assert_settled(
        &site,
        &["after.off".into()],
        &["big.off".into(), "boom.off".into()],
    );
}

#[test]
fn an_overrunning_job_is_retried_then_failed_and_its_late_result_discarded() {
    let _timed = support::timed();
    let tmp = tempfile::tempdir().unwrap();
    // A flat 8 × 8 grid: the quick job has to finish well within the 1 s
    // limit on a loaded 2-core machine (patch-01 took 0.7-0.9 s alone in
    // the test build, and overran in CI).
    let patch = tmp.path().join("flat.off");
    flatcut::mesh::write_off(
        &patch,
        &support::grid(8, 8, |u, v| [100.0 * u, 100.0 * v, 0.0]),
    )
    .unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 3\ntimeout_s = 1\nmax_attempts = 2", "");
    let mut service = site.start(Some("delay:2500:slow"));
    site.drop_file(&patch, "slow.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.failed_inputs().len() == 1),
        "{}",
        site.stderr()
    );
    let e = site.error_json("slow.off");
    assert!(
        e["reason"]
            .as_str()
            .unwrap()
            .contains("timed out after 1 s"),
        "{e}"
    );
    assert_eq!(e["attempts"], 2);
    site.drop_file(&patch, "quick.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs().len() == 1),
        "{}",
        site.stderr()
    );
    // The abandoned attempts return (2.5 s) and are discarded, not published.
    assert!(wait_for(
        Duration::from_secs(5),
        || site.status()["overrunning"] == 0
    ));
    assert_settled(&site, &["quick.off".into()], &["slow.off".into()]);
    assert_eq!(service.stop().code(), Some(0));
}

#[test]
fn when_every_worker_is_held_by_an_overrun_the_service_exits_1_for_a_restart() {
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 1\ntimeout_s = 1\nmax_attempts = 3", "");
    let mut service = site.start(Some("delay:20000:stuck"));
    site.drop_file(&patch, "stuck.off");
    let exit = service
        .wait_exit(Duration::from_secs(10))
        .expect("the service gives up");
    assert_eq!(exit.code(), Some(1));
    assert_eq!(
        site.processing_count(),
        1,
        "the job stays journalled for the next start"
    );
}

#[test]
fn sighup_reloads_the_config_and_an_invalid_one_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "extensions = [\"off\"]");
    let mut service = site.start(None);
    site.drop_bytes(TINY_STL, "one.stl");
    std::thread::sleep(Duration::from_millis(800));
    assert!(site.jobs().is_empty(), "stl is not allowed yet");

    site.write_config(JOBS, "extensions = [\"off\", \"stl\"]");
    service.signal("HUP");
    assert!(
        wait_for(Duration::from_secs(5), || site.jobs() == ["one"]),
        "{}",
        site.stderr()
    );

    let log = fs::read_to_string(site.log_file()).unwrap();
    assert!(
        log.lines()
            .any(|l| l.contains("configuration reloaded") && l.contains("watch.extensions")),
        "the reload says what changed"
    );

    fs::write(site.config_file(), "[jobs]\nwrokers = 2\n").unwrap();
    service.signal("HUP");
    site.drop_bytes(TINY_STL, "two.stl");
    assert!(
        wait_for(Duration::from_secs(5), || site.jobs().len() == 2),
        "{}",
        site.stderr()
    );
    assert!(service.is_running());
    assert!(
        site.stderr().contains("wrokers"),
        "the refusal names the key"
    );
    // A reload runs check-config's checks: a filter that would silence the log.
    site.write_config(JOBS, "extensions = [\"off\", \"stl\"]");
    let good = fs::read_to_string(site.config_file()).unwrap();
    fs::write(
        site.config_file(),
        good.replace("level = \"info\"", "level = \"loud\""),
    )
    .unwrap();
    service.signal("HUP");
    assert!(
        wait_for(Duration::from_secs(5), || site
            .stderr()
            .contains("log.level")),
        "{}",
        site.stderr()
    );
    site.drop_bytes(TINY_STL, "three.stl");
    assert!(
        wait_for(Duration::from_secs(5), || site.jobs().len() == 3),
        "still running on the old configuration, still logging: {}",
        site.stderr()
    );
}

#[test]
fn hidden_temporary_unknown_and_special_files_are_not_processed() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let _service = site.start(None);
    let ignored = [
        ".hidden.off",
        "upload.off.part",
        "copy.off.tmp",
        "edit.off~",
        "._mac.off",
        "notes.txt",
    ];
    for n in ignored {
        fs::copy(&patch, site.inbox().join(n)).unwrap();
    }
    fs::write(site.inbox().join(".~lock.x.off#"), "lock").unwrap();
    std::os::unix::fs::symlink(&patch, site.inbox().join("link.off")).unwrap();
    let fifo = site.inbox().join("pipe.off");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    site.drop_file(&patch, "real.off");
    assert!(wait_for(Duration::from_secs(10), || site.jobs().len() == 1
        && site.failed_inputs().len() == 2));
    std::thread::sleep(Duration::from_millis(800));
    assert_settled(
        &site,
        &["real.off".into()],
        &["link.off".into(), "pipe.off".into()],
    );
    for n in ["link.off", "pipe.off"] {
        let reason = site.failure_reason(n);
        assert!(reason.contains("not a regular file"), "{n}: {reason}");
    }
    let left = daemon::names(&site.inbox());
    for n in ignored {
        assert!(left.iter().any(|l| l == n), "{n} left alone");
    }
}

/// An inbox that cannot be listed (replaced by a regular file) is tried
/// again after a backoff, logged once and shown as `degraded`; once it is
/// a folder again, files are taken and the service is no longer degraded.
/// Tried again at once, the loop logged 30,000 errors a second, rotated
/// the whole log history away and froze status.json.
#[test]
fn an_inbox_that_cannot_be_listed_is_retried_after_a_backoff() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    site.create_inbox();
    let _service = site.start(None);
    let moved = tmp.path().join("inbox-moved");
    fs::rename(site.inbox(), &moved).unwrap();
    fs::write(site.inbox(), "not a folder").unwrap();
    assert!(
        wait_for(
            Duration::from_secs(10),
            || site.status()["degraded"]["reason"] == "the inbox cannot be listed"
        ),
        "{}",
        site.stderr()
    );
    std::thread::sleep(Duration::from_secs(3));
    let errors = site.stderr().matches("cannot list the inbox").count();
    assert!((1..=2).contains(&errors), "{errors} errors logged");
    fs::remove_file(site.inbox()).unwrap();
    fs::rename(&moved, site.inbox()).unwrap();
    site.drop_file(&patch, "after.off");
    assert!(
        wait_for(Duration::from_secs(20), || site.jobs().len() == 1),
        "{}",
        site.stderr()
    );
    assert!(
        wait_for(Duration::from_secs(5), || site.status()["degraded"]
            .is_null()),
        "{}",
        site.status()
    );
}

/// A file over `[mesh] max_bytes` fails at once with the reader's words,
/// before it is hashed: a sparse 64 GiB file (no disk used) held its job
/// slot for minutes while the journal's sha256 read it.
#[test]
fn a_file_over_the_size_limit_fails_without_being_read() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    site.create_inbox();
    let _service = site.start(None);
    // made sparse in place (a copy would write the 64 GiB), then renamed in
    let upload = site.inbox().join(".huge.stl.upload");
    fs::File::create(&upload)
        .and_then(|f| f.set_len(64 << 30))
        .unwrap();
    fs::rename(&upload, site.inbox().join("huge.stl")).unwrap();
    assert!(
        wait_for(Duration::from_secs(20), || site.failed_inputs().len() == 1),
        "{}",
        site.stderr()
    );
    let reason = site.failure_reason("huge.stl");
    assert!(
        reason.contains("huge.stl") && reason.contains("over the configured limit"),
        "{reason}"
    );
    assert_eq!(site.error_json("huge.stl")["stage"], "load");
}

#[test]
fn same_content_under_another_name_is_skipped_when_configured_and_logged() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(&format!("{JOBS}\nduplicates = \"skip\""), "");
    let _service = site.start(None);
    site.drop_file(&patch, "first.off");
    assert!(wait_for(Duration::from_secs(10), || site.jobs().len() == 1));
    site.drop_file(&patch, "again.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.status()["skipped_total"]
            == 1),
        "{}",
        site.stderr()
    );
    assert_eq!(site.jobs(), ["first"]);
    assert_eq!(daemon::visible(&site.archive()), ["again.off", "first.off"]);
    let log = fs::read_to_string(site.log_file()).unwrap();
    assert!(
        log.lines()
            .any(|l| l.contains("\"outcome\":\"duplicate\"") && l.contains("again.off"))
    );
}

#[test]
fn watch_with_a_bad_config_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("bad.toml");
    fs::write(&file, "[jobs]\nmax_attempts = 0\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("watch")
        .arg("--config")
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("jobs.max_attempts"));
}

#[test]
fn watcher_events_alone_bring_a_file_in_with_inotify_and_with_polling() {
    let patch = shared_mesh!("patch-01.off");
    for (mode, watch) in [
        ("inotify", "rescan_s = 600"),
        (
            "poll",
            "rescan_s = 600\npoll = true\npoll_interval_ms = 200",
        ),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let site = Site::new(tmp.path(), "a");
        site.write_config(JOBS, watch);
        let _service = site.start(None);
        assert_eq!(site.status()["watcher"], mode);
        // After the first listing only an event can make the service look again.
        std::thread::sleep(Duration::from_millis(300));
        site.drop_file(&patch, "evented.off");
        assert!(
            wait_for(Duration::from_secs(5), || site.jobs().len() == 1),
            "{mode}: {}",
            site.stderr()
        );
    }
}

#[test]
fn systemd_hears_ready_watchdog_pings_and_stopping() {
    let _timed = support::timed();
    use std::os::unix::net::UnixDatagram;
    let tmp = tempfile::tempdir().unwrap();
    let socket_path = tmp.path().join("notify.sock");
    let socket = UnixDatagram::bind(&socket_path).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let sock = socket_path.display().to_string();
    // WatchdogSec=0.4 s: the service pings every 0.2 s while its loop runs.
    let mut service = site.start_env(
        None,
        &[("NOTIFY_SOCKET", &sock), ("WATCHDOG_USEC", "400000")],
    );
    let mut messages = Vec::new();
    let mut buf = [0u8; 4096];
    let t = Instant::now();
    while t.elapsed() < Duration::from_millis(1500) {
        if let Ok(n) = socket.recv(&mut buf) {
            messages.push(String::from_utf8_lossy(&buf[..n]).into_owned());
        }
    }
    assert!(
        messages
            .first()
            .is_some_and(|m| m.lines().any(|l| l == "READY=1")),
        "{messages:?}"
    );
    let pings = messages
        .iter()
        .filter(|m| m.lines().any(|l| l == "WATCHDOG=1"))
        .count();
    assert!(
        (4..=12).contains(&pings),
        "about one ping per 0.2 s, got {pings}: {messages:?}"
    );
    service.signal("TERM");
    let mut stopping = false;
    let t = Instant::now();
    while !stopping && t.elapsed() < Duration::from_secs(5) {
        if let Ok(n) = socket.recv(&mut buf) {
            stopping = String::from_utf8_lossy(&buf[..n])
                .lines()
                .any(|l| l == "STOPPING=1");
        }
    }
    assert!(stopping);
    assert_eq!(
        service
            .wait_exit(Duration::from_secs(5))
            .and_then(|s| s.code()),
        Some(0)
    );
}

#[test]
fn a_name_that_is_not_utf8_is_warned_about_once_not_at_every_scan() {
    use std::os::unix::ffi::OsStrExt;
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(None);
    let raw = std::ffi::OsStr::from_bytes(b"scan-\xff.stl");
    fs::write(site.inbox().join(raw), TINY_STL).unwrap();
    // rescan_s = 1: three rescans at least.
    std::thread::sleep(Duration::from_millis(3500));
    assert_eq!(service.stop().code(), Some(0));
    let log = fs::read_to_string(site.log_file()).unwrap();
    let warnings = log.lines().filter(|l| l.contains("not UTF-8")).count();
    assert_eq!(warnings, 1, "{log}");
}

#[test]
fn status_lists_running_jobs_and_keeps_its_totals_across_a_restart() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(Some("delay:1500:slow"));
    site.drop_file(&patch, "slow.off");
    assert!(
        wait_for(Duration::from_secs(10), || {
            let s = site.status();
            s["running"][0]["file"] == "slow.off"
                && s["running"][0]["stage"] == "pipeline"
                && s["running"][0]["elapsed_s"]
                    .as_f64()
                    .is_some_and(|e| e > 0.2)
        }),
        "{}",
        site.status()
    );
    let running = site.status()["running"][0].clone();
    assert!(
        running["job"].is_string() && running["started"].is_string(),
        "{running}"
    );
    site.drop_bytes(b"", "empty.off");
    assert!(wait_for(Duration::from_secs(10), || {
        let s = site.status();
        s["done_total"] == 1 && s["failed_total"] == 1 && s["running"] == serde_json::json!([])
    }));
    assert_eq!(site.status()["last_failure"]["file"], "empty.off");
    assert_eq!(service.stop().code(), Some(0));
    let _service = site.start(None);
    let s = site.status();
    assert_eq!(
        (s["done_total"].as_u64(), s["failed_total"].as_u64()),
        (Some(1), Some(1))
    );
    assert_eq!(s["last_success"]["file"], "slow.off");
    assert_eq!(s["last_failure"]["file"], "empty.off");
}

/// One sample: metric name, labels, value.
type Sample = (String, Vec<(String, String)>, f64);

/// The samples of a Prometheus text-format exposition, checked against the
/// format's grammar: `# HELP name text`, `# TYPE name kind` before the
/// metric's samples, samples `name{label="value",...} value`.
fn parse_prometheus(text: &str) -> Vec<Sample> {
    let is_name = |n: &str| {
        let mut c = n.chars();
        c.next()
            .is_some_and(|f| f.is_ascii_alphabetic() || f == '_' || f == ':')
            && c.all(|x| x.is_ascii_alphanumeric() || x == '_' || x == ':')
    };
    let mut types: std::collections::HashMap<String, String> = Default::default();
    let mut samples = Vec::new();
    for line in text.lines().filter(|l| !l.is_empty()) {
        if let Some(rest) = line.strip_prefix("# ") {
            let mut parts = rest.splitn(3, ' ');
            let (kw, name, arg) = (parts.next(), parts.next().unwrap(), parts.next().unwrap());
            assert!(is_name(name), "{line}");
            match kw {
                Some("HELP") => {}
                Some("TYPE") => {
                    assert!(["counter", "gauge", "histogram", "summary", "untyped"].contains(&arg));
                    assert!(
                        types.insert(name.to_owned(), arg.to_owned()).is_none(),
                        "one TYPE: {line}"
                    );
                }
                _ => panic!("bad comment line {line}"),
            }
            continue;
        }
        let (series, value) = line.rsplit_once(' ').expect("name value");
        let value: f64 = match value {
            "+Inf" => f64::INFINITY,
            v => v.parse().unwrap_or_else(|_| panic!("value in {line}")),
        };
        let (name, labels) = match series.split_once('{') {
            Some((n, l)) => {
                let l = l.strip_suffix('}').expect("labels end with }");
                let labels = l
                    .split(',')
                    .map(|kv| {
                        let (k, v) = kv.split_once('=').expect("label=value");
                        assert!(is_name(k), "{line}");
                        let v = v
                            .strip_prefix('"')
                            .and_then(|v| v.strip_suffix('"'))
                            .expect("quoted");
                        (k.to_owned(), v.to_owned())
                    })
                    .collect();
                (n, labels)
            }
            None => (series, Vec::new()),
        };
        assert!(is_name(name), "{line}");
        let family = ["_bucket", "_sum", "_count"]
            .iter()
            .find_map(|s| {
                name.strip_suffix(s)
                    .filter(|b| types.get(*b).is_some_and(|t| t == "histogram"))
            })
            .unwrap_or(name);
        assert!(types.contains_key(family), "a TYPE before {line}");
        samples.push((name.to_owned(), labels, value));
    }
    samples
}

#[test]
fn the_metrics_file_parses_and_its_counters_equal_the_folders() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(None);
    for i in 0..3 {
        site.drop_file(&patch, &format!("good-{i}.off"));
    }
    site.drop_bytes(b"", "bad-0.off");
    site.drop_bytes(b"", "bad-1.off");
    assert!(wait_for(Duration::from_secs(20), || site.jobs().len() == 3
        && site.failed_inputs().len() == 2
        && site.processing_count() == 0));
    let value = |samples: &[Sample], name: &str, label: Option<(&str, &str)>| {
        samples
            .iter()
            .find(|(n, l, _)| {
                n == name && label.is_none_or(|(k, v)| l.iter().any(|(lk, lv)| lk == k && lv == v))
            })
            .map(|s| s.2)
    };
    assert!(
        wait_for(Duration::from_secs(3), || {
            let text = fs::read_to_string(site.metrics_file()).unwrap_or_default();
            let s = parse_prometheus(&text);
            value(&s, "flatcut_jobs_total", Some(("outcome", "done"))) == Some(3.0)
                && value(&s, "flatcut_in_flight", None) == Some(0.0)
        }),
        "{}",
        fs::read_to_string(site.metrics_file()).unwrap_or_default()
    );
    let text = fs::read_to_string(site.metrics_file()).unwrap();
    let s = parse_prometheus(&text);
    let done = site.jobs().len() as f64;
    assert_eq!(
        value(&s, "flatcut_jobs_total", Some(("outcome", "done"))),
        Some(done)
    );
    assert_eq!(
        value(&s, "flatcut_jobs_total", Some(("outcome", "failed"))),
        Some(site.failed_inputs().len() as f64)
    );
    assert_eq!(value(&s, "flatcut_queue_depth", None), Some(0.0));
    assert_eq!(
        value(&s, "flatcut_triangles_total", None),
        Some(3.0 * 1396.0)
    );
    let bytes = fs::metadata(&patch).unwrap().len() as f64;
    assert_eq!(
        value(&s, "flatcut_input_bytes_total", None),
        Some(3.0 * bytes)
    );
    assert_eq!(
        value(&s, "flatcut_job_duration_seconds_count", None),
        Some(done)
    );
    assert_eq!(
        value(
            &s,
            "flatcut_job_duration_seconds_bucket",
            Some(("le", "+Inf"))
        ),
        Some(done)
    );
    let buckets: Vec<f64> = s
        .iter()
        .filter(|(n, _, _)| n == "flatcut_job_duration_seconds_bucket")
        .map(|b| b.2)
        .collect();
    assert!(
        buckets.windows(2).all(|w| w[0] <= w[1]),
        "cumulative buckets"
    );
    assert!(value(&s, "flatcut_last_success_timestamp_seconds", None).is_some_and(|t| t > 1.7e9));
    assert_eq!(service.stop().code(), Some(0));
}

#[test]
fn a_file_with_an_mtime_in_the_future_is_processed_and_the_skew_reported_once() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(None);
    let tmp_name = site.inbox().join(".ahead.off.upload");
    fs::copy(&patch, &tmp_name).unwrap();
    let ahead = std::time::SystemTime::now() + Duration::from_secs(3600);
    fs::File::options()
        .write(true)
        .open(&tmp_name)
        .unwrap()
        .set_modified(ahead)
        .unwrap();
    fs::rename(&tmp_name, site.inbox().join("ahead.off")).unwrap();
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs() == ["ahead"]),
        "{}",
        site.stderr()
    );
    assert_eq!(service.stop().code(), Some(0));
    let log = fs::read_to_string(site.log_file()).unwrap();
    let warnings = log
        .lines()
        .filter(|l| l.contains("mtime is in the future"))
        .count();
    assert_eq!(warnings, 1, "{log}");
}

#[test]
fn a_deleted_and_recreated_inbox_is_watched_again() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    // No rescan during the test: only the watcher can bring the file in.
    site.write_config(JOBS, "rescan_s = 600");
    let _service = site.start(None);
    fs::remove_dir(site.inbox()).unwrap();
    fs::create_dir(site.inbox()).unwrap();
    std::thread::sleep(Duration::from_millis(2500)); // the folder is checked every 2 s
    site.drop_file(&patch, "after.off");
    assert!(
        wait_for(Duration::from_secs(5), || site.jobs() == ["after"]),
        "{}",
        site.stderr()
    );
    assert!(site.stderr().contains("watching the new one"));
}

/// The service's CPU time (all its threads, user + system) in seconds,
/// from `/proc/PID/stat` (fields 14 and 15, in the kernel's fixed USER_HZ
/// of 100 ticks a second).
fn cpu_seconds(pid: u32) -> f64 {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).expect("/proc/PID/stat");
    // the fields after the command name, which may itself hold spaces
    let after = &stat[stat.rfind(')').expect("comm") + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |k: usize| f[k - 3].parse::<f64>().expect("ticks");
    (ticks(14) + ticks(15)) / 100.0
}

/// While a job runs (here it sleeps, by fault injection) the service itself
/// waits: the status writer once named a moment to wake that it then
/// refused to write at, and the supervisor spun a whole core for as long
/// as any job ran and nothing changed, which made every job of the daemon
/// benchmark on a 2-core machine 1.6× slower.
#[test]
fn the_service_sleeps_while_its_jobs_run() {
    let _timed = support::timed();
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    // no rescan in the window: one listing would hide the spin for a second
    site.write_config(JOBS, "rescan_s = 60");
    let mut service = site.start(Some("delay:6000:slow"));
    site.drop_file(&patch, "slow.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.status()["in_flight"] == 1),
        "{}",
        site.stderr()
    );
    let (t, before) = (Instant::now(), cpu_seconds(service.pid()));
    std::thread::sleep(Duration::from_secs(3));
    let (wall, used) = (
        t.elapsed().as_secs_f64(),
        cpu_seconds(service.pid()) - before,
    );
    assert_eq!(site.status()["in_flight"], 1, "the job still sleeps");
    assert!(
        used < 0.1 * wall,
        "the service used {used:.2} s of CPU in {wall:.2} s while its one job slept"
    );
    assert_eq!(service.stop().code(), Some(0));
}
