//! `gaitopt-nlp`: a primal-dual interior-point solver for sparse nonlinear
//! programs, following Wächter & Biegler (2006), "On the implementation of an
//! interior-point filter line-search algorithm for large-scale nonlinear
//! programming" (the Ipopt paper; cited below as W&B 2006), with QDLDL's
//! sparse LDLᵀ (its symbolic work kept per pattern, or Clarabel's own) as the
//! linear solver.
//!
//! ```text
//!     minimise f(x)  s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u
//! ```
//!
//! Implement [`Nlp`] and call [`solve`] with [`Options`], or
//! [`solve_with_hooks`] to cancel the solve or watch its iterations
//! ([`Hooks`]). The solver knows nothing about the application.

#![warn(missing_docs)]
// Index loops over several parallel arrays are the clearest form for the
// numerical kernels here.
#![allow(clippy::needless_range_loop)]

mod derivative_check;
mod filter;
mod hooks;
mod ipm;
mod kkt;
mod linsolve;
mod options;
pub mod problem;
mod reformulation;
mod restoration;
mod scaling;
mod status;
mod warm_start;

use std::cell::Cell;
use std::time::{Duration, Instant};

pub use derivative_check::{check_derivatives, DerivativeCheck};
pub use hooks::{Hooks, IterateInfo, Monitor};
pub use linsolve::LinearSolver;
pub use options::{MuOracle, MuStrategy, Options};
pub use problem::{Nlp, WarmStarted};
pub use status::{KktResiduals, Report, SolveError, Stats, Status};

/// Counts user callbacks and their wall time.
struct Counted<'a, P: Nlp + ?Sized> {
    nlp: &'a P,
    f: Cell<usize>,
    g: Cell<usize>,
    grad: Cell<usize>,
    jac: Cell<usize>,
    hess: Cell<usize>,
    time: Cell<Duration>,
}

impl<P: Nlp + ?Sized> Counted<'_, P> {
    fn timed<R>(&self, counter: &Cell<usize>, f: impl FnOnce() -> R) -> R {
        let t0 = Instant::now();
        let r = f();
        counter.set(counter.get() + 1);
        self.time.set(self.time.get() + t0.elapsed());
        r
    }
}

impl<P: Nlp + ?Sized> Nlp for Counted<'_, P> {
    fn num_variables(&self) -> usize {
        self.nlp.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.nlp.num_constraints()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        self.nlp.bounds(x_l, x_u, g_l, g_u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.nlp.initial_point(x)
    }
    fn initial_multipliers(&self, lambda: &mut [f64], z_l: &mut [f64], z_u: &mut [f64]) -> bool {
        self.nlp.initial_multipliers(lambda, z_l, z_u)
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.timed(&self.f, || self.nlp.objective(x))
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        self.timed(&self.grad, || self.nlp.gradient(x, grad))
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.timed(&self.g, || self.nlp.constraints(x, g))
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.timed(&self.jac, || self.nlp.jacobian_values(x, values))
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        self.timed(&self.hess, || {
            self.nlp.hessian_values(x, obj_factor, lambda, values)
        })
    }
}

fn check_options(o: &Options) -> Result<(), SolveError> {
    let bad = |name, reason| Err(SolveError::InvalidOption { name, reason });
    if o.tol.is_nan() || o.tol <= 0.0 {
        return bad("tol", "must be > 0");
    }
    if o.acceptable_tol.is_nan() || o.acceptable_tol <= 0.0 {
        return bad("acceptable_tol", "must be > 0");
    }
    if o.constr_viol_tol.is_nan() || o.constr_viol_tol <= 0.0 {
        return bad("constr_viol_tol", "must be > 0");
    }
    if !o.mu_init.is_finite() || o.mu_init <= 0.0 {
        return bad("mu_init", "must be finite and > 0");
    }
    if !o.mu_min.is_finite() || o.mu_min <= 0.0 {
        return bad("mu_min", "must be finite and > 0");
    }
    if !o.mu_max_fact.is_finite() || o.mu_max_fact <= 0.0 {
        return bad("mu_max_fact", "must be finite and > 0");
    }
    if !o.adaptive_mu_safeguard_factor.is_finite() || o.adaptive_mu_safeguard_factor < 0.0 {
        return bad("adaptive_mu_safeguard_factor", "must be finite and >= 0");
    }
    if o.bound_push.is_nan() || o.bound_push <= 0.0 {
        return bad("bound_push", "must be > 0");
    }
    if o.bound_frac.is_nan() || o.bound_frac <= 0.0 || o.bound_frac > 0.5 {
        return bad("bound_frac", "must be in (0, 0.5]");
    }
    if o.watchdog_shortened_iter_trigger > 0 && o.watchdog_trial_iter_max == 0 {
        return bad(
            "watchdog_trial_iter_max",
            "must be >= 1 when the watchdog is on",
        );
    }
    if o.warm_start_bound_push.is_nan() || o.warm_start_bound_push <= 0.0 {
        return bad("warm_start_bound_push", "must be > 0");
    }
    if o.warm_start_bound_frac.is_nan()
        || o.warm_start_bound_frac <= 0.0
        || o.warm_start_bound_frac > 0.5
    {
        return bad("warm_start_bound_frac", "must be in (0, 0.5]");
    }
    if o.warm_start_mult_bound_push.is_nan() || o.warm_start_mult_bound_push <= 0.0 {
        return bad("warm_start_mult_bound_push", "must be > 0");
    }
    if let Some(g) = o.nlp_scaling_max_gradient {
        if g.is_nan() || g <= 0.0 {
            return bad("nlp_scaling_max_gradient", "must be > 0");
        }
    }
    Ok(())
}

