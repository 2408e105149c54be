//! A per-thread cache of the gait NLP's Jacobian and Hessian sparsity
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
//! Memory: per thread at most [`MAX_ENTRIES`] patterns and [`MAX_BYTES`]
//! bytes of them (a larger pattern is built and not kept), so long-running
//! processes stay flat. A fig. 4d walking structure at 240 intervals has a
//! 1.3 MB Hessian and a 0.5 MB Jacobian pattern.

use std::cell::RefCell;

/// Patterns kept per thread (two per NLP: Jacobian and Hessian).
pub const MAX_ENTRIES: usize = 8;

/// Bytes of patterns kept per thread.
pub const MAX_BYTES: usize = 16 << 20;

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
    pattern: Vec<(usize, usize)>,
}

impl Entry {
    fn bytes(&self) -> usize {
        self.key.len() + std::mem::size_of_val(self.pattern.as_slice())
    }
}

#[derive(Default)]
struct Cache {
    /// Most recently used first.
    entries: Vec<Entry>,
    stats: CacheStats,
}

/// This thread's cache counters since it started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Patterns served from the cache.
    pub hits: u64,
    /// Patterns built by traversal.
    pub misses: u64,
}

thread_local! {
    static CACHE: RefCell<Cache> = RefCell::new(Cache::default());
}

/// This thread's hit and miss counts (for tests and diagnostics).
pub fn thread_stats() -> CacheStats {
    CACHE.with(|c| c.borrow().stats)
}

/// The `which` pattern of the NLP `key`: a copy of the cached one, or
/// `build()`'s, which is then kept (least recently used evicted first).
pub(super) fn cached(
    key: &str,
    which: Which,
    build: impl FnOnce() -> Vec<(usize, usize)>,
) -> Vec<(usize, usize)> {
    let hit = CACHE.with(|c| {
        let mut c = c.borrow_mut();
        let i = c
            .entries
            .iter()
            .position(|e| e.which == which && e.key == key)?;
        let e = c.entries.remove(i);
        let pattern = e.pattern.clone();
        c.entries.insert(0, e);
        c.stats.hits += 1;
        Some(pattern)
    });
    if let Some(p) = hit {
        return p;
    }
    let pattern = build();
    CACHE.with(|c| {
        let mut c = c.borrow_mut();
        c.stats.misses += 1;
        let e = Entry {
            key: key.to_owned(),
            which,
            pattern: pattern.clone(),
        };
        if e.bytes() > MAX_BYTES {
            return;
        }
        c.entries.insert(0, e);
        let mut bytes = 0;
        let keep = c
            .entries
            .iter()
            .take(MAX_ENTRIES)
            .take_while(|e| {
                bytes += e.bytes();
                bytes <= MAX_BYTES
            })
            .count();
        c.entries.truncate(keep);
    });
    pattern
}
