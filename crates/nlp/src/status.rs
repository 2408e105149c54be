//! Solver results: status, report, statistics and errors.

use std::fmt;
use std::time::Duration;

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// `E_0 <= tol` and the unscaled constraint violation is at most
    /// `constr_viol_tol`: a local optimum to the requested accuracy.
    Converged,
    /// `E_0 <= acceptable_tol` for `acceptable_iter` consecutive iterations
    /// (or the solver could make no more progress at such a point).
    Acceptable,
    /// `max_iter` iterations were performed.
    IterationLimit,
    /// `max_wall_time` was exceeded.
    TimeLimit,
    /// The feasibility restoration phase converged to a point that is
    /// stationary for the constraint violation but not feasible: the problem
    /// is (locally) infeasible.
    LocallyInfeasible,
    /// The algorithm could not proceed (e.g. line search failure inside the
    /// restoration phase, non-finite values that could not be recovered from,
    /// or the inertia correction reached `δ_w > 1e40`).
    NumericalFailure,
    /// The [`crate::Hooks::cancel`] flag was raised.
    Interrupted,
    /// The caller's [`crate::Hooks::monitor`] stopped the solve.
    Pruned,
}

impl Status {
    /// `true` for [`Status::Converged`] and [`Status::Acceptable`].
    pub fn is_success(&self) -> bool {
        matches!(self, Status::Converged | Status::Acceptable)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Status::Converged => "converged",
            Status::Acceptable => "acceptable",
            Status::IterationLimit => "iteration_limit",
            Status::TimeLimit => "time_limit",
            Status::LocallyInfeasible => "infeasible",
            Status::NumericalFailure => "numerical_failure",
            Status::Interrupted => "interrupted",
            Status::Pruned => "pruned",
        };
        f.write_str(s)
    }
}

/// Optimality residuals at the returned point.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct KktResiduals {
    /// Unscaled `max |violation|` of `g_l <= g(x) <= g_u` and `x_l <= x <= x_u`.
    pub primal_infeasibility: f64,
    /// Unscaled `‖∇f + Jᵀλ − z_l + z_u‖∞`.
    pub dual_infeasibility: f64,
    /// Unscaled `max(‖(x − x_l)·z_l‖∞, ‖(x_u − x)·z_u‖∞)` including slacks.
    pub complementarity: f64,
    /// Ipopt's scaled NLP error `E_0` (W&B 2006 eq. (5), `s_max = 100`),
    /// measured on the internally scaled problem.
    pub scaled_error: f64,
}

/// Work counters and timings.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Stats {
    /// Regular (non-restoration) iterations.
    pub iterations: usize,
    /// Numerical LDLᵀ factorizations (all trials included).
    pub factorizations: usize,
    /// Factorizations repeated with an increased `δ_w` (Algorithm IC).
    pub inertia_corrections: usize,
    /// Number of times the feasibility restoration phase was entered.
    pub restoration_phases: usize,
    /// Iterations performed inside the restoration phase.
    pub restoration_iterations: usize,
    /// Accepted second-order-correction trial points.
    pub second_order_corrections: usize,
    /// Iterations whose Newton matrix carried the proximal damping of
    /// [`crate::Options::pinned_step_damping`].
    pub damped_iterations: usize,
    /// Regular iterations that [`crate::MuStrategy::Adaptive`] spent in its
    /// fixed (monotone) mode; `0` under [`crate::MuStrategy::Monotone`].
    pub fixed_mu_iterations: usize,
    /// Times [`crate::MuStrategy::Adaptive`] fell back from its free mode to
    /// the fixed (monotone) mode.
    pub fixed_mu_switches: usize,
    /// Times the watchdog was started (W&B 2006 §3.2).
    pub watchdog_activations: usize,
    /// Times the watchdog's tentative full steps failed and the solver
    /// returned to the point where the watchdog started.
    pub watchdog_reverts: usize,
    /// User objective evaluations.
    pub objective_evaluations: usize,
    /// User constraint evaluations.
    pub constraint_evaluations: usize,
    /// User gradient evaluations.
    pub gradient_evaluations: usize,
    /// User Jacobian evaluations.
    pub jacobian_evaluations: usize,
    /// User Hessian evaluations.
    pub hessian_evaluations: usize,
    /// Wall time spent in user callbacks.
    pub eval_time: Duration,
    /// Wall time spent in KKT assembly, factorization and solves.
    pub linear_solver_time: Duration,
    /// Total wall time of the solve.
    pub total_time: Duration,
}

