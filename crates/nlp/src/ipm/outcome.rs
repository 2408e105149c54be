//! The result of a solve in user space.

use crate::options::Options;
use crate::reformulation::Problem;
use crate::status::{Stats, Status};

use super::termination::Errors;
use super::Solver;

pub(crate) struct Outcome {
    pub status: Status,
    /// user-space x (not yet projected onto the bounds)
    pub x: Vec<f64>,
    pub z_l: Vec<f64>,
    pub z_u: Vec<f64>,
    pub lambda: Vec<f64>,
    pub scaled_error: f64,
    pub complementarity: f64,
    pub stats: Stats,
    /// Whether the restoration phase's exit test stopped the solve.
    pub exit_test_passed: bool,
}

impl Solver<'_, '_> {
    /// The outcome at the final iterate, whose errors are `errs`: the
    /// multipliers unscaled and mapped back to the user's variables.
    pub(super) fn finish(self, status: Status, errs: &Errors) -> Outcome {
        let (prob, it) = (&self.prob, &self.it);
        let (lo, hi) = (&prob.lo, &prob.hi);
        let mut stats = self.stats;
        stats.iterations = self.iter;
        stats.factorizations += self.newton.kkt.factorizations;
        stats.inertia_corrections += self.newton.kkt.inertia_corrections;
        stats.linear_solver_time += self.newton.kkt.time;
        let df = prob.obj_scale;
        let mut x = vec![0.0; prob.n_user];
        prob.user_x(&it.v, &mut x);
        let mut z_l = vec![0.0; prob.n_user];
        let mut z_u = vec![0.0; prob.n_user];
        for (k, &i) in prob.free.iter().enumerate() {
            z_l[i] = it.zl[k] / df;
            z_u[i] = it.zu[k] / df;
        }
        let lambda: Vec<f64> = (0..prob.m)
            .map(|i| it.y[i] * prob.row_scale[i] / df)
            .collect();
        let mut comp: f64 = 0.0;
        for i in 0..prob.nv {
            if lo[i].is_finite() {
                comp = comp.max(((it.v[i] - lo[i]) * it.zl[i]).abs());
            }
            if hi[i].is_finite() {
                comp = comp.max(((hi[i] - it.v[i]) * it.zu[i]).abs());
            }
        }
        Outcome {
            status,
            x,
            z_l,
            z_u,
            lambda,
            scaled_error: errs.e0,
            complementarity: comp / df,
            stats,
            exit_test_passed: self.termination.exit_test_passed,
        }
    }
}

/// Every variable is fixed and there are no inequality rows: nothing to
/// optimise, only feasibility to report.
pub(super) fn all_fixed(prob: &Problem, opts: &Options) -> Outcome {
    let m = prob.m;
    let mut c = vec![0.0; m];
    prob.eval_c(&[], &mut c);
    let viol = (0..m).fold(0.0f64, |a, i| a.max(c[i].abs() / prob.row_scale[i]));
    let status = if viol <= opts.constr_viol_tol {
        Status::Converged
    } else {
        Status::LocallyInfeasible
    };
    Outcome {
        status,
        x: prob.x0_user.clone(),
        z_l: vec![0.0; prob.n_user],
        z_u: vec![0.0; prob.n_user],
        lambda: vec![0.0; m],
        scaled_error: if viol.is_finite() {
            viol
        } else {
            f64::INFINITY
        },
        complementarity: 0.0,
        stats: Stats::default(),
        exit_test_passed: false,
    }
}
