//! The filter line search (W&B 2006 §2.3–2.4, Algorithm A steps A-5 to
//! backtracking from `α_max` with the filter and sufficient-decrease
//! tests, second-order corrections ([`super::soc`]), the watchdog
//! ([`super::watchdog`]), tiny steps, Ipopt's filter reset and the proximal
//! damping's update ([`super::damping`]).

use crate::filter::Filter;
use crate::reformulation::Problem;
use crate::status::Status;

use super::iterate::barrier;
use super::termination::Errors;
use super::vector::{all_finite, norm_1};
use super::watchdog::WatchdogTrial;
use super::Solver;

/// W&B 2006 §2.3 constants (Ipopt defaults): the switching condition
/// (eq. (19)) …
const DELTA: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
/// … the Armijo condition (eq. (20)) …
const ETA_PHI: f64 = 1e-8;
/// … the filter's margins (eq. (18)) …
pub(super) const GAMMA_THETA: f64 = 1e-5;
pub(super) const GAMMA_PHI: f64 = 1e-8;
/// … and the smallest step (eq. (23)).
const GAMMA_ALPHA: f64 = 0.05;
/// Ipopt's `filter_reset_trigger`.
const FILTER_RESET_TRIGGER: usize = 5;
/// Ipopt's `max_filter_resets`.
const MAX_FILTER_RESETS: usize = 5;
/// Backtracks (α ≤ α_max / 2⁸) from which a filter-limited step counts
/// towards a filter reset. Ipopt counts every filter-limited step; here
/// that reset the filter in ordinary short-step phases too (fig. 14's level
/// start took 1,500 more iterations).
const PINNED_BACKTRACKS: usize = 8;

/// A trial point `v + α d` and the problem's values there.
pub(crate) struct Trial {
    pub v: Vec<f64>,
    pub c: Vec<f64>,
    pub f: f64,
}

impl Trial {
    fn zeros(nv: usize, m: usize) -> Trial {
        Trial {
            v: vec![0.0; nv],
            c: vec![0.0; m],
            f: 0.0,
        }
    }

    /// Move to `v + alpha dv` and evaluate f and c; `false` if either is
    /// not finite.
    pub fn at(&mut self, prob: &Problem, v: &[f64], dv: &[f64], alpha: f64) -> bool {
        for i in 0..v.len() {
            self.v[i] = v[i] + alpha * dv[i];
        }
        self.f = prob.eval_f(&self.v);
        prob.eval_c(&self.v, &mut self.c);
        self.f.is_finite() && all_finite(&self.c)
    }

    /// `(θ, φ_μ)` at the point.
    pub fn theta_phi(&self, prob: &Problem, mu: f64) -> (f64, f64) {
        (
            norm_1(&self.c),
            barrier(&prob.lo, &prob.hi, &self.v, self.f, mu),
        )
    }
}

/// The point a line search starts from, as the filter tests see it:
/// `θ = ‖c‖₁`, the barrier value `φ_μ` and its directional derivative
/// `∇φ_μᵀ d`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reference {
    pub theta: f64,
    pub phi: f64,
    pub dphi: f64,
}

/// Acceptance test of W&B 2006 for a trial point
/// `(θ_t, φ_t)` at step `a` from `r`: `None` if rejected, else
/// `Some(augment)`, where `augment` says the filter must grow (A-7: the step
/// was not both switching, eq. (19), and Armijo, eq. (20)). `by_filter`
/// records whether a rejection came from the filter itself.
pub(super) fn acceptance(
    filter: &Filter,
    r: &Reference,
    theta_min: f64,
    (theta_t, phi_t): (f64, f64),
    a: f64,
    by_filter: &mut bool,
) -> Option<bool> {
    if !filter.acceptable(theta_t, phi_t) {
        *by_filter = true;
        return None;
    }
    let eps_phi = 10.0 * f64::EPSILON * r.phi.abs();
    // switching condition, eq. (19)
    let switching = r.dphi < 0.0 && a * (-r.dphi).powf(S_PHI) > DELTA * r.theta.powf(S_THETA);
    // Armijo condition, eq. (20)
    let armijo = phi_t - r.phi - ETA_PHI * a * r.dphi <= eps_phi;
    let ok = if r.theta <= theta_min && switching {
        armijo
    } else {
        // sufficient reduction of θ or φ, eq. (18)
        theta_t <= (1.0 - GAMMA_THETA) * r.theta || phi_t - (r.phi - GAMMA_PHI * r.theta) <= eps_phi
    };
    if !ok {
        *by_filter = false;
    }
    ok.then_some(!(switching && armijo))
}

