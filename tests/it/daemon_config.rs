//! `flatcut check-config`: the effective configuration, or exit 2 naming the bad key.
use std::process::Command;

fn check_config(text: &str) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("flatcut.toml");
    std::fs::write(&file, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("check-config")
        .arg(&file)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_config_prints_every_default_of_a_partial_file() {
    let (code, stdout, _) = check_config("[jobs]\nworkers = 2\n");
    assert_eq!(code, 0);
    for line in [
        "workers = 2",
        "settle_ms = 2000",
        "rescan_s = 30",
        "max_triangles = 10000000",
        "on_success = \"archive\"",
        "inbox = \"var/inbox\"",
        "weld_tolerance = 0.0",
    ] {
        assert!(
            stdout.lines().any(|l| l == line),
            "missing {line:?} in\n{stdout}"
        );
    }
}

#[test]
fn check_config_refuses_an_unknown_key_naming_it() {
    let (code, stdout, stderr) = check_config("[watch]\nsettle = 10\n");
    assert_eq!(code, 2);
    assert!(stdout.is_empty());
    assert!(stderr.contains("settle"), "{stderr}");
    assert!(stderr.contains("flatcut.toml"), "{stderr}");
}

#[test]
fn check_config_on_a_missing_file_exits_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .args(["check-config", "/nonexistent/flatcut.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// A configuration whose folders are all under `root`, plus `extra` TOML.
fn config_under(root: &std::path::Path, paths: &str, extra: &str) -> String {
    let p = |name: &str| format!("{name} = {:?}\n", root.join(name).display().to_string());
    let mut text = String::from("[paths]\n");
    for name in ["inbox", "outbox", "state", "failed", "logs"] {
        if !paths.lines().any(|l| l.starts_with(name)) {
            text.push_str(&p(name));
        }
    }
    text.push_str(&format!(
        "status = {:?}\n{paths}\n{extra}",
        root.join("status.json").display().to_string()
    ));
    text
}

#[test]
fn check_config_refuses_what_would_break_the_service_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    std::fs::write(root.join("plain-file"), "").unwrap();
    let file_as_outbox = format!(
        "outbox = {:?}",
        root.join("plain-file").display().to_string()
    );
    let mut cases = vec![
        ("", "[log]\nlevel = \"loud\"\n", "log.level"),
        ("", "[jobs]\nworkers = 100000\n", "jobs.workers"),
        (
            "",
            "[refine]\nedge_max_target = -0.5\n",
            "refine.edge_max_target",
        ),
        // the key's old name is read as the new one, and checked as it
        (
            "",
            "[flatten]\nedge_max_target = 0.0\n",
            "refine.edge_max_target",
        ),
        ("", "[refine]\nmin_gain = 1.0\n", "refine.min_gain"),
        (
            "",
            "[refine]\nseam_tolerance = 0.0\n",
            "refine.seam_tolerance",
        ),
        ("", "[flatten]\nseam_weight = -1.0\n", "flatten.seam_weight"),
        // both names at once
        (
            "",
            "[flatten]\nmax_darts = 2\n[refine]\nmax_darts = 3\n",
            "[refine] max_darts",
        ),
        ("", "[cut]\nmax_segments = 0\n", "cut.max_segments"),
        ("", "[cut]\nsnap = 0.6\n", "cut.snap"),
        ("", "[cut]\nmin_angle_deg = 60.0\n", "cut.min_angle_deg"),
        ("inbox = \"/proc/flatcut/inbox\"", "", "paths.inbox"),
        (file_as_outbox.as_str(), "", "paths.outbox"),
    ];
    // Another file system for failed/: /dev/shm is a tmpfs on Linux.
    let shm = std::path::Path::new("/dev/shm");
    let other_fs = format!(
        "failed = {:?}",
        shm.join("flatcut-check").display().to_string()
    );
    if shm.is_dir() {
        cases.push((other_fs.as_str(), "", "paths.failed"));
    } else {
        eprintln!("SKIPPED (one case): no /dev/shm for a folder on another file system");
    }
    for (paths, extra, key) in cases {
        let (code, stdout, stderr) = check_config(&config_under(root, paths, extra));
        assert_eq!(code, 2, "{key}: {stderr}");
        assert!(stdout.is_empty(), "{key}");
        assert!(stderr.contains(key), "{key} named: {stderr}");
    }
    // The same folders, all on one file system and writable, pass.
    let (code, _, stderr) = check_config(&config_under(root, "", ""));
    assert_eq!(code, 0, "{stderr}");
    assert!(
        !root.join("inbox").exists(),
        "check-config creates no folder"
    );
}

/// The keys that moved into `[refine]` still work under their old names
/// for one release, with a WARN naming the new ones, and mean the same.
#[test]
fn the_refinement_keys_old_names_still_work_with_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let old = "[flatten]\nedge_max_target = 0.05\nrefine_min_gain = 0.2\nmax_darts = 2\n";
    let (code, stdout, stderr) = check_config(&config_under(root, "", old));
    assert_eq!(code, 0, "{stderr}");
    for (from, to) in [
        ("[flatten] edge_max_target", "[refine] edge_max_target"),
        ("[flatten] refine_min_gain", "[refine] min_gain"),
        ("[flatten] max_darts", "[refine] max_darts"),
    ] {
        assert!(
            stderr.contains(&format!("{from} is now {to}")) && stderr.contains("WARN"),
            "{from}: {stderr}"
        );
    }
    let new = "[refine]\nedge_max_target = 0.05\nmin_gain = 0.2\nmax_darts = 2\n";
    let (code, same, stderr) = check_config(&config_under(root, "", new));
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("is now"), "{stderr}");
    assert_eq!(stdout, same, "the old names mean the same");
    assert!(stdout.contains("edge_max_target = 0.05"), "{stdout}");
}

#[test]
fn watch_refuses_the_same_configuration_at_start() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("flatcut.toml");
    std::fs::write(
        &file,
        config_under(tmp.path(), "inbox = \"/proc/flatcut/inbox\"", ""),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatcut"))
        .arg("watch")
        .arg("--config")
        .arg(&file)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("paths.inbox") && stderr.contains("/proc/flatcut/inbox"),
        "{stderr}"
    );
}
