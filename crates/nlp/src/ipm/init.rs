//! Initialisation (W&B 2006 §3.6): the solver's state, the starting point
//! pushed into its bounds and the least-squares constraint multipliers.

use crate::filter::Filter;
use crate::kkt::KktSystem;
use crate::options::Options;
use crate::reformulation::Problem;
use crate::status::{SolveError, Stats};

use super::damping::ProximalDamping;
use super::direction::{Direction, Newton};
use super::iterate::Iterate;
use super::line_search::LineSearch;
use super::log::LastStep;
use super::mu::{MuControl, TAU_MIN};
use super::quality_function::QualityFunction;
use super::termination::Termination;
use super::vector::{all_finite, norm_1, norm_inf};
use super::watchdog::WatchdogState;
use super::{Context, Solver, WarmStart};

/// Ipopt's `constr_mult_init_max`: a larger least-squares estimate is
/// dropped for `y = 0`.
const MULT_INIT_MAX: f64 = 1e3;

impl<'a, 'h> Solver<'a, 'h> {
    /// The solver at the starting point of `prob`, with μ = `ctx.mu_init`
    /// and an empty filter.
    pub(super) fn new(
        prob: Problem<'a>,
        opts: &'a Options,
        mut ctx: Context<'h>,
    ) -> Result<Self, SolveError> {
        let is_resto = ctx.restoration;
        let (nv, m) = (prob.nv, prob.m);
        let kkt = KktSystem::new(
            nv,
            m,
            &prob.hess,
            &prob.jac,
            opts.max_refinement_steps,
            opts.linear_solver,
        )
        .map_err(SolveError::LinearSolver)?;
        let mut newton = Newton::new(kkt, &prob);
        let mut it = Iterate::zeros(&prob);
        initial_point(&prob, opts, is_resto, ctx.warm.take(), &mut it, &mut newton)?;
        it.mu = ctx.mu_init;
        it.tau = TAU_MIN.max(1.0 - it.mu);
        let theta0 = norm_1(&it.c);
        let theta_max = 1e4 * theta0.max(1.0);
        let theta_min = 1e-4 * theta0.max(1.0);
        // the restoration phase's inner solve has neither the watchdog nor
        // the damping, and its μ is monotone
        let watchdog_trigger = if is_resto {
            0
        } else {
            opts.watchdog_shortened_iter_trigger
        };
        Ok(Solver {
            line_search: LineSearch::new(&prob),
            termination: Termination::new(prob.n_user),
            prob,
            opts,
            limits: ctx.limits,
            is_resto,
            exit_test: ctx.exit_test,
            it,
            dir: Direction::zeros(nv, m),
            newton,
            quality: QualityFunction::new(opts, nv + m),
            mu_control: MuControl::new(opts, is_resto),
            filter: Filter::new(theta_max),
            theta_min,
            watchdog: WatchdogState::new(watchdog_trigger, opts.watchdog_trial_iter_max),
            damping: ProximalDamping::new(!is_resto && opts.pinned_step_damping),
            iter: 0,
            last: LastStep::default(),
            stats: Stats::default(),
        })
    }
}

