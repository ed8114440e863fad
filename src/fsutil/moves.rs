//! Moving a file to a name that must not be replaced, whoever owns the file.
//!
//! The first choice is `renameat2(RENAME_NOREPLACE)`: one atomic step that
//! needs only write access to the two folders, so it also moves a file owned
//! by another user that the service cannot read. File systems without it
//! (NFS, some FUSE) answer `EINVAL`; then a hard link and an unlink. A hard
//! link to another user's file is refused under `fs.protected_hardlinks=1`
//! (`EPERM`); then the file is copied under a hidden temporary name in the
//! destination folder (created `O_EXCL | O_NOFOLLOW`), fsynced, linked to
//! its name (never replacing one), and the source unlinked. A file that
//! cannot even be read is renamed after a check that the name is free.
//!
//! Only the atomic rename leaves no state in between. After a crash in the
//! middle of the other two the file may exist under both names; a caller
//! that journalled the destination first finishes the move with
//! [`finish_move`], which recognises its own earlier link or copy.
use std::fs::File;
use std::io;
use std::os::fd::{AsFd, OwnedFd};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;

use rustix::fs::{AtFlags, RenameFlags};
use rustix::io::Errno;

use super::{create_new_in, open_dir, split};

/// How [`move_noreplace`] moved a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Moved {
    Renamed,
    Linked,
    Copied,
}

/// Whether `renameat2(RENAME_NOREPLACE)` is tried (tests turn it off to
/// show the fallbacks on a file system that has it).
static RENAME_NOREPLACE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Makes [`move_noreplace`] behave as on a file system without
/// `RENAME_NOREPLACE` (fault injection in tests).
#[cfg(feature = "fault-inject")]
pub fn pretend_no_rename_noreplace() {
    RENAME_NOREPLACE.store(false, std::sync::atomic::Ordering::Relaxed);
}

/// Moves the file `src` to `dest` without ever replacing an existing `dest`
/// (`AlreadyExists` then, `src` untouched). Both folders are fsynced.
pub fn move_noreplace(src: &Path, dest: &Path) -> io::Result<Moved> {
    let (sdir, sname) = split(src)?;
    let (ddir, dname) = split(dest)?;
    let (sfd, dfd) = (open_dir(sdir)?, open_dir(ddir)?);
    let done = |how| -> io::Result<Moved> {
        rustix::fs::fsync(&dfd)?;
        rustix::fs::fsync(&sfd)?;
        Ok(how)
    };
    if RENAME_NOREPLACE.load(std::sync::atomic::Ordering::Relaxed) {
        match rustix::fs::renameat_with(&sfd, sname, &dfd, dname, RenameFlags::NOREPLACE) {
            Ok(()) => return done(Moved::Renamed),
            Err(Errno::INVAL | Errno::NOSYS | Errno::OPNOTSUPP) => {}
            Err(e) => return Err(e.into()),
        }
    }
    match rustix::fs::linkat(&sfd, sname, &dfd, dname, AtFlags::empty()) {
        Ok(()) => {
            rustix::fs::fsync(&dfd)?;
            rustix::fs::unlinkat(&sfd, sname, AtFlags::empty())?;
            done(Moved::Linked)
        }
        // protected_hardlinks, a file system without links, or another one.
        Err(Errno::PERM | Errno::ACCESS | Errno::MLINK | Errno::XDEV) => {
            match copy_into(&sfd, sname, &dfd, dname) {
                Ok(()) => {
                    rustix::fs::unlinkat(&sfd, sname, AtFlags::empty())?;
                    done(Moved::Copied)
                }
                // Not even readable: a plain rename is all that is left. It
                // would replace a name taken between the check and the
                // rename, so it comes last.
                Err(e) if e.kind() == io::ErrorKind::PermissionDenied => {
                    if rustix::fs::statat(&dfd, dname, AtFlags::SYMLINK_NOFOLLOW).is_ok() {
                        return Err(io::Error::from(io::ErrorKind::AlreadyExists));
                    }
                    rustix::fs::renameat(&sfd, sname, &dfd, dname)?;
                    done(Moved::Renamed)
                }
                Err(e) => Err(e),
            }
        }
        Err(e) => Err(e.into()),
    }
}

