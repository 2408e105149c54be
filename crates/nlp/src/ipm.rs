//! The primal-dual interior-point main loop (W&B 2006, Algorithm A).

use std::time::Instant;

use crate::filter::Filter;
use crate::hooks::{Hooks, IterateInfo};
use crate::kkt::KktSystem;
use crate::options::{MuOracle, MuStrategy, Options};
use crate::problem::Nlp;
use crate::reformulation::Problem;
use crate::restoration::{self, RestoOutcome};
use crate::status::{SolveError, Stats, Status};

// W&B 2006 §2.1 / §2.3 / §3 constants (Ipopt defaults).
const KAPPA_EPS: f64 = 10.0;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
const TAU_MIN: f64 = 0.99;
const KAPPA_SIGMA: f64 = 1e10;
const DELTA: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const ETA_PHI: f64 = 1e-8;
pub(crate) const GAMMA_THETA: f64 = 1e-5;
pub(crate) const GAMMA_PHI: f64 = 1e-8;
const GAMMA_ALPHA: f64 = 0.05;
const KAPPA_SOC: f64 = 0.99;
const P_MAX: usize = 4;
/// Ipopt's `kappa_d`: linear damping of the barrier for one-sided bounds.
const KAPPA_D: f64 = 1e-5;
const S_MAX: f64 = 100.0;
/// Ipopt's `bound_relax_factor`.
const BOUND_RELAX: f64 = 1e-8;
/// Ipopt's `constr_mult_init_max`.
const MULT_INIT_MAX: f64 = 1e3;
/// Ipopt's `bound_mult_reset_threshold` (after restoration).
const BOUND_MULT_RESET: f64 = 1e3;
/// Ipopt's `filter_reset_trigger`.
const FILTER_RESET_TRIGGER: usize = 5;
/// Ipopt's `max_filter_resets`.
const MAX_FILTER_RESETS: usize = 5;
/// Backtracks (α ≤ α_max / 2⁸) from which a filter-limited step counts
/// towards a filter reset. Ipopt counts every filter-limited step; doing so
/// here reset the filter in ordinary short-step phases too and cost fig. 14's
/// level start 1,500 extra iterations.
const PINNED_BACKTRACKS: usize = 8;
/// Backtracks (α ≤ α_max / 2³) after which the next Newton matrices get the
/// proximal damping `δ_p` ([`crate::Options::pinned_step_damping`]). It was 8
/// (the pinned searches only) until session 9; measured over `reproduce
/// --all` in four rounding variants of the KKT factorisation (the order of
/// the same operations), 3 took the springy presets from 1990–2588
/// iterations to 1707–2164 (lower in each variant), the others from
/// 7247–7346 to 7252–7380, and the starts over 5× their winner's time and
/// iterations from 2–4 to 0–2; 4 gave 1906–2074 and 7232–7358.
const DAMPING_BACKTRACKS: usize = 3;
/// First proximal damping `δ_p` after a pinned line search: W&B's first
/// inertia-correction trial `δ_w^0`.
const DAMPING_INIT: f64 = 1e-4;
/// Factor by which `δ_p` grows after each pinned line search and shrinks
/// after each full step.
const DAMPING_GROWTH: f64 = 10.0;
/// Upper limit of `δ_p` (a steepest-descent-like step of length ‖∇φ‖/δ_p).
const DAMPING_MAX: f64 = 1e6;
/// Below this `δ_p` is dropped to exactly zero.
const DAMPING_OFF: f64 = 1e-8;
/// Ipopt's `acceptable_constr_viol_tol`.
const ACCEPTABLE_CONSTR_VIOL: f64 = 1e-2;
/// Ipopt's `adaptive_mu_kkterror_red_fact`: the KKT error that counts as
/// progress in the free mode of the adaptive μ (Nocedal, Wächter & Waltz
/// 2009, §4: "sufficient progress" against the last references).
const KKT_RED_FACT: f64 = 0.9999;
/// Ipopt's `adaptive_mu_kkterror_red_iters`: the number of references.
const KKT_RED_ITERS: usize = 4;
/// Ipopt's `adaptive_mu_monotone_init_factor`: the fixed mode starts at this
/// fraction of the average complementarity.
const MONOTONE_INIT_FACTOR: f64 = 0.8;
/// Ipopt's `sigma_max` of the probing oracle.
const PROBING_SIGMA_MAX: f64 = 100.0;

