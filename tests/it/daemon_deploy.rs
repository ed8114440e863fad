//! The service as deployed, not as in a folder owned by one user: inputs
//! written by another user (`fs.protected_hardlinks=1`), an outbox that is
//! read-only or full for a while, and links planted in the folders it
//! shares with others. Each test skips with a message naming what the
//! machine lacks (root, setpriv, useradd, chattr, tmpfs).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crate::support::daemon::{Site, service_user, visible, wait_for};

/// Triangle limit as in daemon_watch: patch-01.off (1396 triangles) is under it.
const JOBS: &str = "workers = 2\nmax_triangles = 2500";

fn sorted(v: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

/// Root's files 0644, 0664 and 0600 in the inbox of a service running as
/// its own user: the readable two are published once each and archived,
/// the unreadable one goes to failed/ with its error file; nothing stays
/// in processing.
fn files_of_another_user(fault: Option<&str>) {
    let patch = shared_mesh!("patch-01.off");
    let Some(user) = service_user() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start_as(user, fault);
    for (name, mode) in [
        ("world.off", 0o644),
        ("group.off", 0o664),
        ("private.off", 0o600),
    ] {
        site.drop_file_mode(&patch, name, mode);
    }
    assert!(
        wait_for(Duration::from_secs(20), || site.jobs().len() == 2
            && site.failed_inputs().len() == 1
            && site.processing_count() == 0),
        "jobs {:?}, failed {:?}, processing {}; stderr:\n{}",
        site.jobs(),
        site.failed_all(),
        site.processing_count(),
        site.stderr()
    );
    std::thread::sleep(Duration::from_millis(1000)); // a second publish would show by now
    assert_eq!(site.jobs(), ["group", "world"], "each published once");
    assert_eq!(site.published_inputs(), ["group.off", "world.off"]);
    assert_eq!(visible(&site.archive()), ["group.off", "world.off"]);
    let original = fs::read(&patch).unwrap();
    for n in ["group.off", "world.off"] {
        assert_eq!(fs::read(site.archive().join(n)).unwrap(), original, "{n}");
    }
    assert_eq!(site.failed_all(), ["private.off", "private.off.error.json"]);
    let reason = site.failure_reason("private.off");
    assert!(
        reason.contains("private.off") && reason.contains("cannot read"),
        "{reason}"
    );
    assert_eq!(site.processing_count(), 0);
    let s = site.status();
    assert_eq!(
        (s["done_total"].as_u64(), s["failed_total"].as_u64()),
        (Some(2), Some(1))
    );
    assert!(s["degraded"].is_null(), "{s}");
    assert_eq!(service.stop().code(), Some(0));
    let log = fs::read_to_string(site.log_file()).unwrap();
    assert!(!log.contains("left there"), "nothing left in processing");
    if fault.is_some() {
        assert!(
            log.contains("copied, not linked"),
            "the copy fallback was taken"
        );
    }
}

#[test]
fn files_of_another_user_are_published_once_or_failed_never_stuck() {
    files_of_another_user(None);
}

#[test]
fn without_rename_noreplace_files_of_another_user_are_copied_out_once() {
    // As on a file system without RENAME_NOREPLACE (NFS): the hard link is
    // refused by protected_hardlinks, so the input is copied.
    if fs::read_to_string("/proc/sys/fs/protected_hardlinks").is_ok_and(|s| s.trim() != "1") {
        eprintln!("SKIPPED: fs.protected_hardlinks is not 1 here");
        return;
    }
    files_of_another_user(Some("no-rename-noreplace"));
}

/// `chattr +i` on a folder for as long as it lives (root is held back by it too).
struct Immutable(PathBuf);

impl Immutable {
    fn set(dir: &Path) -> Option<Self> {
        let ok = Command::new("chattr")
            .arg("+i")
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("SKIPPED: chattr +i does not work on {}", dir.display());
            return None;
        }
        Some(Self(dir.to_owned()))
    }
}

impl Drop for Immutable {
    fn drop(&mut self) {
        let _ = Command::new("chattr").arg("-i").arg(&self.0).status();
    }
}