/// Copies `sdir/sname` to `ddir/dname` (never replacing it) through a
/// hidden temporary in `ddir`, with the source's permission bits, fsynced.
fn copy_into(sfd: &OwnedFd, sname: &Path, dfd: &OwnedFd, dname: &Path) -> io::Result<()> {
    let src = rustix::fs::openat(
        sfd,
        sname,
        rustix::fs::OFlags::RDONLY | rustix::fs::OFlags::NOFOLLOW | rustix::fs::OFlags::CLOEXEC,
        rustix::fs::Mode::empty(),
    )?;
    let mut src = File::from(src);
    let mode = src.metadata()?.permissions().mode() & 0o777;
    let tmp = super::temp_name(dname);
    let result = (|| {
        let mut out = create_new_in(dfd.as_fd(), &tmp)?;
        io::copy(&mut src, &mut out)?;
        out.set_permissions(std::fs::Permissions::from_mode(mode))?;
        out.sync_all()?;
        rustix::fs::linkat(dfd, &tmp, dfd, dname, AtFlags::empty())?;
        Ok(())
    })();
    let _ = rustix::fs::unlinkat(dfd, &tmp, AtFlags::empty());
    result
}

/// Finishes a move from `src` to `dest` that may have been interrupted:
/// `Ok(true)` when it is complete (`src` is gone, or `dest` is `src`'s own
/// hard link or a complete copy of it, and `src` is then unlinked),
/// `Ok(false)` when `dest` is free or holds something else.
pub fn finish_move(src: &Path, dest: &Path) -> io::Result<bool> {
    let Ok(s) = std::fs::symlink_metadata(src) else {
        return Ok(true);
    };
    let Ok(d) = std::fs::symlink_metadata(dest) else {
        return Ok(false);
    };
    let same_inode = (s.dev(), s.ino()) == (d.dev(), d.ino());
    let copy = || -> io::Result<bool> {
        Ok(d.is_file()
            && s.len() == d.len()
            && super::sha256_file(src)? == super::sha256_file(dest)?)
    };
    if same_inode || copy()? {
        std::fs::remove_file(src)?;
        super::fsync_dir(super::parent_of(src))?;
        return Ok(true);
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn a_move_never_replaces_and_leaves_one_name() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a"), d.path().join("b"));
        fs::write(&a, "one").unwrap();
        fs::write(&b, "two").unwrap();
        let e = move_noreplace(&a, &b).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert_eq!(fs::read_to_string(&b).unwrap(), "two");
        fs::remove_file(&b).unwrap();
        assert_eq!(move_noreplace(&a, &b).unwrap(), Moved::Renamed);
        assert!(!a.exists());
        assert_eq!(fs::read_to_string(&b).unwrap(), "one");
    }

    #[test]
    fn a_copy_keeps_the_mode_and_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let (sd, dd) = (d.path().join("s"), d.path().join("d"));
        fs::create_dir(&sd).unwrap();
        fs::create_dir(&dd).unwrap();
        fs::write(sd.join("x"), "data").unwrap();
        fs::set_permissions(sd.join("x"), fs::Permissions::from_mode(0o640)).unwrap();
        let (s, t) = (open_dir(&sd).unwrap(), open_dir(&dd).unwrap());
        copy_into(&s, Path::new("x"), &t, Path::new("x")).unwrap();
        let e = copy_into(&s, Path::new("x"), &t, Path::new("x")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert_eq!(fs::read_to_string(dd.join("x")).unwrap(), "data");
        let mode = fs::metadata(dd.join("x")).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o640);
        assert_eq!(fs::read_dir(&dd).unwrap().count(), 1, "no temporary left");
    }

    #[test]
    fn finish_move_recognises_its_link_and_its_copy_but_not_another_file() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a"), d.path().join("b"));
        fs::write(&a, "x").unwrap();
        assert!(!finish_move(&a, &b).unwrap(), "dest free: not moved yet");
        fs::hard_link(&a, &b).unwrap();
        assert!(finish_move(&a, &b).unwrap());
        assert!(!a.exists() && b.exists());
        fs::write(&a, "x").unwrap();
        let c = d.path().join("c");
        fs::write(&c, "x").unwrap();
        assert!(finish_move(&a, &c).unwrap(), "a complete copy");
        fs::write(&a, "y").unwrap();
        assert!(!finish_move(&a, &b).unwrap(), "another file of that name");
        assert!(a.exists());
    }
}
