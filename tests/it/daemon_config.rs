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
