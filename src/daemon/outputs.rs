//! The steps that move a job's files to their final places, each one
//! journalled first so that a crash in the middle is finished on the next
//! start instead of leaving a half-done state:
//! publish the job folder, archive or delete the input, or fail it into
//! `failed/` beside its `NAME.error.json`.
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::build::Build;
use super::journal::{FailureRecord, JobDir, Journal, Step};
use super::names;
use crate::config::{Config, OnSuccess};
use crate::fsutil::{self, Moved};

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

    /// The name in the outbox where attempt `attempt` of job `id` builds
    /// its folder: hidden, inside the outbox so that publishing is a rename
    /// on one file system.
    pub fn build_name(id: &str, attempt: u32) -> String {
        format!(".flatcut-{id}-a{attempt}")
    }

    /// Whether `name` is one of [`Self::build_name`]'s.
    pub fn is_build_name(name: &str) -> bool {
        name.strip_prefix(".flatcut-")
            .and_then(|rest| rest.rsplit_once("-a"))
            .is_some_and(|(id, n)| {
                !id.is_empty() && !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit())
            })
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
/// Returns the published folder. On an error the build folder is kept and
/// the journal says where the job is: a retry resumes there.
pub fn publish(
    folders: &Folders,
    config: &Config,
    job: &JobDir,
    journal: &mut Journal,
    build: &Build,
) -> io::Result<PathBuf> {
    let stem = names::job_folder_name(&job.name);
    for candidate in fsutil::numbered_names(&stem).take(10_000) {
        let dest = folders.outbox.join(&candidate);
        if fs::symlink_metadata(&dest).is_ok() {
            continue;
        }
        journal.step = Step::Publishing {
            built: build.path(),
            dest: dest.clone(),
        };
        job.save(journal)?;
        match build.publish(&candidate) {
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
    if !matches!(&journal.step, Step::Published { dest: d, .. } if d == dest) {
        journal.step = Step::Published {
            dest: dest.to_owned(),
            archive: None,
        };
        job.save(journal)?;
    }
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
    finish_input(folders, config, job, journal)
}

/// The input of a successful (or skipped) job goes to the archive (its
/// name there journalled first when the step is `Published`) or is deleted.
pub fn finish_input(
    folders: &Folders,
    config: &Config,
    job: &JobDir,
    journal: &mut Journal,
) -> io::Result<()> {
    if fs::symlink_metadata(job.input()).is_ok() {
        match config.jobs.on_success {
            OnSuccess::Archive => {
                let previous = match &journal.step {
                    Step::Published { archive, .. } => archive.clone(),
                    _ => None,
                };
                let name = names::sanitize(&job.name);
                move_input(
                    job,
                    &folders.archive,
                    &name,
                    previous.as_deref(),
                    |_| false,
                    |a| {
                        if let Step::Published { archive, .. } = &mut journal.step {
                            *archive = Some(a.to_owned());
                            job.save(journal)?;
                        }
                        Ok(())
                    },
                )?;
            }
            OnSuccess::Delete => fs::remove_file(job.input())?,
        }
    }
    job.remove()
}

/// Moves the job's input into `dir` under the first free name for `name`,
/// exactly once: a destination `previous` journalled by an interrupted try
/// is finished first, and each new choice is given to `journal` before the
/// move. `taken` marks further names as not free.
fn move_input(
    job: &JobDir,
    dir: &Path,
    name: &str,
    previous: Option<&Path>,
    taken: impl Fn(&str) -> bool,
    mut journal: impl FnMut(&Path) -> io::Result<()>,
) -> io::Result<PathBuf> {
    let input = job.input();
    if let Some(p) = previous
        && fsutil::finish_move(&input, p)?
    {
        return Ok(p.to_owned());
    }
    for candidate in fsutil::numbered_names(name).take(10_000) {
        let dest = dir.join(&candidate);
        if fs::symlink_metadata(&dest).is_ok() || taken(&candidate) {
            continue;
        }
        journal(&dest)?;
        match fsutil::move_noreplace(&input, &dest) {
            Ok(how) => {
                if how == Moved::Copied {
                    tracing::info!(job = %job.id, file = %job.name, to = %dest.display(),
                        "the input was copied, not linked (a hard link to another user's file is refused)");
                }
                return Ok(dest);
            }
            Err(e) if fsutil::is_taken(&e) => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!("no free name for {name} in {}", dir.display()),
    ))
}

/// Moves the input to `failed/` (first free name, or the one an interrupted
/// try journalled) with `NAME.error.json`, and removes the job's folder.
/// Returns where the input went.
pub fn fail(
    folders: &Folders,
    job: &JobDir,
    journal: &mut Journal,
    record: FailureRecord,
) -> io::Result<PathBuf> {
    let previous = match &journal.step {
        Step::Failing { dest, .. } => Some(dest.clone()),
        _ => None,
    };
    let name = names::sanitize(&job.name);
    let error_file = |candidate: &str| {
        fs::symlink_metadata(folders.failed.join(format!("{candidate}.error.json"))).is_ok()
    };
    let dest = move_input(
        job,
        &folders.failed,
        &name,
        previous.as_deref(),
        error_file,
        |dest| {
            journal.step = Step::Failing {
                dest: dest.to_owned(),
                record: record.clone(),
            };
            job.save(journal)
        },
    )?;
    finish_failure(folders, job, &dest, &record)?;
    Ok(dest)
}

/// The report of a job below `jobs.accept`, kept in its job folder until
/// it is written beside the input in `failed/` (hidden: no input has the name).
pub const KEPT_REPORT: &str = ".report.json";

/// After the input is at `dest` in `failed/`: write the kept report (if
/// any) as `NAME.report.json`, then the error file beside it, and remove
/// the job's folder.
pub fn finish_failure(
    folders: &Folders,
    job: &JobDir,
    dest: &Path,
    record: &FailureRecord,
) -> io::Result<()> {
    let beside = |ext: &str| {
        let mut p = dest.as_os_str().to_owned();
        p.push(ext);
        std::path::PathBuf::from(p)
    };
    match fs::read(job.dir.join(KEPT_REPORT)) {
        Ok(report) => fsutil::write_atomic(&beside(".report.json"), &report)?,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    let error_json = beside(".error.json");
    let text = serde_json::to_vec_pretty(record).map_err(io::Error::other)?;
    fsutil::write_atomic(&error_json, &text)?;
    fsutil::fsync_dir(&folders.failed)?;
    job.remove()
}
