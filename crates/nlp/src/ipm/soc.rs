//! Second-order correction of a rejected first trial step (W&B 2006
//! Algorithm A, steps ).

use super::direction::ftb_primal;
use super::line_search::{acceptance, Reference};
use super::vector::all_finite;
use super::Solver;

/// Ipopt's `kappa_soc`: corrections go on while θ falls at least by this
/// factor.
const KAPPA_SOC: f64 = 0.99;
/// Ipopt's `max_soc`: corrections of one trial step.
const P_MAX: usize = 4;

impl Solver<'_, '_> {
    /// Up to [`P_MAX`] corrections of the trial step `alpha` (in
    /// `line_search.trial`, rejected with θ grown), each solving with the
    /// current factorization for the accumulated constraint values
    /// `c_soc`. On acceptance the corrected point becomes the trial point;
    /// returns whether the filter must grow and the correction's step length.
    pub(super) fn second_order_correction(
        &mut self,
        reference: &Reference,
        alpha: f64,
        by_filter: &mut bool,
    ) -> Option<(bool, f64)> {
        let (prob, it, newton) = (&self.prob, &self.it, &mut self.newton);
        let (nv, m) = (prob.nv, prob.m);
        let ls = &mut self.line_search;
        for i in 0..m {
            ls.c_soc_rhs[i] = alpha * it.c[i] + ls.trial.c[i];
        }
        let mut theta_old = reference.theta;
        for _p in 0..P_MAX {
            let rhs = &mut newton.rhs;
            for i in 0..nv {
                rhs[i] = -(newton.grad_phi[i] + it.jty[i]);
            }
            for i in 0..m {
                rhs[nv + i] = -ls.c_soc_rhs[i];
            }
            newton.kkt.solve(rhs);
            if !all_finite(rhs) {
                break;
            }
            let a_soc = ftb_primal(&prob.lo, &prob.hi, &it.v, &rhs[..nv], it.tau);
            if !ls.soc.at(prob, &it.v, &rhs[..nv], a_soc) {
                break;
            }
            let theta_phi = ls.soc.theta_phi(prob, it.mu);
            if let Some(augment) = acceptance(
                &self.filter,
                reference,
                self.theta_min,
                theta_phi,
                alpha,
                by_filter,
            ) {
                std::mem::swap(&mut ls.trial, &mut ls.soc);
                return Some((augment, a_soc));
            }
            let theta_s = theta_phi.0;
            if theta_s > KAPPA_SOC * theta_old {
                break;
            }
            theta_old = theta_s;
            for i in 0..m {
                ls.c_soc_rhs[i] = a_soc * ls.c_soc_rhs[i] + ls.soc.c[i];
            }
        }
        None
    }
}
