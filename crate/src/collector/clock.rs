//! The collector's only source of time.
//!
//! Every timestamp the collector stores (a session's `created_ms`, `last_seen_ms` and
//! `completed_ms`, a record's `received_ms`) and every "now" it compares against (the
//! `--abandon-after` window that frees a Latin-square row, the status view's active/abandoned
//! split) is read from the [`Clock`] the caller hands to [`super::app`]. `trustaware serve`
//! passes [`SystemClock`]; tests pass a [`ManualClock`] and move it forward, so abandonment and
//! reassignment are tested without sleeping.

use std::sync::atomic::{AtomicI64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Wall-clock time in milliseconds since the Unix epoch.
///
/// Shared by every request handler (hence `Send + Sync`); read on the database writer thread,
/// in the order the writes are applied.
pub trait Clock: Send + Sync {
    /// Milliseconds since 1970-01-01T00:00:00Z.
    fn now_ms(&self) -> i64;
}

/// The operating system's clock: what `trustaware serve` uses.
#[derive(Clone, Copy, Debug, Default)]
pub struct SystemClock;

impl Clock for SystemClock {
    fn now_ms(&self) -> i64 {
        // A clock set before 1970 reads as the epoch rather than failing a request.
        SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX))
            .unwrap_or(0)
    }
}

/// A clock that stands still until it is moved: for tests, and for replaying a timeline.
///
/// ```
/// use std::time::Duration;
/// use trustaware::collector::{Clock, ManualClock};
/// let clock = ManualClock::new(1_000);
/// assert_eq!(clock.now_ms(), 1_000);
/// clock.advance(Duration::from_secs(90));
/// assert_eq!(clock.now_ms(), 91_000);
/// clock.set_ms(5);
/// assert_eq!(clock.now_ms(), 5);
/// ```
#[derive(Debug, Default)]
pub struct ManualClock {
    now_ms: AtomicI64,
}

impl ManualClock {
    /// A clock reading `start_ms`.
    pub fn new(start_ms: i64) -> ManualClock {
        ManualClock {
            now_ms: AtomicI64::new(start_ms),
        }
    }

    /// Moves the clock forward by `by` (saturating at `i64::MAX` milliseconds).
    pub fn advance(&self, by: Duration) {
        let by = i64::try_from(by.as_millis()).unwrap_or(i64::MAX);
        // fetch_update cannot fail with a closure that always returns Some.
        let _ = self
            .now_ms
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |t| {
                Some(t.saturating_add(by))
            });
    }

    /// Sets the reading to `ms` (backwards too: a wall clock can be stepped back).
    pub fn set_ms(&self, ms: i64) {
        self.now_ms.store(ms, Ordering::SeqCst);
    }
}

impl Clock for ManualClock {
    fn now_ms(&self) -> i64 {
        self.now_ms.load(Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_system_clock_reads_after_2020() {
        // 2020-01-01T00:00:00Z; a clock reading earlier would mean the conversion is wrong.
        assert!(SystemClock.now_ms() > 1_577_836_800_000);
    }

    #[test]
    fn a_manual_clock_saturates_instead_of_wrapping() {
        let clock = ManualClock::new(i64::MAX - 1);
        clock.advance(Duration::from_millis(10));
        assert_eq!(clock.now_ms(), i64::MAX);
    }
}
