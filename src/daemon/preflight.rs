//! The folders of a configuration, checked before the service relies on
//! them: each exists or can be created, is a folder, and can be written
//! (a file is created and removed in it); inbox, state and failed share
//! one file system (files move between them by rename). An error names the
//! key. `flatcut check-config` and a reload look without creating
//! anything but the probe; the start creates the missing folders.
use std::io;
use std::os::fd::AsFd;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use crate::config::{Config, ConfigError};
use crate::fsutil;

/// The folders of `config` with their keys; `paths.status` and
/// `paths.metrics` stand for their folders.
fn folders(config: &Config) -> Vec<(&'static str, PathBuf)> {
    let p = &config.paths;
    let folder_of = |f: &Path| match f.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    let status_dir = folder_of(&p.status);
    let metrics = p
        .metrics
        .as_deref()
        .map(|m| ("paths.metrics", folder_of(m)));
    let mut v = vec![
        ("paths.inbox", p.inbox.clone()),
        ("paths.outbox", p.outbox.clone()),
        ("paths.state", p.state.clone()),
        ("paths.failed", p.failed.clone()),
        ("paths.logs", p.logs.clone()),
        ("paths.status", status_dir),
    ];
    v.extend(metrics);
    v
}

/// `path`, or when it does not exist the nearest ancestor that does.
fn existing(path: &Path) -> &Path {
    let mut p = path;
    while std::fs::symlink_metadata(p).is_err() {
        match p.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => p = parent,
            _ => return Path::new("."),
        }
    }
    p
}

/// Creates and removes a hidden file in `dir`.
fn probe(dir: &Path) -> io::Result<()> {
    let fd = fsutil::open_dir(dir)?;
    let name = PathBuf::from(format!(".flatcut-probe-{}", std::process::id()));
    drop(fsutil::create_new_in(fd.as_fd(), &name)?);
    rustix::fs::unlinkat(&fd, &name, rustix::fs::AtFlags::empty())?;
    Ok(())
}

/// Checks (and with `create`, creates) the folders of `config`; `file`
/// names the configuration in errors.
pub fn check(config: &Config, file: &Path, create: bool) -> Result<(), ConfigError> {
    let invalid = |key: &'static str, problem: String| ConfigError::Invalid {
        file: file.to_owned(),
        key,
        problem,
    };
    let mut devices = Vec::new();
    for (key, dir) in folders(config) {
        if create {
            std::fs::create_dir_all(&dir)
                .map_err(|e| invalid(key, format!("cannot create {}: {e}", dir.display())))?;
        }
        let at = existing(&dir);
        let meta =
            std::fs::metadata(at).map_err(|e| invalid(key, format!("{}: {e}", at.display())))?;
        if !meta.is_dir() {
            return Err(invalid(key, format!("{} is not a folder", at.display())));
        }
        probe(at).map_err(|e| {
            let what = if at == dir {
                "cannot write in"
            } else {
                "cannot be created: cannot write in"
            };
            invalid(
                key,
                format!("{}: {what} {}: {e}", dir.display(), at.display()),
            )
        })?;
        devices.push((key, meta.dev()));
    }
    let dev = |k: &str| devices.iter().find(|(key, _)| *key == k).map(|d| d.1);
    for key in ["paths.inbox", "paths.failed"] {
        if dev(key) != dev("paths.state") {
            return Err(invalid(
                key,
                "is on another file system than paths.state: inbox, state and failed must share one (files move between them by rename)".to_owned(),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config_under(root: &Path) -> Config {
        let mut c = Config::default();
        c.paths.inbox = root.join("inbox");
        c.paths.outbox = root.join("outbox");
        c.paths.state = root.join("state");
        c.paths.failed = root.join("failed");
        c.paths.logs = root.join("logs");
        c.paths.status = root.join("status.json");
        c
    }

    #[test]
    fn missing_folders_pass_the_check_and_are_created_at_start() {
        let d = tempfile::tempdir().unwrap();
        let c = config_under(d.path());
        check(&c, Path::new("f.toml"), false).unwrap();
        assert!(!d.path().join("inbox").exists(), "a check creates nothing");
        check(&c, Path::new("f.toml"), true).unwrap();
        assert!(d.path().join("inbox").is_dir());
        assert_eq!(
            std::fs::read_dir(d.path().join("inbox")).unwrap().count(),
            0
        );
    }

    #[test]
    fn a_file_in_the_way_is_refused_naming_the_key() {
        let d = tempfile::tempdir().unwrap();
        let mut c = config_under(d.path());
        std::fs::write(d.path().join("plain"), "").unwrap();
        c.paths.outbox = d.path().join("plain");
        let e = check(&c, Path::new("f.toml"), false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("paths.outbox") && e.contains("not a folder"),
            "{e}"
        );
    }
}
