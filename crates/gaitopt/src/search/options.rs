//! How a search runs, apart from the problem it solves.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// Options of a search that are not part of the problem.
#[derive(Debug, Clone)]
pub struct SearchOptions {
    /// Worker threads; `None` uses rayon's global pool (all cores).
    pub threads: Option<usize>,
    /// Print the solver's iteration log (stderr).
    pub verbose: bool,
    /// Set to stop the search early: running solves end as interrupted and
    /// no further start is transcribed or launched.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Wall-clock deadline of the whole search (all structures and starts).
    /// A start that has not begun by then is skipped, and a running one stops
    /// with `time_limit`; each start's own limit is the sooner of this and the
    /// spec's `time_limit_s`.
    pub deadline: Option<Instant>,
    /// Run every start to its end, even one that is clearly dominated
    /// ([`super::dominated`]); by default such starts stop early as `pruned`.
    pub keep_dominated_starts: bool,
    /// After the multi-start, when the winner has a phase of (near) zero
    /// length, start every other structure of the search once from the
    /// winner's gait mapped onto it (cross-structure polish,
    /// [`super::POLISH_ROUNDS`]), so that the optimum does not hang on one start's
    /// path into its basin; in a search without warm seeds the first round
    /// also gives each of those structures one more cold start
    /// ([`super::probe_start`]). Default on; a no-op for a one-structure search
    /// and for a winner whose phases are all long.
    pub cross_structure_polish: bool,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            threads: None,
            verbose: false,
            cancel: None,
            deadline: None,
            keep_dominated_starts: false,
            cross_structure_polish: true,
        }
    }
}
