//! A claimed job: its folder in `state/processing/` and its journal.
//!
//! Claiming is one atomic rename of `inbox/NAME` to
//! `processing/<job id>/NAME`: of two instances racing for a file exactly one
//! rename succeeds, the other finds the name gone. The job folder's
//! `.journal.json` records, before any work, the attempts and the input's
//! sha256, and then each step that moves files (publishing, failing), so a
//! start after a crash can finish the step or redo the job without losing or
//! duplicating anything. (Input names are never hidden, so the journal's
//! name cannot collide with one.)
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::fsutil;

const JOURNAL: &str = ".journal.json";

/// What the job was doing when the journal was last written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "lowercase")]
pub enum Step {
    /// Claimed, not started.
    Claimed,
    /// An attempt is running (or the process died during it).
    Running,
    /// The job folder was built completely at `built` and is being renamed to `dest`.
    Publishing { built: PathBuf, dest: PathBuf },
    /// The job folder is at `dest`; the input is being archived (to
    /// `archive`, once chosen) or deleted.
    Published {
        dest: PathBuf,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        archive: Option<PathBuf>,
    },
    /// The input is being moved to `dest` in `failed/`, with this record.
    Failing {
        dest: PathBuf,
        record: FailureRecord,
    },
    /// A graceful shutdown stopped waiting for the running attempt (not counted).
    Interrupted,
}

/// The content of `NAME.error.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureRecord {
    pub file: String,
    pub job: String,
    pub reason: String,
    /// The pipeline stage that failed; `None` for panics, timeouts and files
    /// that were never read.
    pub stage: Option<String>,
    pub attempts: u32,
    pub sha256: Option<String>,
    pub time: String,
    pub flatcut_version: String,
}

/// The journal of one job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Journal {
    pub job: String,
    /// The input's name as dropped.
    pub file: String,
    pub claimed_at: String,
    /// Attempts started so far (an attempt counts from its start).
    pub attempts: u32,
    pub sha256: Option<String>,
    pub bytes: Option<u64>,
    #[serde(flatten)]
    pub step: Step,
}

/// A job's folder in `state/processing/`.
#[derive(Clone, Debug)]
pub struct JobDir {
    pub id: String,
    pub dir: PathBuf,
    /// The input's name as dropped (also its name inside `dir`).
    pub name: String,
}

impl JobDir {
    pub fn input(&self) -> PathBuf {
        self.dir.join(&self.name)
    }

    pub fn load(&self) -> io::Result<Journal> {
        let text = fs::read(self.dir.join(JOURNAL))?;
        serde_json::from_slice(&text).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
    }

    pub fn save(&self, journal: &Journal) -> io::Result<()> {
        let text = serde_json::to_vec_pretty(journal).map_err(io::Error::other)?;
        fsutil::write_atomic(&self.dir.join(JOURNAL), &text)
    }

    /// Removes the (emptied) job folder: the journal last, so a crash in
    /// between leaves a folder that recovery recognises as finished.
    pub fn remove(&self) -> io::Result<()> {
        match fs::remove_file(self.input()) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        fs::remove_dir_all(&self.dir)?;
        fsutil::fsync_dir(self.dir.parent().unwrap_or(Path::new(".")))
    }

    /// A fresh journal for a just-claimed input.
    pub fn new_journal(&self) -> Journal {
        Journal {
            job: self.id.clone(),
            file: self.name.clone(),
            claimed_at: now_rfc3339(),
            attempts: 0,
            sha256: None,
            bytes: None,
            step: Step::Claimed,
        }
    }
}

/// Now as RFC 3339 UTC with milliseconds.
pub fn now_rfc3339() -> String {
    humantime::format_rfc3339_millis(SystemTime::now()).to_string()
}

/// Makes job ids: `<UTC time>-<instance>-<sequence>`, unique across the
/// instances sharing an outbox (the instance part mixes the start time's
/// nanoseconds with the process id).
pub struct JobIds {
    instance: String,
    seq: AtomicU64,
}

