//! Feasibility restoration phase (W&B 2006 §3.3).
//!
//! The restoration problem
//!
//! ```text
//!   min  ρ Σ (p_i + n_i) + ζ/2 ‖D_R (v − v_R)‖²
//!   s.t. c(v) − p + n = 0,   v_l <= v <= v_u,   p, n >= 0
//! ```
//!
//! (ρ = 1000, ζ = √μ, D_R = diag(min(1, 1/|v_R,i|)), eq. (31)) is itself an
//! [`Nlp`] ([`RestorationNlp`]) over the slack-reformulated, scaled original
//! variables `v = (x, s)`, solved by the same interior-point method with the
//! closed-form initial `p`, `n` of eq. (33). It returns as soon as the
//! original problem's constraint violation has dropped to `θ <= 0.9 θ_R` at a
//! point acceptable to the original filter.

use std::cell::RefCell;

use crate::filter::Filter;
use crate::ipm::{self, Context, Iterate, Limits, WarmStart};
use crate::options::{MuStrategy, Options};
use crate::problem::Nlp;
use crate::reformulation::Problem;
use crate::status::{Stats, Status};

const RHO: f64 = 1000.0;
const KAPPA_RESTO: f64 = 0.9;

/// The restoration NLP around a reformulated original problem.
pub(crate) struct RestorationNlp<'a, 'b> {
    prob: &'b Problem<'a>,
    nv: usize,
    m: usize,
    v_ref: Vec<f64>,
    dr2: Vec<f64>,
    zeta: f64,
    x0: Vec<f64>,
    buf: RefCell<Vec<f64>>,
}

