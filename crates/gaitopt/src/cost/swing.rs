//! Additive leg-swing costs for massless legs (§4's swing term, §11), per
//! stride, as closed-form functions of each leg's swing time and the
//! stride length. The derivation is in the manual
//! (`docs/src/guide/swing.md`).
//!
//! * **Bang-coast-bang** (appendix B in the hip's frame). A point-mass foot
//!   of mass m_f moves relative to a hip that moves at the mean speed V. At
//!   lift-off and at touchdown the foot is at rest on the ground, so it
//!   moves at −V relative to the hip; in between it must gain the stance
//!   sweep V t_st ahead of the hip in the swing time t_sw. The least work is
//!   an impulse to the coast velocity u = D/t_sw − V, a coast, and an
//!   impulse back to −V. Each impulse passes the relative velocity through
//!   zero, so per swing W⁺ = W⁻ = m_f (u² + V²)/2, priced b1 W⁺ + b2 W⁻.
//! * **Power law.** A cost rate c f^k of the stride frequency f = V/D
//!   (Kuo 2001 uses k = 4 on the step frequency, 2f: the factor 2^k is in c),
//!   so c f^k T = c (V/D)^(k−1) per stride.

use std::fmt;

/// A swing cost's form, as named in TOML (`swing_cost`) and on the command
/// line (`--swing-cost`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SwingKind {
    /// No swing cost: massless legs swing for free (the paper's models).
    #[default]
    None,
    /// Appendix B's bang-coast-bang swing of a point-mass foot relative to
    /// the hip, with `swing_foot_mass`.
    BangCoastBang,
    /// c f^k per unit time, with `swing_coefficient` and `swing_exponent`.
    PowerLaw,
}

impl SwingKind {
    /// TOML and CLI name.
    pub fn name(self) -> &'static str {
        match self {
            SwingKind::None => "none",
            SwingKind::BangCoastBang => "bang-coast-bang",
            SwingKind::PowerLaw => "power-law",
        }
    }
}

impl fmt::Display for SwingKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A swing cost with its parameters, ready to evaluate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SwingCost {
    /// Bang-coast-bang swing of a foot of mass `foot_mass` (body masses,
    /// per leg), its work priced b1 W⁺ + b2 W⁻.
    BangCoastBang {
        /// m_f, body masses per leg.
        foot_mass: f64,
        /// Inverse efficiency of positive work.
        b1: f64,
        /// Inverse efficiency of negative work.
        b2: f64,
    },
    /// c f^k per unit time, f = V/D the stride frequency.
    PowerLaw {
        /// c (cost per unit time at f = 1).
        coefficient: f64,
        /// k.
        exponent: f64,
    },
}

/// A function of two variables with its gradient and Hessian:
/// (value, [∂a, ∂b], [∂aa, ∂ab, ∂bb]).
pub type Second2 = (f64, [f64; 2], [f64; 3]);

impl SwingCost {
    /// Whether the cost depends on each leg's swing time (else on D only).
    pub fn uses_swing_time(&self) -> bool {
        matches!(self, SwingCost::BangCoastBang { .. })
    }

    /// One leg's bang-coast-bang work per swing, W⁺ = W⁻ = m_f (u² + V²)/2
    /// with u = D/t_sw − V, for `foot_mass` m_f.
    pub fn bang_coast_bang_work(
        foot_mass: f64,
        speed: f64,
        stride_length: f64,
        swing_time: f64,
    ) -> f64 {
        let u = stride_length / swing_time - speed;
        0.5 * foot_mass * (u * u + speed * speed)
    }

    /// One leg's bang-coast-bang cost per swing, (b1 + b2) W⁺, as a
    /// function of (t_sw, D) at speed V, with its derivatives.
    fn per_swing(foot_mass: f64, b: f64, speed: f64, d: f64, s: f64) -> Second2 {
        let a = 0.5 * foot_mass * b;
        let u = d / s - speed;
        let (us, ud) = (-d / (s * s), 1.0 / s);
        let (uss, usd) = (2.0 * d / (s * s * s), -1.0 / (s * s));
        (
            a * (u * u + speed * speed),
            [2.0 * a * u * us, 2.0 * a * u * ud],
            [
                2.0 * a * (us * us + u * uss),
                2.0 * a * (us * ud + u * usd),
                2.0 * a * ud * ud,
            ],
        )
    }