/// Fill `it` with the starting point and the problem's values there: the
/// restoration phase's point as given, the caller's multipliers
/// ([`Options::warm_start_init_point`]) with their small pushes, or x0
/// pushed into its bounds with `z = 1` and least-squares `y`.
fn initial_point(
    prob: &Problem,
    opts: &Options,
    is_resto: bool,
    warm: Option<WarmStart>,
    it: &mut Iterate,
    newton: &mut Newton,
) -> Result<(), SolveError> {
    let (nv, m, nx) = (prob.nv, prob.m, prob.nx);
    let (lo, hi) = (&prob.lo, &prob.hi);
    let has_warm = warm.is_some();
    let warm_duals = !has_warm
        && !is_resto
        && opts.warm_start_init_point
        && crate::warm_start::initial_iterate(
            prob, opts, &mut it.v, &mut it.c, &mut it.y, &mut it.zl, &mut it.zu,
        );
    if let Some(w) = &warm {
        for (k, &i) in prob.free.iter().enumerate() {
            it.v[k] = w.x[i];
            it.zl[k] = w.z_l[i];
            it.zu[k] = w.z_u[i];
        }
        it.y.copy_from_slice(&w.y);
    } else if !warm_duals {
        for (k, &i) in prob.free.iter().enumerate() {
            it.v[k] = push_into_bounds(
                prob.x0_user[i],
                lo[k],
                hi[k],
                opts.bound_push,
                opts.bound_frac,
            );
        }
        // slacks from g(x0)
        prob.eval_c(&it.v, &mut it.c);
        for k in 0..prob.ns {
            let r = prob.slack_row[k];
            let j = nx + k;
            it.v[j] = push_into_bounds(it.c[r], lo[j], hi[j], opts.bound_push, opts.bound_frac);
        }
    }
    // given multipliers are kept where positive
    let keep = has_warm || warm_duals;
    for k in 0..nv {
        if lo[k].is_finite() {
            if !keep || it.zl[k] <= 0.0 {
                it.zl[k] = 1.0;
            }
        } else {
            it.zl[k] = 0.0;
        }
        if hi[k].is_finite() {
            if !keep || it.zu[k] <= 0.0 {
                it.zu[k] = 1.0;
            }
        } else {
            it.zu[k] = 0.0;
        }
    }
    it.f = prob.eval_f(&it.v);
    if !it.f.is_finite() {
        return Err(SolveError::NonFiniteAtStart { what: "objective" });
    }
    prob.eval_grad(&it.v, &mut it.grad);
    if !all_finite(&it.grad) {
        return Err(SolveError::NonFiniteAtStart { what: "gradient" });
    }
    prob.eval_c(&it.v, &mut it.c);
    if !all_finite(&it.c) {
        return Err(SolveError::NonFiniteAtStart {
            what: "constraints",
        });
    }
    prob.eval_jac(&it.v, &mut it.jac);
    if !all_finite(&it.jac) {
        return Err(SolveError::NonFiniteAtStart { what: "jacobian" });
    }
    if !keep && m > 0 {
        least_squares_y(&mut newton.kkt, &mut newton.rhs, it);
    }
    Ok(())
}

/// Push a point into its bounds (W&B 2006 §3.6, Ipopt `bound_push`/`bound_frac`).
pub(crate) fn push_into_bounds(x: f64, l: f64, u: f64, k1: f64, k2: f64) -> f64 {
    match (l.is_finite(), u.is_finite()) {
        (true, true) => {
            let pl = (k1 * l.abs().max(1.0)).min(k2 * (u - l));
            let pu = (k1 * u.abs().max(1.0)).min(k2 * (u - l));
            let (a, b) = (l + pl, u - pu);
            if a > b {
                0.5 * (l + u)
            } else {
                x.clamp(a, b)
            }
        }
        (true, false) => x.max(l + k1 * l.abs().max(1.0)),
        (false, true) => x.min(u - k1 * u.abs().max(1.0)),
        (false, false) => x,
    }
}

/// Least-squares multiplier estimate (W&B 2006 §3.6):
/// `[I Jᵀ; J 0] [w; y] = [−(∇f − z_l + z_u); 0]`, discarded (y = 0) if
/// `‖y‖∞ > 1e3`. `rhs` is scratch of the KKT system's size.
pub(super) fn least_squares_y(kkt: &mut KktSystem, rhs: &mut [f64], it: &mut Iterate) {
    let nv = it.v.len();
    let ones = vec![1.0; nv];
    it.y.iter_mut().for_each(|v| *v = 0.0);
    if !kkt.factorize(None, &ones, &it.jac) {
        return;
    }
    for i in 0..nv {
        rhs[i] = -(it.grad[i] - it.zl[i] + it.zu[i]);
    }
    for r in rhs[nv..].iter_mut() {
        *r = 0.0;
    }
    kkt.solve(rhs);
    let sol = &rhs[nv..];
    if all_finite(sol) && norm_inf(sol) <= MULT_INIT_MAX {
        it.y.copy_from_slice(sol);
    }
}
