//! The barrier-parameter update (W&B 2006 Algorithm A, step A-3): the
//! monotone rule, and the adaptive strategy's free and fixed modes (Nocedal,
//! Wächter & Waltz 2009, Algorithm 2 with the KKT-error globalization).

use std::collections::VecDeque;

use crate::options::{MuOracle, MuStrategy, Options};

use super::iterate::Iterate;
use super::oracle::{loqo_mu, Oracle};
use super::termination::Errors;
use super::vector::norm_1;
use super::Solver;

/// W&B 2006 §2.1: μ is cut once the barrier problem is solved to `κ_ε μ` …
const KAPPA_EPS: f64 = 10.0;
/// … to `min(κ_μ μ, μ^θ_μ)` (eq. (7)).
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
/// `τ_min` of the fraction to the boundary, `τ = max(τ_min, 1 − μ)`.
pub(super) const TAU_MIN: f64 = 0.99;
/// Ipopt's `adaptive_mu_kkterror_red_fact`: the KKT error that counts as
/// progress in the free mode of the adaptive μ (Nocedal, Wächter & Waltz
/// 2009, §4: "sufficient progress" against the last references).
const KKT_RED_FACT: f64 = 0.9999;
/// Ipopt's `adaptive_mu_kkterror_red_iters`: the number of references.
const KKT_RED_ITERS: usize = 4;
/// Ipopt's `adaptive_mu_monotone_init_factor`: the fixed mode starts at this
/// fraction of the average complementarity.
const MONOTONE_INIT_FACTOR: f64 = 0.8;

/// The barrier parameter's rule and its state.
pub(super) struct MuControl {
    /// [`MuStrategy::Adaptive`]'s state; `None` for the monotone rule.
    pub adaptive: Option<AdaptiveMu>,
    /// The monotone rule's floor (and the fixed mode's): `tol / 10`.
    pub floor: f64,
    /// Set by a tiny step: the next update cuts μ (monotone) or ends the
    /// free mode (adaptive).
    pub force_decrease: bool,
}

impl MuControl {
    pub fn new(opts: &Options, is_resto: bool) -> MuControl {
        // the restoration phase's inner solve is always monotone
        let adaptive =
            (opts.mu_strategy == MuStrategy::Adaptive && !is_resto).then(|| AdaptiveMu {
                free: true,
                refs: VecDeque::with_capacity(KKT_RED_ITERS),
                mu_max: None,
                init_inf: None,
            });
        MuControl {
            adaptive,
            floor: opts.tol / 10.0,
            force_decrease: false,
        }
    }

    /// Leave the adaptive strategy's free mode (for the restoration phase).
    /// Returns whether it was in it.
    pub fn leave_free_mode(&mut self) -> bool {
        match self.adaptive.as_mut() {
            Some(am) if am.free => {
                am.free = false;
                true
            }
            _ => false,
        }
    }
}

/// State of [`MuStrategy::Adaptive`] (Nocedal, Wächter & Waltz 2009,
/// Algorithm 2 with the KKT-error globalization).
pub(super) struct AdaptiveMu {
    /// Free mode (μ from the oracle) or fixed mode (monotone rule).
    pub free: bool,
    /// KKT errors of the last accepted free-mode iterates, oldest first.
    refs: VecDeque<f64>,
    /// Upper bound on μ, set from the starting point's complementarity.
    pub mu_max: Option<f64>,
    /// Average dual and primal infeasibility (1-norms over their lengths)
    /// at the start, floored at 1: the scale of the μ safeguard.
    init_inf: Option<(f64, f64)>,
}

impl AdaptiveMu {
    /// Progress is sufficient while fewer than [`KKT_RED_ITERS`] references
    /// exist, or when the error is below [`KKT_RED_FACT`] times one of them.
    fn sufficient_progress(&self, kkt_error: f64) -> bool {
        self.refs.len() < KKT_RED_ITERS || self.refs.iter().any(|&r| kkt_error <= KKT_RED_FACT * r)
    }
    fn remember(&mut self, kkt_error: f64) {
        if self.refs.len() >= KKT_RED_ITERS {
            self.refs.pop_front();
        }
        self.refs.push_back(kkt_error);
    }
}

