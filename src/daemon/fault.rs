//! Test-only fault injection, so the integration tests can show what the
//! service does with a job that panics or runs long, without an input that
//! really does so.
//!
//! `FLATCUT_FAULT_INJECT` is read once at start: a comma-separated list of
//! `panic:SUBSTR` (a job whose input name contains SUBSTR panics),
//! `delay:MS:SUBSTR` (such a job sleeps MS milliseconds before the pipeline)
//! and `no-rename-noreplace` (files move as on a file system without
//! `RENAME_NOREPLACE`: link, or copy). An unparsable entry is ignored with a
//! warning. The knob exists only in builds with the `fault-inject` feature,
//! which the tests enable; a release build ignores the variable.

#[derive(Clone, Debug, Default)]
pub struct Faults {
    #[cfg(feature = "fault-inject")]
    panic: Vec<String>,
    #[cfg(feature = "fault-inject")]
    delay: Vec<(u64, String)>,
}

impl Faults {
    #[cfg(feature = "fault-inject")]
    pub fn from_env() -> Self {
        std::env::var("FLATCUT_FAULT_INJECT")
            .map(|s| Self::parse(&s))
            .unwrap_or_default()
    }

    #[cfg(not(feature = "fault-inject"))]
    pub fn from_env() -> Self {
        Self::default()
    }

    #[cfg(feature = "fault-inject")]
    fn parse(spec: &str) -> Self {
        let mut f = Self::default();
        for entry in spec.split(',').filter(|e| !e.is_empty()) {
            if entry == "no-rename-noreplace" {
                crate::fsutil::pretend_no_rename_noreplace();
                tracing::warn!("fault injection: moves as without RENAME_NOREPLACE");
                continue;
            }
            match entry.split_once(':') {
                Some(("panic", s)) if !s.is_empty() => f.panic.push(s.to_owned()),
                Some(("delay", rest)) => match rest.split_once(':') {
                    Some((ms, s)) if !s.is_empty() && ms.parse::<u64>().is_ok() => {
                        f.delay.push((ms.parse().unwrap_or(0), s.to_owned()))
                    }
                    _ => tracing::warn!(entry, "FLATCUT_FAULT_INJECT: entry ignored"),
                },
                _ => tracing::warn!(entry, "FLATCUT_FAULT_INJECT: entry ignored"),
            }
        }
        if !f.panic.is_empty() || !f.delay.is_empty() {
            tracing::warn!(?f, "fault injection is active (FLATCUT_FAULT_INJECT)");
        }
        f
    }

    /// Applies the faults configured for input `name` (call inside the job).
    #[cfg(feature = "fault-inject")]
    pub fn apply(&self, name: &str) {
        for (ms, s) in &self.delay {
            if name.contains(s.as_str()) {
                std::thread::sleep(std::time::Duration::from_millis(*ms));
            }
        }
        if self.panic.iter().any(|s| name.contains(s.as_str())) {
            panic!("injected fault (FLATCUT_FAULT_INJECT) for {name}");
        }
    }
}

#[cfg(not(feature = "fault-inject"))]
impl Faults {
    /// Without the feature there is nothing to inject.
    pub fn apply(&self, _name: &str) {}
}

#[cfg(all(test, feature = "fault-inject"))]
mod tests {
    use super::*;

    #[test]
    fn parses_panic_and_delay_entries() {
        let f = Faults::parse("panic:boom,delay:50:slow,bogus");
        assert_eq!(f.panic, ["boom"]);
        assert_eq!(f.delay, [(50, "slow".to_owned())]);
        f.apply("other.stl");
        assert!(std::panic::catch_unwind(|| f.apply("a-boom.stl")).is_err());
    }
}