/// Solve `nlp` from its initial point, without hooks.
///
/// Returns `Err` only for defects of the problem definition or the options;
/// every algorithmic outcome (including failures) is a [`Report`] with a
/// [`Status`].
pub fn solve<P: Nlp + ?Sized>(nlp: &P, options: &Options) -> Result<Report, SolveError> {
    solve_with_hooks(nlp, options, &Hooks::default())
}

/// Solve `nlp` from its initial point; `hooks` can cancel the solve or
/// watch (and stop) its iterations. Errors as for [`solve`].
pub fn solve_with_hooks<P: Nlp + ?Sized>(
    nlp: &P,
    options: &Options,
    hooks: &Hooks,
) -> Result<Report, SolveError> {
    let start = Instant::now();
    check_options(options)?;
    let counted = Counted {
        nlp,
        f: Cell::new(0),
        g: Cell::new(0),
        grad: Cell::new(0),
        jac: Cell::new(0),
        hess: Cell::new(0),
        time: Cell::new(Duration::ZERO),
    };
    let ctx = ipm::Context {
        limits: ipm::Limits {
            start,
            max_iter: options.max_iter,
            hooks,
        },
        restoration: false,
        warm: None,
        mu_init: options.mu_init,
        exit_test: None,
    };
    let out = ipm::run(&counted, options, ctx)?;

    // ---- unscaled report at the final point ----
    let n = nlp.num_variables();
    let m = nlp.num_constraints();
    let mut x_l = vec![f64::NEG_INFINITY; n];
    let mut x_u = vec![f64::INFINITY; n];
    let mut g_l = vec![f64::NEG_INFINITY; m];
    let mut g_u = vec![f64::INFINITY; m];
    nlp.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
    let mut x = out.x;
    for i in 0..n {
        x[i] = x[i].clamp(x_l[i], x_u[i]);
    }
    let objective = counted.objective(&x);
    let mut g = vec![0.0; m];
    counted.constraints(&x, &mut g);
    let mut grad = vec![0.0; n];
    counted.gradient(&x, &mut grad);
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.len()];
    counted.jacobian_values(&x, &mut jv);
    let lambda = out.lambda;
    // r = ∇f + Jᵀλ
    let mut r = grad;
    for (k, &(row, col)) in js.iter().enumerate() {
        r[col] += jv[k] * lambda[row];
    }
    let mut z_l = out.z_l;
    let mut z_u = out.z_u;
    let mut primal: f64 = 0.0;
    for i in 0..n {
        if x_l[i] == x_u[i] {
            // removed fixed variable: multiplier from stationarity
            z_l[i] = r[i].max(0.0);
            z_u[i] = (-r[i]).max(0.0);
        }
        primal = primal.max(x_l[i] - x[i]).max(x[i] - x_u[i]);
    }
    for i in 0..m {
        primal = primal.max(g_l[i] - g[i]).max(g[i] - g_u[i]);
    }
    let mut dual: f64 = 0.0;
    for i in 0..n {
        dual = dual.max((r[i] - z_l[i] + z_u[i]).abs());
    }
    let mut stats = out.stats;
    stats.objective_evaluations = counted.f.get();
    stats.constraint_evaluations = counted.g.get();
    stats.gradient_evaluations = counted.grad.get();
    stats.jacobian_evaluations = counted.jac.get();
    stats.hessian_evaluations = counted.hess.get();
    stats.eval_time = counted.time.get();
    stats.total_time = start.elapsed();
    Ok(Report {
        status: out.status,
        x,
        objective,
        g,
        lambda,
        z_l,
        z_u,
        kkt: KktResiduals {
            primal_infeasibility: primal.max(0.0),
            dual_infeasibility: dual,
            complementarity: out.complementarity,
            scaled_error: out.scaled_error,
        },
        stats,
    })
}
