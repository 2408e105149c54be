//! Solver options (names and defaults follow Ipopt where an Ipopt option exists).

use std::time::Duration;

use crate::LinearSolver;

/// Barrier-parameter update strategy ([`Options::mu_strategy`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MuStrategy {
    /// Fiacco–McCormick monotone decrease (W&B 2006 §2.1, eq. (7)): μ is
    /// held until the barrier problem is solved to `κ_ε μ`, then cut to
    /// `min(κ_μ μ, μ^θ_μ)`.
    Monotone,
    /// Adaptive ("free") μ (Nocedal, Wächter & Waltz 2009; Ipopt's
    /// `mu_strategy adaptive` with `adaptive_mu_globalization kkt-error`):
    /// every iteration μ is chosen afresh by [`Options::mu_oracle`] within
    /// `[Options::mu_min, Options::mu_max_fact · (sᵀz/N)₀]`, the filter is
    /// reset and `τ = max(τ_min, 1 − E_0)`. As long as the primal-dual KKT
    /// error `‖∇L‖²/n + ‖c‖²/m + ‖s∘z‖²/N` falls to 0.9999 of one of the
    /// last 4 accepted free-mode values, the free mode goes on; otherwise
    /// (and after a tiny step or a feasibility restoration) the solver
    /// switches to the monotone rule ("fixed mode", starting at
    /// `μ = 0.8 · sᵀz/N`) until the KKT error is back below the references.
    Adaptive,
}

/// How [`MuStrategy::Adaptive`] picks μ in its free mode
/// ([`Options::mu_oracle`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MuOracle {
    /// Mehrotra's probing (Ipopt's `mu_oracle probing`): the affine-scaling
    /// step (μ = 0) is solved with the iteration's own factorization (one
    /// extra back-solve, no extra factorization), cut to the boundary, and
    /// `μ = σ · sᵀz/N` with `σ = min((μ_aff / (sᵀz/N))³, 100)`, `μ_aff` the
    /// average complementarity at the end of that step.
    Probing,
    /// LOQO's rule (Vanderbei & Shanno 1999; Ipopt's `mu_oracle loqo`), no
    /// extra solve: `μ = σ · sᵀz/N`, `σ = 0.1 · min(0.05 · (1 − ξ)/ξ, 2)³`,
    /// `ξ = min_i(s_i z_i)/(sᵀz/N)`.
    Loqo,
    /// The quality function (NWW 2009 §3; Ipopt's `mu_oracle
    /// quality-function`, its default): the Newton step is affine in μ, so
    /// two extra back-solves (no extra factorization) give it for every μ,
    /// and μ minimises the linearized KKT error after the step cut to the
    /// boundary, by a golden-section search over
    /// `ln μ ∈ [ln(10⁻⁶ sᵀz/N), ln(100 sᵀz/N)]`.
    QualityFunction,
}

/// Declares [`Options`] with each setting's default written once, next to
/// the setting: it is both the value of `Options::default()` and the
/// "Default:" line of the setting's documentation.
macro_rules! settings {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                pub $field:ident: $ty:ty = $default:expr,
            )*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                $(#[doc = $doc])*
                #[doc = ""]
                #[doc = concat!("Default: `", stringify!($default), "`.")]
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name {
                    $($field: $default,)*
                }
            }
        }
    };
}

