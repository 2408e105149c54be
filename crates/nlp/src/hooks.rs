//! The caller's hooks into a running solve: a cancellation flag and a
//! per-iteration monitor. They are behaviour, not settings, so they are kept
//! apart from [`crate::Options`] and passed to [`crate::solve_with_hooks`].

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// What a [`Monitor`] sees after each regular (not restoration) iteration.
/// Values are in the user's (unscaled) units.
#[derive(Debug, Clone, Copy)]
pub struct IterateInfo {
    /// Iteration number.
    pub iteration: usize,
    /// Objective f(x).
    pub objective: f64,
    /// `max |violation|` of the constraints and bounds.
    pub primal_infeasibility: f64,
    /// `‖∇f + Jᵀλ − z_l + z_u‖∞`.
    pub dual_infeasibility: f64,
    /// Σ sᵢ zᵢ over every bound (slacks of inequalities included): for a
    /// convex problem at a dual-feasible point, f − this is a lower bound
    /// on the optimum (weak duality).
    pub complementarity_gap: f64,
    /// Barrier parameter μ.
    pub mu: f64,
}

/// A caller's look at every iterate; returning `true` stops the solve with
/// [`crate::Status::Pruned`].
pub type Monitor = Arc<dyn Fn(&IterateInfo) -> bool + Send + Sync>;

/// Hooks of [`crate::solve_with_hooks`]; the default has none.
#[derive(Clone, Default)]
pub struct Hooks {
    /// Cooperative cancellation flag, checked once per iteration (the
    /// restoration phase's included); when it is `true` the solver stops
    /// with [`crate::Status::Interrupted`].
    pub cancel: Option<Arc<AtomicBool>>,
    /// Called after every regular iteration; `true` stops the solve with
    /// [`crate::Status::Pruned`] (e.g. a multi-start search dropping a start
    /// that is dominated by another).
    pub monitor: Option<Monitor>,
}

impl std::fmt::Debug for Hooks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hooks")
            .field("cancel", &self.cancel)
            .field("monitor", &self.monitor.as_ref().map(|_| "Fn"))
            .finish()
    }
}
