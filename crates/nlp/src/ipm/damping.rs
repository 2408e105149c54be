//! Proximal damping after pinned line searches
//! ([`crate::Options::pinned_step_damping`]; not in Ipopt).
//!
//! A step cut 2³ times or more means the Newton model is wrong at the scale
//! of its own step: on a curved constraint manifold θ grows like α²‖d‖² and
//! the filter's corners at θ ≈ θ_k pin α, iteration after iteration, along
//! the same direction (springy k = 16, `f s1 d s2`: thousands of iterations
//! of α = 2⁻¹⁷ along one ‖d‖ ≈ 33 direction). As a trust-region radius
//! would shrink, a proximal term δ_p I on W shortens the next direction and
//! turns it towards the projected gradient; it decays after each full step,
//! so the local Newton steps are unchanged.

/// Backtracks (α ≤ α_max / 2³) after which the next Newton matrices get
/// the proximal damping. Over `reproduce --all` 2³ took fewer iterations
/// on the springy presets than 2⁴ and 2⁸ in each of four rounding variants
/// of the KKT factorisation, with every winner the same.
const DAMPING_BACKTRACKS: usize = 3;
/// First `δ_p` after a pinned line search: W&B's first inertia-correction
/// trial `δ_w^0`.
const DAMPING_INIT: f64 = 1e-4;
/// Factor by which `δ_p` grows after each pinned line search and shrinks
/// after each full step.
const DAMPING_GROWTH: f64 = 10.0;
/// Upper limit of `δ_p` (a steepest-descent-like step of length ‖∇φ‖/δ_p).
const DAMPING_MAX: f64 = 1e6;
/// Below this `δ_p` is dropped to exactly zero.
const DAMPING_OFF: f64 = 1e-8;

/// The damping `δ_p` added to the primal block of the Newton matrix.
pub(super) struct ProximalDamping {
    on: bool,
    pub delta_p: f64,
}

impl ProximalDamping {
    pub fn new(on: bool) -> ProximalDamping {
        ProximalDamping { on, delta_p: 0.0 }
    }

    /// Grow `δ_p` after a line search that accepted a step after
    /// `backtracks` halvings of at least [`DAMPING_BACKTRACKS`], shrink it
    /// after a full step.
    pub fn after_line_search(&mut self, backtracks: usize) {
        if !self.on {
            return;
        }
        if backtracks >= DAMPING_BACKTRACKS {
            self.delta_p = (DAMPING_GROWTH * self.delta_p).clamp(DAMPING_INIT, DAMPING_MAX);
        } else if backtracks == 0 {
            self.delta_p = if self.delta_p > DAMPING_OFF {
                self.delta_p / DAMPING_GROWTH
            } else {
                0.0
            };
        }
    }
}
