//! The timers the supervisor loop waits on besides its events: the next
//! rescan (`watch.rescan_s`: the listing decides, events only hint), the
//! moment the next inbox file may settle, the end of the shutdown grace,
//! and the systemd watchdog's pings.
use std::time::{Duration, Instant};

use super::systemd::Watchdog;

pub struct Schedule {
    next_settle: Option<Instant>,
    next_rescan: Instant,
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
            stopping: None,
            watchdog: Watchdog::from_env(),
        }
    }

    /// The inbox was listed: the next rescan is `rescan_s` from now, and
    /// the next file may settle at `next_settle`.
    pub fn listed(&mut self, rescan_s: u64, next_settle: Option<Instant>) {
        self.next_rescan = Instant::now() + Duration::from_secs(rescan_s);
        self.next_settle = next_settle;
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
