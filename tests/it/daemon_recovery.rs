//! A crash between any two steps of a job is finished (or the job redone) on
//! the next start: `state/processing/` is laid out as a killed service leaves
//! it, one job per journal step, and one start must settle every job exactly once.

use std::fs;
use std::path::Path;
use std::time::Duration;

use crate::support::daemon::{self, Site, read_json, wait_for};
use serde_json::json;

fn job(site: &Site, id: &str, input: &Path, name: &str, journal: Option<serde_json::Value>) {
    let dir = site.processing().join(id);
    fs::create_dir_all(&dir).unwrap();
    fs::copy(input, dir.join(name)).unwrap();
    if let Some(mut j) = journal {
        let base = json!({"job": id, "file": name, "claimed_at": "2026-01-01T00:00:00.000Z",
                          "sha256": null, "bytes": null});
        for (k, v) in base.as_object().unwrap() {
            j[k] = v.clone();
        }
        fs::write(dir.join(".journal.json"), serde_json::to_vec(&j).unwrap()).unwrap();
    }
}

/// A job folder built before the crash; with `manifest`, complete (its
/// `.manifest.json`, written last, names the job and every file's size).
fn fake_job_folder(dir: &Path, file: &str, manifest: Option<&str>) {
    fs::create_dir_all(dir).unwrap();
    let report = json!({"input": {"file": file}, "marker": "built before the crash"});
    let bytes = serde_json::to_vec(&report).unwrap();
    fs::write(dir.join("report.json"), &bytes).unwrap();
    if let Some(job) = manifest {
        let m = json!({"job": job, "files": {"report.json": bytes.len()}});
        fs::write(dir.join(".manifest.json"), serde_json::to_vec(&m).unwrap()).unwrap();
    }
}

