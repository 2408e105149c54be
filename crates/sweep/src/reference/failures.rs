//! Failed background solves, remembered with an exponential back-off.
//!
//! A solve can fail for good (no gait at that speed) or only for now (it ran
//! out of time on a loaded machine). The two look alike from outside, so a
//! failure is not asked again until its back-off has passed: the deadline
//! first, doubled at every further failure of the same key, up to
//! [`MAX_BACKOFF`]. A speed that cannot be solved thus costs one solve per
//! back-off, not one per stride; one that failed under load is tried again
//! when it is next asked for after its back-off (a command, or a stride
//! boundary's transition to it), not by itself.

use std::time::{Duration, Instant};

/// Failures remembered; the oldest is forgotten first.
pub const MAX_FAILED: usize = 64;

/// The longest wait before a failed key is tried again.
pub const MAX_BACKOFF: Duration = Duration::from_secs(300);

/// One remembered failure.
#[derive(Debug, Clone)]
struct Failure<K> {
    key: K,
    why: String,
    /// Failures of this key in a row.
    attempts: u32,
    /// Not asked again before this.
    retry_at: Instant,
}

/// Failed keys (speeds, transitions) with the time each may be tried again.
#[derive(Debug, Clone)]
pub struct Failures<K> {
    entries: Vec<Failure<K>>,
    /// The first back-off (the solve deadline).
    base: Duration,
}

impl<K: PartialEq + Copy> Failures<K> {
    /// No failures yet; the first back-off is `base`.
    pub fn new(base: Duration) -> Self {
        Failures {
            entries: Vec::new(),
            base,
        }
    }

    /// Why `key` failed, while it is still in its back-off at `now`.
    pub fn blocked(&self, key: K, now: Instant) -> Option<&str> {
        self.entries
            .iter()
            .find(|f| f.key == key && now < f.retry_at)
            .map(|f| f.why.as_str())
    }

    /// Record that `key` failed at `now`, because of `why`.
    pub fn record(&mut self, key: K, why: String, now: Instant) {
        let attempts = match self.entries.iter().position(|f| f.key == key) {
            Some(i) => self.entries.remove(i).attempts + 1,
            None => 1,
        };
        if self.entries.len() >= MAX_FAILED {
            self.entries.remove(0);
        }
        let backoff = self
            .base
            .saturating_mul(1u32 << (attempts - 1).min(16))
            .min(MAX_BACKOFF);
        self.entries.push(Failure {
            key,
            why,
            attempts,
            retry_at: now + backoff,
        });
    }

    /// Forget `key` (it was solved).
    pub fn forget(&mut self, key: K) {
        self.entries.retain(|f| f.key != key);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_blocks_its_key_for_a_doubling_back_off() {
        let t0 = Instant::now();
        let s = Duration::from_secs(1);
        let mut f = Failures::new(s);
        f.record(7, "timed out".into(), t0);
        assert_eq!(f.blocked(7, t0), Some("timed out"));
        assert_eq!(f.blocked(8, t0), None);
        assert!(f.blocked(7, t0 + s).is_none(), "tried again after 1 s");
        // a second failure waits twice as long, a third four times
        f.record(7, "again".into(), t0 + s);
        assert!(f.blocked(7, t0 + 2 * s).is_some());
        assert!(f.blocked(7, t0 + 3 * s).is_none());
        f.record(7, "again".into(), t0 + 3 * s);
        assert!(f.blocked(7, t0 + 6 * s).is_some());
        assert!(f.blocked(7, t0 + 7 * s).is_none());
        f.forget(7);
        f.record(7, "fresh".into(), t0 + 7 * s);
        assert!(f.blocked(7, t0 + 8 * s).is_none(), "a solve resets it");
    }

    #[test]
    fn the_back_off_is_capped_and_the_memory_bounded() {
        let t0 = Instant::now();
        let mut f = Failures::new(Duration::from_secs(2));
        for i in 0..40 {
            f.record(1, "no".into(), t0 + Duration::from_secs(i));
        }
        assert!(f
            .blocked(1, t0 + Duration::from_secs(39) + MAX_BACKOFF)
            .is_none());
        for k in 0..(MAX_FAILED as i64 + 10) {
            f.record(100 + k, "no".into(), t0);
        }
        assert_eq!(f.entries.len(), MAX_FAILED);
        assert!(f.blocked(100, t0).is_none(), "the oldest is forgotten");
        assert!(f.blocked(100 + MAX_FAILED as i64 + 9, t0).is_some());
    }
}