/// The smallest step before the restoration phase, W&B 2006 eq. (23).
fn alpha_min(r: &Reference, theta_min: f64) -> f64 {
    let (theta, dphi) = (r.theta, r.dphi);
    GAMMA_ALPHA
        * if dphi < 0.0 {
            if theta <= theta_min {
                GAMMA_THETA
                    .min(GAMMA_PHI * theta / -dphi)
                    .min(DELTA * theta.powf(S_THETA) / (-dphi).powf(S_PHI))
            } else {
                GAMMA_THETA.min(GAMMA_PHI * theta / -dphi)
            }
        } else {
            GAMMA_THETA
        }
}

/// An accepted step to the trial point.
pub(super) struct Step {
    /// Step length of the primal variables and `y`, and of the bound
    /// multipliers.
    pub alpha: f64,
    pub alpha_z: f64,
    /// Halvings of the step before it was accepted.
    pub backtracks: usize,
    /// Whether a second-order correction or the watchdog made it.
    pub soc: bool,
    pub watchdog: bool,
}

/// What the line search decided.
pub(super) enum Verdict {
    /// Take the trial point.
    Accept(Step),
    /// No acceptable step: the restoration phase.
    Restore,
    /// A tiny step at the smallest μ: the solve ends.
    Stop(Status),
}

/// The line search's work vectors and what it carries between iterations.
pub(super) struct LineSearch {
    /// The trial point, and the second-order correction's.
    pub trial: Trial,
    pub soc: Trial,
    /// The second-order correction's right-hand side `c_soc`.
    pub c_soc_rhs: Vec<f64>,
    /// Tiny steps in a row.
    tiny_count: usize,
    /// Pinned, filter-limited line searches in a row, and the filter resets
    /// they caused.
    filter_rejections_in_a_row: usize,
    filter_resets: usize,
}

impl LineSearch {
    pub fn new(prob: &Problem) -> LineSearch {
        let (nv, m) = (prob.nv, prob.m);
        LineSearch {
            trial: Trial::zeros(nv, m),
            soc: Trial::zeros(nv, m),
            c_soc_rhs: vec![0.0; m],
            tiny_count: 0,
            filter_rejections_in_a_row: 0,
            filter_resets: 0,
        }
    }
}

impl Solver<'_, '_> {
    /// A-5 … A-7: a step along the direction acceptable to the filter, the
    /// watchdog's tentative step, or a tiny step; the filter is augmented
    /// as A-7 asks.
    pub(super) fn line_search(&mut self, errs: &Errors) -> Verdict {
        if self.is_tiny_step(errs) {
            return self.tiny_step(errs);
        }
        self.line_search.tiny_count = 0;
        let (prob, it) = (&self.prob, &self.it);
        let mut reference = Reference {
            theta: norm_1(&it.c),
            phi: barrier(&prob.lo, &prob.hi, &it.v, it.f, it.mu),
            dphi: self
                .newton
                .grad_phi
                .iter()
                .zip(&self.dir.dv)
                .map(|(a, b)| a * b)
                .sum(),
        };
        // whether the last rejected trial was rejected by the filter
        // (rather than by eq. (18)/(20))
        let mut by_filter = false;
        let (mut alpha, mut backtracks, mut soc_allowed) = (self.dir.alpha_max, 0, true);
        match self.watchdog_trial(&mut reference, &mut by_filter) {
            WatchdogTrial::Inactive => {}
            WatchdogTrial::Taken { augment } => {
                let step = Step {
                    alpha,
                    alpha_z: self.dir.alpha_z,
                    backtracks,
                    soc: false,
                    watchdog: true,
                };
                return self.accept_with_filter(step, augment, &reference);
            }
            WatchdogTrial::Reverted => {
                // the stored direction, backtracking from half its step;
                // the factorization no longer matches it, so no
                // second-order correction
                alpha = 0.5 * self.dir.alpha_max;
                backtracks = 1;
                soc_allowed = false;
            }
        }
        let Some((step, augment)) =
            self.backtrack(&reference, alpha, backtracks, soc_allowed, &mut by_filter)
        else {
            return Verdict::Restore;
        };
        // the watchdog's trigger: steps cut below α_max in a row
        if step.backtracks == 0 {
            self.watchdog.shortened_in_a_row = 0;
        } else {
            self.watchdog.shortened_in_a_row += 1;
        }
        self.damping.after_line_search(step.backtracks);
        self.filter_reset(step.backtracks, by_filter);
        self.accept_with_filter(step, augment, &reference)
    }

    /// move to the accepted trial point; `false` if ∇f or J is not
    /// finite there.
    pub(super) fn accept(&mut self, step: &Step) -> bool {
        let trial = &self.line_search.trial;
        if !self
            .it
            .step_to(&self.prob, trial, &self.dir, step.alpha, step.alpha_z)
        {
            return false;
        }
        self.last.alpha = step.alpha;
        self.last.alpha_z = step.alpha_z;
        self.last.ls = step.backtracks;
        self.last.soc = step.soc;
        self.last.watchdog = step.watchdog;
        true
    }

