//! The search direction (W&B 2006 Algorithm A, step A-4): the Newton step of
//! the barrier problem from the augmented system (eq. (13)) with inertia
//! correction and refinement ([`KktSystem`]), the bound-multiplier steps
//! (eq. (11)) and the fraction-to-the-boundary step lengths (eq. (15)).

use crate::kkt::KktSystem;
use crate::reformulation::Problem;

use super::iterate::KAPPA_D;
use super::vector::{all_finite, norm_inf};
use super::Solver;

/// A primal-dual search direction and its largest step lengths.
#[derive(Clone)]
pub(super) struct Direction {
    /// Steps of the primal variables, the constraint multipliers and the
    /// bound multipliers.
    pub dv: Vec<f64>,
    pub dy: Vec<f64>,
    pub dzl: Vec<f64>,
    pub dzu: Vec<f64>,
    /// Fraction to the boundary: the largest primal step `α_max` (also the
    /// first trial of the line search) and the dual step `α_z`.
    pub alpha_max: f64,
    pub alpha_z: f64,
}

impl Direction {
    pub fn zeros(nv: usize, m: usize) -> Direction {
        Direction {
            dv: vec![0.0; nv],
            dy: vec![0.0; m],
            dzl: vec![0.0; nv],
            dzu: vec![0.0; nv],
            alpha_max: 0.0,
            alpha_z: 0.0,
        }
    }
}

/// The Newton system: the KKT matrix's factorization and its work vectors.
pub(super) struct Newton {
    pub kkt: KktSystem,
    /// Lagrangian Hessian values at the iterate.
    hess: Vec<f64>,
    /// The primal diagonal `Σ` (plus the proximal damping).
    sigma: Vec<f64>,
    /// Right-hand side and solution of the KKT system, `(x, s | y)`.
    pub rhs: Vec<f64>,
    /// `∇φ_μ` at the iterate, the primal part of the right-hand side.
    pub grad_phi: Vec<f64>,
}

impl Newton {
    pub fn new(kkt: KktSystem, prob: &Problem) -> Newton {
        let (nv, m) = (prob.nv, prob.m);
        Newton {
            kkt,
            hess: vec![0.0; prob.hess.len()],
            sigma: vec![0.0; nv],
            rhs: vec![0.0; nv + m],
            grad_phi: vec![0.0; nv],
        }
    }
}

impl Solver<'_, '_> {
    /// Factorize the Newton matrix `[W + Σ + δ_p I, Jᵀ; J, 0]` at the
    /// iterate, with inertia correction; `false` if that fails. It does not
    /// depend on μ, so the μ oracles can solve with it.
    pub(super) fn factorize_newton_matrix(&mut self) -> bool {
        let (prob, it, newton) = (&self.prob, &self.it, &mut self.newton);
        let (lo, hi) = (&prob.lo, &prob.hi);
        let delta_p = self.damping.delta_p;
        prob.eval_hess(&it.v, 1.0, &it.y, &mut newton.hess);
        for i in 0..prob.nv {
            let mut sg = 0.0;
            if lo[i].is_finite() {
                sg += it.zl[i] / (it.v[i] - lo[i]);
            }
            if hi[i].is_finite() {
                sg += it.zu[i] / (hi[i] - it.v[i]);
            }
            newton.sigma[i] = sg + delta_p;
        }
        if delta_p > 0.0 {
            self.stats.damped_iterations += 1;
        }
        newton
            .kkt
            .factorize(Some(&newton.hess), &newton.sigma, &it.jac)
    }

    /// The search direction for the current μ (eq. (13), (11)) and its step
    /// lengths, given whether the Newton matrix is `factorized`; `false` if
    /// there is none (not factorized, or a non-finite solve).
    pub(super) fn search_direction(&mut self, factorized: bool) -> bool {
        let (prob, it, newton) = (&self.prob, &self.it, &mut self.newton);
        let (lo, hi, nv, m) = (&prob.lo, &prob.hi, prob.nv, prob.m);
        let mu = it.mu;
        for i in 0..nv {
            let mut gp = it.grad[i];
            let (hl, hu) = (lo[i].is_finite(), hi[i].is_finite());
            if hl {
                gp -= mu / (it.v[i] - lo[i]);
                if !hu {
                    gp += KAPPA_D * mu;
                }
            }
            if hu {
                gp += mu / (hi[i] - it.v[i]);
                if !hl {
                    gp -= KAPPA_D * mu;
                }
            }
            newton.grad_phi[i] = gp;
        }
        if !factorized {
            return false;
        }
        let rhs = &mut newton.rhs;
        for i in 0..nv {
            rhs[i] = -(newton.grad_phi[i] + it.jty[i]);
        }
        for i in 0..m {
            rhs[nv + i] = -it.c[i];
        }
        newton.kkt.solve(rhs);
        if !all_finite(rhs) {
            return false;
        }
        let dir = &mut self.dir;
        dir.dv.copy_from_slice(&rhs[..nv]);
        dir.dy.copy_from_slice(&rhs[nv..]);
        // W&B 2006 eq. (11)
        for i in 0..nv {
            dir.dzl[i] = 0.0;
            dir.dzu[i] = 0.0;
            if lo[i].is_finite() {
                let s = it.v[i] - lo[i];
                dir.dzl[i] = mu / s - it.zl[i] - it.zl[i] / s * dir.dv[i];
            }
            if hi[i].is_finite() {
                let s = hi[i] - it.v[i];
                dir.dzu[i] = mu / s - it.zu[i] + it.zu[i] / s * dir.dv[i];
            }
        }
        dir.alpha_max = ftb_primal(lo, hi, &it.v, &dir.dv, it.tau);
        dir.alpha_z =
            ftb_dual(lo, &it.zl, &dir.dzl, it.tau).min(ftb_dual(hi, &it.zu, &dir.dzu, it.tau));
        self.last.dnorm = norm_inf(&dir.dv);
        true
    }
}

/// Fraction-to-the-boundary rule for the primal variables (W&B 2006 eq. (15a)).
pub(super) fn ftb_primal(lo: &[f64], hi: &[f64], v: &[f64], dv: &[f64], tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for i in 0..v.len() {
        if dv[i] < 0.0 && lo[i].is_finite() {
            a = a.min(-tau * (v[i] - lo[i]) / dv[i]);
        } else if dv[i] > 0.0 && hi[i].is_finite() {
            a = a.min(tau * (hi[i] - v[i]) / dv[i]);
        }
    }
    a
}

/// Fraction-to-the-boundary rule for the bound multipliers (W&B 2006 eq. (15b)).
pub(super) fn ftb_dual(bnd: &[f64], z: &[f64], dz: &[f64], tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for i in 0..z.len() {
        if bnd[i].is_finite() && dz[i] < 0.0 {
            a = a.min(-tau * z[i] / dz[i]);
        }
    }
    a
}