impl Default for JobIds {
    fn default() -> Self {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let mix =
            (nanos ^ (u64::from(std::process::id()) << 32)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        Self {
            instance: format!("{:08x}", mix >> 32),
            seq: AtomicU64::new(1),
        }
    }
}

impl JobIds {
    pub fn next(&self) -> String {
        let time: String = humantime::format_rfc3339_seconds(SystemTime::now())
            .to_string()
            .chars()
            .filter(|c| !matches!(c, '-' | ':'))
            .collect();
        format!(
            "{time}-{}-{:04}",
            self.instance,
            self.seq.fetch_add(1, Ordering::Relaxed)
        )
    }
}

/// Claims `inbox/name` into `processing/<id>/name`. `Ok(None)` when the file
/// is gone (another instance claimed it, or its writer removed it).
pub fn claim(
    inbox: &Path,
    processing: &Path,
    name: &str,
    id: String,
) -> io::Result<Option<JobDir>> {
    let dir = processing.join(&id);
    fs::create_dir(&dir)?;
    let job = JobDir {
        id,
        dir,
        name: name.to_owned(),
    };
    match fs::rename(inbox.join(name), job.input()) {
        Ok(()) => {}
        Err(e) => {
            let _ = fs::remove_dir(&job.dir);
            return if e.kind() == io::ErrorKind::NotFound {
                Ok(None)
            } else {
                Err(e)
            };
        }
    }
    fsutil::fsync_dir(&job.dir)?;
    fsutil::fsync_dir(processing)?;
    fsutil::fsync_dir(inbox)?;
    job.save(&job.new_journal())?;
    Ok(Some(job))
}

/// Lists the jobs in `processing/` (oldest id first), each with its journal
/// (a fresh one when the claim crashed before writing it). Folders left by a
/// job that had finished moving its input (nothing but maybe a journal
/// without input) are removed.
pub fn list(processing: &Path) -> io::Result<Vec<(JobDir, Journal)>> {
    let mut dirs: Vec<_> = fs::read_dir(processing)?
        .filter_map(Result::ok)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .collect();
    dirs.sort_by_key(|e| e.file_name());
    let mut found = Vec::new();
    for entry in dirs {
        let dir = entry.path();
        let id = entry.file_name().to_string_lossy().into_owned();
        let input = fs::read_dir(&dir)?
            .filter_map(Result::ok)
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .find(|n| !n.starts_with('.'));
        let journal = fs::read(dir.join(JOURNAL)).ok().and_then(|t| {
            serde_json::from_slice::<Journal>(&t)
                .inspect_err(|e| {
                    // (written atomically, so damaged from outside: its
                    // attempts are lost, and a poison input gets
                    // jobs.max_attempts again)
                    tracing::warn!(job = %id, error = %e,
                        "the job's journal is damaged: it starts again as newly claimed, its attempts from 0");
                })
                .ok()
        });
        let name = match (&input, &journal) {
            (Some(n), _) => n.clone(),
            // The input already moved on; the step in the journal says where.
            (None, Some(j)) => j.file.clone(),
            (None, None) => {
                fs::remove_dir_all(&dir)?;
                continue;
            }
        };
        let job = JobDir { id, dir, name };
        let journal = match journal {
            Some(j) => j,
            None => {
                let j = job.new_journal();
                job.save(&j)?;
                j
            }
        };
        found.push((job, journal));
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claim_moves_the_file_and_records_it() {
        let d = tempfile::tempdir().unwrap();
        let (inbox, proc_) = (d.path().join("inbox"), d.path().join("processing"));
        fs::create_dir(&inbox).unwrap();
        fs::create_dir(&proc_).unwrap();
        fs::write(inbox.join("a.stl"), "solid").unwrap();
        let ids = JobIds::default();
        let job = claim(&inbox, &proc_, "a.stl", ids.next()).unwrap().unwrap();
        assert!(!inbox.join("a.stl").exists());
        assert_eq!(fs::read_to_string(job.input()).unwrap(), "solid");
        let j = job.load().unwrap();
        assert_eq!((j.attempts, j.step), (0, Step::Claimed));
        // The same name again: gone, so nothing claimed and no folder left.
        assert!(
            claim(&inbox, &proc_, "a.stl", ids.next())
                .unwrap()
                .is_none()
        );
        assert_eq!(fs::read_dir(&proc_).unwrap().count(), 1);
    }

    #[test]
    fn list_recovers_a_claim_without_journal_and_drops_finished_folders() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path();
        fs::create_dir_all(p.join("j1")).unwrap();
        fs::write(p.join("j1/a.off"), "OFF").unwrap();
        fs::create_dir_all(p.join("j2")).unwrap();
        let found = list(p).unwrap();
        assert_eq!(found.len(), 1);
        let (job, j) = &found[0];
        assert_eq!((job.name.as_str(), j.attempts), ("a.off", 0));
        assert!(job.load().is_ok(), "a journal is written");
        assert!(!p.join("j2").exists());
    }

    #[test]
    fn job_ids_are_distinct() {
        let ids = JobIds::default();
        let (a, b) = (ids.next(), ids.next());
        assert_ne!(a, b);
        assert!(!a.contains(':') && !a.contains('/'), "{a}");
    }
}
