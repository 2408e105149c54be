//! The free mode's μ oracles (Ipopt's `mu_oracle`): LOQO's rule, Mehrotra's
//! probing and the quality function ([`super::quality_function`]).

use crate::options::MuOracle;

use super::direction::{ftb_dual, ftb_primal};
use super::vector::all_finite;
use super::Solver;

/// Ipopt's `sigma_max` of the probing oracle (and the quality function's
/// upper end): μ ≤ this · sᵀz/N.
const PROBING_SIGMA_MAX: f64 = 100.0;
/// Ipopt's `sigma_min` of the quality-function oracle: μ ≥ this · sᵀz/N.
const QF_SIGMA_MIN: f64 = 1e-6;

/// A free-mode μ to be chosen once the Newton matrix is factorized.
pub(super) struct Oracle {
    /// The average complementarity `sᵀz/N`.
    pub avg_compl: f64,
    /// The lower end of μ (`mu_min` and the safeguard).
    pub mu_floor: f64,
}

/// LOQO's barrier rule (Vanderbei & Shanno 1999; Ipopt's `LoqoMuOracle`).
pub(super) fn loqo_mu(avg: f64, min: f64) -> f64 {
    let xi = (min / avg).clamp(1e-12, 1.0);
    let sigma = 0.1 * (0.05 * (1.0 - xi) / xi).min(2.0).powi(3);
    sigma * avg
}

impl Solver<'_, '_> {
    /// Set μ from the free mode's oracle, which solves with the Newton
    /// matrix when `factorized`; LOQO's rule when it cannot.
    pub(super) fn mu_from_oracle(&mut self, o: &Oracle, factorized: bool) {
        let mu_max = self
            .mu_control
            .adaptive
            .as_ref()
            .and_then(|a| a.mu_max)
            .unwrap_or(self.it.mu);
        let (_, mn, _) = self.it.complementarity(&self.prob);
        let mut new_mu = loqo_mu(o.avg_compl, mn);
        if factorized && self.opts.mu_oracle == MuOracle::QualityFunction {
            let range = (
                o.mu_floor.max(QF_SIGMA_MIN * o.avg_compl).min(mu_max),
                (PROBING_SIGMA_MAX * o.avg_compl).min(mu_max),
            );
            if let Some(q) = self.quality_function_mu(range) {
                new_mu = q;
            }
        } else if factorized {
            if let Some(p) = self.probing_mu(o.avg_compl) {
                new_mu = p;
            }
        }
        self.it.mu = new_mu.clamp(o.mu_floor, mu_max);
    }

    /// Mehrotra's probing: the affine-scaling (μ = 0) step from the
    /// factorized Newton matrix, cut to the boundary (τ = 1), and
    /// `μ = σ sᵀz/N` with `σ = min((μ_aff / (sᵀz/N))³, 100)`. `None` when the
    /// step or σ is not finite. The step's bound-multiplier parts use the
    /// direction's buffers, which the Newton step overwrites.
    fn probing_mu(&mut self, avg_compl: f64) -> Option<f64> {
        let (prob, it) = (&self.prob, &self.it);
        let (lo, hi, v, zl, zu) = (&prob.lo, &prob.hi, &it.v, &it.zl, &it.zu);
        let (nv, m) = (prob.nv, prob.m);
        let rhs = &mut self.newton.rhs;
        let (dzl, dzu) = (&mut self.dir.dzl, &mut self.dir.dzu);
        for i in 0..nv {
            rhs[i] = -(it.grad[i] + it.jty[i]);
        }
        for i in 0..m {
            rhs[nv + i] = -it.c[i];
        }
        self.newton.kkt.solve_unrefined(rhs);
        if !all_finite(rhs) {
            return None;
        }
        let dv_aff = &rhs[..nv];
        for i in 0..nv {
            dzl[i] = 0.0;
            dzu[i] = 0.0;
            if lo[i].is_finite() {
                dzl[i] = -zl[i] - zl[i] / (v[i] - lo[i]) * dv_aff[i];
            }
            if hi[i].is_finite() {
                dzu[i] = -zu[i] + zu[i] / (hi[i] - v[i]) * dv_aff[i];
            }
        }
        let ap = ftb_primal(lo, hi, v, dv_aff, 1.0);
        let ad = ftb_dual(lo, zl, dzl, 1.0).min(ftb_dual(hi, zu, dzu, 1.0));
        let (mut sum, mut cnt) = (0.0, 0usize);
        for i in 0..nv {
            if lo[i].is_finite() {
                sum += (v[i] - lo[i] + ap * dv_aff[i]) * (zl[i] + ad * dzl[i]);
                cnt += 1;
            }
            if hi[i].is_finite() {
                sum += (hi[i] - v[i] - ap * dv_aff[i]) * (zu[i] + ad * dzu[i]);
                cnt += 1;
            }
        }
        let mu_aff = sum / cnt as f64;
        let sigma_c = (mu_aff / avg_compl).powi(3).min(PROBING_SIGMA_MAX);
        (sigma_c.is_finite() && sigma_c >= 0.0).then_some(sigma_c * avg_compl)
    }
}
