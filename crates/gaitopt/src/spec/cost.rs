//! What the optimiser minimises: the cost expression and its parameters.

use crate::cost::swing::{SwingCost, SwingKind};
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
    /// The additive leg-swing cost (§11; [`crate::cost::swing`]). Default
    /// none: massless legs swing for free.
    pub swing: SwingSpec,
}

/// An additive leg-swing cost and its parameters, as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingSpec {
    /// `none`, `bang-coast-bang` or `power-law`. Default `none`.
    pub kind: SwingKind,
    /// m_f of the bang-coast-bang swing: a point mass at the foot, body
    /// masses per leg, in [0, 1]. Default 0.05.
    pub foot_mass: f64,
    /// c of the power law c f^k (cost per unit time at a stride frequency
    /// of 1), in [0, 1e3]; must be positive for `power-law`. Default 0.
    pub coefficient: f64,
    /// k of the power law, in (0, 8]. Default 4 (Kuo 2001).
    pub exponent: f64,
}

/// Default m_f of the bang-coast-bang swing: 0.05 body masses per leg.
/// A human leg is about 16 % of body mass with its centre of mass 0.45 l
/// below the hip and a radius of gyration of about 0.3 l, so its moment of
/// inertia about the hip is 0.16 (0.45² + 0.3²) ≈ 0.047 m l²: a point
/// mass of about 0.05 at the foot swings with the same kinetic energy.
pub const DEFAULT_SWING_FOOT_MASS: f64 = 0.05;
/// Default k of the power-law swing cost (Kuo 2001).
pub const DEFAULT_SWING_EXPONENT: f64 = 4.0;

impl Default for SwingSpec {
    fn default() -> Self {
        SwingSpec {
            kind: SwingKind::None,
            foot_mass: DEFAULT_SWING_FOOT_MASS,
            coefficient: 0.0,
            exponent: DEFAULT_SWING_EXPONENT,
        }
    }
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
            swing: SwingSpec::default(),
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

    /// The swing cost to add, if any (b1 and b2 price the bang-coast-bang
    /// swing's work).
    pub fn swing_cost(&self) -> Option<SwingCost> {
        let w = &self.swing;
        match w.kind {
            SwingKind::None => None,
            SwingKind::BangCoastBang => Some(SwingCost::BangCoastBang {
                foot_mass: w.foot_mass,
                b1: self.b1,
                b2: self.b2,
            }),
            SwingKind::PowerLaw => Some(SwingCost::PowerLaw {
                coefficient: w.coefficient,
                exponent: w.exponent,
            }),
        }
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