#[test]
fn an_outbox_read_only_for_three_seconds_delays_but_fails_nothing() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let mut service = site.start(None);
    let names: Vec<String> = (0..20).map(|i| format!("scan-{i:02}.off")).collect();
    for n in &names {
        site.drop_file(&patch, n);
    }
    assert!(wait_for(Duration::from_secs(20), || !site
        .jobs()
        .is_empty()));
    let Some(lock) = Immutable::set(&site.outbox()) else {
        return;
    };
    assert!(
        wait_for(
            Duration::from_secs(3),
            || site.status()["degraded"]["reason"] == "a folder cannot be written"
        ),
        "status.json says degraded: {}",
        site.status()
    );
    std::thread::sleep(Duration::from_secs(3));
    let during = site.jobs().len();
    drop(lock);
    assert!(
        wait_for(Duration::from_secs(30), || site.jobs().len() == names.len()
            && site.processing_count() == 0),
        "{} of {} published; stderr:\n{}",
        site.jobs().len(),
        names.len(),
        site.stderr()
    );
    assert!(during < names.len(), "the outage held some back");
    std::thread::sleep(Duration::from_millis(500));
    let mut expected = names.clone();
    expected.sort();
    assert_eq!(site.published_inputs(), expected, "each published once");
    assert_eq!(site.jobs().len(), names.len(), "no second folder for any");
    assert!(site.failed_all().is_empty(), "{:?}", site.failed_all());
    assert!(
        site.hidden_in_outbox().is_empty(),
        "{:?}",
        site.hidden_in_outbox()
    );
    assert!(wait_for(Duration::from_secs(2), || {
        site.status()["degraded"].is_null()
    }));
    assert_eq!(site.status()["done_total"], 20);
    assert_eq!(service.stop().code(), Some(0));
}

/// A `failed/` that cannot be written holds a bad input (degraded); once
/// it can, the input goes there and the service is no longer degraded,
/// with nothing published (it stayed degraded until the next publish).
#[test]
fn degraded_ends_when_no_job_is_held_not_at_the_next_publish() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    site.create_inbox();
    fs::create_dir_all(site.failed()).unwrap();
    let _service = site.start(None);
    let Some(lock) = Immutable::set(&site.failed()) else {
        return;
    };
    site.drop_bytes(b"not a mesh", "bad.off");
    assert!(
        wait_for(Duration::from_secs(10), || !site.status()["degraded"]
            .is_null()),
        "{}",
        site.stderr()
    );
    drop(lock);
    assert!(
        wait_for(Duration::from_secs(20), || site.failed_inputs()
            == ["bad.off"]),
        "{}",
        site.stderr()
    );
    assert!(
        wait_for(Duration::from_secs(3), || site.status()["degraded"]
            .is_null()),
        "{}",
        site.status()
    );
    assert!(site.jobs().is_empty());
}

#[test]
fn a_deleted_outbox_is_created_again() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let _service = site.start(None);
    fs::remove_dir(site.outbox()).unwrap();
    site.drop_file(&patch, "after.off");
    assert!(
        wait_for(Duration::from_secs(10), || site.jobs() == ["after"]),
        "{}",
        site.stderr()
    );
    assert!(site.failed_all().is_empty());
}

