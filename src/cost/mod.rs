//! Metabolic cost models (§5.1), as a cost *rate* in terms of the muscle force
//! F_m and signed shortening velocity v_m. Generic over the scalar for AD.

use num_dual::DualNum;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which cost is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CostKind {
    /// Work cost C_w = ∫ (b1 [P]⁺ + b2 [P]⁻) dt, eq. (5.1).
    #[default]
    Work,
}

impl CostKind {
    /// Name as used on the command line and in TOML.
    pub fn name(&self) -> &'static str {
        match self {
            CostKind::Work => "work",
        }
    }
}

impl fmt::Display for CostKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A cost model with its parameters resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CostModel {
    /// Work cost with inverse efficiencies b1 (positive work) and b2
    /// (negative work) and the supplement's ε-smoothing of [·]±.
    Work { b1: f64, b2: f64, smoothing: f64 },
}

impl CostModel {
    /// Metabolic rate for muscle force `fm` and shortening velocity `vm`.
    #[inline]
    pub fn rate<T: DualNum<Primitive = f64> + Copy>(&self, fm: T, vm: T) -> T {
        match *self {
            CostModel::Work { b1, b2, smoothing } => {
                // eq. (5.1) with P = F_m v_m, smoothed as in supplement §2.1:
                // [P]⁺ ≈ (P + sqrt(P² + ε²))/2, [P]⁻ ≈ (−P + sqrt(P² + ε²))/2.
                let p = fm * vm;
                let r = (p * p + smoothing * smoothing).sqrt();
                (p + r) * (0.5 * b1) + (r - p) * (0.5 * b2)
            }
        }
    }
}

/// Unsmoothed positive part [x]⁺.
#[inline]
pub fn positive_part(x: f64) -> f64 {
    x.max(0.0)
}

/// Unsmoothed negative part [x]⁻ = [−x]⁺.
#[inline]
pub fn negative_part(x: f64) -> f64 {
    (-x).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothed_work_rate_approaches_the_exact_positive_and_negative_parts() {
        let c = CostModel::Work {
            b1: 1.0,
            b2: 2.0,
            smoothing: 1e-6,
        };
        assert!((c.rate(2.0f64, 0.5) - 1.0).abs() < 1e-9);
        assert!((c.rate(2.0f64, -0.5) - 2.0).abs() < 1e-9);
        // at P = 0 the smoothing floor is (b1 + b2) ε / 2
        let c = CostModel::Work {
            b1: 1.0,
            b2: 1.0,
            smoothing: 0.01,
        };
        assert!((c.rate(1.0f64, 0.0) - 0.01).abs() < 1e-15);
    }
}
