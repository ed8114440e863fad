//! The one-shot commands on what a user's shell gives them: special files,
//! a pipe closed early, stderr that is not a terminal, inputs of the same
//! stem, out-of-range options.

use std::fs;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A one-triangle ASCII STL.
const TINY_STL: &[u8] = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

fn flatcut() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flatcut"));
    c.env_remove("NO_COLOR").env_remove("RUST_LOG");
    c
}

/// Runs `cmd`, killed after `limit`: (exit code, stdout, stderr), or None on a hang.
fn run_with_limit(mut cmd: Command, limit: Duration) -> Option<(Option<i32>, String, String)> {
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    Some((
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

#[test]
fn inspect_refuses_a_fifo_and_a_link_to_a_device_without_reading() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("pipe.stl");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let zero = tmp.path().join("zero.stl");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    for input in [&fifo, &zero] {
        let mut cmd = flatcut();
        cmd.arg("inspect").arg(input);
        let (code, _, stderr) = run_with_limit(cmd, Duration::from_secs(5))
            .unwrap_or_else(|| panic!("inspect {} hangs", input.display()));
        assert_eq!(code, Some(1), "{stderr}");
        assert!(stderr.contains("not a regular file"), "{stderr}");
        assert!(stderr.contains(&input.display().to_string()), "{stderr}");
    }
}

#[test]
fn inspect_into_a_closed_pipe_exits_quietly() {
    let patch = shared_mesh!("patch-01.off");
    let mut child = flatcut()
        .arg("inspect")
        .arg(&patch)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // As `| head -0`: the reader is gone before anything is written.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn segment_gives_inputs_of_one_stem_their_own_folders_and_a_line_each() {
    let patch = shared_mesh!("patch-01.off");
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    fs::create_dir(&a).unwrap();
    fs::create_dir(&b).unwrap();
    fs::copy(&patch, a.join("scan.off")).unwrap();
    fs::write(b.join("scan.stl"), TINY_STL).unwrap();
    let out_dir = tmp.path().join("o");
    let mut cmd = flatcut();
    cmd.arg("segment")
        .arg(a.join("scan.off"))
        .arg(b.join("scan.stl"))
        .arg("--out")
        .arg(&out_dir);
    let (code, stdout, stderr) = run_with_limit(cmd, Duration::from_secs(60)).expect("finishes");
    assert_eq!(code, Some(0), "{stderr}");
    let mut folders: Vec<String> = fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    folders.sort();
    assert_eq!(folders, ["scan", "scan-2"]);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "one line per job: {stdout}");
    for (line, input, folder) in [
        (lines[0], a.join("scan.off"), "scan"),
        (lines[1], b.join("scan.stl"), "scan-2"),
    ] {
        let fields: Vec<(&str, &str)> = line
            .split('\t')
            .map(|f| f.split_once('=').expect("key=value"))
            .collect();
        let get = |k: &str| fields.iter().find(|(key, _)| *key == k).map(|f| f.1);
        assert_eq!(get("input"), Some(input.to_str().unwrap()), "{line}");
        assert_eq!(
            get("out"),
            Some(out_dir.join(folder).to_str().unwrap()),
            "{line}"
        );
        assert_eq!(get("outcome"), Some("done"), "{line}");
        let report: serde_json::Value =
            serde_json::from_slice(&fs::read(out_dir.join(folder).join("report.json")).unwrap())
                .unwrap();
        let pieces = report["segments"].as_array().unwrap().len();
        assert_eq!(get("pieces"), Some(pieces.to_string().as_str()), "{line}");
        let edge_max: f64 = get("edge_max").unwrap().parse().unwrap();
        let worst = report["segments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["distortion"]["edge_max"].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert!((edge_max - worst).abs() <= 1e-6 * worst.max(1.0), "{line}");
        assert!(get("time_s").unwrap().parse::<f64>().unwrap() >= 0.0);
    }
    assert!(
        !stderr.contains('\x1b'),
        "no colour on a stderr that is not a terminal"
    );
    assert!(
        stdout.lines().all(|l| l.starts_with("input=")),
        "the log is on stderr"
    );
}

#[test]
fn segment_refuses_zero_segments_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("t.stl");
    fs::write(&input, TINY_STL).unwrap();
    let mut cmd = flatcut();
    cmd.arg("segment")
        .arg(&input)
        .args(["--max-segments", "0", "--out"])
        .arg(tmp.path().join("o"));
    let (code, _, stderr) = run_with_limit(cmd, Duration::from_secs(20)).unwrap();
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("cut.max_segments"), "{stderr}");
}