/// A tmpfs mounted for as long as it lives.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Self> {
        fs::create_dir_all(at).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!(
                "SKIPPED: cannot mount a tmpfs at {} (needs root)",
                at.display()
            );
            return None;
        }
        Some(Self(at.to_owned()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

/// Fills the file system of `dir` with one file; returns it.
fn fill(dir: &Path) -> PathBuf {
    use std::io::Write;
    let path = dir.join(".filler");
    let mut f = fs::File::create(&path).unwrap();
    let block = vec![0xAB; 64 << 10];
    while f.write_all(&block).is_ok() {}
    let _ = f.sync_all();
    path
}

#[test]
fn a_full_outbox_delays_jobs_until_space_is_freed_and_fails_none() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let Some(_mount) = Tmpfs::mount(&site.outbox(), "16m") else {
        return;
    };
    let mut service = {
        let filler = fill(&site.outbox());
        let service = site.start(None);
        let names: Vec<String> = (0..4).map(|i| format!("full-{i}.off")).collect();
        for n in &names {
            site.drop_file(&patch, n);
        }
        assert!(
            wait_for(
                Duration::from_secs(10),
                || site.status()["degraded"]["reason"] == "disk full"
            ),
            "{}\n{}",
            site.status(),
            site.stderr()
        );
        std::thread::sleep(Duration::from_secs(2));
        assert!(site.jobs().is_empty());
        assert!(site.failed_all().is_empty(), "a full disk fails no input");
        assert_eq!(site.processing_count(), 4, "all wait in processing");
        fs::remove_file(filler).unwrap();
        assert!(
            wait_for(Duration::from_secs(20), || site.jobs().len() == 4
                && site.processing_count() == 0),
            "{:?}; stderr:\n{}",
            site.jobs(),
            site.stderr()
        );
        service
    };
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(
        site.published_inputs(),
        sorted(&["full-0.off", "full-1.off", "full-2.off", "full-3.off"])
    );
    assert!(site.failed_all().is_empty());
    assert!(
        site.hidden_in_outbox().is_empty(),
        "{:?}",
        site.hidden_in_outbox()
    );
    assert!(site.status()["degraded"].is_null());
    let log = fs::read_to_string(site.log_file()).unwrap();
    assert!(
        log.lines()
            .any(|l| l.contains("\"level\":\"WARN\"") && l.contains("disk full")),
        "a WARN says why"
    );
    assert_eq!(service.stop().code(), Some(0));
}

#[test]
fn a_link_planted_for_the_build_folder_mid_job_redirects_nothing() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let elsewhere = tmp.path().join("elsewhere");
    fs::create_dir(&elsewhere).unwrap();
    let _service = site.start(Some("delay:2500:slow"));
    site.drop_file(&patch, "slow.off");
    // The job waits 2.5 s in its build folder: swap that for a link.
    assert!(wait_for(Duration::from_secs(10), || !site
        .hidden_in_outbox()
        .is_empty()));
    let build = site.outbox().join(&site.hidden_in_outbox()[0]);
    fs::rename(&build, site.outbox().join(".moved-away")).unwrap();
    std::os::unix::fs::symlink(&elsewhere, &build).unwrap();
    assert!(
        wait_for(Duration::from_secs(15), || site.jobs() == ["slow"]
            && site.processing_count() == 0),
        "{}",
        site.stderr()
    );
    assert!(
        crate::support::daemon::names(&elsewhere).is_empty(),
        "nothing written through the link: {:?}",
        crate::support::daemon::names(&elsewhere)
    );
    let published = site.outbox().join("slow");
    assert!(
        fs::symlink_metadata(&published).unwrap().is_dir(),
        "a folder, not the link"
    );
    assert_eq!(site.published_inputs(), ["slow.off"]);
    assert!(site.failed_all().is_empty());
}

#[test]
fn links_planted_at_the_error_files_temporary_names_are_not_followed() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config(JOBS, "");
    let _service = site.start(None);
    let pid = site.status()["pid"].as_u64().unwrap();
    // Whoever can write failed/ guesses the temporaries' names: links at
    // the first 3000 sequence numbers of this process, to a file outside.
    let target = tmp.path().join("target");
    let planted: Vec<PathBuf> = (0..3000)
        .map(|n| {
            site.failed()
                .join(format!(".bad.off.error.json.tmp-{pid}-{n}"))
        })
        .collect();
    for link in &planted {
        std::os::unix::fs::symlink(&target, link).unwrap();
    }
    site.drop_bytes(b"", "bad.off");
    assert!(wait_for(Duration::from_secs(10), || site
        .failed_all()
        .contains(&"bad.off".to_owned())));
    std::thread::sleep(Duration::from_secs(2));
    assert!(!target.exists(), "nothing written through a planted link");
    assert!(site.failed_inputs().is_empty(), "no error file yet");
    for link in &planted {
        fs::remove_file(link).unwrap();
    }
    assert!(
        wait_for(Duration::from_secs(15), || site.failed_inputs()
            == ["bad.off"]
            && site.processing_count() == 0),
        "{}",
        site.stderr()
    );
    assert!(!target.exists());
    let e = site.error_json("bad.off");
    assert!(e["reason"].as_str().unwrap().contains("empty"), "{e}");
}
