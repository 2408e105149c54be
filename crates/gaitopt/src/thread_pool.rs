//! Rayon pools of a given size, leased to one search at a time and kept
//! for the next.
//!
//! A search with [`crate::search::SearchOptions::threads`] set used to build
//! its own pool and drop it at the end, so every request of a long-running
//! node (which sets `threads`) started fresh threads. Each new thread
//! allocates its own derivative buffers (the transcription's thread-local
//! node buffers) in whatever malloc arena it is given, and the resident
//! memory of the node stepped up by up to 10 MB now and then
//! (`tools/soak_node.py`, 60 solves at 400 intervals). Reused threads reuse
//! their buffers. Concurrent searches each lease a pool of their own, so
//! they still run side by side.
//!
//! An idle pool is dropped once it has been idle for [`IDLE_LIFETIME`]
//! (checked whenever a pool is leased or returned, and by [`trim_idle`]):
//! a burst of concurrent searches does not keep its threads for good.

use rayon::{ThreadPool, ThreadPoolBuildError, ThreadPoolBuilder};
use std::ops::Deref;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Idle pools kept beyond this many are dropped when returned (a burst of
/// concurrent searches does not keep its threads forever).
pub const MAX_IDLE_POOLS: usize = 8;

/// How long a returned pool is kept for the next search.
pub const IDLE_LIFETIME: Duration = Duration::from_secs(60);

/// Idle pools: (threads, pool, returned at).
static IDLE: Mutex<Vec<(usize, ThreadPool, Instant)>> = Mutex::new(Vec::new());

/// Drop the pools idle for longer than [`IDLE_LIFETIME`]; how many were
/// dropped. A long-running caller calls it now and then, so that idle
/// threads end even when no search follows.
pub fn trim_idle() -> usize {
    let stale: Vec<ThreadPool> = {
        let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
        let now = Instant::now();
        let (keep, stale): (Vec<_>, Vec<_>) = idle
            .drain(..)
            .partition(|(_, _, t)| now.saturating_duration_since(*t) < IDLE_LIFETIME);
        *idle = keep;
        stale.into_iter().map(|(_, p, _)| p).collect()
    };
    // the pools end their threads as they drop here, after the lock is released
    stale.len()
}

/// A pool of `threads` threads, held by one caller until dropped.
pub struct PoolLease {
    threads: usize,
    pool: Option<ThreadPool>,
}

impl Deref for PoolLease {
    type Target = ThreadPool;
    fn deref(&self) -> &ThreadPool {
        // `pool` is taken only in `drop`
        self.pool.as_ref().expect("a leased pool")
    }
}

impl Drop for PoolLease {
    fn drop(&mut self) {
        if let Some(pool) = self.pool.take() {
            let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
            if idle.len() < MAX_IDLE_POOLS {
                idle.push((self.threads, pool, Instant::now()));
            }
        }
    }
}

/// Lease an idle pool of `threads` threads (at least 1), or build one.
pub fn lease(threads: usize) -> Result<PoolLease, ThreadPoolBuildError> {
    let threads = threads.max(1);
    trim_idle();
    let reused = {
        let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
        idle.iter()
            .position(|(n, _, _)| *n == threads)
            .map(|i| idle.swap_remove(i).1)
    };
    let pool = match reused {
        Some(p) => p,
        None => ThreadPoolBuilder::new().num_threads(threads).build()?,
    };
    Ok(PoolLease {
        threads,
        pool: Some(pool),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_returned_pool_is_leased_again_and_concurrent_leases_are_distinct() {
        // an odd size no other test leases, so the idle list's other
        // entries do not matter
        let workers = |p: &ThreadPool| {
            let mut ids = p.broadcast(|_| format!("{:?}", std::thread::current().id()));
            ids.sort();
            ids
        };
        let a = lease(7).unwrap();
        let b = lease(7).unwrap();
        let (wa, wb) = (workers(&a), workers(&b));
        assert_eq!(wa.len(), 7);
        assert!(
            wa.iter().all(|id| !wb.contains(id)),
            "two leases share no threads"
        );
        drop(b);
        drop(a);
        // both are idle now: the next two leases get their threads back
        let c = lease(7).unwrap();
        let d = lease(7).unwrap();
        for w in [workers(&c), workers(&d)] {
            assert!(w == wa || w == wb, "a new pool was built");
        }
    }
}
