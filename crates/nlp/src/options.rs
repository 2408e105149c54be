//! Solver options (names and defaults follow Ipopt where an Ipopt option exists).

use std::time::Duration;

use crate::LinearSolver;

/// Barrier-parameter update strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MuStrategy {
    /// Fiacco–McCormick monotone decrease (W&B 2006 §2.1, eq. (7)): μ is
    /// held until the barrier problem is solved to `κ_ε μ`, then cut to
    /// `min(κ_μ μ, μ^θ_μ)`. Default.
    #[default]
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

/// How [`MuStrategy::Adaptive`] picks μ in its free mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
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
    /// `ln μ ∈ [ln(10⁻⁶ sᵀz/N), ln(100 sᵀz/N)]`. Default: of the three it
    /// took the fewest iterations on the gait benchmarks (crates/nlp/README.md).
    #[default]
    QualityFunction,
}

/// Options of [`crate::solve`].
#[derive(Clone)]
pub struct Options {
    /// Desired convergence tolerance on the scaled NLP error `E_0`
    /// (W&B 2006 eq. (5), `s_max = 100`). Default `1e-8`.
    pub tol: f64,
    /// "Acceptable" tolerance on `E_0`. Default `1e-6`.
    pub acceptable_tol: f64,
    /// Number of consecutive iterations with `E_0 <= acceptable_tol` after
    /// which the solver stops with [`crate::Status::Acceptable`]; `0`
    /// disables the acceptable stop. Default `15`.
    pub acceptable_iter: usize,
    /// Tolerance on the unscaled constraint violation `max |violation|`
    /// required for [`crate::Status::Converged`] (Ipopt's `constr_viol_tol`).
    /// Default `1e-4`.
    pub constr_viol_tol: f64,
    /// Maximum number of (regular plus restoration) iterations. Default `3000`.
    pub max_iter: usize,
    /// Wall-clock limit for the whole solve. Default `None` (no limit).
    pub max_wall_time: Option<Duration>,
    /// Initial barrier parameter `μ_0`. Default `0.1`.
    pub mu_init: f64,
    /// Barrier update strategy. Default [`MuStrategy::Monotone`].
    pub mu_strategy: MuStrategy,
    /// The free-mode rule of [`MuStrategy::Adaptive`] (unused by
    /// [`MuStrategy::Monotone`]). Default [`MuOracle::QualityFunction`].
    pub mu_oracle: MuOracle,
    /// Lower bound on μ in the free mode of [`MuStrategy::Adaptive`]
    /// (Ipopt's `mu_min`; the fixed mode keeps the monotone floor
    /// `tol / 10`). Must be `> 0`. Default `1e-11`.
    pub mu_min: f64,
    /// Upper bound on μ in [`MuStrategy::Adaptive`], as a multiple of the
    /// average complementarity `sᵀz/N` at the starting point (Ipopt's
    /// `mu_max_fact`). Must be `> 0`. Default `1e3`.
    pub mu_max_fact: f64,
    /// Lower safeguard of the adaptive μ (Ipopt's
    /// `adaptive_mu_safeguard_factor`): in the free mode μ is kept above
    /// this factor times `max(d/d₀, p/p₀)`, the average dual and primal
    /// infeasibility relative to the start's (each floored at 1), capped by
    /// the smallest KKT-error reference. `0` disables it. Default `0`.
    pub adaptive_mu_safeguard_factor: f64,
    /// Add Ipopt's centrality term `C/ξ³` (`quality_function_centrality
    /// cubed-reciprocal`, ξ = min(s∘z)/(sᵀz/N) after the step) to the
    /// quality function of [`MuOracle::QualityFunction`], which keeps μ from
    /// collapsing while products s_i z_i are far apart. Default `false`.
    pub quality_function_centrality: bool,
    /// Absolute push `κ_1` of the starting point into the bounds
    /// (W&B 2006 §3.6). Default `1e-2`.
    pub bound_push: f64,
    /// Relative push `κ_2` of the starting point into the bounds
    /// (W&B 2006 §3.6). Default `1e-2`.
    pub bound_frac: f64,
    /// Gradient-based scaling: objective and constraint rows are scaled so
    /// that their gradients at the starting point have `‖·‖∞ <= value`
    /// (Ipopt's `nlp_scaling_max_gradient`). `None` disables scaling.
    /// Default `Some(100.0)`.
    pub nlp_scaling_max_gradient: Option<f64>,
    /// Maximum number of iterative-refinement steps after each KKT solve.
    /// Default `3`.
    pub max_refinement_steps: usize,
    /// Sparse LDLᵀ of the KKT systems. Both give the same factors bit for
    /// bit; [`LinearSolver::StaticLdl`] is faster. Default
    /// [`LinearSolver::StaticLdl`].
    pub linear_solver: LinearSolver,
    /// Watchdog (W&B 2006 §3.2, Chamberlain et al. 1982; Ipopt's
    /// `watchdog_shortened_iter_trigger`): after this many consecutive
    /// iterations whose accepted step was shorter than the fraction-to-the-
    /// boundary step `α_max`, the next steps are taken in full tentatively;
    /// `0` disables the watchdog. Default `0` (off): Ipopt's 10 cost the
    /// springy k = 16 search 26 % more iterations (2,587 against 2,056) and
    /// the figure presets 1–4 % on the springy cases, and freed no pinned
    /// start; with `pinned_step_damping` no preset needs it.
    pub watchdog_shortened_iter_trigger: usize,
    /// Full steps the watchdog takes without a sufficient-progress test before
    /// it reverts to the point where it started (Ipopt's
    /// `watchdog_trial_iter_max`). Must be `>= 1`. Default `3`.
    pub watchdog_trial_iter_max: usize,
    /// Proximal damping after pinned line searches (not in Ipopt): when a
    /// filter line search had to halve the step at least 3 times, the next
    /// Newton matrices get `δ_p I` added to their primal block, `δ_p = 1e-4`
    /// and ×10 after each further such line search (at most 1e6), ÷10 after
    /// each full step (0 below 1e-8), like a trust region that shrinks when
    /// the model fails at the scale of its step. Default `true`.
    pub pinned_step_damping: bool,
    /// Print an Ipopt-like per-iteration table to stderr. Default `false`.
    pub verbose: bool,

