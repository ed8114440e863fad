//! A job folder's manifest, `.manifest.json`: the job that built it and
//! every file in it with its size, written last (atomically, fsynced) once
//! the pipeline has written everything. A folder whose manifest is missing,
//! belongs to another job, or does not match the files is incomplete: it
//! is rebuilt, never published. Hidden, so outbox readers skip it; it stays
//! in the published folder for downstream checks.
use std::collections::BTreeMap;
use std::fs;
use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

pub const MANIFEST: &str = ".manifest.json";

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    job: String,
    /// Path relative to the job folder → size in bytes.
    files: BTreeMap<String, u64>,
}

/// Every regular file under `dir` (links not followed), relative paths.
fn files(dir: &Path, prefix: &str, out: &mut BTreeMap<String, u64>) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if prefix.is_empty() && name == MANIFEST {
            continue;
        }
        let rel = format!("{prefix}{name}");
        let kind = entry.file_type()?;
        if kind.is_dir() {
            files(&entry.path(), &format!("{rel}/"), out)?;
        } else if kind.is_file() {
            out.insert(rel, entry.metadata()?.len());
        }
    }
    Ok(())
}

/// Writes the manifest of job `job` into `dir`, after everything else.
pub fn write(dir: &Path, job: &str) -> io::Result<()> {
    let mut m = Manifest {
        job: job.to_owned(),
        files: BTreeMap::new(),
    };
    files(dir, "", &mut m.files)?;
    crate::fsutil::fsync_tree(dir)?;
    let text = serde_json::to_vec_pretty(&m).map_err(io::Error::other)?;
    crate::fsutil::write_atomic(&dir.join(MANIFEST), &text)
}

/// Why a folder is not a complete job folder of a job.
#[derive(Debug, thiserror::Error)]
pub enum Incomplete {
    #[error("no manifest: {0}")]
    NoManifest(io::Error),
    #[error("unreadable manifest: {0}")]
    Unreadable(serde_json::Error),
    #[error("built by job {built}, not {job}")]
    OtherJob { built: String, job: String },
    #[error("cannot list: {0}")]
    CannotList(io::Error),
    #[error("{file}: expected {expected} bytes, found {found:?}")]
    Size {
        file: String,
        expected: u64,
        found: Option<u64>,
    },
}

/// Whether `dir` is a complete job folder of job `job`; the reason if not.
pub fn check(dir: &Path, job: &str) -> Result<(), Incomplete> {
    let text = fs::read(dir.join(MANIFEST)).map_err(Incomplete::NoManifest)?;
    let m: Manifest = serde_json::from_slice(&text).map_err(Incomplete::Unreadable)?;
    if m.job != job {
        return Err(Incomplete::OtherJob {
            built: m.job,
            job: job.to_owned(),
        });
    }
    let mut found = BTreeMap::new();
    files(dir, "", &mut found).map_err(Incomplete::CannotList)?;
    match m.files.iter().find(|(f, n)| found.get(*f) != Some(n)) {
        Some((f, n)) => Err(Incomplete::Size {
            file: f.clone(),
            expected: *n,
            found: found.get(f).copied(),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_complete_folder_checks_and_a_damaged_one_does_not() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path();
        fs::create_dir(dir.join("segments")).unwrap();
        fs::write(dir.join("report.json"), "{}").unwrap();
        fs::write(dir.join("segments/segment_00.obj"), "v 0 0 0\n").unwrap();
        assert!(matches!(check(dir, "J1"), Err(Incomplete::NoManifest(_))));
        write(dir, "J1").unwrap();
        assert!(check(dir, "J1").is_ok());
        assert!(
            matches!(check(dir, "J2"), Err(Incomplete::OtherJob { built, .. }) if built == "J1")
        );
        fs::write(dir.join("segments/segment_00.obj"), "").unwrap();
        let e = check(dir, "J1").unwrap_err();
        assert!(
            matches!(&e, Incomplete::Size { file, expected: 8, found: Some(0) } if file == "segments/segment_00.obj"),
            "{e}"
        );
        fs::remove_file(dir.join("segments/segment_00.obj")).unwrap();
        assert!(check(dir, "J1").is_err());
    }
}
