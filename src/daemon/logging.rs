//! Logs: JSON lines (or text) to `logs/flatcut.jsonl`, human-readable text to
//! stderr (journald under systemd), one filter for both, reloadable.
//!
//! The file rotates by size, not by date: the contract names the live file
//! `flatcut.jsonl` (so `tail -F` and log shippers follow one name), and a
//! size bound keeps the disk use bounded even in a burst of errors, which a
//! daily rotation (tracing-appender) would not. When the live file reaches
//! `max_file_bytes` it becomes `flatcut.jsonl.1`, `.1` becomes `.2`, ...,
//! and the file beyond `max_files` is removed: at most
//! `(max_files + 1) * max_file_bytes` bytes.
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::{EnvFilter, Layer, Registry, reload};

use crate::config::{Log, LogFormat};

pub const LOG_FILE: &str = "flatcut.jsonl";

/// A file that rotates itself by size, at write boundaries (one event is
/// one write, so lines are never split across files).
pub struct RotatingFile {
    path: PathBuf,
    file: File,
    size: u64,
    max_bytes: u64,
    keep: usize,
}

impl RotatingFile {
    pub fn open(path: PathBuf, max_bytes: u64, keep: usize) -> io::Result<Self> {
        let file = OpenOptions::new().create(true).append(true).open(&path)?;
        let size = file.metadata()?.len();
        Ok(Self {
            path,
            file,
            size,
            max_bytes,
            keep,
        })
    }

    fn numbered(&self, n: usize) -> PathBuf {
        let mut s = self.path.clone().into_os_string();
        s.push(format!(".{n}"));
        s.into()
    }

    fn rotate(&mut self) -> io::Result<()> {
        self.file.flush()?;
        if self.keep == 0 {
            fs::remove_file(&self.path)?;
        } else {
            let _ = fs::remove_file(self.numbered(self.keep));
            for n in (1..self.keep).rev() {
                let _ = fs::rename(self.numbered(n), self.numbered(n + 1));
            }
            fs::rename(&self.path, self.numbered(1))?;
        }
        self.file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)?;
        self.size = 0;
        Ok(())
    }
}

impl Write for RotatingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.size > 0 && self.size + buf.len() as u64 > self.max_bytes {
            self.rotate()?;
        }
        let n = self.file.write(buf)?;
        self.size += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file.flush()
    }
}

/// Changes the log filter of the running process.
pub type FilterHandle = reload::Handle<EnvFilter, Registry>;

/// Installs the global subscriber: `log.level` for both outputs.
pub fn init(logs: &Path, log: &Log) -> io::Result<FilterHandle> {
    let file = RotatingFile::open(logs.join(LOG_FILE), log.max_file_bytes, log.max_files)?;
    let filter = EnvFilter::try_new(&log.level).unwrap_or_else(|_| EnvFilter::new("info"));
    let (filter, handle) = reload::Layer::new(filter);
    let writer = Mutex::new(file);
    let file_layer = match log.format {
        LogFormat::Json => tracing_subscriber::fmt::layer()
            .json()
            .flatten_event(true)
            .with_current_span(true)
            .with_span_list(false)
            .with_thread_names(true)
            .with_writer(writer)
            .boxed(),
        LogFormat::Text => tracing_subscriber::fmt::layer()
            .with_ansi(false)
            .with_writer(writer)
            .boxed(),
    };
    let stderr_layer = tracing_subscriber::fmt::layer()
        .with_ansi(false)
        .with_target(false)
        .with_writer(io::stderr);
    // A second init (tests calling run twice in one process) keeps the first.
    let _ = tracing_subscriber::registry()
        .with(filter)
        .with(file_layer)
        .with(stderr_layer)
        .try_init();
    Ok(handle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_keeps_whole_lines_and_bounds_the_files() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join(LOG_FILE);
        let mut f = RotatingFile::open(path.clone(), 100, 2).unwrap();
        for i in 0..50 {
            f.write_all(format!("{{\"line\":{i:03}}}\n").as_bytes())
                .unwrap();
        }
        let mut names: Vec<_> = fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["flatcut.jsonl", "flatcut.jsonl.1", "flatcut.jsonl.2"]
        );
        for n in &names {
            let text = fs::read_to_string(d.path().join(n)).unwrap();
            assert!(text.len() <= 100, "{n} is {} bytes", text.len());
            assert!(
                text.lines()
                    .all(|l| l.starts_with("{\"line\":") && l.ends_with('}'))
            );
        }
        let live = fs::read_to_string(&path).unwrap();
        assert!(
            live.ends_with("{\"line\":049}\n"),
            "the newest line is in the live file"
        );
    }
}
