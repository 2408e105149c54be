//! The verbose iteration table ([`crate::Options::verbose`]), Ipopt-like, on
//! stderr: restoration iterations are prefixed `r`, a second-order
//! correction is marked `s`, a watchdog step `w`.

use super::termination::Errors;
use super::Solver;

/// The last accepted step, as the table shows it in the next row.
#[derive(Default)]
pub(super) struct LastStep {
    /// `‖d_v‖∞` of the last direction.
    pub dnorm: f64,
    /// Primal and dual step lengths.
    pub alpha: f64,
    pub alpha_z: f64,
    /// Backtracks of its line search.
    pub ls: usize,
    /// A second-order correction or a watchdog step.
    pub soc: bool,
    pub watchdog: bool,
}

impl Solver<'_, '_> {
    /// One row of the table (and the header every 10 rows) when verbose.
    pub(super) fn log_iteration(&self, errs: &Errors) {
        if !self.opts.verbose {
            return;
        }
        let prefix = if self.is_resto { "r" } else { "" };
        if self.iter.is_multiple_of(10) {
            eprintln!(
                "{}iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls",
                if self.is_resto { " " } else { "" }
            );
        }
        let delta_w = self.newton.kkt.delta_w;
        let lg_rg = if delta_w > 0.0 {
            format!("{:5.1}", delta_w.log10())
        } else {
            "    -".to_string()
        };
        let last = &self.last;
        eprintln!(
            "{}{:4} {:14.7e} {:8.2e} {:8.2e} {:5.1} {:8.2e} {} {:8.2e} {:8.2e} {:3}{}{}",
            prefix,
            self.iter,
            self.it.f / self.prob.obj_scale,
            errs.c_inf,
            errs.dual_inf,
            self.it.mu.log10(),
            last.dnorm,
            lg_rg,
            last.alpha_z,
            last.alpha,
            last.ls,
            if last.soc { "s" } else { "" },
            if last.watchdog { "w" } else { "" }
        );
    }
}