    /// The cost of leg `leg`'s swing per stride as a function of (t_sw, D)
    /// at speed V: the bang-coast-bang swing, or for the power law half of
    /// c (V/D)^(k−1) (each leg's share; it does not depend on t_sw).
    pub fn leg(&self, speed: f64, stride_length: f64, swing_time: f64) -> Second2 {
        match *self {
            SwingCost::BangCoastBang { foot_mass, b1, b2 } => {
                Self::per_swing(foot_mass, b1 + b2, speed, stride_length, swing_time)
            }
            SwingCost::PowerLaw {
                coefficient,
                exponent,
            } => {
                let d = stride_length;
                let k1 = exponent - 1.0;
                let v = 0.5 * coefficient * (speed / d).powf(k1);
                (
                    v,
                    [0.0, -k1 * v / d],
                    [0.0, 0.0, k1 * (k1 + 1.0) * v / (d * d)],
                )
            }
        }
    }

    /// The swing cost per stride of both legs, with swing times `t_sw`.
    pub fn per_stride(&self, speed: f64, stride_length: f64, swing_times: [f64; 2]) -> f64 {
        swing_times
            .iter()
            .map(|&s| self.leg(speed, stride_length, s).0)
            .sum()
    }

    /// A short description with the parameters, e.g.
    /// `bang-coast-bang (m_f = 0.05)`.
    pub fn label(&self) -> String {
        match *self {
            SwingCost::BangCoastBang { foot_mass, .. } => {
                format!("bang-coast-bang (m_f = {foot_mass})")
            }
            SwingCost::PowerLaw {
                coefficient,
                exponent,
            } => format!("power-law (c = {coefficient}, k = {exponent})"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of (value, gradient) against the closed forms.
    fn check(c: SwingCost, v: f64, d: f64, s: f64) {
        let h = 1e-6;
        let (f, g, hh) = c.leg(v, d, s);
        let fs = |s: f64, d: f64| c.leg(v, d, s);
        let num_gs = (fs(s + h, d).0 - fs(s - h, d).0) / (2.0 * h);
        let num_gd = (fs(s, d + h).0 - fs(s, d - h).0) / (2.0 * h);
        let num_hss = (fs(s + h, d).1[0] - fs(s - h, d).1[0]) / (2.0 * h);
        let num_hsd = (fs(s, d + h).1[0] - fs(s, d - h).1[0]) / (2.0 * h);
        let num_hdd = (fs(s, d + h).1[1] - fs(s, d - h).1[1]) / (2.0 * h);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs()));
        assert!(f.is_finite());
        for (a, b) in [
            (g[0], num_gs),
            (g[1], num_gd),
            (hh[0], num_hss),
            (hh[1], num_hsd),
            (hh[2], num_hdd),
        ] {
            assert!(close(a, b), "{c:?}: {a} vs {b}");
        }
    }

    #[test]
    fn closed_form_derivatives_match_differences() {
        let bcb = SwingCost::BangCoastBang {
            foot_mass: 0.05,
            b1: 1.0,
            b2: 0.8,
        };
        let pl = SwingCost::PowerLaw {
            coefficient: 0.3,
            exponent: 4.0,
        };
        for (v, d, s) in [(0.4, 1.4, 1.7), (1.2, 2.5, 0.6), (0.1, 0.5, 2.0)] {
            check(bcb, v, d, s);
            check(pl, v, d, s);
        }
    }

    #[test]
    fn a_half_duty_swing_costs_m_f_v_squared_each_way() {
        // duty factor 1/2: t_sw = T/2, so u = D/t_sw − V = V and
        // W⁺ = m_f (V² + V²)/2 = m_f V² (physics notes, appendix B)
        let (m, v, d) = (0.05, 0.4, 1.36);
        let w = SwingCost::bang_coast_bang_work(m, v, d, 0.5 * d / v);
        assert!((w - m * v * v).abs() < 1e-15);
    }
}
