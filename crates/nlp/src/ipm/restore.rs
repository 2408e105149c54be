//! The hand-off to the feasibility restoration phase and back (W&B 2006
//! Algorithm A, step A-9; the phase itself is [`crate::restoration`]).

use crate::restoration::{self, RestoOutcome};
use crate::status::Status;

use super::init::least_squares_y;
use super::iterate::barrier;
use super::line_search::{GAMMA_PHI, GAMMA_THETA};
use super::log::LastStep;
use super::termination::{Errors, ACCEPTABLE_CONSTR_VIOL};
use super::vector::{all_finite, norm_1};
use super::{Limits, Solver};

/// Ipopt's `bound_mult_reset_threshold`: bound multipliers above it after
/// the restoration phase are reset to 1.
const BOUND_MULT_RESET: f64 = 1e3;

impl Solver<'_, '_> {
    /// the filter gets the current point and the restoration phase
    /// looks for a less infeasible point acceptable to it. `Err` with the
    /// final status if the solve ends here: no restoration is possible (in
    /// the restoration phase itself, without constraints, or at a feasible
    /// point), or it failed.
    pub(super) fn restore(&mut self, errs: &Errors) -> Result<(), Status> {
        // the adaptive μ goes on in its fixed mode (NWW 2009 §4)
        if self.mu_control.leave_free_mode() {
            self.stats.fixed_mu_switches += 1;
        }
        self.watchdog.drop_stored();
        let (prob, opts, it) = (&self.prob, self.opts, &self.it);
        if self.is_resto || prob.m == 0 || errs.c_inf <= opts.tol {
            return Err(
                if errs.e0 <= opts.acceptable_tol && errs.viol <= ACCEPTABLE_CONSTR_VIOL {
                    Status::Acceptable
                } else {
                    Status::NumericalFailure
                },
            );
        }
        let theta = norm_1(&it.c);
        let phi = barrier(&prob.lo, &prob.hi, &it.v, it.f, it.mu);
        self.filter.augment(theta, phi, GAMMA_THETA, GAMMA_PHI);
        self.stats.restoration_phases += 1;
        let limits = Limits {
            max_iter: self
                .limits
                .max_iter
                .saturating_sub(self.iter + self.stats.restoration_iterations),
            ..self.limits
        };
        match restoration::restore(prob, it, &self.filter, opts, limits, &mut self.stats) {
            RestoOutcome::Success {
                v,
                z_l,
                z_u,
                reset_filter,
            } => self.resume(&v, &z_l, &z_u, reset_filter),
            RestoOutcome::Failed(s) => Err(s),
        }
    }

    /// Back from the restoration phase at `v`: its bound multipliers where
    /// they are moderate (else 1), a fresh filter if it asks for one, the
    /// problem's values and least-squares `y`.
    fn resume(
        &mut self,
        v: &[f64],
        z_l: &[f64],
        z_u: &[f64],
        reset_filter: bool,
    ) -> Result<(), Status> {
        let (prob, it) = (&self.prob, &mut self.it);
        let (lo, hi) = (&prob.lo, &prob.hi);
        it.v.copy_from_slice(v);
        for i in 0..prob.nv {
            it.zl[i] = if lo[i].is_finite() {
                if z_l[i] > BOUND_MULT_RESET || z_l[i] <= 0.0 {
                    1.0
                } else {
                    z_l[i]
                }
            } else {
                0.0
            };
            it.zu[i] = if hi[i].is_finite() {
                if z_u[i] > BOUND_MULT_RESET || z_u[i] <= 0.0 {
                    1.0
                } else {
                    z_u[i]
                }
            } else {
                0.0
            };
        }
        if reset_filter {
            self.filter.reset();
        }
        it.f = prob.eval_f(&it.v);
        prob.eval_grad(&it.v, &mut it.grad);
        prob.eval_c(&it.v, &mut it.c);
        prob.eval_jac(&it.v, &mut it.jac);
        if !it.f.is_finite() || !all_finite(&it.grad) || !all_finite(&it.c) || !all_finite(&it.jac)
        {
            return Err(Status::NumericalFailure);
        }
        least_squares_y(&mut self.newton.kkt, &mut self.newton.rhs, it);
        self.last = LastStep {
            dnorm: self.last.dnorm,
            alpha: 1.0,
            alpha_z: 1.0,
            ls: 0,
            soc: false,
            watchdog: false,
        };
        Ok(())
    }
}
