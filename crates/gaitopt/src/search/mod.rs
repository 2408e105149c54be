//! Multi-start structure search (supplement §1): every requested structure
//! from every start, in parallel (rayon); the converged optimum of least
//! ranked cost ([`crate::resimulate::Resimulation::ranked_cost`]) wins.
//!
//! A search is set up as a [`Search`] request (the spec, then warm seeds,
//! an incumbent, a progress callback, as needed) and run once; [`optimize`]
//! is the request with nothing but the spec and its options.

mod assemble;
mod jobs;
mod options;
mod outcome;
mod polish;
mod prune;
mod request;
mod run;
mod tie;
pub(crate) mod warm;

pub use options::SearchOptions;
pub use outcome::{
    ProgressEvent, SearchError, Solution, SolverSummary, StartOutcome, StructureResult,
};
pub use polish::{probe_start, POLISH_ROUNDS};
pub use prune::{dominated, floor_dominated, objective_floor, PRUNE_MARGIN};
pub use request::Search;
pub use tie::{is_tie, TIE_ABSOLUTE, TIE_RELATIVE};
pub use warm::{
    cold_start_options, POLISH_MU_INIT, WARM_BOUND_PUSH, WARM_DUAL_BOUND_PUSH, WARM_DUAL_MU_FACTOR,
    WARM_DUAL_MU_RANGE, WARM_MU_INIT,
};

use crate::spec::ProblemSpec;

/// Relative cost window within which a start counts as reaching the best.
pub const SAME_OPTIMUM_TOLERANCE: f64 = 1e-3;

/// Solve `spec`: every structure × every start, keep the best
/// ([`Search`] with `opts` and `progress`).
///
/// The work is bounded: once [`SearchOptions::cancel`] is set or
/// [`SearchOptions::deadline`] has passed, no further start is transcribed or
/// launched and running ones stop at their next iteration; only the best
/// start's solver report is kept in memory.
pub fn optimize(
    spec: &ProblemSpec,
    opts: &SearchOptions,
    progress: &(dyn Fn(&ProgressEvent) + Sync),
) -> Result<Solution, SearchError> {
    Search::new(spec).options(opts).progress(progress).run()
}