#[test]
fn every_journal_step_left_by_a_crash_is_finished_once_on_start() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 2\nmax_attempts = 3", "");
    for d in [
        site.outbox(),
        site.failed(),
        site.processing(),
        site.inbox(),
    ] {
        fs::create_dir_all(d).unwrap();
    }
    let outbox = site.outbox();

    // Built completely, crashed before the rename.
    let built = outbox.join(".flatcut-J1-a1");
    fake_job_folder(&built, "pub.off", Some("J1"));
    job(
        &site,
        "J1",
        &patch,
        "pub.off",
        Some(
            json!({"attempts": 1, "state": "publishing", "built": built, "dest": outbox.join("pub")}),
        ),
    );
    // Renamed, crashed before the input was archived.
    fake_job_folder(&outbox.join("done"), "done.off", Some("J2"));
    job(
        &site,
        "J2",
        &patch,
        "done.off",
        Some(json!({"attempts": 1, "state": "published", "dest": outbox.join("done")})),
    );
    // Linked into failed/, crashed before the error file.
    fs::copy(&patch, site.failed().join("bad.off")).unwrap();
    let record = json!({"file": "bad.off", "job": "J3", "reason": "load: bad.off: recorded before the crash",
        "stage": "load", "attempts": 1, "sha256": null, "time": "2026-01-01T00:00:00.000Z",
        "flatcut_version": "0.1.0"});
    job(
        &site,
        "J3",
        &patch,
        "bad.off",
        Some(
            json!({"attempts": 1, "state": "failing", "dest": site.failed().join("bad.off"), "record": record}),
        ),
    );
    // Killed during its last allowed attempt.
    job(
        &site,
        "J4",
        &patch,
        "stuck.off",
        Some(json!({"attempts": 3, "state": "running"})),
    );
    // Claimed, crashed before the journal was written.
    job(&site, "J5", &patch, "crash.off", None);
    // Killed during an attempt, with a half-written build folder.
    fs::create_dir_all(outbox.join(".flatcut-J6-a1/segments")).unwrap();
    job(
        &site,
        "J6",
        &patch,
        "again.off",
        Some(json!({"attempts": 1, "state": "running"})),
    );
    // The build of a job that is not in processing any more (failed after
    // its attempts overran, before the restart): left by its thread, older
    // than an attempt may last (timeout_s, 600 by default). One made just
    // now may be another instance's, building: it stays.
    let orphan = outbox.join(".flatcut-J99-a2");
    fs::create_dir_all(orphan.join("segments")).unwrap();
    let hours_ago = std::time::SystemTime::now() - Duration::from_secs(7200);
    fs::File::open(&orphan)
        .and_then(|d| d.set_modified(hours_ago))
        .unwrap();
    let building = outbox.join(".flatcut-K1-a1");
    fs::create_dir_all(&building).unwrap();
    // An empty job folder (crash between mkdir and the claim's rename).
    fs::create_dir_all(site.processing().join("J7")).unwrap();
    // Publishing, but the build folder was emptied (a publish that failed
    // on a read-only outbox, then the service stopped): built again.
    let emptied = outbox.join(".flatcut-J8-a1");
    fs::create_dir_all(&emptied).unwrap();
    job(
        &site,
        "J8",
        &patch,
        "emptied.off",
        Some(
            json!({"attempts": 1, "state": "publishing", "built": emptied, "dest": outbox.join("emptied")}),
        ),
    );
    // Publishing, built but without its manifest (crashed before it): built again.
    let unfinished = outbox.join(".flatcut-J9-a1");
    fake_job_folder(&unfinished, "unfinished.off", None);
    job(
        &site,
        "J9",
        &patch,
        "unfinished.off",
        Some(
            json!({"attempts": 1, "state": "publishing", "built": unfinished, "dest": outbox.join("unfinished")}),
        ),
    );
    // Published, killed between the archive's hard link and the unlink:
    // the input is in processing and, the same file, in the archive.
    fake_job_folder(&outbox.join("linked"), "linked.off", Some("J10"));
    job(
        &site,
        "J10",
        &patch,
        "linked.off",
        Some(
            json!({"attempts": 1, "state": "published", "dest": outbox.join("linked"),
                    "archive": site.archive().join("linked.off")}),
        ),
    );
    fs::create_dir_all(site.archive()).unwrap();
    fs::hard_link(
        site.processing().join("J10/linked.off"),
        site.archive().join("linked.off"),
    )
    .unwrap();

    let mut service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(10), || site.processing_count() == 0
            && site.jobs().len() == 7),
        "{}",
        site.stderr()
    );
    assert_eq!(
        site.jobs(),
        [
            "again",
            "crash",
            "done",
            "emptied",
            "linked",
            "pub",
            "unfinished"
        ]
    );
    assert_eq!(
        site.hidden_in_outbox(),
        [".flatcut-K1-a1"],
        "only the recent orphan is left"
    );
    for (folder, recovered) in [
        ("pub", true),
        ("done", true),
        ("crash", false),
        ("again", false),
        ("emptied", false),
        ("unfinished", false),
    ] {
        let r = read_json(&outbox.join(folder).join("report.json")).unwrap();
        assert_eq!(
            r["marker"].is_string(),
            recovered,
            "{folder}: published as built, not redone"
        );
    }
    assert_eq!(site.failed_inputs(), ["bad.off", "stuck.off"]);
    assert_eq!(site.failed_all().len(), 4);
    assert_eq!(
        site.error_json("bad.off")["reason"],
        "load: bad.off: recorded before the crash"
    );
    let stuck = site.error_json("stuck.off");
    assert!(
        stuck["reason"]
            .as_str()
            .unwrap()
            .contains("gave up after 3 attempts"),
        "{stuck}"
    );
    assert_eq!(
        daemon::visible(&site.archive()),
        [
            "again.off",
            "crash.off",
            "done.off",
            "emptied.off",
            "linked.off",
            "pub.off",
            "unfinished.off"
        ]
    );
    for folder in ["emptied", "unfinished"] {
        let r = read_json(&outbox.join(folder).join("report.json")).unwrap();
        assert_eq!(r["whole"]["triangles"], 1396, "{folder}: a real job folder");
    }
    assert!(wait_for(Duration::from_secs(3), || {
        let s = site.status();
        s["done_total"] == 7 && s["failed_total"] == 2
    }));
    assert_eq!(service.stop().code(), Some(0));
}

/// State damaged between two runs (a truncated status file, a journal that
/// is not JSON) is not silently reset: each gets a WARN saying what is
/// lost, and the job is still done once.
#[test]
fn damaged_state_is_said_aloud_and_the_job_still_done() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 1", "");
    fs::create_dir_all(site.status_file().parent().unwrap()).unwrap();
    fs::write(site.status_file(), br#"{"done_total": 3, "fail"#).unwrap();
    job(&site, "J1", &patch, "damaged.off", None);
    fs::write(site.processing().join("J1/.journal.json"), b"{garbage").unwrap();
    let mut service = site.start(None);
    assert!(
        wait_for(Duration::from_secs(20), || site.jobs().len() == 1),
        "{}",
        site.stderr()
    );
    service.stop();
    let log = site.stderr();
    assert!(log.contains("status file is damaged"), "{log}");
    assert!(log.contains("journal is damaged"), "{log}");
    assert_eq!(site.published_inputs(), ["damaged.off"]);
}
