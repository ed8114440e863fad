//! systemd's notify protocol (`Type=notify`): READY once recovery and the
//! first scan are done, STOPPING on shutdown, RELOADING on SIGHUP, and
//! watchdog pings. Outside systemd (`NOTIFY_SOCKET` unset) every call is a
//! no-op.
//!
//! The pings are sent by the supervisor loop itself, after it has done its
//! work of the moment (scan, claims, completions), never by a separate timer:
//! a loop stuck on a hung file system, or a service whose every worker is
//! held by an overrunning job, stops pinging and systemd restarts it.
use std::time::{Duration, Instant};

use sd_notify::NotifyState;

fn send(states: &[NotifyState]) {
    if let Err(e) = sd_notify::notify(states) {
        tracing::warn!(error = %e, "cannot notify systemd");
    }
}

pub fn ready(status: &str) {
    send(&[NotifyState::Ready, NotifyState::Status(status)]);
}

pub fn reloading() {
    match NotifyState::monotonic_usec_now() {
        Ok(now) => send(&[NotifyState::Reloading, now]),
        Err(_) => send(&[NotifyState::Reloading]),
    }
}

pub fn reloaded(status: &str) {
    send(&[NotifyState::Ready, NotifyState::Status(status)]);
}

pub fn stopping() {
    send(&[NotifyState::Stopping]);
}

/// Watchdog pings at half of `WatchdogSec`, when enabled.
pub struct Watchdog {
    every: Option<Duration>,
    last: Instant,
}

impl Watchdog {
    pub fn from_env() -> Self {
        Self {
            every: sd_notify::watchdog_enabled().map(|d| d / 2),
            last: Instant::now(),
        }
    }

    /// When the next ping is due, if the watchdog is on.
    pub fn due(&self) -> Option<Instant> {
        self.every.map(|e| self.last + e)
    }

    /// Pings if due. `healthy` is false when the service cannot make
    /// progress (every worker held by an overrunning job).
    pub fn progress(&mut self, healthy: bool) {
        if let Some(due) = self.due()
            && healthy
            && Instant::now() >= due
        {
            send(&[NotifyState::Watchdog]);
            self.last = Instant::now();
        }
    }
}