/// The primal-dual KKT error the adaptive μ measures progress with (Ipopt's
/// `quality_function_pd_system`, 2-norm-squared form): `‖∇L‖²/n + ‖c‖²/m +
/// ‖s∘z‖²/N`, each term averaged over its own length.
fn kkt_error(lo: &[f64], hi: &[f64], it: &Iterate) -> f64 {
    let (v, zl, zu, dual_res, c) = (&it.v, &it.zl, &it.zu, &it.dual_res, &it.c);
    let sq = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>();
    let per = |t: f64, n: usize| if n > 0 { t / n as f64 } else { 0.0 };
    let (mut comp, mut nb) = (0.0, 0usize);
    for i in 0..v.len() {
        if lo[i].is_finite() {
            comp += ((v[i] - lo[i]) * zl[i]).powi(2);
            nb += 1;
        }
        if hi[i].is_finite() {
            comp += ((hi[i] - v[i]) * zu[i]).powi(2);
            nb += 1;
        }
    }
    per(sq(dual_res), dual_res.len()) + per(sq(c), c.len()) + per(comp, nb)
}

impl Solver<'_, '_> {
    /// the barrier parameter (and τ) for this iteration. Returns the
    /// oracle to consult once the Newton matrix is factorized, when the
    /// adaptive free mode's μ comes from one that solves with it.
    pub(super) fn update_mu(&mut self, errs: &Errors) -> Option<Oracle> {
        let (monotone, oracle) = self.adaptive_mu(errs);
        if monotone {
            self.monotone_mu(errs.e_mu);
        }
        oracle
    }

    /// W&B 2006 Algorithm A step A-3, eq. (7): μ is cut while the barrier
    /// problem is solved to `κ_ε μ` (or a tiny step forces it), and each cut
    /// poses a new barrier problem (the filter is reset).
    fn monotone_mu(&mut self, e_mu: f64) {
        let floor = self.mu_control.floor;
        let it = &mut self.it;
        let mut e_mu = e_mu;
        while (e_mu <= KAPPA_EPS * it.mu || self.mu_control.force_decrease) && it.mu > floor {
            self.mu_control.force_decrease = false;
            it.mu = floor.max((KAPPA_MU * it.mu).min(it.mu.powf(THETA_MU)));
            it.tau = TAU_MIN.max(1.0 - it.mu);
            self.filter.reset();
            e_mu = Errors::at(&self.prob, it).e_mu;
        }
        self.mu_control.force_decrease = false;
    }

