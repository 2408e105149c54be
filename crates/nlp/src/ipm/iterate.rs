//! The primal-dual iterate and the barrier terms of its bounds.

use crate::reformulation::Problem;

use super::direction::Direction;
use super::line_search::Trial;
use super::vector::{all_finite, jt_mul};

/// Ipopt's `kappa_d`: linear damping of the barrier for one-sided bounds.
pub(super) const KAPPA_D: f64 = 1e-5;
/// W&B 2006 eq. (16): the bound multipliers stay within this factor of μ/s.
const KAPPA_SIGMA: f64 = 1e10;

/// The primal-dual point of the scaled, slack-reformulated problem, the
/// problem's values at it and the barrier problem it belongs to.
#[derive(Clone)]
pub(crate) struct Iterate {
    /// Primal variables: the free x, then the slacks.
    pub v: Vec<f64>,
    /// Constraint multipliers.
    pub y: Vec<f64>,
    /// Multipliers of the lower bounds of `v` (0 where infinite).
    pub zl: Vec<f64>,
    /// Multipliers of the upper bounds of `v` (0 where infinite).
    pub zu: Vec<f64>,
    /// f, ∇f, c and the Jacobian's values at `v`.
    pub f: f64,
    pub grad: Vec<f64>,
    pub c: Vec<f64>,
    pub jac: Vec<f64>,
    /// `Jᵀy` and `∇L = ∇f + Jᵀy − z_l + z_u`, set by [`Iterate::residuals`].
    pub jty: Vec<f64>,
    pub dual_res: Vec<f64>,
    /// Barrier parameter μ and fraction-to-the-boundary parameter τ.
    pub mu: f64,
    pub tau: f64,
}

impl Iterate {
    /// All zeros, sized for `prob`.
    pub(super) fn zeros(prob: &Problem) -> Iterate {
        let (nv, m) = (prob.nv, prob.m);
        Iterate {
            v: vec![0.0; nv],
            y: vec![0.0; m],
            zl: vec![0.0; nv],
            zu: vec![0.0; nv],
            f: 0.0,
            grad: vec![0.0; nv],
            c: vec![0.0; m],
            jac: vec![0.0; prob.jac.len()],
            jty: vec![0.0; nv],
            dual_res: vec![0.0; nv],
            mu: 0.0,
            tau: 0.0,
        }
    }

    /// Set `jty` and `dual_res` at the current point.
    pub(super) fn residuals(&mut self, prob: &Problem) {
        jt_mul(&prob.jac, &self.jac, &self.y, &mut self.jty);
        for i in 0..self.v.len() {
            self.dual_res[i] = self.grad[i] + self.jty[i] - self.zl[i] + self.zu[i];
        }
    }

    /// Move to the trial point, with step `alpha` for `y` and `alpha_z` for
    /// the bound multipliers along `dir` (W&B 2006 eq. (14)), evaluate ∇f and
    /// J there and apply the multiplier safeguard (eq. (16)). `false` if ∇f
    /// or J is not finite.
    pub(super) fn step_to(
        &mut self,
        prob: &Problem,
        trial: &Trial,
        dir: &Direction,
        alpha: f64,
        alpha_z: f64,
    ) -> bool {
        self.v.copy_from_slice(&trial.v);
        self.c.copy_from_slice(&trial.c);
        self.f = trial.f;
        for i in 0..self.y.len() {
            self.y[i] += alpha * dir.dy[i];
        }
        for i in 0..self.v.len() {
            self.zl[i] += alpha_z * dir.dzl[i];
            self.zu[i] += alpha_z * dir.dzu[i];
        }
        prob.eval_grad(&self.v, &mut self.grad);
        prob.eval_jac(&self.v, &mut self.jac);
        if !all_finite(&self.grad) || !all_finite(&self.jac) {
            return false;
        }
        let mu = self.mu;
        for i in 0..self.v.len() {
            if prob.lo[i].is_finite() {
                let s = self.v[i] - prob.lo[i];
                self.zl[i] = self.zl[i]
                    .min(KAPPA_SIGMA * mu / s)
                    .max(mu / (KAPPA_SIGMA * s));
            }
            if prob.hi[i].is_finite() {
                let s = prob.hi[i] - self.v[i];
                self.zu[i] = self.zu[i]
                    .min(KAPPA_SIGMA * mu / s)
                    .max(mu / (KAPPA_SIGMA * s));
            }
        }
        true
    }

    /// Go back to the point `saved` and its values; μ, τ and the residuals
    /// stay (the caller drops a saved point when μ changes, and the
    /// residuals are recomputed at the next iteration).
    pub(super) fn revert_to(&mut self, saved: Iterate) {
        self.v = saved.v;
        self.y = saved.y;
        self.zl = saved.zl;
        self.zu = saved.zu;
        self.c = saved.c;
        self.f = saved.f;
        self.grad = saved.grad;
        self.jac = saved.jac;
    }

    /// `(Σ s_i z_i, min_i s_i z_i, N)` over every finite bound.
    pub(super) fn complementarity(&self, prob: &Problem) -> (f64, f64, usize) {
        let (lo, hi, v, zl, zu) = (&prob.lo, &prob.hi, &self.v, &self.zl, &self.zu);
        let (mut sum, mut mn, mut cnt) = (0.0, f64::INFINITY, 0usize);
        for i in 0..v.len() {
            if lo[i].is_finite() {
                let p = (v[i] - lo[i]) * zl[i];
                sum += p;
                mn = mn.min(p);
                cnt += 1;
            }
            if hi[i].is_finite() {
                let p = (hi[i] - v[i]) * zu[i];
                sum += p;
                mn = mn.min(p);
                cnt += 1;
            }
        }
        (sum, mn, cnt)
    }
}

/// Barrier function φ_μ (W&B 2006 eq. (3b)) plus Ipopt's κ_d damping.
pub(crate) fn barrier(lo: &[f64], hi: &[f64], v: &[f64], f: f64, mu: f64) -> f64 {
    let mut phi = f;
    for i in 0..v.len() {
        let (hl, hu) = (lo[i].is_finite(), hi[i].is_finite());
        if hl {
            let s = v[i] - lo[i];
            if s <= 0.0 {
                return f64::INFINITY;
            }
            phi -= mu * s.ln();
            if !hu {
                phi += KAPPA_D * mu * s;
            }
        }
        if hu {
            let s = hi[i] - v[i];
            if s <= 0.0 {
                return f64::INFINITY;
            }
            phi -= mu * s.ln();
            if !hl {
                phi += KAPPA_D * mu * s;
            }
        }
    }
    phi
}
