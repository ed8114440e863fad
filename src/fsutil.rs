//! Crash-safe file system steps: a reader (or the next start after a power
//! cut) sees either the old state or the new one, never a half-written file
//! or folder.
//!
//! The recipe is always the same: write under a temporary name in the
//! destination's own folder (so the rename cannot cross file systems), fsync
//! the data, rename into place, fsync the parent folder so the rename itself
//! is durable.
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A name for a temporary sibling of `dest`, unique within this process and
/// hidden (leading dot) so that folder readers skip it.
pub fn temp_sibling(dest: &Path) -> PathBuf {
    static SEQ: AtomicU64 = AtomicU64::new(0);
    let name = dest
        .file_name()
        .map_or_else(|| "tmp".into(), |n| n.to_string_lossy().into_owned());
    let tmp = format!(
        ".{name}.tmp-{}-{}",
        std::process::id(),
        SEQ.fetch_add(1, Ordering::Relaxed)
    );
    dest.with_file_name(tmp)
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
    let tmp = temp_sibling(dest);
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, dest)?;
        fsync_dir(parent_of(dest))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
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

/// Moves the file `src` to `dest` without ever replacing an existing `dest`:
/// hard link then unlink (works on local and network file systems alike).
/// Fails with `AlreadyExists` when `dest` exists. Both folders are fsynced.
pub fn move_noreplace(src: &Path, dest: &Path) -> io::Result<()> {
    fs::hard_link(src, dest)?;
    fsync_dir(parent_of(dest))?;
    fs::remove_file(src)?;
    fsync_dir(parent_of(src))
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

/// Moves `src` into `dir` under the first free name of [`numbered_names`],
/// returning where it went.
pub fn move_into_unique(src: &Path, dir: &Path, name: &str) -> io::Result<PathBuf> {
    for candidate in numbered_names(name).take(10_000) {
        let dest = dir.join(&candidate);
        match move_noreplace(src, &dest) {
            Ok(()) => return Ok(dest),
            Err(e) if is_taken(&e) => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!("no free name for {name} in {}", dir.display()),
    ))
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
    fn move_into_unique_numbers_collisions() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("failed");
        fs::create_dir(&out).unwrap();
        let mut got = Vec::new();
        for i in 0..3 {
            let src = d.path().join("x.stl");
            fs::write(&src, format!("{i}")).unwrap();
            got.push(move_into_unique(&src, &out, "x.stl").unwrap());
            assert!(!src.exists());
        }
        let names: Vec<_> = got
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["x.stl", "x-2.stl", "x-3.stl"]);
        assert_eq!(fs::read_to_string(&got[2]).unwrap(), "2");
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
