//! The steps that move a job's files to their final places, each one
//! journalled first so that a crash in the middle is finished on the next
//! start instead of leaving a half-done state:
//! publish the job folder, archive or delete the input, or fail it into
//! `failed/` beside its `NAME.error.json`.
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::journal::{FailureRecord, JobDir, Journal, Step};
use super::names;
use crate::config::{Config, OnSuccess};
use crate::fsutil;

/// The folders a job's files move between, resolved from the configuration.
#[derive(Clone, Debug)]
pub struct Folders {
    pub inbox: PathBuf,
    pub outbox: PathBuf,
    pub processing: PathBuf,
    pub archive: PathBuf,
    /// `state/seen/<sha256>`: inputs already processed, for the duplicate policy.
    pub seen: PathBuf,
    pub failed: PathBuf,
    pub logs: PathBuf,
    pub status: PathBuf,
}

impl Folders {
    pub fn new(config: &Config) -> Self {
        let p = &config.paths;
        Self {
            inbox: p.inbox.clone(),
            outbox: p.outbox.clone(),
            processing: p.state.join("processing"),
            archive: p.state.join("archive"),
            seen: p.state.join("seen"),
            failed: p.failed.clone(),
            logs: p.logs.clone(),
            status: p.status.clone(),
        }
    }

    /// Creates every folder that is missing.
    pub fn create(&self) -> io::Result<()> {
        for d in [
            &self.inbox,
            &self.outbox,
            &self.processing,
            &self.archive,
            &self.seen,
            &self.failed,
            &self.logs,
        ] {
            fs::create_dir_all(d)?;
        }
        if let Some(parent) = self.status.parent().filter(|p| !p.as_os_str().is_empty()) {
            fs::create_dir_all(parent)?;
        }
        Ok(())
    }

    /// Where attempt `attempt` of job `id` builds its folder: hidden, inside
    /// the outbox so that publishing is a rename on one file system.
    pub fn build_dir(&self, id: &str, attempt: u32) -> PathBuf {
        self.outbox.join(format!(".flatcut-{id}-a{attempt}"))
    }
}

/// An input already processed successfully, keyed by its sha256.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Seen {
    pub file: String,
    pub job: String,
    pub outbox: PathBuf,
    pub time: String,
}

pub fn seen(folders: &Folders, sha256: &str) -> Option<Seen> {
    let text = fs::read(folders.seen.join(sha256)).ok()?;
    serde_json::from_slice(&text).ok()
}

/// Publishes the built folder under the first free name for the input's stem
/// (`stem`, `stem-2`, ...), journalling the step, then finishes the input.
/// Returns the published folder.
pub fn publish(
    folders: &Folders,
    config: &Config,
    job: &JobDir,
    journal: &mut Journal,
    built: &Path,
) -> io::Result<PathBuf> {
    let stem = names::job_folder_name(&job.name);
    for candidate in fsutil::numbered_names(&stem).take(10_000) {
        let dest = folders.outbox.join(candidate);
        if fs::symlink_metadata(&dest).is_ok() {
            continue;
        }
        journal.step = Step::Publishing {
            built: built.to_owned(),
            dest: dest.clone(),
        };
        job.save(journal)?;
        match fsutil::publish_dir(built, &dest) {
            Ok(()) => {
                finish_success(folders, config, job, journal, &dest)?;
                return Ok(dest);
            }
            Err(e) if fsutil::is_taken(&e) => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!("no free job folder name for {stem}"),
    ))
}

/// After the job folder is at `dest`: record the content as seen, archive
/// or delete the input, remove the job's folder.
pub fn finish_success(
    folders: &Folders,
    config: &Config,
    job: &JobDir,
    journal: &mut Journal,
    dest: &Path,
) -> io::Result<()> {
    journal.step = Step::Published {
        dest: dest.to_owned(),
    };
    job.save(journal)?;
    if let Some(sha) = &journal.sha256 {
        let seen = Seen {
            file: job.name.clone(),
            job: job.id.clone(),
            outbox: dest.to_owned(),
            time: super::journal::now_rfc3339(),
        };
        let text = serde_json::to_vec(&seen).map_err(io::Error::other)?;
        fsutil::write_atomic(&folders.seen.join(sha), &text)?;
    }
    finish_input(folders, config, job)
}

/// The input of a successful (or skipped) job goes to the archive or is deleted.
pub fn finish_input(folders: &Folders, config: &Config, job: &JobDir) -> io::Result<()> {
    let input = job.input();
    if fs::symlink_metadata(&input).is_ok() {
        match config.jobs.on_success {
            OnSuccess::Archive => {
                fsutil::move_into_unique(&input, &folders.archive, &names::sanitize(&job.name))?;
            }
            OnSuccess::Delete => fs::remove_file(&input)?,
        }
    }
    job.remove()
}

/// Moves the input to `failed/` (first free name) with `NAME.error.json`,
/// and removes the job's folder. Returns where the input went.
pub fn fail(
    folders: &Folders,
    job: &JobDir,
    journal: &mut Journal,
    record: FailureRecord,
) -> io::Result<PathBuf> {
    let name = names::sanitize(&job.name);
    for candidate in fsutil::numbered_names(&name).take(10_000) {
        let dest = folders.failed.join(&candidate);
        let error_json = folders.failed.join(format!("{candidate}.error.json"));
        if fs::symlink_metadata(&dest).is_ok() || fs::symlink_metadata(&error_json).is_ok() {
            continue;
        }
        journal.step = Step::Failing {
            dest: dest.clone(),
            record: record.clone(),
        };
        job.save(journal)?;
        match fs::hard_link(job.input(), &dest) {
            Ok(()) => {}
            Err(e) if fsutil::is_taken(&e) => continue,
            Err(e) => return Err(e),
        }
        finish_failure(folders, job, &dest, &record)?;
        return Ok(dest);
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!("no free name for {name} in failed/"),
    ))
}

/// After the input is linked at `dest` in `failed/`: write the error file
/// beside it and remove the job's folder (and with it the input's old link).
pub fn finish_failure(
    folders: &Folders,
    job: &JobDir,
    dest: &Path,
    record: &FailureRecord,
) -> io::Result<()> {
    let mut error_json = dest.as_os_str().to_owned();
    error_json.push(".error.json");
    let text = serde_json::to_vec_pretty(record).map_err(io::Error::other)?;
    fsutil::write_atomic(Path::new(&error_json), &text)?;
    fsutil::fsync_dir(&folders.failed)?;
    job.remove()
}
