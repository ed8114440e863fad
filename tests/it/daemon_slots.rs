//! Job slots and compute threads are separate: `jobs.workers` jobs run at
//! once, each on its own slot's pool of `jobs.threads` threads.
use std::time::{Duration, Instant};

use flatcut::mesh::write_off;

use crate::support::daemon::{Site, read_json, wait_for};
use crate::support::{grid, timed};

#[test]
fn one_job_slot_still_flattens_its_pieces_on_two_threads() {
    let head = shared_mesh!("head.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 1\nthreads = 2", "");
    let mut service = site.start(None);
    site.drop_file(&head, "head.off");
    assert!(
        wait_for(Duration::from_secs(60), || site.status()["done_total"] == 1),
        "{}",
        site.status()
    );
    assert_eq!(service.stop().code(), Some(0));
    let job = &site.jobs()[0];
    let r = read_json(&site.outbox().join(job).join("report.json")).expect("report");
    assert_eq!(r["compute"]["threads"], 2, "{}", r["compute"]);
    assert!(r["summary"]["pieces"].as_u64().unwrap_or(0) > 2);
    assert_eq!(r["compute"]["flatten_threads"], 2, "{}", r["compute"]);
}

/// A light job beside a heavy one meets a time limit it meets alone: its
/// slot's pool runs none of the heavy job's work. (With one pool of one
/// thread shared by both slots, the light job queues behind the heavy one,
/// or its thread waiting in rayon takes up the heavy job, and it times out
/// in most runs; the job::tests unit test shows the sharing every time.)
#[test]
fn a_light_job_beside_a_heavy_one_meets_its_time_limit_timed_by_its_own_work() {
    let _timed = timed();
    let heavy = shared_mesh!("man.off");
    let tmp = tempfile::tempdir().unwrap();
    let light = tmp.path().join("light.off");
    let bump = |u: f64, v: f64| {
        let h = 8.0 * (std::f64::consts::PI * u).sin() * (std::f64::consts::PI * v).sin();
        [100.0 * u, 100.0 * v, h]
    };
    write_off(&light, &grid(16, 16, bump)).unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(
        "workers = 2\nthreads = 1\ntimeout_s = 1\nmax_attempts = 1",
        "",
    );
    let total_ms = |job: &str| {
        let r = read_json(&site.outbox().join(job).join("report.json")).expect("report");
        assert_eq!(r["compute"]["threads"], 1, "{}", r["compute"]);
        r["timings_ms"]["total"].as_f64().expect("timings_ms.total")
    };
    let mut service = site.start(None);

    site.drop_file(&light, "alone.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs() == ["alone"]),
        "{}",
        site.stderr()
    );
    let alone_ms = total_ms("alone");

    let start = Instant::now();
    site.drop_file(&light, "light.off");
    site.drop_file(&heavy, "heavy.off");
    assert!(
        wait_for(Duration::from_secs(10), || {
            let s = site.status();
            s["done_total"] == 2 && s["failed_total"] == 1
        }),
        "{}\n{}",
        site.status(),
        site.stderr()
    );
    let both_s = start.elapsed().as_secs_f64();
    // The heavy job's attempt (seconds of work) still holds its slot: it
    // ran through the light job's whole attempt.
    assert_eq!(site.status()["overrunning"], 1, "{}", site.status());
    assert_eq!(site.failed_inputs(), ["heavy.off"]);
    let e = site.error_json("heavy.off");
    assert!(
        e["reason"]
            .as_str()
            .unwrap()
            .contains("timed out after 1 s"),
        "{e}"
    );
    assert_eq!(site.published_inputs(), ["alone.off", "light.off"]);
    let light_ms = total_ms("light");
    assert!(
        light_ms < 3.0 * alone_ms + 250.0,
        "the light job took {light_ms:.0} ms beside the heavy one, {alone_ms:.0} ms alone"
    );
    eprintln!(
        "light job: {alone_ms:.0} ms alone, {light_ms:.0} ms beside the heavy one; both settled in {both_s:.1} s"
    );
    assert_eq!(service.stop().code(), Some(0));
}
