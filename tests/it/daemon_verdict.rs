//! The service publishes only jobs whose verdict reaches `jobs.accept`; a
//! job below it goes to `failed/` with its report beside the error file, and
//! status.json and the metrics file count every verdict.
use std::time::Duration;

use crate::support::daemon::{Site, read_json, wait_for};

#[test]
fn jobs_below_accept_go_to_failed_with_their_report_and_every_verdict_is_counted() {
    // patch-01 meets the target in pieces; head does not (cuttable).
    let patch = shared_mesh!("patch-01.off");
    let head = shared_mesh!("head.off");
    let tmp = tempfile::tempdir().unwrap();
    let site = Site::new(tmp.path(), "a");
    site.write_config("workers = 2\naccept = \"target\"", "");
    let mut service = site.start(None);
    site.drop_file(&patch, "patch.off");
    site.drop_file(&head, "head.off");
    assert!(
        wait_for(Duration::from_secs(60), || {
            let s = site.status();
            s["done_total"] == 1 && s["failed_total"] == 1
        }),
        "{}",
        site.status()
    );
    assert_eq!(site.published_inputs(), ["patch.off"]);
    assert_eq!(site.failed_inputs(), ["head.off"]);
    let error = site.error_json("head.off");
    assert_eq!(error["stage"], "verdict");
    assert!(
        error["reason"]
            .as_str()
            .is_some_and(|r| r.contains("below jobs.accept")),
        "{error}"
    );
    // the report is kept beside it, whole
    let report = read_json(&site.failed().join("head.off.report.json")).expect("report kept");
    assert_eq!(report["summary"]["verdict"], "cuttable");
    assert_eq!(report["input"]["file"], "head.off");
    let s = site.status();
    assert_eq!(
        (
            &s["verdicts"]["target"],
            &s["verdicts"]["cuttable"],
            &s["verdicts"]["defective"]
        ),
        (&1.into(), &1.into(), &0.into()),
        "{s}"
    );
    let metrics = std::fs::read_to_string(site.metrics_file()).expect("metrics file");
    assert!(
        metrics.contains("flatcut_jobs_verdict_total{verdict=\"cuttable\"} 1"),
        "{metrics}"
    );
    // the log says why, at WARN
    let log = std::fs::read_to_string(site.log_file()).expect("log");
    assert!(
        log.lines()
            .any(|l| l.contains("\"WARN\"") && l.contains("below jobs.accept")),
        "{log}"
    );
    assert_eq!(service.stop().code(), Some(0));
    // the counts survive a restart
    let mut again = site.start(None);
    assert!(wait_for(Duration::from_secs(10), || site.status()["state"]
        == "running"));
    assert_eq!(site.status()["verdicts"]["target"], 1);
    assert_eq!(again.stop().code(), Some(0));
}
