//! The inbox listing and the settle rule: a file is taken only when its size
//! and mtime have not changed for `settle_ms` (by our clock) and its mtime is
//! at least that old (by the file system's clock), and, when configured, its
//! `NAME.done` marker exists. A copy still in progress changes size or mtime
//! between two looks, so it is never taken half-written. (An mtime in the
//! future, from a writer with a skewed clock, is reported once and the
//! file settles by this host's clock alone.)
use std::collections::{HashMap, HashSet};
use std::ffi::OsString;
use std::fs;
use std::io;
use std::path::Path;
use std::time::{Duration, Instant, SystemTime};

use super::names;
use crate::config::Watch;

/// An mtime ahead of this host's clock by more than this is a skewed clock,
/// not a file written a moment ago.
const FUTURE_MTIME: Duration = Duration::from_secs(2);

struct Observed {
    size: u64,
    mtime: SystemTime,
    /// When (size, mtime) took its current value, by our clock.
    unchanged_since: Instant,
    first_seen: Instant,
}

/// What one listing found.
#[derive(Debug, Default)]
pub struct Listing {
    /// Settled inputs, longest waiting first.
    pub settled: Vec<String>,
    /// Inputs seen, settled or not.
    pub waiting: usize,
    /// How long the input waiting longest has been seen.
    pub oldest_wait: Option<Duration>,
    /// When the next not-yet-settled input may settle.
    pub next_due: Option<Instant>,
}

/// Remembers what earlier listings saw.
#[derive(Default)]
pub struct Tracker {
    seen: HashMap<String, Observed>,
    /// Names already reported as unusable, so each is logged once.
    reported: HashSet<String>,
    /// Names that are not UTF-8, already reported.
    reported_raw: HashSet<OsString>,
}

impl Tracker {
    /// Lists `inbox` and applies the settle rule.
    pub fn scan(&mut self, inbox: &Path, watch: &Watch) -> io::Result<Listing> {
        let settle = Duration::from_millis(watch.settle_ms);
        let now = Instant::now();
        let wall = SystemTime::now();
        let mut names_present = HashSet::new();
        let mut raw_present = HashSet::new();
        let mut inputs = Vec::new();
        for entry in fs::read_dir(inbox)? {
            let Ok(entry) = entry else { continue };
            let Ok(name) = entry.file_name().into_string() else {
                let raw = entry.file_name();
                if self.reported_raw.insert(raw.clone()) {
                    tracing::warn!(file = ?raw, "inbox file name is not UTF-8: ignored (rename it to process it)");
                }
                raw_present.insert(raw);
                continue;
            };
            names_present.insert(name.clone());
            if names::classify(&name, &watch.extensions).is_err() {
                continue;
            }
            // lstat: a link is judged (and later refused) as a link.
            let Ok(meta) = fs::symlink_metadata(entry.path()) else {
                continue;
            };
            if meta.is_dir() {
                if self.reported.insert(name.clone()) {
                    tracing::warn!(file = %name, "a folder in the inbox: ignored (the inbox is flat)");
                }
                continue;
            }
            inputs.push((name, meta.len(), meta.modified().unwrap_or(wall)));
        }
        self.seen.retain(|n, _| names_present.contains(n));
        self.reported.retain(|n| names_present.contains(n));
        self.reported_raw.retain(|n| raw_present.contains(n));

        let mut listing = Listing::default();
        let mut settled = Vec::new();
        for (name, size, mtime) in inputs {
            let o = self.seen.entry(name.clone()).or_insert(Observed {
                size,
                mtime,
                unchanged_since: now,
                first_seen: now,
            });
            if o.size != size || o.mtime != mtime {
                (o.size, o.mtime, o.unchanged_since) = (size, mtime, now);
            }
            listing.waiting += 1;
            let waited = now - o.first_seen;
            listing.oldest_wait = listing.oldest_wait.max(Some(waited));
            let quiet = now - o.unchanged_since;
            // An mtime ahead of our clock (the writer's clock is off, e.g.
            // on a network share) says nothing about the file's age: then
            // our own clock alone decides, and the skew is reported once.
            let age = match wall.duration_since(mtime) {
                Ok(age) => age,
                Err(ahead) if ahead.duration() > FUTURE_MTIME => {
                    if self.reported.insert(name.clone()) {
                        tracing::warn!(file = %name, ahead_s = ahead.duration().as_secs_f64(),
                            "inbox file's mtime is in the future (clock skew?): settled by this host's clock alone");
                    }
                    settle
                }
                Err(_) => Duration::ZERO,
            };
            if quiet >= settle && age >= settle {
                if watch.require_done_marker && !names_present.contains(&format!("{name}.done")) {
                    continue;
                }
                settled.push((o.first_seen, name));
            } else {
                let due = now + (settle - quiet.min(settle)).max(settle - age.min(settle));
                listing.next_due = Some(listing.next_due.map_or(due, |d| d.min(due)));
            }
        }
        settled.sort();
        listing.settled = settled.into_iter().map(|(_, n)| n).collect();
        Ok(listing)
    }

    /// Forgets `name` (claimed, or gone).
    pub fn forget(&mut self, name: &str) {
        self.seen.remove(name);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn watch(settle_ms: u64) -> Watch {
        Watch {
            settle_ms,
            ..Watch::default()
        }
    }

    #[test]
    fn a_file_settles_only_after_an_unchanged_settle_time() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("a.stl");
        fs::write(&f, "part").unwrap();
        fs::write(d.path().join("b.stl.part"), "x").unwrap();
        let mut t = Tracker::default();
        let l = t.scan(d.path(), &watch(150)).unwrap();
        assert_eq!((l.waiting, l.settled.len()), (1, 0));
        assert!(l.next_due.is_some());
        std::thread::sleep(Duration::from_millis(100));
        fs::write(&f, "part, more").unwrap(); // still being written
        std::thread::sleep(Duration::from_millis(100));
        assert!(t.scan(d.path(), &watch(150)).unwrap().settled.is_empty());
        std::thread::sleep(Duration::from_millis(200));
        assert_eq!(t.scan(d.path(), &watch(150)).unwrap().settled, ["a.stl"]);
    }

    #[test]
    fn a_name_that_is_not_utf8_is_reported_once_while_it_stays() {
        use std::os::unix::ffi::OsStrExt;
        let d = tempfile::tempdir().unwrap();
        let raw = std::ffi::OsStr::from_bytes(b"scan-\xff.stl");
        fs::write(d.path().join(raw), "x").unwrap();
        let mut t = Tracker::default();
        for _ in 0..3 {
            assert!(t.scan(d.path(), &watch(0)).unwrap().settled.is_empty());
        }
        assert_eq!(t.reported_raw.len(), 1, "remembered, so warned once");
        fs::remove_file(d.path().join(raw)).unwrap();
        t.scan(d.path(), &watch(0)).unwrap();
        assert!(t.reported_raw.is_empty(), "forgotten once gone");
    }

    #[test]
    fn done_marker_is_required_when_configured() {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("a.stl"), "x").unwrap();
        let w = Watch {
            settle_ms: 0,
            require_done_marker: true,
            ..Watch::default()
        };
        let mut t = Tracker::default();
        assert!(t.scan(d.path(), &w).unwrap().settled.is_empty());
        fs::write(d.path().join("a.stl.done"), "").unwrap();
        assert_eq!(t.scan(d.path(), &w).unwrap().settled, ["a.stl"]);
    }
}