    // ---- warm start of the multipliers (Ipopt's `warm_start_*` options) ----
    /// Start the duals from [`crate::Nlp::initial_multipliers`] when it
    /// provides them (Ipopt's `warm_start_init_point`): λ as given instead of
    /// the least-squares estimate, z_l and z_u as given instead of 1, and the
    /// warm bound pushes below instead of [`Options::bound_push`] and
    /// [`Options::bound_frac`]. Pair it with a small [`Options::mu_init`]
    /// (about the complementarity the multipliers came from); a large μ₀
    /// undoes the warm start. Default `false`.
    pub warm_start_init_point: bool,
    /// Absolute push κ₁ of a warm primal point into its bounds (Ipopt's
    /// `warm_start_bound_push`). Default `1e-9`.
    pub warm_start_bound_push: f64,
    /// Relative push κ₂ of a warm primal point into its bounds (Ipopt's
    /// `warm_start_bound_frac`). Default `1e-9`.
    pub warm_start_bound_frac: f64,
    /// Lower floor of the warm bound multipliers z_l, z_u (Ipopt's
    /// `warm_start_mult_bound_push`): a multiplier of an inactive bound
    /// (zero at the previous optimum) starts here. Default `1e-9`.
    pub warm_start_mult_bound_push: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            constr_viol_tol: 1e-4,
            max_iter: 3000,
            max_wall_time: None,
            mu_init: 0.1,
            mu_strategy: MuStrategy::Monotone,
            mu_oracle: MuOracle::QualityFunction,
            mu_min: 1e-11,
            mu_max_fact: 1e3,
            adaptive_mu_safeguard_factor: 0.0,
            quality_function_centrality: false,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            nlp_scaling_max_gradient: Some(100.0),
            max_refinement_steps: 3,
            linear_solver: LinearSolver::default(),
            watchdog_shortened_iter_trigger: 0,
            watchdog_trial_iter_max: 3,
            pinned_step_damping: true,
            verbose: false,
            warm_start_init_point: false,
            warm_start_bound_push: 1e-9,
            warm_start_bound_frac: 1e-9,
            warm_start_mult_bound_push: 1e-9,
        }
    }
}

impl std::fmt::Debug for Options {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("tol", &self.tol)
            .field("acceptable_tol", &self.acceptable_tol)
            .field("acceptable_iter", &self.acceptable_iter)
            .field("constr_viol_tol", &self.constr_viol_tol)
            .field("max_iter", &self.max_iter)
            .field("max_wall_time", &self.max_wall_time)
            .field("mu_init", &self.mu_init)
            .field("mu_strategy", &self.mu_strategy)
            .field("mu_oracle", &self.mu_oracle)
            .field("mu_min", &self.mu_min)
            .field("mu_max_fact", &self.mu_max_fact)
            .field(
                "adaptive_mu_safeguard_factor",
                &self.adaptive_mu_safeguard_factor,
            )
            .field(
                "quality_function_centrality",
                &self.quality_function_centrality,
            )
            .field("bound_push", &self.bound_push)
            .field("bound_frac", &self.bound_frac)
            .field("nlp_scaling_max_gradient", &self.nlp_scaling_max_gradient)
            .field("max_refinement_steps", &self.max_refinement_steps)
            .field("linear_solver", &self.linear_solver)
            .field(
                "watchdog_shortened_iter_trigger",
                &self.watchdog_shortened_iter_trigger,
            )
            .field("watchdog_trial_iter_max", &self.watchdog_trial_iter_max)
            .field("pinned_step_damping", &self.pinned_step_damping)
            .field("verbose", &self.verbose)
            .field("warm_start_init_point", &self.warm_start_init_point)
            .field("warm_start_bound_push", &self.warm_start_bound_push)
            .field("warm_start_bound_frac", &self.warm_start_bound_frac)
            .field(
                "warm_start_mult_bound_push",
                &self.warm_start_mult_bound_push,
            )
            .finish()
    }
}
