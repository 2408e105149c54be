//! The quality-function oracle (Nocedal, Wächter & Waltz 2009 §3; Ipopt's
//! `QualityFunctionMuOracle`, 2-norm-squared form, optionally with its
//! centrality term).

use crate::options::{MuOracle, MuStrategy, Options};

use super::iterate::KAPPA_D;
use super::vector::all_finite;
use super::Solver;

/// Ipopt's `quality_function_max_section_steps`.
const QF_SECTION_STEPS: usize = 8;

/// The quality-function oracle's two directions, the affine (μ = 0) and the
/// centring one (∂/∂μ), allocated only when that oracle is in use.
pub(super) struct QualityFunction {
    pub aff: Vec<f64>,
    pub cen: Vec<f64>,
}

impl QualityFunction {
    /// Work vectors of `dim` (the KKT system's size) if `opts` use the
    /// quality function, else empty.
    pub fn new(opts: &Options, dim: usize) -> QualityFunction {
        let used =
            opts.mu_strategy == MuStrategy::Adaptive && opts.mu_oracle == MuOracle::QualityFunction;
        let n = if used { dim } else { 0 };
        QualityFunction {
            aff: vec![0.0; n],
            cen: vec![0.0; n],
        }
    }
}

impl Solver<'_, '_> {
    /// The Newton step is affine in μ, `d(μ) = d_aff + μ d_1`, so two
    /// back-solves with the factorized matrix give it for every μ; μ
    /// minimises the linearized KKT error after the step cut to the boundary,
    /// `q(μ) = (1 − α_d)² ‖∇L‖²/n + (1 − α_p)² ‖c‖²/m + ‖(s + α_p Δs)∘(z + α_d Δz)‖²/N`,
    /// by a golden-section search over `ln μ ∈ [ln μ_lo, ln μ_hi]`; with
    /// [`Options::quality_function_centrality`] plus Ipopt's `C/ξ³`. `None`
    /// when a back-solve is not finite.
    pub(super) fn quality_function_mu(&mut self, (mu_lo, mu_hi): (f64, f64)) -> Option<f64> {
        let (prob, it) = (&self.prob, &self.it);
        let (lo, hi, v, zl, zu) = (&prob.lo, &prob.hi, &it.v, &it.zl, &it.zu);
        let (grad, jty, c, dual_res) = (&it.grad, &it.jty, &it.c, &it.dual_res);
        let (tau, centrality_on) = (it.tau, self.opts.quality_function_centrality);
        let (aff, cen) = (&mut self.quality.aff, &mut self.quality.cen);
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
        self.newton.kkt.solve_unrefined(aff);
        self.newton.kkt.solve_unrefined(cen);
        let (aff, cen) = (&*aff, &*cen);
        if !all_finite(aff) || !all_finite(cen) {
            return None;
        }
        let per = |t: f64, n: usize| if n > 0 { t / n as f64 } else { 0.0 };
        let quality = Quality {
            lo,
            hi,
            v,
            zl,
            zu,
            aff,
            cen,
            tau,
            centrality_on,
            d2: per(dual_res.iter().map(|a| a * a).sum(), nv),
            p2: per(c.iter().map(|a| a * a).sum(), m),
        };
        golden_section(|mu| quality.at(mu), mu_lo, mu_hi)
    }
}

/// `q(μ)` of one iterate, for the two back-solved directions.
struct Quality<'a> {
    lo: &'a [f64],
    hi: &'a [f64],
    v: &'a [f64],
    zl: &'a [f64],
    zu: &'a [f64],
    aff: &'a [f64],
    cen: &'a [f64],
    tau: f64,
    centrality_on: bool,
    /// `‖∇L‖²/n` and `‖c‖²/m`.
    d2: f64,
    p2: f64,
}

impl Quality<'_> {
    /// Two passes, nothing stored: the step lengths, then the
    /// complementarity at the end of the cut step.
    fn at(&self, mu: f64) -> f64 {
        let (lo, hi, v, zl, zu) = (self.lo, self.hi, self.v, self.zl, self.zu);
        let (aff, cen, tau) = (self.aff, self.cen, self.tau);
        let nv = v.len();
        let per = |t: f64, n: usize| if n > 0 { t / n as f64 } else { 0.0 };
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
        let centrality = if self.centrality_on && nb > 0 && psum > 0.0 {
            let xi = (pmin / (psum / nb as f64)).max(1e-300);
            c2 / xi.powi(3)
        } else {
            0.0
        };
        (1.0 - ad).powi(2) * self.d2 + (1.0 - ap).powi(2) * self.p2 + c2 + centrality
    }
}

/// The minimiser of `q` over `ln μ ∈ [ln μ_lo, ln μ_hi]` by a golden-section
/// search of [`QF_SECTION_STEPS`] steps, or μ_lo if that is better (`None`
/// if no value is finite).
fn golden_section(q: impl Fn(f64) -> f64, mu_lo: f64, mu_hi: f64) -> Option<f64> {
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
