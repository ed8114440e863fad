//! File system events as hints. Events only say "look again": the inbox
//! listing decides what is there, so a lost, merged or overflowed event
//! costs at most the time to the next rescan, never a file.
//!
//! notify-debouncer-full coalesces bursts (a copy writes many events) and,
//! unlike debouncer-mini, passes the backend's "rescan needed" flag on.
//! `watch.poll` selects notify's `PollWatcher` for network shares, where
//! inotify sees nothing of changes made by other hosts.
use std::path::Path;
use std::time::Duration;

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
pub struct Running {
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

/// Starts watching `inbox`. Returns the watcher and its mode for the status
/// file; when inotify cannot be set up (e.g. the watch limit is reached) it
/// falls back to polling and says so.
pub fn start(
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
