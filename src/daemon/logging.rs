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
//!
//! The log is for operators: dependencies that log their own progress at
//! INFO are kept at WARN ([`QUIET`]) unless the filter names them, in the
//! daemon and the one-shot commands alike ([`log_filter`]).
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tracing::Level;
use tracing::level_filters::LevelFilter;
use tracing_subscriber::filter::ParseError;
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

/// Directives that go before every filter: jagua-rs (the nest's collision
/// detection) logs its shape preparation at INFO, two lines a piece
/// ("[PS] simplified from 96 to 36 edges ...").
const QUIET: &str = "jagua_rs=warn";

/// The filter of `spec` (`RUST_LOG`, `[log] level`) after [`QUIET`]'s
/// directives. They go first because tracing keeps the last of two
/// directives for the same target: `jagua_rs=debug` in `spec` replaces
/// them, while one added after parsing would replace the user's.
pub fn parse_filter(spec: &str) -> Result<EnvFilter, ParseError> {
    EnvFilter::try_new(format!("{QUIET},{spec}"))
}

/// [`parse_filter`] of `spec`, or of `info` where `spec` is no filter.
pub fn log_filter(spec: &str) -> EnvFilter {
    parse_filter(spec).unwrap_or_else(|_| EnvFilter::new(format!("{QUIET},info")))
}

/// Changes the log filter of the running process.
pub type FilterHandle = reload::Handle<EnvFilter, Registry>;

/// Replaces the running filter. The `log` crate's records (jagua-rs's)
/// pass its own maximum level first, which tracing sets once at start:
/// it is raised to the new filter's, or a level raised by SIGHUP would
/// never reach them.
pub fn reload(handle: &FilterHandle, filter: EnvFilter) -> Result<(), reload::Error> {
    handle.reload(filter)?;
    log::set_max_level(match LevelFilter::current().into_level() {
        None => log::LevelFilter::Off,
        Some(Level::ERROR) => log::LevelFilter::Error,
        Some(Level::WARN) => log::LevelFilter::Warn,
        Some(Level::INFO) => log::LevelFilter::Info,
        Some(Level::DEBUG) => log::LevelFilter::Debug,
        Some(_) => log::LevelFilter::Trace,
    });
    Ok(())
}

/// Installs the global subscriber: `log.level` for both outputs.
pub fn init(logs: &Path, log: &Log) -> io::Result<FilterHandle> {
    let file = RotatingFile::open(logs.join(LOG_FILE), log.max_file_bytes, log.max_files)?;
    let (filter, handle) = reload::Layer::new(log_filter(&log.level));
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
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    /// Counts the events that pass the filter it is layered under.
    struct Count(Arc<AtomicUsize>);

    impl<S: tracing::Subscriber> Layer<S> for Count {
        fn on_event(&self, _: &tracing::Event<'_>, _: tracing_subscriber::layer::Context<'_, S>) {
            self.0.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Which of jagua-rs's INFO and DEBUG and flatcut's INFO and DEBUG
    /// events pass the filter of `spec`.
    fn passes(spec: &str) -> [bool; 4] {
        let n = Arc::new(AtomicUsize::new(0));
        let subscriber = tracing_subscriber::registry()
            .with(log_filter(spec))
            .with(Count(n.clone()));
        let mut seen = [false; 4];
        tracing::subscriber::with_default(subscriber, || {
            let mut emit = |k: usize, event: &dyn Fn()| {
                let before = n.load(Ordering::Relaxed);
                event();
                seen[k] = n.load(Ordering::Relaxed) > before;
            };
            emit(
                0,
                &|| tracing::info!(target: "jagua_rs::geometry::shape_modification", "[PS] simplified"),
            );
            emit(
                1,
                &|| tracing::debug!(target: "jagua_rs::io::import", "[IMPORT] item"),
            );
            emit(
                2,
                &|| tracing::info!(target: "flatcut::pipeline", "stage done"),
            );
            emit(
                3,
                &|| tracing::debug!(target: "flatcut::pipeline", "detail"),
            );
        });
        seen
    }

    #[test]
    fn jagua_rs_logs_at_warn_unless_the_filter_names_it() {
        assert_eq!(passes("info"), [false, false, true, false]);
        assert_eq!(passes("debug"), [false, false, true, true]);
        assert_eq!(passes("flatcut=debug,info"), [false, false, true, true]);
        assert_eq!(passes("info,jagua_rs=info"), [true, false, true, false]);
        assert_eq!(passes("jagua_rs=debug,warn"), [true, true, false, false]);
        assert_eq!(passes("jagua_rs::io=debug"), [false, true, false, false]);
        // not a filter: info, jagua-rs still at warn
        assert_eq!(passes("no such=level=x"), [false, false, true, false]);
    }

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
