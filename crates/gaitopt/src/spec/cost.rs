//! What the optimiser minimises: the cost expression and its parameters.

use crate::cost::{CostExpr, CostModel, CostTerm, GFunction, MinettiAlexander, TermKind};
use std::fmt;

/// The cost of a problem (§5.1) with every parameter of its terms.
#[derive(Debug, Clone, PartialEq)]
pub struct CostSpec {
    /// A weighted sum of `work`, `generalized`, `minetti-alexander`,
    /// `force-power`, e.g. `0.9*work + 0.1*force-power`. Default `work`.
    pub expr: CostExpr,
    /// Inverse efficiency of positive work b1, ≥ 0. Default 1.
    pub b1: f64,
    /// Inverse efficiency of negative work b2, ≥ 0. Default 1.
    pub b2: f64,
    /// Smoothing ε of [P]± (supplement §2.1), in [0, 1]. Default 0: the
    /// exact work cost, through slack variables ([`crate::cost::ExactWork`]);
    /// the paper's presets use its ε = 0.01.
    pub smoothing: f64,
    /// Exponent β of the force-power cost ∫ F_m^β, in [1, 4]. Default 2.
    pub beta: f64,
    /// g(v) of the generalized cost ∫ F_m g(v_m) dt. Default `v^2`.
    pub g: GFunction,
    /// Constant added to g of the generalized and Minetti–Alexander costs
    /// (a linear force cost). Default 0.
    pub g_constant: f64,
    /// ρ of the control smoothing ρ Σ (u_{i+1} − 2u_i + u_{i−1})² that
    /// removes trapezoidal collocation's alternating-force null space (u = F,
    /// or Ḟ for springy legs), in [0, 1e-2]. Reported apart from the cost.
    /// Default 1e-6.
    pub force_regularization: f64,
}

/// Default smoothing ε of [P]±: 0, the exact work cost. (The paper's
/// supplement, §2.1, smooths with ε = 0.01; its presets keep that.)
pub const DEFAULT_SMOOTHING: f64 = 0.0;
/// Default exponent β of the force-power cost.
pub const DEFAULT_BETA: f64 = 2.0;
/// Default ρ of the control smoothing.
pub const DEFAULT_FORCE_REGULARIZATION: f64 = 1e-6;

impl Default for CostSpec {
    fn default() -> Self {
        CostSpec {
            expr: CostExpr::default(),
            b1: 1.0,
            b2: 1.0,
            smoothing: DEFAULT_SMOOTHING,
            beta: DEFAULT_BETA,
            g: GFunction::default(),
            g_constant: 0.0,
            force_regularization: DEFAULT_FORCE_REGULARIZATION,
        }
    }
}

impl fmt::Display for CostSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.expr.fmt(f)
    }
}

impl CostSpec {
    /// Whether a term of this kind has a positive or zero weight in the sum.
    pub fn uses(&self, kind: TermKind) -> bool {
        self.expr.uses(kind)
    }

    /// Whether the cost is Minetti–Alexander's, as a term or as the g of
    /// the generalized cost: it then needs the muscle's F0 and v_max.
    pub fn uses_minetti_alexander(&self) -> bool {
        self.uses(TermKind::MinettiAlexander)
            || (self.uses(TermKind::Generalized) && self.g == GFunction::MinettiAlexander)
    }

    /// The cost model with its parameters; `muscle` is the Minetti–Alexander
    /// muscle of the spec, if F0 and v_max are set.
    pub fn model(&self, muscle: Option<MinettiAlexander>) -> CostModel {
        let muscle = muscle.unwrap_or_else(|| MinettiAlexander::new(1.0, 1.0, 4.0));
        let terms = self
            .expr
            .terms
            .iter()
            .map(|&(w, kind)| {
                let term = match kind {
                    TermKind::Work => CostTerm::Work {
                        b1: self.b1,
                        b2: self.b2,
                        smoothing: self.smoothing,
                    },
                    TermKind::Generalized => match &self.g {
                        GFunction::Polynomial(c) => CostTerm::Polynomial {
                            coeffs: c.clone(),
                            constant: self.g_constant,
                        },
                        GFunction::MinettiAlexander => CostTerm::MinettiAlexander {
                            muscle,
                            constant: self.g_constant,
                        },
                    },
                    TermKind::MinettiAlexander => CostTerm::MinettiAlexander {
                        muscle,
                        constant: self.g_constant,
                    },
                    TermKind::ForcePower => CostTerm::ForcePower { beta: self.beta },
                };
                (w, term)
            })
            .collect();
        CostModel { terms }
    }
}
