//! Crash-safe file system steps: a reader (or the next start after a power
//! cut) sees either the old state or the new one, never a half-written file
//! or folder.
//!
//! The recipe is always the same: write under a temporary name in the
//! destination's own folder (so the rename cannot cross file systems), fsync
//! the data, rename into place, fsync the parent folder so the rename itself
//! is durable. Temporary files are created relative to a handle on that
//! folder with `O_CREAT | O_EXCL | O_NOFOLLOW`: a link planted at the
//! temporary name (by whoever else can write the folder) makes the write
//! fail instead of being followed.
mod moves;

use std::fs::{self, File};
use std::io::{self, Write};
use std::os::fd::{AsFd, BorrowedFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use rustix::fs::{AtFlags, Mode, OFlags};

#[cfg(feature = "fault-inject")]
pub use moves::pretend_no_rename_noreplace;
pub use moves::{Moved, finish_move, move_noreplace};

/// A hidden temporary name for `name`, unique within this process.
fn temp_name(name: &Path) -> PathBuf {
    static SEQ: AtomicU64 = AtomicU64::new(0);
    format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        SEQ.fetch_add(1, Ordering::Relaxed)
    )
    .into()
}

/// A name for a temporary sibling of `dest`, unique within this process and
/// hidden (leading dot) so that folder readers skip it.
pub fn temp_sibling(dest: &Path) -> PathBuf {
    let name = dest.file_name().map_or_else(|| "tmp".into(), PathBuf::from);
    dest.with_file_name(temp_name(&name))
}

/// A handle on the folder `path` (its own path may go through links: the
/// operator's configuration chose it).
pub fn open_dir(path: &Path) -> io::Result<OwnedFd> {
    Ok(rustix::fs::open(
        path,
        OFlags::RDONLY | OFlags::DIRECTORY | OFlags::CLOEXEC,
        Mode::empty(),
    )?)
}

/// Creates the file `name` in the folder `dir` for writing: never an
/// existing name, never through a link (`O_EXCL | O_NOFOLLOW`).
pub fn create_new_in(dir: BorrowedFd<'_>, name: &Path) -> io::Result<File> {
    let fd = rustix::fs::openat(
        dir,
        name,
        OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | OFlags::NOFOLLOW | OFlags::CLOEXEC,
        Mode::from_bits_truncate(0o666),
    )?;
    Ok(File::from(fd))
}

/// `path` as (its folder, its file name); an error for a path without a name.
fn split(path: &Path) -> io::Result<(&Path, &Path)> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a file name", path.display()),
        )
    })?;
    Ok((parent_of(path), Path::new(name)))
}

/// Flushes a folder's entries (creations, renames, removals) to disk.
pub fn fsync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

/// The folder holding `path` (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Writes `bytes` to `dest` atomically and durably.
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> io::Result<()> {
    let (dir, name) = split(dest)?;
    let dir = open_dir(dir)?;
    write_atomic_in(dir.as_fd(), name, bytes)
}

/// Writes `bytes` to `dir/name` atomically and durably, relative to the
/// folder handle `dir`.
pub fn write_atomic_in(dir: BorrowedFd<'_>, name: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = temp_name(name);
    let mut f = create_new_in(dir, &tmp)?;
    let result = (|| {
        f.write_all(bytes)?;
        f.sync_all()?;
        rustix::fs::renameat(dir, &tmp, dir, name)?;
        Ok(rustix::fs::fsync(dir)?)
    })();
    if result.is_err() {
        let _ = rustix::fs::unlinkat(dir, &tmp, AtFlags::empty());
    }
    result
}

/// Fsyncs every file and folder under `dir`, `dir` included. Symbolic links
/// are not followed.
pub fn fsync_tree(dir: &Path) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let kind = entry.file_type()?;
        if kind.is_dir() {
            fsync_tree(&entry.path())?;
        } else if kind.is_file() {
            File::open(entry.path())?.sync_all()?;
        }
    }
    fsync_dir(dir)
}

/// Publishes the finished folder `built` as `dest` in one step: everything in
/// it is fsynced, it is renamed to `dest`, and `dest`'s parent is fsynced.
/// `built` must be on `dest`'s file system (build it at [`temp_sibling`]).
///
/// The rename refuses to replace a non-empty `dest` (`ENOTEMPTY`/`EEXIST`,
/// see [`is_taken`]), so of two publishers racing for one name exactly one
/// wins and the other can pick another name.
pub fn publish_dir(built: &Path, dest: &Path) -> io::Result<()> {
    fsync_tree(built)?;
    fs::rename(built, dest)?;
    fsync_dir(parent_of(dest))
}

/// Whether a rename or link failed because the destination name is taken.
pub fn is_taken(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::AlreadyExists
            | io::ErrorKind::DirectoryNotEmpty
            | io::ErrorKind::NotADirectory
    )
}

/// Candidate names for `name` in a folder: `name`, then `stem-2.ext`,
/// `stem-3.ext`, ... (for a folder name, `name-2`, ...).
pub fn numbered_names(name: &str) -> impl Iterator<Item = String> + '_ {
    let (stem, ext) = match name.rfind('.') {
        Some(i) if i > 0 => (&name[..i], &name[i..]),
        _ => (name, ""),
    };
    std::iter::once(name.to_owned()).chain((2u32..).map(move |n| format!("{stem}-{n}{ext}")))
}

/// The sha256 of a file's content, as lowercase hex. Reads in 64 KiB blocks.
pub fn sha256_file(path: &Path) -> io::Result<String> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let mut f = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 64 << 10];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher
        .finalize()
        .iter()
        .fold(String::with_capacity(64), |mut s, b| {
            use std::fmt::Write as _;
            let _ = write!(s, "{b:02x}");
            s
        }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_replaces_whole_and_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("status.json");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(fs::read(&f).unwrap(), b"two");
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn publish_dir_moves_a_tree_and_refuses_a_taken_name() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("job");
        for round in 0..2 {
            let built = temp_sibling(&dest);
            fs::create_dir_all(built.join("segments")).unwrap();
            fs::write(built.join("segments/a.obj"), "v 0 0 0\n").unwrap();
            fs::write(built.join("report.json"), format!("{round}")).unwrap();
            let r = publish_dir(&built, &dest);
            if round == 0 {
                r.unwrap();
            } else {
                assert!(is_taken(&r.unwrap_err()));
                assert!(built.exists(), "a refused publish keeps the built folder");
            }
        }
        assert_eq!(fs::read_to_string(dest.join("report.json")).unwrap(), "0");
        assert!(dest.join("segments/a.obj").is_file());
    }

    #[test]
    fn a_planted_link_at_a_new_name_is_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("target");
        std::os::unix::fs::symlink(&target, d.path().join("new")).unwrap();
        let dir = open_dir(d.path()).unwrap();
        let e = create_new_in(dir.as_fd(), Path::new("new")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::AlreadyExists);
        assert!(!target.exists(), "nothing written through the link");
    }

    #[test]
    fn sha256_of_abc_is_the_fips_vector() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("abc");
        fs::write(&f, "abc").unwrap();
        assert_eq!(
            sha256_file(&f).unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn numbered_names_of_a_folder_and_a_dotless_name() {
        let v: Vec<_> = numbered_names("scan").take(2).collect();
        assert_eq!(v, ["scan", "scan-2"]);
        let v: Vec<_> = numbered_names("a.b.off").take(2).collect();
        assert_eq!(v, ["a.b.off", "a.b-2.off"]);
    }
}