    /// augment the filter with the reference point if the step asks
    /// for it, and accept the step.
    fn accept_with_filter(&mut self, step: Step, augment: bool, r: &Reference) -> Verdict {
        if augment {
            self.filter.augment(r.theta, r.phi, GAMMA_THETA, GAMMA_PHI);
        }
        Verdict::Accept(step)
    }

    /// Backtracking from `alpha` (after `backtracks` halvings) with
    /// second-order corrections of the first trial when `soc_allowed`: the
    /// accepted step and whether the filter must grow, or `None` below
    /// `α_min`.
    fn backtrack(
        &mut self,
        reference: &Reference,
        mut alpha: f64,
        mut backtracks: usize,
        soc_allowed: bool,
        by_filter: &mut bool,
    ) -> Option<(Step, bool)> {
        let alpha_min = alpha_min(reference, self.theta_min);
        let alpha_z = self.dir.alpha_z;
        loop {
            if alpha < alpha_min {
                return None;
            }
            let trial = &mut self.line_search.trial;
            if trial.at(&self.prob, &self.it.v, &self.dir.dv, alpha) {
                let theta_phi = trial.theta_phi(&self.prob, self.it.mu);
                let verdict = acceptance(
                    &self.filter,
                    reference,
                    self.theta_min,
                    theta_phi,
                    alpha,
                    by_filter,
                );
                let step = |alpha, soc| Step {
                    alpha,
                    alpha_z,
                    backtracks,
                    soc,
                    watchdog: false,
                };
                if let Some(augment) = verdict {
                    return Some((step(alpha, false), augment));
                }
                // W&B 2006: correct the first trial if θ grew
                if soc_allowed
                    && backtracks == 0
                    && theta_phi.0 >= reference.theta
                    && self.prob.m > 0
                {
                    if let Some((augment, a_soc)) =
                        self.second_order_correction(reference, alpha, by_filter)
                    {
                        self.stats.second_order_corrections += 1;
                        return Some((step(a_soc, true), augment));
                    }
                }
            }
            alpha *= 0.5;
            backtracks += 1;
        }
    }

    /// Ipopt's filter reset (`filter_reset_trigger` = 5, `max_filter_resets`
    /// = 5), narrowed to pinned iterates: when the filter, not the
    /// sufficient-decrease test, rejected the last trial and the step was
    /// cut at least [`PINNED_BACKTRACKS`] times, in 5 line searches in a
    /// row, the iterate is pinned against a staircase of old corners at
    /// lower φ and creeps along θ ≈ const (springy k = 16 starts crawled for
    /// hundreds of iterations at α ≈ 1e-4). Clearing the filter lets full
    /// steps through; the cap keeps its guarantee.
    fn filter_reset(&mut self, backtracks: usize, by_filter: bool) {
        let ls = &mut self.line_search;
        if by_filter && backtracks >= PINNED_BACKTRACKS {
            ls.filter_rejections_in_a_row += 1;
            if ls.filter_rejections_in_a_row >= FILTER_RESET_TRIGGER
                && ls.filter_resets < MAX_FILTER_RESETS
            {
                self.filter.reset();
                ls.filter_resets += 1;
                ls.filter_rejections_in_a_row = 0;
            }
        } else {
            ls.filter_rejections_in_a_row = 0;
        }
    }

    /// Ipopt's `tiny_step_tol`: every `|d_i| < 10 ε (1 + |v_i|)` at a nearly
    /// feasible point.
    fn is_tiny_step(&self, errs: &Errors) -> bool {
        let (v, dv) = (&self.it.v, &self.dir.dv);
        (0..v.len()).all(|i| dv[i].abs() / (1.0 + v[i].abs()) < 10.0 * f64::EPSILON)
            && errs.c_inf < 1e-4
    }

    /// A tiny step is taken in full and forces a μ decrease; the second in a
    /// row at the smallest μ ends the solve.
    fn tiny_step(&mut self, errs: &Errors) -> Verdict {
        self.line_search.tiny_count += 1;
        self.watchdog.shortened_in_a_row = 0;
        let mu_floor = self.mu_control.floor;
        if self.it.mu <= mu_floor * (1.0 + 1e-12) && self.line_search.tiny_count >= 2 {
            return Verdict::Stop(if errs.e0 <= self.opts.acceptable_tol {
                Status::Acceptable
            } else {
                Status::NumericalFailure
            });
        }
        self.mu_control.force_decrease = true;
        let alpha = self.dir.alpha_max;
        let trial = &mut self.line_search.trial;
        if trial.at(&self.prob, &self.it.v, &self.dir.dv, alpha) {
            Verdict::Accept(Step {
                alpha,
                alpha_z: self.dir.alpha_z,
                backtracks: 0,
                soc: false,
                watchdog: false,
            })
        } else {
            // non-finite values at the tiny step
            Verdict::Restore
        }
    }
}