/// Result of [`crate::solve`]. All quantities are in the user's (unscaled)
/// problem.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Report {
    /// Why the solver stopped.
    pub status: Status,
    /// Final primal point (projected onto the original variable bounds).
    pub x: Vec<f64>,
    /// `f(x)`.
    pub objective: f64,
    /// `g(x)`.
    pub g: Vec<f64>,
    /// Constraint multipliers, Ipopt convention `∇f + Jᵀλ − z_l + z_u = 0`.
    pub lambda: Vec<f64>,
    /// Lower-bound multipliers (`>= 0`; zero where there is no bound).
    pub z_l: Vec<f64>,
    /// Upper-bound multipliers (`>= 0`; zero where there is no bound).
    pub z_u: Vec<f64>,
    /// Optimality residuals at `x`.
    pub kkt: KktResiduals,
    /// Counters and timings.
    pub stats: Stats,
}

/// A defect in the problem definition (or options), detected before or at the
/// start of the solve.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum SolveError {
    /// The problem has no variables.
    #[error("the problem has no variables")]
    NoVariables,
    /// A buffer or structure has the wrong length.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being checked.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An entry of the Jacobian structure is outside `m × n`.
    #[error(
        "jacobian_structure entry {index} = ({row}, {col}) is out of range for m = {m}, n = {n}"
    )]
    JacobianIndexOutOfRange {
        /// Position in the structure.
        index: usize,
        /// Row index given.
        row: usize,
        /// Column index given.
        col: usize,
        /// Number of constraints.
        m: usize,
        /// Number of variables.
        n: usize,
    },
    /// An entry of the Hessian structure is outside `n × n`.
    #[error("hessian_structure entry {index} = ({row}, {col}) is out of range for n = {n}")]
    HessianIndexOutOfRange {
        /// Position in the structure.
        index: usize,
        /// Row index given.
        row: usize,
        /// Column index given.
        col: usize,
        /// Number of variables.
        n: usize,
    },
    /// An entry of the Hessian structure is in the strict upper triangle.
    #[error("hessian_structure entry {index} = ({row}, {col}) is in the upper triangle (need row >= col)")]
    HessianUpperTriangle {
        /// Position in the structure.
        index: usize,
        /// Row index given.
        row: usize,
        /// Column index given.
        col: usize,
    },
    /// `x_l[index] > x_u[index]` or a bound is NaN.
    #[error("variable bounds of x[{index}] are inconsistent: [{lower}, {upper}]")]
    InvalidVariableBounds {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// `g_l[index] > g_u[index]`, a bound is NaN, or an equality has an
    /// infinite right-hand side.
    #[error("constraint bounds of g[{index}] are inconsistent: [{lower}, {upper}]")]
    InvalidConstraintBounds {
        /// Constraint index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// The initial point contains NaN or infinity.
    #[error("initial point component x[{index}] is not finite")]
    NonFiniteInitialPoint {
        /// Variable index.
        index: usize,
    },
    /// A function returned a non-finite value at the (bound-pushed) starting point.
    #[error("{what} is not finite at the starting point")]
    NonFiniteAtStart {
        /// Which function ("objective", "gradient", "constraints", "jacobian").
        what: &'static str,
    },
    /// An option has an invalid value.
    #[error("invalid option {name}: {reason}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// The sparse LDLᵀ could not be set up (should not happen for valid input).
    #[error("linear solver setup failed: {0}")]
    LinearSolver(String),
}