settings! {
    /// Settings of [`crate::solve`] and [`crate::solve_with_hooks`]: plain
    /// data, with every default below.
    #[derive(Debug, Clone)]
    pub struct Options {
        /// Desired convergence tolerance on the scaled NLP error `E_0`
        /// (W&B 2006 eq. (5), `s_max = 100`).
        pub tol: f64 = 1e-8,
        /// "Acceptable" tolerance on `E_0`.
        pub acceptable_tol: f64 = 1e-6,
        /// Number of consecutive iterations with `E_0 <= acceptable_tol`
        /// after which the solver stops with [`crate::Status::Acceptable`];
        /// `0` disables the acceptable stop.
        pub acceptable_iter: usize = 15,
        /// Tolerance on the unscaled constraint violation `max |violation|`
        /// required for [`crate::Status::Converged`] (Ipopt's
        /// `constr_viol_tol`).
        pub constr_viol_tol: f64 = 1e-4,
        /// Maximum number of (regular plus restoration) iterations.
        pub max_iter: usize = 3000,
        /// Wall-clock limit for the whole solve; `None`: no limit.
        pub max_wall_time: Option<Duration> = None,
        /// Initial barrier parameter `μ_0`.
        pub mu_init: f64 = 0.1,
        /// Barrier update strategy. Monotone: on the gait NLPs the adaptive
        /// strategy lowers iterations only on the running and kneed gaits
        /// and loses local optima on the walking ones (crates/nlp/README.md).
        pub mu_strategy: MuStrategy = MuStrategy::Monotone,
        /// The free-mode rule of [`MuStrategy::Adaptive`] (unused by
        /// [`MuStrategy::Monotone`]). The quality function took the fewest
        /// iterations of the three on the gait benchmarks.
        pub mu_oracle: MuOracle = MuOracle::QualityFunction,
        /// Lower bound on μ in the free mode of [`MuStrategy::Adaptive`]
        /// (Ipopt's `mu_min`; the fixed mode keeps the monotone floor
        /// `tol / 10`). Must be `> 0`.
        pub mu_min: f64 = 1e-11,
        /// Upper bound on μ in [`MuStrategy::Adaptive`], as a multiple of the
        /// average complementarity `sᵀz/N` at the starting point (Ipopt's
        /// `mu_max_fact`). Must be `> 0`.
        pub mu_max_fact: f64 = 1e3,
        /// Lower safeguard of the adaptive μ (Ipopt's
        /// `adaptive_mu_safeguard_factor`): in the free mode μ is kept above
        /// this factor times `max(d/d₀, p/p₀)`, the average dual and primal
        /// infeasibility relative to the start's (each floored at 1); unlike
        /// Ipopt's, it is not capped by the smallest KKT-error reference, a
        /// squared norm that makes it vanish near the end. `0` disables it.
        pub adaptive_mu_safeguard_factor: f64 = 0.0,
        /// Add Ipopt's centrality term `C/ξ³` (`quality_function_centrality
        /// cubed-reciprocal`, ξ = min(s∘z)/(sᵀz/N) after the step) to the
        /// quality function of [`MuOracle::QualityFunction`], which keeps μ
        /// from collapsing while products s_i z_i are far apart.
        pub quality_function_centrality: bool = false,
        /// Absolute push `κ_1` of the starting point into the bounds
        /// (W&B 2006 §3.6).
        pub bound_push: f64 = 1e-2,
        /// Relative push `κ_2` of the starting point into the bounds
        /// (W&B 2006 §3.6).
        pub bound_frac: f64 = 1e-2,
        /// Gradient-based scaling: objective and constraint rows are scaled
        /// so that their gradients at the starting point have
        /// `‖·‖∞ <= value` (Ipopt's `nlp_scaling_max_gradient`). `None`
        /// disables scaling.
        pub nlp_scaling_max_gradient: Option<f64> = Some(100.0),
        /// Maximum number of iterative-refinement steps after each KKT solve.
        pub max_refinement_steps: usize = 3,
        /// Sparse LDLᵀ of the KKT systems. Both agree bit for bit except in
        /// [`LinearSolver::StaticLdl`]'s tail groups, where the same
        /// operations in another order agree to rounding;
        /// [`LinearSolver::StaticLdl`] is faster.
        pub linear_solver: LinearSolver = LinearSolver::StaticLdl,
        /// Watchdog (W&B 2006 §3.2, Chamberlain et al. 1982; Ipopt's
        /// `watchdog_shortened_iter_trigger`): after this many consecutive
        /// iterations whose accepted step was shorter than the
        /// fraction-to-the-boundary step `α_max`, the next steps are taken
        /// in full tentatively; `0` disables the watchdog. Ipopt's 10 cost
        /// the springy k = 16 search 26 % more iterations and the figure
        /// presets 1–4 % on the springy cases, and freed no pinned start;
        /// with `pinned_step_damping` no preset needs it.
        pub watchdog_shortened_iter_trigger: usize = 0,
        /// Full steps the watchdog takes without a sufficient-progress test
        /// before it reverts to the point where it started (Ipopt's
        /// `watchdog_trial_iter_max`). Must be `>= 1`.
        pub watchdog_trial_iter_max: usize = 3,
        /// Proximal damping after pinned line searches (not in Ipopt): when
        /// a filter line search had to halve the step at least 3 times, the
        /// next Newton matrices get `δ_p I` added to their primal block,
        /// `δ_p = 1e-4` and ×10 after each further such line search (at most
        /// 1e6), ÷10 after each full step (0 below 1e-8), like a trust
        /// region that shrinks when the model fails at the scale of its step.
        pub pinned_step_damping: bool = true,
        /// Print an Ipopt-like per-iteration table to stderr.
        pub verbose: bool = false,

        // ---- warm start of the multipliers (Ipopt's `warm_start_*` options) ----
        /// Start the duals from [`crate::Nlp::initial_multipliers`] when it
        /// provides them (Ipopt's `warm_start_init_point`): λ as given
        /// instead of the least-squares estimate, z_l and z_u as given
        /// instead of 1, and the warm bound pushes below instead of
        /// [`Options::bound_push`] and [`Options::bound_frac`]. Pair it with
        /// a small [`Options::mu_init`] (about the complementarity the
        /// multipliers came from); a large μ₀ undoes the warm start.
        pub warm_start_init_point: bool = false,
        /// Absolute push κ₁ of a warm primal point into its bounds (Ipopt's
        /// `warm_start_bound_push`).
        pub warm_start_bound_push: f64 = 1e-9,
        /// Relative push κ₂ of a warm primal point into its bounds (Ipopt's
        /// `warm_start_bound_frac`).
        pub warm_start_bound_frac: f64 = 1e-9,
        /// Lower floor of the warm bound multipliers z_l, z_u (Ipopt's
        /// `warm_start_mult_bound_push`): a multiplier of an inactive bound
        /// (zero at the previous optimum) starts here.
        pub warm_start_mult_bound_push: f64 = 1e-9,
    }
}
