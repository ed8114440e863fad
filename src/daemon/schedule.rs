//! The timers the supervisor loop waits on besides its events: the next
//! rescan (`watch.rescan_s`: the listing decides, events only hint), the
//! moment the next inbox file may settle, the end of the shutdown grace,
//! and the systemd watchdog's pings.
use std::time::{Duration, Instant};

use super::systemd::Watchdog;

pub struct Schedule {
    next_settle: Option<Instant>,
    next_rescan: Instant,
    /// Listings of the inbox that failed in a row (0 after one that did
    /// not): the next is tried after a backoff, not at once.
    list_failures: u32,
    /// Set on SIGTERM/SIGINT: the end of the grace period.
    stopping: Option<Instant>,
    watchdog: Watchdog,
}

impl Schedule {
    /// A rescan due now, the watchdog as the environment sets it.
    pub fn new() -> Self {
        Self {
            next_settle: None,
            next_rescan: Instant::now(),
            list_failures: 0,
            stopping: None,
            watchdog: Watchdog::from_env(),
        }
    }

    /// The inbox was listed: the next rescan is `rescan_s` from now, and
    /// the next file may settle at `next_settle`. Returns how many
    /// listings had failed in a row before this one.
    pub fn listed(&mut self, rescan_s: u64, next_settle: Option<Instant>) -> u32 {
        self.next_rescan = Instant::now() + Duration::from_secs(rescan_s);
        self.next_settle = next_settle;
        std::mem::take(&mut self.list_failures)
    }

    /// The inbox could not be listed: the next try is after a backoff,
    /// 0.25 s doubling up to `rescan_s` (at least 1 s). Tried again at once,
    /// an inbox replaced by a file was listed 30,000 times a second, each
    /// failure logged, the log's whole history rotated away in a second.
    /// Returns how many listings have now failed in a row.
    pub fn listing_failed(&mut self, rescan_s: u64) -> u32 {
        self.list_failures = self.list_failures.saturating_add(1);
        let backoff = Duration::from_millis(250 << (self.list_failures - 1).min(10))
            .min(Duration::from_secs(rescan_s.max(1)));
        self.next_rescan = Instant::now() + backoff;
        self.next_settle = None;
        self.list_failures
    }

    /// Whether the inbox may be listed at `now`: always, but during the
    /// backoff after a failed listing (hints from the watcher wait too).
    pub fn may_list(&self, now: Instant) -> bool {
        self.list_failures == 0 || now >= self.next_rescan
    }

    /// Whether a listing is due at `now` (rescan or settle time reached).
    pub fn scan_due(&self, now: Instant) -> bool {
        now >= self.next_rescan || self.next_settle.is_some_and(|t| now >= t)
    }

    /// Begins the shutdown grace of `grace`; false when already stopping.
    pub fn stop(&mut self, grace: Duration) -> bool {
        if self.stopping.is_some() {
            return false;
        }
        self.stopping = Some(Instant::now() + grace);
        true
    }

    pub fn stopping(&self) -> bool {
        self.stopping.is_some()
    }

    /// The end of the grace period, when stopping.
    pub fn grace_end(&self) -> Option<Instant> {
        self.stopping
    }

    /// Pings the watchdog if due; `healthy` is false when the service
    /// cannot make progress.
    pub fn ping(&mut self, healthy: bool) {
        self.watchdog.progress(healthy);
    }

    /// The next moment something is due without an event: this schedule's
    /// timers or any of `others`.
    pub fn next_wake(&self, others: impl IntoIterator<Item = Option<Instant>>) -> Instant {
        [self.next_settle, self.watchdog.due()]
            .into_iter()
            .chain(others)
            .flatten()
            .fold(self.next_rescan, Instant::min)
    }
}
