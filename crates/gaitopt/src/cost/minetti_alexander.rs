//! The Alexander–Minetti quasi-steady muscle (Minetti & Alexander 1997, J.
//! Theor. Biol. 186:467; paper §5.1, fig. 2): force F_m = a F0 φ(v′) and
//! metabolic rate a F0 v_max γ(v′), v′ = v_m / v_max (shortening positive),
//! so g(v_m) = v_max γ(v′)/φ(v′) in the C_g form.

use num_dual::{Dual2_64, DualNum};
use serde::Serialize;

/// Half-width (in v′) of the polynomial blend that smooths φ's kink at
/// v′ = 0 (supplement §2.2, q = 3: a quintic matching value, slope and
/// curvature of both pieces, so the optimiser sees a C² function).
pub const BLEND_HALF_WIDTH: f64 = 0.02;
/// Smoothing of φ's positive part where φ appears as a capacity or divisor.
const PHI_FLOOR: f64 = 0.02;

/// Parameters of the muscle, with the blend precomputed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MinettiAlexander {
    /// Isometric force F0 at full activation.
    pub f0: f64,
    /// Maximum shortening velocity v_max.
    pub vmax: f64,
    /// Hill's curvature constant G (the inverse of a/F0).
    pub curvature: f64,
    /// φ and its first two derivatives at −δ (lengthening piece) and +δ (shortening piece).
    #[serde(skip)]
    ends: [f64; 6],
}

fn phi_shortening<T: DualNum<Primitive = f64> + Copy>(v: T, g: f64) -> T {
    // (1 − v′)/(1 + G v′)
    (-v + 1.0) / (v * g + 1.0)
}

fn phi_lengthening<T: DualNum<Primitive = f64> + Copy>(v: T, g: f64) -> T {
    // 1.8 − 0.8 (1 + v′)/(1 − 7.56 G v′)
    -((v + 1.0) * 0.8) / (-(v * (7.56 * g)) + 1.0) + 1.8
}

fn derivs(f: impl Fn(Dual2_64) -> Dual2_64, x: f64) -> (f64, f64, f64) {
    let r = f(Dual2_64::from_re(x).derivative());
    (r.re, r.v1, r.v2)
}

impl MinettiAlexander {
    /// A muscle with isometric force `f0`, maximum shortening velocity
    /// `vmax` and curvature `curvature` (default 4).
    pub fn new(f0: f64, vmax: f64, curvature: f64) -> Self {
        let d = BLEND_HALF_WIDTH;
        let (a0, a1, a2) = derivs(|v| phi_lengthening(v, curvature), -d);
        let (b0, b1, b2) = derivs(|v| phi_shortening(v, curvature), d);
        MinettiAlexander {
            f0,
            vmax,
            curvature,
            ends: [a0, a1, a2, b0, b1, b2],
        }
    }

    /// φ(v′), the normalised force capacity, with the kink at 0 blended.
    #[inline]
    pub fn phi<T: DualNum<Primitive = f64> + Copy>(&self, v: T) -> T {
        let d = BLEND_HALF_WIDTH;
        let x = v.re();
        if x >= d {
            phi_shortening(v, self.curvature)
        } else if x <= -d {
            phi_lengthening(v, self.curvature)
        } else {
            // quintic Hermite on u ∈ [0, 1], v′ = −δ + 2δ u
            let l = 2.0 * d;
            let u = (v + d) / l;
            let u2 = u * u;
            let u3 = u2 * u;
            let u4 = u3 * u;
            let u5 = u4 * u;
            let h0 = -(u3 * 10.0) + u4 * 15.0 - u5 * 6.0 + 1.0;
            let h1 = u - u3 * 6.0 + u4 * 8.0 - u5 * 3.0;
            let h2 = (u2 - u3 * 3.0 + u4 * 3.0 - u5) * 0.5;
            let h3 = u3 * 10.0 - u4 * 15.0 + u5 * 6.0;
            let h4 = -(u3 * 4.0) + u4 * 7.0 - u5 * 3.0;
            let h5 = (u3 - u4 * 2.0 + u5) * 0.5;
            let e = &self.ends;
            h0 * e[0]
                + h1 * (l * e[1])
                + h2 * (l * l * e[2])
                + h3 * e[3]
                + h4 * (l * e[4])
                + h5 * (l * l * e[5])
        }
    }

    /// γ(v′), the normalised metabolic rate at full activation.
    #[inline]
    pub fn gamma<T: DualNum<Primitive = f64> + Copy>(&self, v: T) -> T {
        let v2 = v * v;
        (v * 0.506 + v2 * 2.46 + 0.054) / (-(v * 1.13) + v2 * 12.8 - v2 * v * 1.64 + 1.0)
    }

    /// g(v_m) = v_max γ/φ, the metabolic cost per unit muscle force.
    #[inline]
    pub fn g<T: DualNum<Primitive = f64> + Copy>(&self, vm: T) -> T {
        let v = vm / self.vmax;
        let phi = super::smooth_positive(self.phi(v), PHI_FLOOR);
        self.gamma(v) * self.vmax / phi
    }

    /// The force–velocity capacity F0 [φ(v_m / v_max)]⁺ (smoothed).
    #[inline]
    pub fn capacity<T: DualNum<Primitive = f64> + Copy>(&self, vm: T) -> T {
        super::smooth_positive(self.phi(vm / self.vmax), PHI_FLOOR) * self.f0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_matches_both_pieces_and_is_smooth_across_zero() {
        let m = MinettiAlexander::new(3.0, 0.8, 4.0);
        // the blend rounds the kink (slopes −0.8(1 + 7.56 G) and −(1 + G)) from above
        assert!(
            m.phi(0.0f64) > 1.0 && m.phi(0.0f64) < 1.15,
            "{}",
            m.phi(0.0f64)
        );
        assert!((m.phi(0.5f64) - 0.5 / 3.0).abs() < 1e-12);
        assert!((m.phi(-0.5f64) - (1.8 - 0.8 * 0.5 / (1.0 + 7.56 * 4.0 * 0.5))).abs() < 1e-12);
        assert!(m.phi(1.0f64).abs() < 1e-12);
        // C² at the blend ends
        for x in [-BLEND_HALF_WIDTH, BLEND_HALF_WIDTH] {
            let below = derivs(|v| m.phi(v), x - 1e-9);
            let above = derivs(|v| m.phi(v), x + 1e-9);
            assert!((below.0 - above.0).abs() < 1e-7);
            assert!((below.1 - above.1).abs() < 1e-5);
            assert!((below.2 - above.2).abs() < 1e-2 * below.2.abs().max(1.0));
        }
        // g is positive and grows with shortening speed
        assert!(m.g(0.0f64) > 0.0 && m.g(0.0f64) < m.g(0.4f64) && m.g(-0.4f64) > 0.0);
    }
}
