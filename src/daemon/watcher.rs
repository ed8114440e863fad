//! File system events as hints. Events only say "look again": the inbox
//! listing decides what is there, so a lost, merged or overflowed event
//! costs at most the time to the next rescan, never a file.
//!
//! notify-debouncer-full coalesces bursts (a copy writes many events) and,
//! unlike debouncer-mini, passes the backend's "rescan needed" flag on.
//! `watch.poll` selects notify's `PollWatcher` for network shares, where
//! inotify sees nothing of changes made by other hosts.
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use notify::{PollWatcher, RecursiveMode};
use notify_debouncer_full::{DebounceEventResult, NoCache, new_debouncer, new_debouncer_opt};
use tokio::sync::mpsc::UnboundedSender;

use crate::config::Watch;

/// A reason to list the inbox again.
#[derive(Debug)]
pub enum Hint {
    /// Something changed in the inbox.
    Changed,
    /// The watcher lost events (overflow) or failed: list everything.
    Rescan(String),
}

/// Keeps the watcher alive; dropping it stops watching.
struct Running {
    _debouncer: Box<dyn Send>,
}

fn handler(tx: UnboundedSender<Hint>) -> impl FnMut(DebounceEventResult) + Send + 'static {
    move |result: DebounceEventResult| {
        let hint = match result {
            Ok(events) if events.iter().any(|e| e.need_rescan()) => {
                Hint::Rescan("the watcher lost events".into())
            }
            Ok(_) => Hint::Changed,
            Err(errors) => Hint::Rescan(format!(
                "watcher error: {}",
                errors
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; ")
            )),
        };
        let _ = tx.send(hint);
    }
}

/// Starts watching `inbox` (see [`InboxWatcher`], which keeps one on the
/// folder that is there). Returns the watcher and its mode for the status
/// file; when inotify cannot be set up (e.g. the watch limit is reached) it
/// falls back to polling and says so.
fn start(
    inbox: &Path,
    watch: &Watch,
    tx: UnboundedSender<Hint>,
) -> notify::Result<(Running, String)> {
    let debounce = Duration::from_millis((watch.settle_ms / 4).clamp(20, 500));
    let poll = |why: Option<String>| -> notify::Result<(Running, String)> {
        let config = notify_debouncer_full::Config::default()
            .with_timeout(debounce)
            .with_notify_config(
                notify::Config::default()
                    .with_event_kinds(notify::EventKindMask::CORE)
                    .with_poll_interval(Duration::from_millis(watch.poll_interval_ms)),
            );
        let mut d =
            new_debouncer_opt::<_, PollWatcher, NoCache>(config, handler(tx.clone()), NoCache)?;
        d.watch(inbox, RecursiveMode::NonRecursive)?;
        let mode = match why {
            None => "poll".to_owned(),
            Some(w) => format!("poll (inotify failed: {w})"),
        };
        Ok((
            Running {
                _debouncer: Box::new(d),
            },
            mode,
        ))
    };
    if watch.poll {
        return poll(None);
    }
    let native = new_debouncer(debounce, None, handler(tx.clone())).and_then(|mut d| {
        d.watch(inbox, RecursiveMode::NonRecursive)?;
        Ok(d)
    });
    match native {
        Ok(d) => Ok((
            Running {
                _debouncer: Box::new(d),
            },
            "inotify".to_owned(),
        )),
        Err(e) => {
            tracing::warn!(error = %e, "inotify watcher failed; polling instead");
            poll(Some(e.to_string()))
        }
    }
}

/// How often the inbox folder's identity is checked.
const CHECK_EVERY: Duration = Duration::from_secs(2);

/// A watcher kept on the inbox folder that is there now. inotify watches
/// an inode, not a name: an inbox deleted and made again would go
/// unwatched (files then come in only at the rescan). Every `CHECK_EVERY`
/// the folder's identity is compared with the watched one and the
/// watcher started again on a new folder; a missing inbox is created again.
pub struct InboxWatcher {
    inbox: PathBuf,
    watch: Watch,
    tx: UnboundedSender<Hint>,
    _running: Running,
    identity: Option<Identity>,
    /// `inotify`, `poll`, or `poll (inotify failed: ...)`.
    pub mode: String,
    next_check: Instant,
}

/// A folder's device, inode and birth time.
type Identity = (u64, u64, Option<std::time::SystemTime>);

/// The folder's device, inode and birth time (a deleted folder's inode
/// number is soon given to a new one).
fn identity(dir: &Path) -> Option<Identity> {
    std::fs::metadata(dir)
        .ok()
        .map(|m| (m.dev(), m.ino(), m.created().ok()))
}

impl InboxWatcher {
    pub fn start(inbox: &Path, watch: &Watch, tx: UnboundedSender<Hint>) -> notify::Result<Self> {
        let identity = identity(inbox);
        let (running, mode) = start(inbox, watch, tx.clone())?;
        Ok(Self {
            inbox: inbox.to_owned(),
            watch: watch.clone(),
            tx,
            _running: running,
            identity,
            mode,
            next_check: Instant::now() + CHECK_EVERY,
        })
    }

    /// When the next check is due.
    pub fn due(&self) -> Instant {
        self.next_check
    }

    /// Starts the watcher again when the inbox folder is not the watched
    /// one (when due); true when it did (the inbox should be listed).
    pub fn check(&mut self) -> bool {
        let now = Instant::now();
        if now < self.next_check {
            return false;
        }
        self.next_check = now + CHECK_EVERY;
        let now_there = identity(&self.inbox);
        if now_there.is_some() && now_there == self.identity {
            return false;
        }
        if now_there.is_none() {
            tracing::warn!(inbox = %self.inbox.display(), "the inbox is missing: created again");
            if let Err(e) = std::fs::create_dir_all(&self.inbox) {
                tracing::error!(inbox = %self.inbox.display(), error = %e, "cannot create the inbox");
                return false;
            }
        }
        match start(&self.inbox, &self.watch, self.tx.clone()) {
            Ok((running, mode)) => {
                tracing::warn!(inbox = %self.inbox.display(), watcher = %mode,
                    "the inbox folder was replaced: watching the new one");
                self._running = running;
                self.mode = mode;
                self.identity = identity(&self.inbox);
                true
            }
            Err(e) => {
                tracing::error!(inbox = %self.inbox.display(), error = %e, "cannot watch the inbox again; the rescan still lists it");
                false
            }
        }
    }
}