    /// The adaptive strategy: switch between the free and the fixed mode by
    /// the KKT error's progress, and in the free mode set τ and μ (LOQO) or
    /// ask for an oracle. Returns whether the monotone rule applies (not
    /// adaptive, the fixed mode, or no bounds at all) and the oracle.
    fn adaptive_mu(&mut self, errs: &Errors) -> (bool, Option<Oracle>) {
        let opts = self.opts;
        let (nv, m) = (self.prob.nv, self.prob.m);
        let Some(am) = self.mu_control.adaptive.as_mut() else {
            return (true, None);
        };
        let (sum, mn, cnt) = self.it.complementarity(&self.prob);
        if cnt == 0 {
            // no bounds: μ means nothing; the monotone rule drives it down
            self.mu_control.adaptive = None;
            return (true, None);
        }
        let it = &mut self.it;
        let avg_compl = sum / cnt as f64;
        let mu_max = *am
            .mu_max
            .get_or_insert((opts.mu_max_fact * avg_compl).max(opts.mu_min));
        let q = kkt_error(&self.prob.lo, &self.prob.hi, it);
        // Ipopt's `lower_mu_safeguard`: μ stays above a fraction of the
        // infeasibility left, relative to the start's
        let d_inf = norm_1(&it.dual_res) / nv.max(1) as f64;
        let p_inf = if m > 0 { norm_1(&it.c) / m as f64 } else { 0.0 };
        let (d0, p0) = *am.init_inf.get_or_insert((d_inf.max(1.0), p_inf.max(1.0)));
        // (Ipopt also caps it by the smallest KKT-error reference, a squared
        // norm, which makes it vanish near the end; not done here: the
        // safeguard is the infeasibility ratio only)
        let safeguard = opts.adaptive_mu_safeguard_factor * (d_inf / d0).max(p_inf / p0);
        let mu_floor = opts.mu_min.max(safeguard).min(mu_max);
        // a tiny step ends the free mode like a lack of progress
        let tiny = self.mu_control.force_decrease;
        let mut monotone = true;
        if am.free {
            if am.sufficient_progress(q) && !tiny {
                am.remember(q);
            } else {
                // NWW 2009 Algorithm 2: switch to the fixed mode
                am.free = false;
                self.stats.fixed_mu_switches += 1;
                it.mu = (MONOTONE_INIT_FACTOR * avg_compl).clamp(mu_floor, mu_max);
                it.tau = TAU_MIN.max(1.0 - it.mu);
                self.filter.reset();
                self.mu_control.force_decrease = false;
                monotone = false;
            }
        } else if am.sufficient_progress(q) && !tiny {
            am.free = true;
            am.remember(q);
        }
        let mut oracle = None;
        if am.free {
            monotone = false;
            it.tau = TAU_MIN.max(1.0 - errs.e0);
            match opts.mu_oracle {
                MuOracle::Loqo => {
                    it.mu = loqo_mu(avg_compl, mn).clamp(mu_floor, mu_max);
                }
                MuOracle::Probing | MuOracle::QualityFunction => {
                    oracle = Some(Oracle {
                        avg_compl,
                        mu_floor,
                    })
                }
            }
            // each free iteration poses a new barrier problem
            self.filter.reset();
        } else {
            self.stats.fixed_mu_iterations += 1;
        }
        (monotone, oracle)
    }
}

#[cfg(test)]
mod tests {
    use super::{kkt_error, AdaptiveMu, Iterate, KKT_RED_FACT, KKT_RED_ITERS};

    fn fresh() -> AdaptiveMu {
        AdaptiveMu {
            free: true,
            refs: Default::default(),
            mu_max: None,
            init_inf: None,
        }
    }

    #[test]
    fn progress_is_measured_against_the_last_four_references() {
        let mut a = fresh();
        // fewer than 4 references: any error is progress (Ipopt's rule)
        for e in [1.0, 2.0, 4.0] {
            assert!(a.sufficient_progress(1e9));
            a.remember(e);
        }
        a.remember(8.0);
        assert_eq!(a.refs.len(), KKT_RED_ITERS);
        // below 0.9999 × the largest reference (8) is progress, at it not
        assert!(a.sufficient_progress(KKT_RED_FACT * 8.0));
        assert!(!a.sufficient_progress(8.0));
        // the oldest reference (1) is dropped, the largest stays 8 ...
        a.remember(0.5);
        assert_eq!(
            a.refs.iter().copied().collect::<Vec<_>>(),
            [2.0, 4.0, 8.0, 0.5]
        );
        // ... until four smaller ones have pushed it out
        for _ in 0..3 {
            a.remember(0.5);
        }
        assert!(!a.sufficient_progress(1.0));
        assert!(a.sufficient_progress(0.49));
    }

    #[test]
    fn kkt_error_averages_each_squared_residual_over_its_length() {
        // x in [0, 2] at 0.5 with z_l = 2, z_u = 1: products 1 and 1.5
        let (lo, hi) = ([0.0], [2.0]);
        let it = Iterate {
            v: vec![0.5],
            y: vec![0.0; 2],
            zl: vec![2.0],
            zu: vec![1.0],
            f: 0.0,
            grad: vec![0.0],
            c: vec![1.0, -1.0],
            jac: Vec::new(),
            jty: vec![0.0],
            dual_res: vec![3.0],
            mu: 0.0,
            tau: 0.0,
        };
        let want = 9.0 / 1.0 + (1.0 + 1.0) / 2.0 + (1.0 + 2.25) / 2.0;
        let got = kkt_error(&lo, &hi, &it);
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
    }
}
