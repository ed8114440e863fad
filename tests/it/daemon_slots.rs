//! Job slots and compute threads are separate: `jobs.workers` jobs run at
//! once, each on its own slot's pool of `jobs.threads` threads.
use std::time::Duration;

use crate::support::daemon::{Site, read_json, wait_for};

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
