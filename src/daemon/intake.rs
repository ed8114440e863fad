//! The inbox side of the service: lists the inbox (the settle rule of
//! [`Tracker`]), claims settled inputs as jobs with new ids, and remembers
//! what the last listing left waiting there.
use std::io;
use std::time::{Duration, Instant};

use super::inbox::Tracker;
use super::journal::{self, JobDir, JobIds};
use super::outputs::Folders;
use crate::config::Watch;

/// What one scan claimed, and when the next file in the inbox may settle.
pub struct Scanned {
    pub claimed: Vec<JobDir>,
    pub next_settle: Option<Instant>,
}

#[derive(Default)]
pub struct Intake {
    ids: JobIds,
    tracker: Tracker,
    /// Settled inputs the last scan had no room to claim.
    settled_left: usize,
    /// Inputs left in the inbox by the last scan, settled or not.
    waiting: usize,
    /// How long the input waiting longest in the inbox has been seen.
    oldest: Option<Duration>,
}

impl Intake {
    /// Lists the inbox and claims up to `room` settled inputs, longest
    /// waiting first.
    pub fn scan(&mut self, folders: &Folders, watch: &Watch, room: usize) -> io::Result<Scanned> {
        let listing = self.tracker.scan(&folders.inbox, watch)?;
        let mut claimed = Vec::new();
        for name in listing.settled.iter().take(room) {
            self.tracker.forget(name);
            match journal::claim(&folders.inbox, &folders.processing, name, self.ids.next()) {
                Ok(Some(job)) => {
                    if watch.require_done_marker {
                        let _ = std::fs::remove_file(folders.inbox.join(format!("{name}.done")));
                    }
                    tracing::info!(job = %job.id, file = %job.name, stage = "claim", outcome = "claimed", "claimed");
                    claimed.push(job);
                }
                Ok(None) => {
                    tracing::debug!(file = %name, "gone before the claim (another instance took it?)")
                }
                Err(e) => {
                    tracing::error!(file = %name, error = %e, stage = "claim", "cannot claim")
                }
            }
        }
        self.settled_left = listing.settled.len().saturating_sub(claimed.len());
        self.waiting = listing.waiting.saturating_sub(claimed.len());
        self.oldest = listing.oldest_wait;
        Ok(Scanned {
            claimed,
            next_settle: listing.next_due,
        })
    }

    /// Whether the last scan left settled inputs unclaimed (for want of room).
    pub fn settled_left(&self) -> bool {
        self.settled_left > 0
    }

    /// Inputs seen in the inbox and not claimed.
    pub fn waiting(&self) -> usize {
        self.waiting
    }

    /// How long the input waiting longest in the inbox has been seen.
    pub fn oldest(&self) -> Option<Duration> {
        self.oldest
    }
}
