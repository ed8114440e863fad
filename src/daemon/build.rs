//! A job's hidden build folder in the outbox, held by a directory handle.
//!
//! Whoever can write the outbox (downstream readers, operators) could swap
//! the folder's name for a link while the job runs. So the folder is made
//! with `mkdirat` (never over an existing name) and opened `O_NOFOLLOW`,
//! and everything is written through the handle (`/proc/self/fd/N`, which
//! names the folder opened, not whatever the name points to now). The
//! rename that publishes it checks first that the name is still that
//! folder, and after it that the published name is.
use std::fs;
use std::io;
use std::os::fd::OwnedFd;
use std::path::{Path, PathBuf};

use rustix::fs::{AtFlags, Mode, OFlags};

use crate::fsutil;

pub struct Build {
    /// The folder's name in the outbox.
    name: String,
    outbox: PathBuf,
    fd: OwnedFd,
    /// Where to write: through the handle when `/proc` is there.
    dir: PathBuf,
}

impl Build {
    /// Creates `outbox/name` (removing a folder or link left at that name
    /// by an earlier attempt). A missing outbox is created again.
    pub fn create(outbox: &Path, name: &str) -> io::Result<Self> {
        let out = match fsutil::open_dir(outbox) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                tracing::warn!(outbox = %outbox.display(), "the outbox is missing: created again");
                fs::create_dir_all(outbox)?;
                fsutil::open_dir(outbox)?
            }
            r => r?,
        };
        let stale = outbox.join(name);
        match fs::symlink_metadata(&stale) {
            Ok(m) if m.is_dir() => fs::remove_dir_all(&stale)?,
            Ok(_) => fs::remove_file(&stale)?,
            Err(_) => {}
        }
        rustix::fs::mkdirat(&out, name, Mode::from_bits_truncate(0o777))?;
        Self::open(outbox, name)
    }

    /// Opens the existing build folder `outbox/name`; an error when the
    /// name is not a folder (a link is not followed).
    pub fn open(outbox: &Path, name: &str) -> io::Result<Self> {
        let out = fsutil::open_dir(outbox)?;
        let fd = rustix::fs::openat(
            &out,
            name,
            OFlags::RDONLY | OFlags::DIRECTORY | OFlags::NOFOLLOW | OFlags::CLOEXEC,
            Mode::empty(),
        )?;
        let via_fd = PathBuf::from(format!(
            "/proc/self/fd/{}",
            std::os::fd::AsRawFd::as_raw_fd(&fd)
        ));
        let dir = if via_fd.is_dir() {
            via_fd
        } else {
            outbox.join(name)
        };
        Ok(Self {
            name: name.to_owned(),
            outbox: outbox.to_owned(),
            fd,
            dir,
        })
    }

    /// The folder to write into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The folder's path in the outbox (for the journal).
    pub fn path(&self) -> PathBuf {
        self.outbox.join(&self.name)
    }

    /// `message` with every path written through the handle named by the
    /// folder's path in the outbox instead: a `/proc/self/fd/N/...` in a
    /// failure reason names nothing the user can find.
    pub fn shown(&self, message: &str) -> String {
        if self.dir == self.path() {
            return message.to_owned();
        }
        let (dir, path) = (
            self.dir.display().to_string(),
            self.path().display().to_string(),
        );
        // the handle's path as a whole component: /proc/self/fd/3 is not
        // the start of /proc/self/fd/35
        let mut shown = String::with_capacity(message.len());
        let mut rest = message;
        while let Some(at) = rest.find(&dir) {
            let after = &rest[at + dir.len()..];
            let whole = !after.starts_with(|c: char| c.is_ascii_digit());
            shown.push_str(&rest[..at]);
            shown.push_str(if whole { &path } else { &dir });
            rest = after;
        }
        shown.push_str(rest);
        shown
    }

    /// Whether `outbox/name` is this folder (not a link or another folder).
    fn is_at(&self, name: &str) -> io::Result<bool> {
        let out = fsutil::open_dir(&self.outbox)?;
        let at = rustix::fs::statat(&out, name, AtFlags::SYMLINK_NOFOLLOW)?;
        let me = rustix::fs::fstat(&self.fd)?;
        Ok((at.st_dev, at.st_ino) == (me.st_dev, me.st_ino))
    }

    /// Publishes the folder (fsynced with its manifest) as `outbox/dest`:
    /// `is_taken` errors when the name is taken (a rename never replaces a
    /// non-empty folder); an error naming the folder when its name was
    /// replaced.
    pub fn publish(&self, dest: &str) -> io::Result<()> {
        let replaced = || {
            io::Error::other(format!(
                "{}: the build folder was replaced (a link or another folder planted in the outbox); not published",
                self.path().display()
            ))
        };
        if !self.is_at(&self.name)? {
            return Err(replaced());
        }
        let out = fsutil::open_dir(&self.outbox)?;
        rustix::fs::renameat(&out, self.name.as_str(), &out, dest)?;
        rustix::fs::fsync(&out)?;
        if !self.is_at(dest)? {
            return Err(replaced());
        }
        Ok(())
    }

    /// Removes the folder, when its name is still it (a planted link is
    /// left alone, and so is the folder it replaced).
    pub fn remove(self) {
        if self.is_at(&self.name).unwrap_or(false) {
            let _ = fs::remove_dir_all(self.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Build;

    #[test]
    fn a_message_names_a_written_file_by_the_outbox_not_the_handle() {
        let outbox = tempfile::tempdir().unwrap();
        let build = Build::create(outbox.path(), ".build-job-1").unwrap();
        let file = build.dir().join("segments").join("segment_00.obj");
        let message = format!("{}: cannot write: Input/output error", file.display());
        let shown = build.shown(&message);
        let expected = outbox.path().join(".build-job-1/segments/segment_00.obj");
        assert_eq!(
            shown,
            format!("{}: cannot write: Input/output error", expected.display())
        );
        assert!(!shown.contains("/proc/self/fd"), "{shown}");
        // another handle's path is left as it is, even where this one's
        // is its start (fd 3 against fd 35)
        let other = format!("{}5/x: cannot write", build.dir().display());
        assert_eq!(build.shown(&other), other);
        build.remove();
        assert!(!outbox.path().join(".build-job-1").exists());
    }
}
