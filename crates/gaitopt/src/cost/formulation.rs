//! How a cost was put to the solver: exactly, or with its kinks smoothed.
//! Every output names it, so a number is never read as the other one.

use super::minetti_alexander::BLEND_HALF_WIDTH;
use super::{CostModel, CostTerm};
use serde::{Deserialize, Serialize};
use std::fmt;

/// The formulation of a cost model as solved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CostFormulation {
    /// No kink is smoothed: the work cost's [P]± is split into slacks
    /// (exact at an optimum), and every other term is smooth as written.
    Exact,
    /// A kink is smoothed: the work cost's [P]± by (±P + √(P² + ε²))/2
    /// (supplement §2.1), or Minetti–Alexander's φ by its polynomial blend.
    Smoothed,
}

impl CostFormulation {
    /// The lower-case name written to every output: `exact` or `smoothed`.
    pub fn as_str(self) -> &'static str {
        match self {
            CostFormulation::Exact => "exact",
            CostFormulation::Smoothed => "smoothed",
        }
    }
}

impl fmt::Display for CostFormulation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl CostModel {
    /// The formulation of this cost and its smoothing width: ε of the work
    /// cost's [P]± (in units of power), or else the half-width in v′ of
    /// Minetti–Alexander's φ blend; 0 when exact.
    pub fn formulation(&self) -> (CostFormulation, f64) {
        let mut width: f64 = 0.0;
        for (_, t) in &self.terms {
            match t {
                CostTerm::Work { smoothing, .. } => width = width.max(*smoothing),
                CostTerm::MinettiAlexander { .. } if width == 0.0 => width = BLEND_HALF_WIDTH,
                _ => {}
            }
        }
        if width > 0.0 {
            (CostFormulation::Smoothed, width)
        } else {
            (CostFormulation::Exact, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_costs_are_exact_only_without_epsilon_and_ma_is_always_blended() {
        assert_eq!(
            CostModel::work(1.0, 1.0, 0.0).formulation(),
            (CostFormulation::Exact, 0.0)
        );
        assert_eq!(
            CostModel::work(4.0, 0.8, 0.01).formulation(),
            (CostFormulation::Smoothed, 0.01)
        );
        let force = CostModel {
            terms: vec![(1.0, CostTerm::ForcePower { beta: 2.0 })],
        };
        assert_eq!(force.formulation().0, CostFormulation::Exact);
        let ma = CostModel {
            terms: vec![(
                1.0,
                CostTerm::MinettiAlexander {
                    muscle: crate::cost::MinettiAlexander::new(1.0, 1.0, 4.0),
                    constant: 0.0,
                },
            )],
        };
        assert_eq!(
            ma.formulation(),
            (CostFormulation::Smoothed, BLEND_HALF_WIDTH)
        );
    }
}
