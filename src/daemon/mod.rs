//! `flatcut watch`: the drop-folder service. It moves files and calls
//! [`crate::pipeline::run`]; it knows nothing about geometry.
//!
//! A file's life: `inbox/NAME` → (settled) claimed by rename into
//! `state/processing/<job>/NAME` → attempt on a worker, built in a hidden
//! folder of the outbox → published by rename as `outbox/<stem>/` → input to
//! `state/archive/` (or deleted); or → `failed/NAME` + `NAME.error.json`.
//! Every step that moves a file is journalled first (see [`journal`]), so a
//! crash at any point is finished or redone on the next start, and no file is
//! ever lost or published twice.
//!
//! Time limit: a thread cannot be killed, so an attempt that overruns
//! `jobs.timeout_s` is abandoned: its result is discarded when it returns
//! (nothing is published), the attempt counts, and the file is retried until
//! `jobs.max_attempts`, then failed. The abandoned attempt keeps its worker;
//! when every worker is held so, the process exits with status 1 for systemd
//! to restart it (the jobs stay journalled in processing).
mod build;
pub mod fault;
mod inbox;
mod intake;
mod job;
pub mod journal;
mod logging;
mod manifest;
mod metrics;
mod names;
mod outputs;
pub mod preflight;
mod queue;
mod schedule;
mod status;
mod status_writer;
mod supervisor;
mod systemd;
mod watcher;

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

pub use logging::log_filter;

use crate::config::{Config, ConfigError};

/// Why the service could not start or had to stop.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("{}: {source}", path.display())]
    Folder {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: another flatcut instance uses this state folder (give each instance its own paths.state)", path.display())]
    StateInUse { path: PathBuf },
    #[error("{0}")]
    Runtime(std::io::Error),
    #[error("all {0} workers are held by jobs that overran their time limit")]
    WorkersStuck(usize),
}

impl Error {
    /// Bad configuration or usage (exit status 2), as opposed to a failure
    /// while running (exit status 1).
    pub fn is_usage(&self) -> bool {
        matches!(
            self,
            Error::Config(_) | Error::Folder { .. } | Error::StateInUse { .. }
        )
    }
}

fn folder_err(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Folder {
        path: path.to_owned(),
        source,
    }
}

/// Holds `state/lock` for the life of the process: one instance per state folder.
fn lock_state(state: &Path) -> Result<File, Error> {
    let path = state.join("lock");
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(folder_err(&path))?;
    // an exclusive flock(2) on Linux, released when the process ends
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(Error::StateInUse { path }),
        Err(std::fs::TryLockError::Error(e)) => Err(folder_err(&path)(e)),
    }
}

/// Runs the service until SIGTERM/SIGINT (Ok) or a fatal error.
pub fn run(config_path: &Path) -> Result<(), Error> {
    let config = Config::load(config_path)?;
    preflight::check(&config, config_path, true)?;
    let folders = outputs::Folders::new(&config);
    folders.create().map_err(folder_err(&config.paths.state))?;
    let _lock = lock_state(&config.paths.state)?;
    let filter = logging::init(&folders.logs, &config.log).map_err(folder_err(&folders.logs))?;
    config.log_moved(config_path);
    std::panic::set_hook(Box::new(|info| {
        let thread = std::thread::current();
        tracing::error!(thread = thread.name().unwrap_or("?"), panic = %info, "panic");
    }));
    let faults = fault::Faults::from_env();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(Error::Runtime)?;
    let supervisor = supervisor::Supervisor::new(config, config_path.to_owned(), filter, faults)?;
    let result = runtime.block_on(supervisor.run());
    // Abandoned attempts may still hold worker threads: do not wait for them.
    runtime.shutdown_background();
    result
}
