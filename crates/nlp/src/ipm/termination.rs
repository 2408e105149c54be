//! The optimality errors (W&B 2006 eq. (5)) and the stopping tests
//! (Algorithm A, step A-2, and the limits and hooks).

use std::sync::atomic::Ordering;

use crate::hooks::IterateInfo;
use crate::reformulation::Problem;
use crate::status::Status;

use super::iterate::Iterate;
use super::vector::{norm_1, norm_inf};
use super::Solver;

/// `s_max` of W&B 2006 eq. (6).
const S_MAX: f64 = 100.0;
/// Ipopt's `acceptable_constr_viol_tol`.
pub(super) const ACCEPTABLE_CONSTR_VIOL: f64 = 1e-2;

/// The errors of an iterate.
pub(super) struct Errors {
    /// `E_0`, the scaled NLP error (eq. (5)).
    pub e0: f64,
    /// `E_μ`, the barrier problem's error.
    pub e_mu: f64,
    /// `‖∇L‖∞`.
    pub dual_inf: f64,
    /// `‖c‖∞` of the scaled, slack-reformulated constraints.
    pub c_inf: f64,
    /// Unscaled `max |violation|` of `g_l <= g(x) <= g_u`.
    pub viol: f64,
}

impl Errors {
    /// The errors at `it` (its residuals set) for its μ.
    pub fn at(prob: &Problem, it: &Iterate) -> Errors {
        let (v, c, y, zl, zu, mu) = (&it.v, &it.c, &it.y, &it.zl, &it.zu, it.mu);
        let (mut nb, mut zsum) = (0usize, 0.0);
        let mut comp0: f64 = 0.0;
        let mut compmu: f64 = 0.0;
        for i in 0..v.len() {
            if prob.lo[i].is_finite() {
                nb += 1;
                zsum += zl[i].abs();
                let p = (v[i] - prob.lo[i]) * zl[i];
                comp0 = comp0.max(p.abs());
                compmu = compmu.max((p - mu).abs());
            }
            if prob.hi[i].is_finite() {
                nb += 1;
                zsum += zu[i].abs();
                let p = (prob.hi[i] - v[i]) * zu[i];
                comp0 = comp0.max(p.abs());
                compmu = compmu.max((p - mu).abs());
            }
        }
        let m = prob.m;
        // W&B 2006 eq. (6): s_d, s_c
        let s_d = if m + nb > 0 {
            (S_MAX.max((norm_1(y) + zsum) / (m + nb) as f64)) / S_MAX
        } else {
            1.0
        };
        let s_c = if nb > 0 {
            (S_MAX.max(zsum / nb as f64)) / S_MAX
        } else {
            1.0
        };
        let dual_inf = norm_inf(&it.dual_res);
        let c_inf = norm_inf(c);
        // unscaled violation of g_l <= g <= g_u
        let mut viol: f64 = 0.0;
        for i in 0..m {
            let k = prob.row_slack[i];
            if k == usize::MAX {
                viol = viol.max(c[i].abs() / prob.row_scale[i]);
            } else {
                let g = (c[i] + v[prob.nx + k]) / prob.row_scale[i];
                viol = viol.max(prob.g_l[i] - g).max(g - prob.g_u[i]);
            }
        }
        // W&B 2006 eq. (5)
        let e0 = (dual_inf / s_d).max(c_inf).max(comp0 / s_c);
        let e_mu = (dual_inf / s_d).max(c_inf).max(compmu / s_c);
        Errors {
            e0,
            e_mu,
            dual_inf,
            c_inf,
            viol,
        }
    }
}

/// What the stopping tests carry from one iteration to the next.
pub(super) struct Termination {
    /// Consecutive iterations at the acceptable level.
    acceptable_count: usize,
    /// Whether the restoration phase's exit test stopped the solve.
    pub exit_test_passed: bool,
    /// The user-space point the exit test sees.
    x_user: Vec<f64>,
}

impl Termination {
    pub fn new(n_user: usize) -> Termination {
        Termination {
            acceptable_count: 0,
            exit_test_passed: false,
            x_user: vec![0.0; n_user],
        }
    }
}

impl Solver<'_, '_> {
    /// The residuals and errors of the current iterate.
    pub(super) fn optimality_errors(&mut self) -> Errors {
        self.it.residuals(&self.prob);
        Errors::at(&self.prob, &self.it)
    }

    /// Why the solve stops at the current iterate, if it does: converged,
    /// acceptable, the restoration phase's exit test, the caller's monitor,
    /// the iteration and time limits, or the cancel flag.
    pub(super) fn stop_test(&mut self, errs: &Errors) -> Option<Status> {
        let opts = self.opts;
        if errs.e0 <= opts.tol && errs.viol <= opts.constr_viol_tol {
            return Some(Status::Converged);
        }
        let t = &mut self.termination;
        if errs.e0 <= opts.acceptable_tol && errs.viol <= ACCEPTABLE_CONSTR_VIOL {
            t.acceptable_count += 1;
        } else {
            t.acceptable_count = 0;
        }
        if opts.acceptable_iter > 0 && t.acceptable_count >= opts.acceptable_iter {
            return Some(Status::Acceptable);
        }
        if self.iter > 0 {
            if let Some(h) = self.exit_test.as_mut() {
                self.prob.user_x(&self.it.v, &mut t.x_user);
                if h(&t.x_user) {
                    t.exit_test_passed = true;
                    return Some(Status::Converged);
                }
            }
        }
        if !self.is_resto && self.iter > 0 {
            if let Some(m) = &self.limits.hooks.monitor {
                if m(&self.iterate_info(errs)) {
                    return Some(Status::Pruned);
                }
            }
        }
        if self.iter + self.stats.restoration_iterations >= self.limits.max_iter {
            return Some(Status::IterationLimit);
        }
        if let Some(t) = opts.max_wall_time {
            if self.limits.start.elapsed() >= t {
                return Some(Status::TimeLimit);
            }
        }
        if let Some(flag) = &self.limits.hooks.cancel {
            if flag.load(Ordering::Relaxed) {
                return Some(Status::Interrupted);
            }
        }
        None
    }

    /// The monitor's view of the current iterate, unscaled.
    fn iterate_info(&self, errs: &Errors) -> IterateInfo {
        let (lo, hi, it) = (&self.prob.lo, &self.prob.hi, &self.it);
        let mut gap = 0.0;
        for i in 0..it.v.len() {
            if lo[i].is_finite() {
                gap += (it.v[i] - lo[i]) * it.zl[i];
            }
            if hi[i].is_finite() {
                gap += (hi[i] - it.v[i]) * it.zu[i];
            }
        }
        let df = self.prob.obj_scale;
        IterateInfo {
            iteration: self.iter,
            objective: it.f / df,
            primal_infeasibility: errs.viol,
            dual_infeasibility: errs.dual_inf / df,
            complementarity_gap: gap / df,
            mu: it.mu,
        }
    }
}