impl Nlp for RestorationNlp<'_, '_> {
    fn num_variables(&self) -> usize {
        self.nv + 2 * self.m
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l[..self.nv].copy_from_slice(&self.prob.lo);
        x_u[..self.nv].copy_from_slice(&self.prob.hi);
        x_l[self.nv..].iter_mut().for_each(|v| *v = 0.0);
        x_u[self.nv..].iter_mut().for_each(|v| *v = f64::INFINITY);
        g_l.iter_mut().for_each(|v| *v = 0.0);
        g_u.iter_mut().for_each(|v| *v = 0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&self, x: &[f64]) -> f64 {
        let nv = self.nv;
        let pn: f64 = x[nv..].iter().sum();
        let mut prox = 0.0;
        for i in 0..nv {
            let d = x[i] - self.v_ref[i];
            prox += self.dr2[i] * d * d;
        }
        RHO * pn + 0.5 * self.zeta * prox
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        let nv = self.nv;
        for i in 0..nv {
            grad[i] = self.zeta * self.dr2[i] * (x[i] - self.v_ref[i]);
        }
        grad[nv..].iter_mut().for_each(|g| *g = RHO);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let (nv, m) = (self.nv, self.m);
        self.prob.eval_c(&x[..nv], g);
        for i in 0..m {
            g[i] += -x[nv + i] + x[nv + m + i];
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let (nv, m) = (self.nv, self.m);
        let mut s = self.prob.jac.clone();
        s.extend((0..m).map(|i| (i, nv + i)));
        s.extend((0..m).map(|i| (i, nv + m + i)));
        s
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        let nj = self.prob.jac.len();
        self.prob.eval_jac(&x[..self.nv], &mut values[..nj]);
        let m = self.m;
        values[nj..nj + m].iter_mut().for_each(|v| *v = -1.0);
        values[nj + m..].iter_mut().for_each(|v| *v = 1.0);
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let mut s = self.prob.hess.clone();
        s.extend((0..self.nv).map(|i| (i, i)));
        s
    }
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        let nh = self.prob.hess.len();
        {
            let mut b = self.buf.borrow_mut();
            b.resize(nh, 0.0);
            self.prob.eval_hess(&x[..self.nv], 0.0, lambda, &mut b);
            values[..nh].copy_from_slice(&b);
        }
        for i in 0..self.nv {
            values[nh + i] = obj_factor * self.zeta * self.dr2[i];
        }
    }
}

pub(crate) enum RestoOutcome {
    Success {
        v: Vec<f64>,
        z_l: Vec<f64>,
        z_u: Vec<f64>,
        reset_filter: bool,
    },
    Failed(Status),
}

/// Run the restoration phase from the current (interior) iterate `it` of the
/// original problem, whose filter is `filter`, within `limits`.
pub(crate) fn restore(
    prob: &Problem,
    it: &Iterate,
    filter: &Filter,
    opts: &Options,
    limits: Limits,
    stats: &mut Stats,
) -> RestoOutcome {
    let (v, zl, zu, mu) = (&it.v[..], &it.zl[..], &it.zu[..], it.mu);
    let (nv, m) = (prob.nv, prob.m);
    let mut c = vec![0.0; m];
    prob.eval_c(v, &mut c);
    let theta_r: f64 = c.iter().map(|x| x.abs()).sum();
    let c_inf = c.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mu_r = mu.max(c_inf);
    // W&B 2006 eq. (33): closed-form p, n for the given v
    let mut x0 = Vec::with_capacity(nv + 2 * m);
    x0.extend_from_slice(v);
    let mut p = vec![0.0; m];
    let mut n = vec![0.0; m];
    for i in 0..m {
        let a = (mu_r - RHO * c[i]) / (2.0 * RHO);
        n[i] = a + (a * a + mu_r * c[i] / (2.0 * RHO)).sqrt();
        n[i] = n[i].max(1e-14 * mu_r.max(1.0));
        p[i] = (c[i] + n[i]).max(1e-14 * mu_r.max(1.0));
    }
    x0.extend_from_slice(&p);
    x0.extend_from_slice(&n);
    let mut z_l = Vec::with_capacity(nv + 2 * m);
    let mut z_u = vec![0.0; nv + 2 * m];
    for i in 0..nv {
        z_l.push(zl[i].min(RHO));
        z_u[i] = zu[i].min(RHO);
    }
    z_l.extend(p.iter().map(|&pi| mu_r / pi));
    z_l.extend(n.iter().map(|&ni| mu_r / ni));
    let dr2: Vec<f64> = v
        .iter()
        .map(|&r| {
            let d = if r.abs() > 1.0 { 1.0 / r.abs() } else { 1.0 };
            d * d
        })
        .collect();
    let rnlp = RestorationNlp {
        prob,
        nv,
        m,
        v_ref: v.to_vec(),
        dr2,
        zeta: mu.sqrt(),
        x0: x0.clone(),
        buf: RefCell::new(Vec::new()),
    };
    let mut inner_opts = opts.clone();
    inner_opts.nlp_scaling_max_gradient = None;
    inner_opts.mu_strategy = MuStrategy::Monotone;
    inner_opts.watchdog_shortened_iter_trigger = 0;
    inner_opts.pinned_step_damping = false;
    inner_opts.mu_init = mu_r;

    let mut cbuf = vec![0.0; m];
    // the phase ends at a point less infeasible by κ_resto that the
    // original filter accepts
    let mut exit_test = |x: &[f64]| -> bool {
        let vv = &x[..nv];
        prob.eval_c(vv, &mut cbuf);
        let theta: f64 = cbuf.iter().map(|x| x.abs()).sum();
        if !theta.is_finite() || theta > KAPPA_RESTO * theta_r {
            return false;
        }
        let f = prob.eval_f(vv);
        let phi = ipm::barrier(&prob.lo, &prob.hi, vv, f, mu);
        filter.acceptable(theta, phi)
    };
    let ctx = Context {
        limits,
        restoration: true,
        warm: Some(WarmStart {
            x: x0,
            z_l,
            z_u,
            y: vec![0.0; m],
        }),
        mu_init: mu_r,
        exit_test: Some(&mut exit_test),
    };
    let out = ipm::run(&rnlp, &inner_opts, ctx);
    let out = match out {
        Ok(o) => o,
        Err(_) => return RestoOutcome::Failed(Status::NumericalFailure),
    };
    stats.restoration_iterations += out.stats.iterations;
    stats.factorizations += out.stats.factorizations;
    stats.inertia_corrections += out.stats.inertia_corrections;
    stats.second_order_corrections += out.stats.second_order_corrections;
    stats.linear_solver_time += out.stats.linear_solver_time;
    let vnew = out.x[..nv].to_vec();
    if out.exit_test_passed {
        return RestoOutcome::Success {
            v: vnew,
            z_l: out.z_l[..nv].to_vec(),
            z_u: out.z_u[..nv].to_vec(),
            reset_filter: false,
        };
    }
    // Restoration stopped without reaching an acceptable point.
    let mut cn = vec![0.0; m];
    prob.eval_c(&vnew, &mut cn);
    let mut viol: f64 = 0.0;
    for i in 0..m {
        viol = viol.max(cn[i].abs() / prob.row_scale[i]);
    }
    let theta_new: f64 = cn.iter().map(|x| x.abs()).sum();
    match out.status {
        Status::Converged | Status::Acceptable => {
            if viol <= opts.constr_viol_tol.min(1e-2 * theta_r.max(opts.tol)) {
                // Feasible but not filter-acceptable: resume with a fresh filter.
                RestoOutcome::Success {
                    v: vnew,
                    z_l: out.z_l[..nv].to_vec(),
                    z_u: out.z_u[..nv].to_vec(),
                    reset_filter: true,
                }
            } else {
                // Stationary point of the infeasibility that is not feasible.
                RestoOutcome::Failed(Status::LocallyInfeasible)
            }
        }
        Status::NumericalFailure | Status::LocallyInfeasible => {
            if theta_new > KAPPA_RESTO * theta_r {
                RestoOutcome::Failed(Status::LocallyInfeasible)
            } else {
                RestoOutcome::Failed(Status::NumericalFailure)
            }
        }
        s => RestoOutcome::Failed(s),
    }
}