/// State of [`MuStrategy::Adaptive`] (Nocedal, Wächter & Waltz 2009,
/// Algorithm 2 with the KKT-error globalization).
struct AdaptiveMu {
    /// Free mode (μ from the oracle) or fixed mode (monotone rule).
    free: bool,
    /// KKT errors of the last accepted free-mode iterates, oldest first.
    refs: std::collections::VecDeque<f64>,
    /// Upper bound on μ, set from the starting point's complementarity.
    mu_max: Option<f64>,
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

/// `(Σ s_i z_i, min_i s_i z_i, N)` over every finite bound.
fn complementarity(lo: &[f64], hi: &[f64], v: &[f64], zl: &[f64], zu: &[f64]) -> (f64, f64, usize) {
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

/// The primal-dual KKT error the adaptive μ measures progress with (Ipopt's
/// `quality_function_pd_system`, 2-norm-squared form): `‖∇L‖²/n + ‖c‖²/m +
/// ‖s∘z‖²/N`, each term averaged over its own length.
#[allow(clippy::too_many_arguments)]
fn kkt_error(
    lo: &[f64],
    hi: &[f64],
    v: &[f64],
    zl: &[f64],
    zu: &[f64],
    dual_res: &[f64],
    c: &[f64],
) -> f64 {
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

/// Ipopt's `sigma_min` of the quality-function oracle: μ ≥ this · sᵀz/N.
const QF_SIGMA_MIN: f64 = 1e-6;
/// Ipopt's `quality_function_max_section_steps`.
const QF_SECTION_STEPS: usize = 8;

/// The quality-function oracle (NWW 2009 §3; Ipopt's
/// `QualityFunctionMuOracle`, 2-norm-squared form, optionally with its centrality term). The
/// Newton step is affine in μ, `d(μ) = d_aff + μ d_1`, so two back-solves
/// with the factorized matrix give it for every μ; μ minimises the
/// linearized KKT error after the step cut to the boundary,
/// `q(μ) = (1 − α_d)² ‖∇L‖²/n + (1 − α_p)² ‖c‖²/m + ‖(s + α_p Δs)∘(z + α_d Δz)‖²/N`,
/// by a golden-section search over `ln μ ∈ [ln μ_lo, ln μ_hi]`; with
/// `centrality_on` plus Ipopt's `C/ξ³`. `None` when
/// a back-solve is not finite.
#[allow(clippy::too_many_arguments)]
fn quality_function_mu(
    kkt: &mut KktSystem,
    lo: &[f64],
    hi: &[f64],
    v: &[f64],
    zl: &[f64],
    zu: &[f64],
    grad: &[f64],
    jty: &[f64],
    c: &[f64],
    dual_res: &[f64],
    tau: f64,
    centrality_on: bool,
    (mu_lo, mu_hi): (f64, f64),
    (aff, cen): (&mut [f64], &mut [f64]),
) -> Option<f64> {
    let nv = v.len();
    let m = c.len();
    // affine (μ = 0) and centring (∂/∂μ) right-hand sides of eq. (13)
    for i in 0..nv {
        aff[i] = -(grad[i] + jty[i]);
        let (hl, hu) = (lo[i].is_finite(), hi[i].is_finite());
        let mut r = 0.0;
        if hl {
            r += 1.0 / (v[i] - lo[i]) - if hu { 0.0 } else { KAPPA_D };
        }
        if hu {
            r -= 1.0 / (hi[i] - v[i]) - if hl { 0.0 } else { KAPPA_D };
        }
        cen[i] = r;
    }
    for i in 0..m {
        aff[nv + i] = -c[i];
        cen[nv + i] = 0.0;
    }
    kkt.solve_unrefined(aff);
    kkt.solve_unrefined(cen);
    if !all_finite(aff) || !all_finite(cen) {
        return None;
    }
    let per = |t: f64, n: usize| if n > 0 { t / n as f64 } else { 0.0 };
    let d2 = per(dual_res.iter().map(|a| a * a).sum(), nv);
    let p2 = per(c.iter().map(|a| a * a).sum(), m);
    // two passes, nothing stored: the step lengths, then the
    // complementarity at the end of the cut step
    let q = |mu: f64| -> f64 {
        let (mut ap, mut ad): (f64, f64) = (1.0, 1.0);
        for i in 0..nv {
            let d = aff[i] + mu * cen[i];
            if lo[i].is_finite() {
                let s = v[i] - lo[i];
                if d < 0.0 {
                    ap = ap.min(-tau * s / d);
                }
                let dz = mu / s - zl[i] - zl[i] / s * d;
                if dz < 0.0 {
                    ad = ad.min(-tau * zl[i] / dz);
                }
            }
            if hi[i].is_finite() {
                let s = hi[i] - v[i];
                if d > 0.0 {
                    ap = ap.min(tau * s / d);
                }
                let dz = mu / s - zu[i] + zu[i] / s * d;
                if dz < 0.0 {
                    ad = ad.min(-tau * zu[i] / dz);
                }
            }
        }
        let (mut comp, mut nb) = (0.0, 0usize);
        let (mut psum, mut pmin) = (0.0, f64::INFINITY);
        for i in 0..nv {
            let d = aff[i] + mu * cen[i];
            if lo[i].is_finite() {
                let s = v[i] - lo[i];
                let dz = mu / s - zl[i] - zl[i] / s * d;
                let p = (s + ap * d) * (zl[i] + ad * dz);
                comp += p * p;
                psum += p;
                pmin = pmin.min(p);
                nb += 1;
            }
            if hi[i].is_finite() {
                let s = hi[i] - v[i];
                let dz = mu / s - zu[i] + zu[i] / s * d;
                let p = (s - ap * d) * (zu[i] + ad * dz);
                comp += p * p;
                psum += p;
                pmin = pmin.min(p);
                nb += 1;
            }
        }
        let c2 = per(comp, nb);
        // Ipopt's `quality_function_centrality cubed-reciprocal`: C / ξ³,
        // ξ = min(s∘z) / (sᵀz/N) after the step
        let centrality = if centrality_on && nb > 0 && psum > 0.0 {
            let xi = (pmin / (psum / nb as f64)).max(1e-300);
            c2 / xi.powi(3)
        } else {
            0.0
        };
        (1.0 - ad).powi(2) * d2 + (1.0 - ap).powi(2) * p2 + c2 + centrality
    };
    // golden section in ln μ
    const G: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (mu_lo.ln(), mu_hi.ln());
    if a.partial_cmp(&b) != Some(std::cmp::Ordering::Less) {
        return Some(mu_hi);
    }
    // μ_lo is often the best near the end (superlinear steps)
    let q_lo = q(mu_lo);
    let mut x1 = b - G * (b - a);
    let mut x2 = a + G * (b - a);
    let (mut q1, mut q2) = (q(x1.exp()), q(x2.exp()));
    for _ in 0..QF_SECTION_STEPS {
        if q1 <= q2 {
            b = x2;
            x2 = x1;
            q2 = q1;
            x1 = b - G * (b - a);
            q1 = q(x1.exp());
        } else {
            a = x1;
            x1 = x2;
            q1 = q2;
            x2 = a + G * (b - a);
            q2 = q(x2.exp());
        }
    }
    let mut best = (q1, x1);
    for cand in [(q2, x2), (q_lo, mu_lo.ln())] {
        if cand.0 < best.0 {
            best = cand;
        }
    }
    best.0.is_finite().then(|| best.1.exp())
}

/// LOQO's barrier rule (Vanderbei & Shanno 1999; Ipopt's `LoqoMuOracle`).
fn loqo_mu(avg: f64, min: f64) -> f64 {
    let xi = (min / avg).clamp(1e-12, 1.0);
    let sigma = 0.1 * (0.05 * (1.0 - xi) / xi).min(2.0).powi(3);
    sigma * avg
}

/// Starting point given by the restoration phase (skips the bound push).
pub(crate) struct WarmStart {
    pub x: Vec<f64>,
    pub z_l: Vec<f64>,
    pub z_u: Vec<f64>,
    pub y: Vec<f64>,
}

pub(crate) type Hook<'h> = &'h mut dyn FnMut(&[f64]) -> bool;

pub(crate) struct Context<'h> {
    pub start: Instant,
    pub restoration: bool,
    pub warm: Option<WarmStart>,
    pub mu_init: f64,
    pub max_iter: usize,
    /// Restoration-phase exit test on the current user-space point.
    pub hook: Option<Hook<'h>>,
}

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
    pub hook_fired: bool,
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

/// Fraction-to-the-boundary rule for the primal variables (W&B 2006 eq. (15a)).
fn ftb_primal(lo: &[f64], hi: &[f64], v: &[f64], dv: &[f64], tau: f64) -> f64 {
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
fn ftb_dual(bnd: &[f64], z: &[f64], dz: &[f64], tau: f64) -> f64 {
    let mut a: f64 = 1.0;
    for i in 0..z.len() {
        if bnd[i].is_finite() && dz[i] < 0.0 {
            a = a.min(-tau * z[i] / dz[i]);
        }
    }
    a
}

fn norm_inf(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, v| a.max(v.abs()))
}
fn norm_1(x: &[f64]) -> f64 {
    x.iter().map(|v| v.abs()).sum()
}
fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// `out = Jᵀ y`.
fn jt_mul(jac: &[(usize, usize)], vals: &[f64], y: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for (k, &(r, c)) in jac.iter().enumerate() {
        out[c] += vals[k] * y[r];
    }
}

/// Push a point into its bounds (W&B 2006 §3.6, Ipopt `bound_push`/`bound_frac`).
pub(crate) fn push_into_bounds(x: f64, l: f64, u: f64, k1: f64, k2: f64) -> f64 {
    match (l.is_finite(), u.is_finite()) {
        (true, true) => {
            let pl = (k1 * l.abs().max(1.0)).min(k2 * (u - l));
            let pu = (k1 * u.abs().max(1.0)).min(k2 * (u - l));
            let (a, b) = (l + pl, u - pu);
            if a > b {
                0.5 * (l + u)
            } else {
                x.clamp(a, b)
            }
        }
        (true, false) => x.max(l + k1 * l.abs().max(1.0)),
        (false, true) => x.min(u - k1 * u.abs().max(1.0)),
        (false, false) => x,
    }
}

/// The point a line search starts from, as the filter tests see it:
/// `θ = ‖c‖₁`, the barrier value `φ_μ` and its directional derivative
/// `∇φ_μᵀ d`.
#[derive(Debug, Clone, Copy)]
struct Reference {
    theta: f64,
    phi: f64,
    dphi: f64,
}

/// Acceptance test of W&B 2006 A-5.3/A-5.4 for a trial point
/// `(θ_t, φ_t)` at step `a` from `r`: `None` if rejected, else
/// `Some(augment)`, where `augment` says the filter must grow (A-7: the step
/// was not both switching, eq. (19), and Armijo, eq. (20)). `by_filter`
/// records whether a rejection came from the filter itself.
fn acceptance(
    filter: &Filter,
    r: &Reference,
    theta_min: f64,
    theta_t: f64,
    phi_t: f64,
    a: f64,
    by_filter: &std::cell::Cell<bool>,
) -> Option<bool> {
    if !filter.acceptable(theta_t, phi_t) {
        by_filter.set(true);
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
        by_filter.set(false);
    }
    ok.then_some(!(switching && armijo))
}

/// The watchdog's stored point and search direction (W&B 2006 §3.2).
struct Watchdog {
    v: Vec<f64>,
    y: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    c: Vec<f64>,
    f: f64,
    grad: Vec<f64>,
    jac: Vec<f64>,
    dv: Vec<f64>,
    dy: Vec<f64>,
    dzl: Vec<f64>,
    dzu: Vec<f64>,
    alpha_max: f64,
    alpha_z: f64,
    reference: Reference,
    /// Tentative full steps taken so far.
    trials: usize,
}

struct Errors {
    e0: f64,
    e_mu: f64,
    dual_inf: f64,
    c_inf: f64,
    viol: f64,
}

#[allow(clippy::too_many_arguments)]
fn compute_errors(
    prob: &Problem,
    v: &[f64],
    c: &[f64],
    y: &[f64],
    zl: &[f64],
    zu: &[f64],
    dual_res: &[f64],
    mu: f64,
) -> Errors {
    let (mut nb, mut zsum) = (0usize, 0.0);
    let mut comp0: f64 = 0.0;
    let mut compmu: f64 = 0.0;
    for i in 0..v.len() {
        if prob.lo[i].is_finite() {
            nb += 1;
            zsum += zl[i].abs();
            let p = (v[i] - prob.lo[i]) * zl[i];
            comp0 = comp0.max(p.abs());
            compmu = compmu.max((p - mu).abs());
        }
        if prob.hi[i].is_finite() {
            nb += 1;
            zsum += zu[i].abs();
            let p = (prob.hi[i] - v[i]) * zu[i];
            comp0 = comp0.max(p.abs());
            compmu = compmu.max((p - mu).abs());
        }
    }
    let m = prob.m;
    // W&B 2006 eq. (6): s_d, s_c
    let s_d = if m + nb > 0 {
        (S_MAX.max((norm_1(y) + zsum) / (m + nb) as f64)) / S_MAX
    } else {
        1.0
    };
    let s_c = if nb > 0 {
        (S_MAX.max(zsum / nb as f64)) / S_MAX
    } else {
        1.0
    };
    let dual_inf = norm_inf(dual_res);
    let c_inf = norm_inf(c);
    // unscaled violation of g_l <= g <= g_u
    let mut viol: f64 = 0.0;
    for i in 0..m {
        let k = prob.row_slack[i];
        if k == usize::MAX {
            viol = viol.max(c[i].abs() / prob.row_scale[i]);
        } else {
            let g = (c[i] + v[prob.nx + k]) / prob.row_scale[i];
            viol = viol.max(prob.g_l[i] - g).max(g - prob.g_u[i]);
        }
    }
    // W&B 2006 eq. (5)
    let e0 = (dual_inf / s_d).max(c_inf).max(comp0 / s_c);
    let e_mu = (dual_inf / s_d).max(c_inf).max(compmu / s_c);
    Errors {
        e0,
        e_mu,
        dual_inf,
        c_inf,
        viol,
    }
}

/// Run the interior-point algorithm on `nlp`.
pub(crate) fn run(
    nlp: &dyn Nlp,
    opts: &Options,
    hooks: &Hooks,
    mut ctx: Context,
) -> Result<Outcome, SolveError> {
    let is_resto = ctx.restoration;
    let prob = Problem::new(
        nlp,
        if is_resto {
            None
        } else {
            opts.nlp_scaling_max_gradient
        },
        if is_resto { 0.0 } else { BOUND_RELAX },
    )?;
    let (nv, m, nx) = (prob.nv, prob.m, prob.nx);
    if nv == 0 {
        return Ok(all_fixed(&prob, opts));
    }
    let lo = prob.lo.clone();
    let hi = prob.hi.clone();
    let mut stats = Stats::default();
    let mut kkt = KktSystem::new(
        nv,
        m,
        &prob.hess,
        &prob.jac,
        opts.max_refinement_steps,
        opts.linear_solver,
    )
    .map_err(SolveError::LinearSolver)?;

    // ---- work vectors (allocated once) ----
    let mut v = vec![0.0; nv];
    let mut y = vec![0.0; m];
    let mut zl = vec![0.0; nv];
    let mut zu = vec![0.0; nv];
    let mut grad = vec![0.0; nv];
    let mut c = vec![0.0; m];
    let mut jac = vec![0.0; prob.jac.len()];
    let mut hess = vec![0.0; prob.hess.len()];
    let mut jty = vec![0.0; nv];
    let mut dual_res = vec![0.0; nv];
    let mut grad_phi = vec![0.0; nv];
    let mut sigma = vec![0.0; nv];
    let mut rhs = vec![0.0; nv + m];
    let mut dv = vec![0.0; nv];
    let mut dy = vec![0.0; m];
    let mut dzl = vec![0.0; nv];
    let mut dzu = vec![0.0; nv];
    // the quality-function oracle's two directions
    let qf =
        opts.mu_strategy == MuStrategy::Adaptive && opts.mu_oracle == MuOracle::QualityFunction;
    let mut qf_aff = vec![0.0; if qf { nv + m } else { 0 }];
    let mut qf_cen = vec![0.0; if qf { nv + m } else { 0 }];
    let mut vt = vec![0.0; nv];
    let mut ct = vec![0.0; m];
    let mut vsoc = vec![0.0; nv];
    let mut csoc = vec![0.0; m];
    let mut c_soc_rhs = vec![0.0; m];
    let mut x_user = vec![0.0; prob.n_user];

    // ---- initial point (W&B 2006 §3.6) ----
    let warm = ctx.warm.take();
    let has_warm = warm.is_some();
    // the caller's multipliers (Options::warm_start_init_point)
    let warm_duals = !has_warm
        && !is_resto
        && opts.warm_start_init_point
        && crate::warm_start::initial_iterate(
            &prob, opts, &mut v, &mut c, &mut y, &mut zl, &mut zu,
        );
    if let Some(w) = &warm {
        for (k, &i) in prob.free.iter().enumerate() {
            v[k] = w.x[i];
            zl[k] = w.z_l[i];
            zu[k] = w.z_u[i];
        }
        y.copy_from_slice(&w.y);
    } else if !warm_duals {
        for (k, &i) in prob.free.iter().enumerate() {
            v[k] = push_into_bounds(
                prob.x0_user[i],
                lo[k],
                hi[k],
                opts.bound_push,
                opts.bound_frac,
            );
        }
        // slacks from g(x0)
        prob.eval_c(&v, &mut c);
        for k in 0..prob.ns {
            let r = prob.slack_row[k];
            let j = nx + k;
            v[j] = push_into_bounds(c[r], lo[j], hi[j], opts.bound_push, opts.bound_frac);
        }
    }
    for k in 0..nv {
        if lo[k].is_finite() {
            if !(has_warm || warm_duals) || zl[k] <= 0.0 {
                zl[k] = 1.0;
            }
        } else {
            zl[k] = 0.0;
        }
        if hi[k].is_finite() {
            if !(has_warm || warm_duals) || zu[k] <= 0.0 {
                zu[k] = 1.0;
            }
        } else {
            zu[k] = 0.0;
        }
    }
    let mut f = prob.eval_f(&v);
    if !f.is_finite() {
        return Err(SolveError::NonFiniteAtStart { what: "objective" });
    }
    prob.eval_grad(&v, &mut grad);
    if !all_finite(&grad) {
        return Err(SolveError::NonFiniteAtStart { what: "gradient" });
    }
    prob.eval_c(&v, &mut c);
    if !all_finite(&c) {
        return Err(SolveError::NonFiniteAtStart {
            what: "constraints",
        });
    }
    prob.eval_jac(&v, &mut jac);
    if !all_finite(&jac) {
        return Err(SolveError::NonFiniteAtStart { what: "jacobian" });
    }
    if !has_warm && !warm_duals && m > 0 {
        least_squares_y(&mut kkt, &jac, &grad, &zl, &zu, &mut rhs, &mut y, nv);
    }

    let mut mu = ctx.mu_init;
    let mut tau = TAU_MIN.max(1.0 - mu);
    let theta0 = norm_1(&c);
    let theta_max = 1e4 * theta0.max(1.0);
    let theta_min = 1e-4 * theta0.max(1.0);
    let mut filter = Filter::new(theta_max);
    // the restoration phase's inner solve is always monotone
    let mut adaptive =
        (opts.mu_strategy == MuStrategy::Adaptive && !is_resto).then(|| AdaptiveMu {
            free: true,
            refs: std::collections::VecDeque::with_capacity(KKT_RED_ITERS),
            mu_max: None,
            init_inf: None,
        });
    // the monotone rule's floor (and the fixed mode's)
    let mu_min = opts.tol / 10.0;

    let mut acceptable_count = 0usize;
    let mut iter = 0usize;
    let mut force_mu_decrease = false;
    let mut tiny_count = 0usize;
    let mut last_alpha = 0.0;
    let mut last_alpha_z = 0.0;
    let mut last_ls = 0usize;
    let mut last_soc = false;
    let mut last_dnorm = 0.0;
    let mut hook_fired = false;
    // Ipopt's filter-reset heuristic (`filter_reset_trigger`, `max_filter_resets`)
    let mut filter_rejections_in_a_row = 0usize;
    let mut filter_resets = 0usize;
    // the watchdog (W&B 2006 §3.2): consecutive shortened steps, and the
    // stored point while it is active
    let watchdog_trigger = if is_resto {
        0
    } else {
        opts.watchdog_shortened_iter_trigger
    };
    let damping_on = !is_resto && opts.pinned_step_damping;
    // proximal damping δ_p of the primal block after pinned line searches
    let mut delta_p = 0.0f64;
    let mut shortened_in_a_row = 0usize;
    let mut watchdog: Option<Watchdog> = None;
    let mut last_watchdog = false;
    let status: Status;
    let mut errs;

    loop {
        // ---- residuals and convergence tests ----
        jt_mul(&prob.jac, &jac, &y, &mut jty);
        for i in 0..nv {
            dual_res[i] = grad[i] + jty[i] - zl[i] + zu[i];
        }
        errs = compute_errors(&prob, &v, &c, &y, &zl, &zu, &dual_res, mu);
        if opts.verbose {
            if iter % 10 == 0 {
                eprintln!(
                    "{}iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls",
                    if is_resto { " " } else { "" }
                );
            }
            let lg_rg = if kkt.delta_w > 0.0 {
                format!("{:5.1}", kkt.delta_w.log10())
            } else {
                "    -".to_string()
            };
            eprintln!(
                "{}{:4} {:14.7e} {:8.2e} {:8.2e} {:5.1} {:8.2e} {} {:8.2e} {:8.2e} {:3}{}{}",
                if is_resto { "r" } else { "" },
                iter,
                f / prob.obj_scale,
                errs.c_inf,
                errs.dual_inf,
                mu.log10(),
                last_dnorm,
                lg_rg,
                last_alpha_z,
                last_alpha,
                last_ls,
                if last_soc { "s" } else { "" },
                if last_watchdog { "w" } else { "" }
            );
        }
        if errs.e0 <= opts.tol && errs.viol <= opts.constr_viol_tol {
            status = Status::Converged;
            break;
        }
        if errs.e0 <= opts.acceptable_tol && errs.viol <= ACCEPTABLE_CONSTR_VIOL {
            acceptable_count += 1;
        } else {
            acceptable_count = 0;
        }
        if opts.acceptable_iter > 0 && acceptable_count >= opts.acceptable_iter {
            status = Status::Acceptable;
            break;
        }
        if iter > 0 {
            if let Some(h) = ctx.hook.as_mut() {
                prob.user_x(&v, &mut x_user);
                if h(&x_user) {
                    hook_fired = true;
                    status = Status::Converged;
                    break;
                }
            }
        }
        if !is_resto && iter > 0 {
            if let Some(m) = &hooks.monitor {
                let mut gap = 0.0;
                for i in 0..nv {
                    if lo[i].is_finite() {
                        gap += (v[i] - lo[i]) * zl[i];
                    }
                    if hi[i].is_finite() {
                        gap += (hi[i] - v[i]) * zu[i];
                    }
                }
                let info = IterateInfo {
                    iteration: iter,
                    objective: f / prob.obj_scale,
                    primal_infeasibility: errs.viol,
                    dual_infeasibility: errs.dual_inf / prob.obj_scale,
                    complementarity_gap: gap / prob.obj_scale,
                    mu,
                };
                if m(&info) {
                    status = Status::Pruned;
                    break;
                }
            }
        }
        if iter + stats.restoration_iterations >= ctx.max_iter {
            status = Status::IterationLimit;
            break;
        }
        if let Some(t) = opts.max_wall_time {
            if ctx.start.elapsed() >= t {
                status = Status::TimeLimit;
                break;
            }
        }
        if let Some(flag) = &hooks.cancel {
            if flag.load(std::sync::atomic::Ordering::Relaxed) {
                status = Status::Interrupted;
                break;
            }
        }

        // ---- barrier parameter update ----
        let mu_before = mu;
        // the free mode's μ comes from the probing oracle once the Newton
        // matrix is factorized (it uses that factorization)
        let mut probe = false;
        let mut avg_compl = 0.0;
        let mut mu_floor = opts.mu_min;
        let mut monotone = true;
        if let Some(am) = adaptive.as_mut() {
            let (sum, mn, cnt) = complementarity(&lo, &hi, &v, &zl, &zu);
            if cnt == 0 {
                // no bounds: μ means nothing; the monotone rule drives it down
                adaptive = None;
            } else {
                avg_compl = sum / cnt as f64;
                let mu_max = *am
                    .mu_max
                    .get_or_insert((opts.mu_max_fact * avg_compl).max(opts.mu_min));
                let q = kkt_error(&lo, &hi, &v, &zl, &zu, &dual_res, &c);
                // Ipopt's `lower_mu_safeguard`: μ stays above a fraction of
                // the infeasibility left, relative to the start's
                let d_inf = norm_1(&dual_res) / nv.max(1) as f64;
                let p_inf = if m > 0 { norm_1(&c) / m as f64 } else { 0.0 };
                let (d0, p0) = *am.init_inf.get_or_insert((d_inf.max(1.0), p_inf.max(1.0)));
                // (Ipopt also caps it by the smallest KKT-error reference,
                // a squared norm, which makes it vanish near the end; not
                // done here: the safeguard is the infeasibility ratio only)
                let safeguard = opts.adaptive_mu_safeguard_factor * (d_inf / d0).max(p_inf / p0);
                mu_floor = opts.mu_min.max(safeguard).min(mu_max);
                // a tiny step ends the free mode like a lack of progress
                let tiny_flag = force_mu_decrease;
                if am.free {
                    if am.sufficient_progress(q) && !tiny_flag {
                        am.remember(q);
                    } else {
                        // NWW 2009 Algorithm 2: switch to the fixed mode
                        am.free = false;
                        stats.fixed_mu_switches += 1;
                        mu = (MONOTONE_INIT_FACTOR * avg_compl).clamp(mu_floor, mu_max);
                        tau = TAU_MIN.max(1.0 - mu);
                        filter.reset();
                        force_mu_decrease = false;
                        monotone = false;
                    }
                } else if am.sufficient_progress(q) && !tiny_flag {
                    am.free = true;
                    am.remember(q);
                }
                if am.free {
                    monotone = false;
                    tau = TAU_MIN.max(1.0 - errs.e0);
                    match opts.mu_oracle {
                        MuOracle::Loqo => {
                            mu = loqo_mu(avg_compl, mn).clamp(mu_floor, mu_max);
                        }
                        MuOracle::Probing | MuOracle::QualityFunction => probe = true,
                    }
                    // each free iteration poses a new barrier problem
                    filter.reset();
                } else {
                    stats.fixed_mu_iterations += 1;
                }
            }
        }
        if monotone {
            // W&B 2006 Algorithm A step A-3, eq. (7); repeated while satisfied.
            let mut e_mu = errs.e_mu;
            while (e_mu <= KAPPA_EPS * mu || force_mu_decrease) && mu > mu_min {
                force_mu_decrease = false;
                mu = mu_min.max((KAPPA_MU * mu).min(mu.powf(THETA_MU)));
                tau = TAU_MIN.max(1.0 - mu);
                filter.reset();
                e_mu = compute_errors(&prob, &v, &c, &y, &zl, &zu, &dual_res, mu).e_mu;
            }
            force_mu_decrease = false;
        }

        // ---- Newton step (W&B 2006 eq. (13)) ----
        prob.eval_hess(&v, 1.0, &y, &mut hess);
        // the Newton matrix does not depend on μ
        for i in 0..nv {
            let mut sg = 0.0;
            if lo[i].is_finite() {
                sg += zl[i] / (v[i] - lo[i]);
            }
            if hi[i].is_finite() {
                sg += zu[i] / (hi[i] - v[i]);
            }
            sigma[i] = sg + delta_p;
        }
        if delta_p > 0.0 {
            stats.damped_iterations += 1;
        }
        let mut step_ok = kkt.factorize(Some(&hess), &sigma, &jac);
        if probe {
            let mu_max = adaptive.as_ref().and_then(|a| a.mu_max).unwrap_or(mu);
            let (_, mn, _) = complementarity(&lo, &hi, &v, &zl, &zu);
            let mut new_mu = loqo_mu(avg_compl, mn);
            if step_ok && opts.mu_oracle == MuOracle::QualityFunction {
                let lo_hi = (
                    mu_floor.max(QF_SIGMA_MIN * avg_compl).min(mu_max),
                    (PROBING_SIGMA_MAX * avg_compl).min(mu_max),
                );
                if let Some(q) = quality_function_mu(
                    &mut kkt,
                    &lo,
                    &hi,
                    &v,
                    &zl,
                    &zu,
                    &grad,
                    &jty,
                    &c,
                    &dual_res,
                    tau,
                    opts.quality_function_centrality,
                    lo_hi,
                    (&mut qf_aff, &mut qf_cen),
                ) {
                    new_mu = q;
                }
            } else if step_ok {
                // Mehrotra's probing: the affine-scaling (μ = 0) step
                for i in 0..nv {
                    rhs[i] = -(grad[i] + jty[i]);
                }
                for i in 0..m {
                    rhs[nv + i] = -c[i];
                }
                kkt.solve_unrefined(&mut rhs);
                if all_finite(&rhs) {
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
                    let ap = ftb_primal(&lo, &hi, &v, dv_aff, 1.0);
                    let ad = ftb_dual(&lo, &zl, &dzl, 1.0).min(ftb_dual(&hi, &zu, &dzu, 1.0));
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
                    if sigma_c.is_finite() && sigma_c >= 0.0 {
                        new_mu = sigma_c * avg_compl;
                    }
                }
            }
            mu = new_mu.clamp(mu_floor, mu_max);
        }
        if mu != mu_before {
            // the watchdog's stored φ belongs to the old barrier problem
            watchdog = None;
            shortened_in_a_row = 0;
        }
        for i in 0..nv {
            let mut gp = grad[i];
            let (hl, hu) = (lo[i].is_finite(), hi[i].is_finite());
            if hl {
                gp -= mu / (v[i] - lo[i]);
                if !hu {
                    gp += KAPPA_D * mu;
                }
            }
            if hu {
                gp += mu / (hi[i] - v[i]);
                if !hl {
                    gp -= KAPPA_D * mu;
                }
            }
            grad_phi[i] = gp;
        }
        if step_ok {
            for i in 0..nv {
                rhs[i] = -(grad_phi[i] + jty[i]);
            }
            for i in 0..m {
                rhs[nv + i] = -c[i];
            }
            kkt.solve(&mut rhs);
            step_ok = all_finite(&rhs);
        }
        let mut need_restoration = !step_ok;
        let mut accepted = false;
        if step_ok {
            dv.copy_from_slice(&rhs[..nv]);
            dy.copy_from_slice(&rhs[nv..]);
            // W&B 2006 eq. (11)
            for i in 0..nv {
                dzl[i] = 0.0;
                dzu[i] = 0.0;
                if lo[i].is_finite() {
                    let s = v[i] - lo[i];
                    dzl[i] = mu / s - zl[i] - zl[i] / s * dv[i];
                }
                if hi[i].is_finite() {
                    let s = hi[i] - v[i];
                    dzu[i] = mu / s - zu[i] + zu[i] / s * dv[i];
                }
            }
            let mut alpha_max = ftb_primal(&lo, &hi, &v, &dv, tau);
            let mut alpha_z = ftb_dual(&lo, &zl, &dzl, tau).min(ftb_dual(&hi, &zu, &dzu, tau));
            last_dnorm = norm_inf(&dv);

            // Tiny step detection (Ipopt `tiny_step_tol`)
            let tiny = (0..nv).all(|i| dv[i].abs() / (1.0 + v[i].abs()) < 10.0 * f64::EPSILON)
                && errs.c_inf < 1e-4;
            let mut reference = Reference {
                theta: norm_1(&c),
                phi: barrier(&lo, &hi, &v, f, mu),
                dphi: grad_phi.iter().zip(&dv).map(|(a, b)| a * b).sum(),
            };
            let mut alpha = alpha_max;
            let mut ls = 0usize;
            let mut soc_used = false;
            let mut augment = false;
            // whether the last rejected trial of this line search was
            // rejected by the filter (rather than by eq. (18)/(20))
            let last_reject_by_filter = std::cell::Cell::new(false);
            let mut ft = f;
            // the watchdog settled this iteration's step
            let mut watchdog_step = false;
            // the second-order correction reuses the current factorization,
            // which no longer matches after a watchdog revert
            let mut soc_allowed = true;
            if tiny {
                tiny_count += 1;
                shortened_in_a_row = 0;
                if mu <= mu_min * (1.0 + 1e-12) && tiny_count >= 2 {
                    status = if errs.e0 <= opts.acceptable_tol {
                        Status::Acceptable
                    } else {
                        Status::NumericalFailure
                    };
                    break;
                }
                force_mu_decrease = true;
                for i in 0..nv {
                    vt[i] = v[i] + alpha * dv[i];
                }
                ft = prob.eval_f(&vt);
                prob.eval_c(&vt, &mut ct);
                accepted = ft.is_finite() && all_finite(&ct);
            } else {
                tiny_count = 0;
                if watchdog.is_none()
                    && watchdog_trigger > 0
                    && shortened_in_a_row >= watchdog_trigger
                {
                    watchdog = Some(Watchdog {
                        v: v.clone(),
                        y: y.clone(),
                        zl: zl.clone(),
                        zu: zu.clone(),
                        c: c.clone(),
                        f,
                        grad: grad.clone(),
                        jac: jac.clone(),
                        dv: dv.clone(),
                        dy: dy.clone(),
                        dzl: dzl.clone(),
                        dzu: dzu.clone(),
                        alpha_max,
                        alpha_z,
                        reference,
                        trials: 0,
                    });
                    stats.watchdog_activations += 1;
                }
                let mut revert = false;
                if let Some(w) = watchdog.as_mut() {
                    // W&B 2006 §3.2: the full step α_max, tested against the
                    // point where the watchdog started
                    for i in 0..nv {
                        vt[i] = v[i] + alpha_max * dv[i];
                    }
                    ft = prob.eval_f(&vt);
                    prob.eval_c(&vt, &mut ct);
                    let finite = ft.is_finite() && all_finite(&ct);
                    let verdict = if finite {
                        let theta_t = norm_1(&ct);
                        let phi_t = barrier(&lo, &hi, &vt, ft, mu);
                        acceptance(
                            &filter,
                            &w.reference,
                            theta_min,
                            theta_t,
                            phi_t,
                            alpha_max,
                            &last_reject_by_filter,
                        )
                    } else {
                        None
                    };
                    if let Some(a) = verdict {
                        // sufficient progress from the stored point: the
                        // filter is augmented with that point if needed
                        accepted = true;
                        watchdog_step = true;
                        augment = a;
                        reference = w.reference;
                        watchdog = None;
                        shortened_in_a_row = 0;
                    } else {
                        w.trials += 1;
                        if finite && w.trials <= opts.watchdog_trial_iter_max {
                            accepted = true;
                            watchdog_step = true;
                            augment = false;
                        } else {
                            revert = true;
                        }
                    }
                }
                if revert {
                    // back to the stored point and its direction; the usual
                    // backtracking line search goes on from half its step
                    let w = watchdog.take().expect("watchdog active");
                    v.copy_from_slice(&w.v);
                    y.copy_from_slice(&w.y);
                    zl.copy_from_slice(&w.zl);
                    zu.copy_from_slice(&w.zu);
                    c.copy_from_slice(&w.c);
                    f = w.f;
                    grad.copy_from_slice(&w.grad);
                    jac.copy_from_slice(&w.jac);
                    dv.copy_from_slice(&w.dv);
                    dy.copy_from_slice(&w.dy);
                    dzl.copy_from_slice(&w.dzl);
                    dzu.copy_from_slice(&w.dzu);
                    alpha_max = w.alpha_max;
                    alpha_z = w.alpha_z;
                    reference = w.reference;
                    alpha = 0.5 * alpha_max;
                    ls = 1;
                    soc_allowed = false;
                    shortened_in_a_row = 0;
                    stats.watchdog_reverts += 1;
                }
                if !watchdog_step {
                    let (theta, dphi) = (reference.theta, reference.dphi);
                    // W&B 2006 eq. (23)
                    let alpha_min = GAMMA_ALPHA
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
                        };
                    let test = |theta_t: f64, phi_t: f64, a: f64| -> Option<bool> {
                        acceptance(
                            &filter,
                            &reference,
                            theta_min,
                            theta_t,
                            phi_t,
                            a,
                            &last_reject_by_filter,
                        )
                    };
                    loop {
                        if alpha < alpha_min {
                            need_restoration = true;
                            break;
                        }
                        for i in 0..nv {
                            vt[i] = v[i] + alpha * dv[i];
                        }
                        ft = prob.eval_f(&vt);
                        prob.eval_c(&vt, &mut ct);
                        if ft.is_finite() && all_finite(&ct) {
                            let theta_t = norm_1(&ct);
                            let phi_t = barrier(&lo, &hi, &vt, ft, mu);
                            if let Some(a) = test(theta_t, phi_t, alpha) {
                                augment = a;
                                accepted = true;
                                break;
                            }
                            // Second-order correction, W&B 2006 A-5.5–A-5.10
                            if soc_allowed && ls == 0 && theta_t >= theta && m > 0 {
                                for i in 0..m {
                                    c_soc_rhs[i] = alpha * c[i] + ct[i];
                                }
                                let mut theta_old = theta;
                                for _p in 0..P_MAX {
                                    for i in 0..nv {
                                        rhs[i] = -(grad_phi[i] + jty[i]);
                                    }
                                    for i in 0..m {
                                        rhs[nv + i] = -c_soc_rhs[i];
                                    }
                                    kkt.solve(&mut rhs);
                                    if !all_finite(&rhs) {
                                        break;
                                    }
                                    let a_soc = ftb_primal(&lo, &hi, &v, &rhs[..nv], tau);
                                    for i in 0..nv {
                                        vsoc[i] = v[i] + a_soc * rhs[i];
                                    }
                                    let fs = prob.eval_f(&vsoc);
                                    prob.eval_c(&vsoc, &mut csoc);
                                    if !fs.is_finite() || !all_finite(&csoc) {
                                        break;
                                    }
                                    let theta_s = norm_1(&csoc);
                                    let phi_s = barrier(&lo, &hi, &vsoc, fs, mu);
                                    if let Some(a) = test(theta_s, phi_s, alpha) {
                                        augment = a;
                                        accepted = true;
                                        soc_used = true;
                                        vt.copy_from_slice(&vsoc);
                                        ct.copy_from_slice(&csoc);
                                        ft = fs;
                                        alpha = a_soc;
                                        break;
                                    }
                                    if theta_s > KAPPA_SOC * theta_old {
                                        break;
                                    }
                                    theta_old = theta_s;
                                    for i in 0..m {
                                        c_soc_rhs[i] = a_soc * c_soc_rhs[i] + csoc[i];
                                    }
                                }
                                if accepted {
                                    stats.second_order_corrections += 1;
                                    break;
                                }
                            }
                        }
                        alpha *= 0.5;
                        ls += 1;
                    }
                    // the watchdog's trigger: steps cut below α_max in a row
                    if accepted {
                        if ls == 0 {
                            shortened_in_a_row = 0;
                        } else {
                            shortened_in_a_row += 1;
                        }
                        // A step cut 2³ times or more means the Newton model
                        // is wrong at the scale of its own step: on a curved
                        // constraint manifold θ grows like α²‖d‖² and the
                        // filter's corners at θ ≈ θ_k pin α (springy k = 16
                        // `f s1 d s2` took 2,600 iterations of α = 2⁻¹⁷ along
                        // one ‖d‖ ≈ 33 direction). As a trust-region radius
                        // would shrink, a proximal term δ_p I on W shortens
                        // and bends the next direction; it decays after each
                        // full step, so the local Newton steps are unchanged.
                        if damping_on {
                            if ls >= DAMPING_BACKTRACKS {
                                delta_p =
                                    (DAMPING_GROWTH * delta_p).clamp(DAMPING_INIT, DAMPING_MAX);
                            } else if ls == 0 {
                                delta_p = if delta_p > DAMPING_OFF {
                                    delta_p / DAMPING_GROWTH
                                } else {
                                    0.0
                                };
                            }
                        }
                    }
                }
            }
            if accepted && !tiny && !watchdog_step {
                // Filter reset (Ipopt `filter_reset_trigger` = 5,
                // `max_filter_resets` = 5), narrowed to pinned iterates:
                // when the filter, not the sufficient-decrease test,
                // rejected the last trial and the step was cut at least
                // PINNED_BACKTRACKS times, in 5 line searches in a row, the
                // iterate is pinned against a staircase of old corners at
                // lower φ and creeps along θ ≈ const (springy k = 16 starts
                // took 650–3000 iterations of α ≈ 1e-4). Clearing the filter
                // lets full steps through; the cap keeps its guarantee.
                if last_reject_by_filter.get() && ls >= PINNED_BACKTRACKS {
                    filter_rejections_in_a_row += 1;
                    if filter_rejections_in_a_row >= FILTER_RESET_TRIGGER
                        && filter_resets < MAX_FILTER_RESETS
                    {
                        filter.reset();
                        filter_resets += 1;
                        filter_rejections_in_a_row = 0;
                    }
                } else {
                    filter_rejections_in_a_row = 0;
                }
            }
            if accepted {
                // W&B 2006 A-7: augment the filter
                if augment {
                    filter.augment(reference.theta, reference.phi, GAMMA_THETA, GAMMA_PHI);
                }
                // A-8: accept the trial point, eq. (14)
                v.copy_from_slice(&vt);
                c.copy_from_slice(&ct);
                f = ft;
                for i in 0..m {
                    y[i] += alpha * dy[i];
                }
                for i in 0..nv {
                    zl[i] += alpha_z * dzl[i];
                    zu[i] += alpha_z * dzu[i];
                }
                prob.eval_grad(&v, &mut grad);
                prob.eval_jac(&v, &mut jac);
                if !all_finite(&grad) || !all_finite(&jac) {
                    status = Status::NumericalFailure;
                    break;
                }
                // W&B 2006 eq. (16): keep z within κ_Σ of μ/s
                for i in 0..nv {
                    if lo[i].is_finite() {
                        let s = v[i] - lo[i];
                        zl[i] = zl[i].min(KAPPA_SIGMA * mu / s).max(mu / (KAPPA_SIGMA * s));
                    }
                    if hi[i].is_finite() {
                        let s = hi[i] - v[i];
                        zu[i] = zu[i].min(KAPPA_SIGMA * mu / s).max(mu / (KAPPA_SIGMA * s));
                    }
                }
                last_alpha = alpha;
                last_alpha_z = alpha_z;
                last_ls = ls;
                last_soc = soc_used;
                last_watchdog = watchdog_step;
            } else if !need_restoration {
                // non-finite values at the tiny step: treat as failure
                need_restoration = true;
            }
        }

        if need_restoration {
            // W&B 2006 A-9: feasibility restoration; the adaptive μ goes
            // on in its fixed mode (NWW 2009 §4)
            if let Some(am) = adaptive.as_mut() {
                if am.free {
                    am.free = false;
                    stats.fixed_mu_switches += 1;
                }
            }
            watchdog = None;
            shortened_in_a_row = 0;
            if is_resto || m == 0 || errs.c_inf <= opts.tol {
                status = if errs.e0 <= opts.acceptable_tol && errs.viol <= ACCEPTABLE_CONSTR_VIOL {
                    Status::Acceptable
                } else {
                    Status::NumericalFailure
                };
                break;
            }
            let theta = norm_1(&c);
            let phi = barrier(&lo, &hi, &v, f, mu);
            filter.augment(theta, phi, GAMMA_THETA, GAMMA_PHI);
            stats.restoration_phases += 1;
            let budget = ctx
                .max_iter
                .saturating_sub(iter + stats.restoration_iterations);
            let res = restoration::restore(
                &prob, &v, &zl, &zu, mu, &filter, opts, hooks, ctx.start, budget, &mut stats,
            );
            match res {
                RestoOutcome::Success {
                    v: vnew,
                    z_l,
                    z_u,
                    reset_filter,
                } => {
                    v.copy_from_slice(&vnew);
                    for i in 0..nv {
                        zl[i] = if lo[i].is_finite() {
                            if z_l[i] > BOUND_MULT_RESET || z_l[i] <= 0.0 {
                                1.0
                            } else {
                                z_l[i]
                            }
                        } else {
                            0.0
                        };
                        zu[i] = if hi[i].is_finite() {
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
                        filter.reset();
                    }
                    f = prob.eval_f(&v);
                    prob.eval_grad(&v, &mut grad);
                    prob.eval_c(&v, &mut c);
                    prob.eval_jac(&v, &mut jac);
                    if !f.is_finite() || !all_finite(&grad) || !all_finite(&c) || !all_finite(&jac)
                    {
                        status = Status::NumericalFailure;
                        break;
                    }
                    least_squares_y(&mut kkt, &jac, &grad, &zl, &zu, &mut rhs, &mut y, nv);
                    last_alpha = 1.0;
                    last_alpha_z = 1.0;
                    last_ls = 0;
                    last_soc = false;
                    last_watchdog = false;
                }
                RestoOutcome::Failed(s) => {
                    status = s;
                    break;
                }
            }
        }
        iter += 1;
    }

    // ---- outputs in user space ----
    stats.iterations = iter;
    stats.factorizations += kkt.factorizations;
    stats.inertia_corrections += kkt.inertia_corrections;
    stats.linear_solver_time += kkt.time;
    let df = prob.obj_scale;
    let mut x = vec![0.0; prob.n_user];
    prob.user_x(&v, &mut x);
    let mut z_l = vec![0.0; prob.n_user];
    let mut z_u = vec![0.0; prob.n_user];
    for (k, &i) in prob.free.iter().enumerate() {
        z_l[i] = zl[k] / df;
        z_u[i] = zu[k] / df;
    }
    let lambda: Vec<f64> = (0..m).map(|i| y[i] * prob.row_scale[i] / df).collect();
    let mut comp: f64 = 0.0;
    for i in 0..nv {
        if lo[i].is_finite() {
            comp = comp.max(((v[i] - lo[i]) * zl[i]).abs());
        }
        if hi[i].is_finite() {
            comp = comp.max(((hi[i] - v[i]) * zu[i]).abs());
        }
    }
    Ok(Outcome {
        status,
        x,
        z_l,
        z_u,
        lambda,
        scaled_error: errs.e0,
        complementarity: comp / df,
        stats,
        hook_fired,
    })
}

/// Least-squares multiplier estimate (W&B 2006 §3.6):
/// `[I Jᵀ; J 0] [w; y] = [−(∇f − z_l + z_u); 0]`, discarded if `‖y‖∞ > 1e3`.
#[allow(clippy::too_many_arguments)]
fn least_squares_y(
    kkt: &mut KktSystem,
    jac: &[f64],
    grad: &[f64],
    zl: &[f64],
    zu: &[f64],
    rhs: &mut [f64],
    y: &mut [f64],
    nv: usize,
) {
    let ones = vec![1.0; nv];
    y.iter_mut().for_each(|v| *v = 0.0);
    if !kkt.factorize(None, &ones, jac) {
        return;
    }
    for i in 0..nv {
        rhs[i] = -(grad[i] - zl[i] + zu[i]);
    }
    for r in rhs[nv..].iter_mut() {
        *r = 0.0;
    }
    kkt.solve(rhs);
    let sol = &rhs[nv..];
    if all_finite(sol) && norm_inf(sol) <= MULT_INIT_MAX {
        y.copy_from_slice(sol);
    }
}

/// Every variable is fixed and there are no inequality rows: nothing to
/// optimise, only feasibility to report.
fn all_fixed(prob: &Problem, opts: &Options) -> Outcome {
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
        hook_fired: false,
    }
}

#[cfg(test)]
mod tests {
    use super::{kkt_error, AdaptiveMu, KKT_RED_FACT, KKT_RED_ITERS};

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
        let (lo, hi, v) = ([0.0], [2.0], [0.5]);
        let (zl, zu) = ([2.0], [1.0]);
        let dual = [3.0];
        let c = [1.0, -1.0];
        let want = 9.0 / 1.0 + (1.0 + 1.0) / 2.0 + (1.0 + 2.25) / 2.0;
        let got = kkt_error(&lo, &hi, &v, &zl, &zu, &dual, &c);
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
    }
}
