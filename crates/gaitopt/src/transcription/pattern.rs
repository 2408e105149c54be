//! A process-wide cache of the gait NLP's Jacobian and Hessian sparsity
//! patterns.
//!
//! A pattern depends only on what the NLP is (layout, node function, leg
//! model, cost, options, constraint families), never on the point: the same
//! traversal writes the values in pattern order at every evaluation
//! ([`super::emit`]). A search solves each structure from several starts and
//! polishes, each a fresh [`super::GaitNlp`] of the same pattern, and
//! building the Hessian pattern runs the whole second-derivative pass; so the
//! last few patterns are kept.
//!
//! Keyed exactly: the key is the `Debug` rendering of everything the pattern
//! depends on (`f64`s print round-trip exact) and is compared in full, never
//! by hash only, so a different NLP cannot be mistaken for a cached one.
//!
//! Memory: one cache for the process, shared by every thread (the starts
//! of a search run on several), of at most [`MAX_ENTRIES`] patterns and
//! [`MAX_BYTES`] bytes of them (a larger pattern is built and not kept), so
//! long-running processes stay flat whatever their thread pools. A fig. 4d
//! walking structure at 240 intervals has a 1.3 MB Hessian and a 0.5 MB
//! Jacobian pattern.

use std::cell::Cell;
use std::sync::{Arc, Mutex};

/// Patterns kept (two per NLP: Jacobian and Hessian): a search's three to
/// six structures, with room for a second search beside it.
pub const MAX_ENTRIES: usize = 16;

/// Bytes of patterns kept.
pub const MAX_BYTES: usize = 64 << 20;

/// Which pattern of an NLP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Which {
    /// The constraint Jacobian's.
    Jacobian,
    /// The Lagrangian Hessian's lower triangle.
    Hessian,
}

struct Entry {
    key: String,
    which: Which,
    pattern: Arc<[(usize, usize)]>,
}

impl Entry {
    fn bytes(&self) -> usize {
        self.key.len() + std::mem::size_of_val(&*self.pattern)
    }
}

/// Most recently used first.
static CACHE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());

/// This thread's lookups in the cache since it started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Patterns served from the cache.
    pub hits: u64,
    /// Patterns built by traversal.
    pub misses: u64,
}

thread_local! {
    static STATS: Cell<CacheStats> = const { Cell::new(CacheStats { hits: 0, misses: 0 }) };
}

/// This thread's hit and miss counts (for tests and diagnostics).
pub fn thread_stats() -> CacheStats {
    STATS.with(|s| s.get())
}

fn count(hit: bool) {
    STATS.with(|s| {
        let mut c = s.get();
        if hit {
            c.hits += 1;
        } else {
            c.misses += 1;
        }
        s.set(c);
    });
}

/// The `which` pattern of the NLP `key`: a copy of the cached one, or
/// `build()`'s, which is then kept (least recently used evicted first).
/// The lock is not held while building, so two threads may build one
/// pattern at once; it is then kept once.
pub(super) fn cached(
    key: &str,
    which: Which,
    build: impl FnOnce() -> Vec<(usize, usize)>,
) -> Vec<(usize, usize)> {
    {
        let mut c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = c.iter().position(|e| e.which == which && e.key == key) {
            let e = c.remove(i);
            let pattern = e.pattern.to_vec();
            c.insert(0, e);
            count(true);
            return pattern;
        }
    }
    count(false);
    let pattern = build();
    let e = Entry {
        key: key.to_owned(),
        which,
        pattern: pattern.as_slice().into(),
    };
    if e.bytes() > MAX_BYTES {
        return pattern;
    }
    let mut c = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if c.iter().any(|x| x.which == which && x.key == key) {
        return pattern;
    }
    c.insert(0, e);
    let mut bytes = 0;
    let keep = c
        .iter()
        .take(MAX_ENTRIES)
        .take_while(|e| {
            bytes += e.bytes();
            bytes <= MAX_BYTES
        })
        .count();
    c.truncate(keep);
    pattern
}