/// Thresholds that no value is above or below are refused on the command
/// line as in the config file (`--eps1 nan` ran, its report saying
/// `eps: null`).
#[test]
fn segment_refuses_thresholds_that_are_not_finite() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("t.stl");
    fs::write(&input, TINY_STL).unwrap();
    for (flag, value) in [("--eps1", "nan"), ("--eps3", "inf"), ("--eps4", "-inf")] {
        let mut cmd = flatcut();
        cmd.arg("segment")
            .arg(&input)
            .arg(format!("{flag}={value}"))
            .arg("--out")
            .arg(tmp.path().join("o"));
        let (code, _, stderr) = run_with_limit(cmd, Duration::from_secs(20)).unwrap();
        assert_eq!(code, Some(2), "{flag} {value}: {stderr}");
        assert!(stderr.contains("finite number"), "{stderr}");
    }
    assert!(!tmp.path().join("o").exists());
}

/// `flatcut nest` says what is wrong: a sheet of no width (it exited 1
/// with no word) and a folder that is no finished job (its error said
/// "cannot write").
#[test]
fn nest_names_a_width_of_zero_and_a_folder_it_cannot_read() {
    let tmp = tempfile::tempdir().unwrap();
    let job = tmp.path().join("job");
    fs::create_dir_all(job.join("patterns")).unwrap();
    for width in ["0", "-3", "nan"] {
        let mut cmd = flatcut();
        cmd.args(["nest", "--width", width, "--out"])
            .arg(tmp.path().join("o"))
            .arg(&job);
        let (code, _, stderr) = run_with_limit(cmd, Duration::from_secs(20)).unwrap();
        assert_eq!(code, Some(2), "{width}: {stderr}");
        assert!(stderr.contains("--width"), "{stderr}");
    }
    let mut cmd = flatcut();
    cmd.args(["nest", "--width", "300", "--out"])
        .arg(tmp.path().join("o"))
        .arg(&job);
    let (code, _, stderr) = run_with_limit(cmd, Duration::from_secs(20)).unwrap();
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("patterns: cannot read: no patterns/segment_NN.dxf"),
        "{stderr}"
    );
}

/// A folder of the input's stem in OUT that is not a job folder of
/// flatcut's, or that holds the input, is left as it is and the job takes
/// the next name: it was replaced, the input and a user's file in it
/// deleted. An earlier job folder there is still replaced.
#[test]
fn segment_replaces_only_its_own_job_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path();
    let mine = out.join("t");
    fs::create_dir_all(&mine).unwrap();
    let input = mine.join("t.stl");
    fs::write(&input, TINY_STL).unwrap();
    fs::write(mine.join("notes.txt"), b"keep").unwrap();
    let run = |input: &std::path::Path| {
        let mut cmd = flatcut();
        cmd.arg("segment").arg(input).arg("--out").arg(out);
        run_with_limit(cmd, Duration::from_secs(60)).unwrap()
    };
    let (code, _, stderr) = run(&input);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(fs::read(&input).unwrap(), TINY_STL);
    assert_eq!(fs::read(mine.join("notes.txt")).unwrap(), b"keep");
    assert!(out.join("t-2/report.json").is_file(), "{stderr}");
    assert!(stderr.contains("not a flatcut job folder"), "{stderr}");
    // from elsewhere, the same stem: t is still not ours, t-2 is replaced
    let other = out.join("elsewhere");
    fs::create_dir_all(&other).unwrap();
    fs::write(other.join("t.stl"), TINY_STL).unwrap();
    fs::write(out.join("t-2/marker"), b"earlier run").unwrap();
    let (code, _, stderr) = run(&other.join("t.stl"));
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        !out.join("t-2/marker").exists(),
        "the earlier job folder is replaced"
    );
    assert!(out.join("t-2/report.json").is_file());
    assert!(!out.join("t-3").exists());
    assert_eq!(fs::read(mine.join("notes.txt")).unwrap(), b"keep");
}
