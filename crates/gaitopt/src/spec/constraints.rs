//! The bounds and relations a gait must satisfy, and the muscle behind
//! the force–velocity bounds.

use crate::cost::MinettiAlexander;
use serde::{Deserialize, Serialize};

/// Force–velocity relation of the muscle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceVelocityKind {
    /// F_m ≤ F0 (1 − v_m / v_max).
    Linear,
    /// F_m ≤ F0 φ(v_m / v_max) (Alexander–Minetti).
    MinettiAlexander,
}

/// The muscle of the force–velocity bounds and of the Minetti–Alexander
/// cost (§5.1, §7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleSpec {
    /// Isometric force F0 (body weights; knee moment for kneed legs).
    pub f0: Option<f64>,
    /// Maximum shortening velocity v_max (√(g l); rad·√(g/l) for kneed legs).
    pub vmax: Option<f64>,
    /// Hill curvature G of the Minetti–Alexander muscle, in (0, 20]. Default 4.
    pub curvature: f64,
}

/// Default Hill curvature G of the Minetti–Alexander muscle.
pub const DEFAULT_CURVATURE: f64 = 4.0;

impl Default for MuscleSpec {
    fn default() -> Self {
        MuscleSpec {
            f0: None,
            vmax: None,
            curvature: DEFAULT_CURVATURE,
        }
    }
}

impl MuscleSpec {
    /// The Minetti–Alexander muscle, if F0 and v_max are set.
    pub fn minetti_alexander(&self) -> Option<MinettiAlexander> {
        match (self.f0, self.vmax) {
            (Some(f0), Some(vmax)) => Some(MinettiAlexander::new(f0, vmax, self.curvature)),
            _ => None,
        }
    }
}

/// Default maximum leg force F_max (body weights), as in the paper.
pub const DEFAULT_MAX_LEG_FORCE: f64 = 3.0;
/// Default maximum leg length l_max (leg lengths).
pub const DEFAULT_MAX_LEG_LENGTH: f64 = 1.0;
/// Default shortest single stance ε_t (time units √(l/g)).
pub const DEFAULT_MIN_STANCE_TIME: f64 = 0.01;
/// Force-rate bound of the springy models when none is given (the paper's 20).
pub const DEFAULT_SPRINGY_FORCE_RATE_MAX: f64 = 20.0;

/// The constraints of a problem (§5.2, §6–§9) beyond the dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraints {
    /// Maximum compressive leg force F_max (body weights), in (0, 100]. Default 3.
    pub max_leg_force: f64,
    /// Maximum leg length l_max (leg lengths), in [0.5, 1]. Default 1.
    pub max_leg_length: f64,
    /// Minimum leg length l_min during stance (springy optima drift to deep
    /// crouches without it).
    pub min_leg_length: Option<f64>,
    /// Force–velocity bound on the muscle: `linear` (F_m ≤ F0 (1 − v_m/v_max);
    /// for a kneed leg this is eq. 8.1 on the knee moment) or
    /// `minetti-alexander` (F_m ≤ F0 φ(v_m/v_max)). The Minetti–Alexander
    /// cost always applies its own bound.
    pub force_velocity: Option<ForceVelocityKind>,
    /// Bound on the knee moment |M| (kneed models).
    pub max_knee_moment: Option<f64>,
    /// Force-rate bound |Ḟ| ≤ r (body weights per time unit); forces then
    /// start and end every stance at 0. Springy models always have one
    /// ([`DEFAULT_SPRINGY_FORCE_RATE_MAX`]).
    pub force_rate_max: Option<f64>,
    /// Second-derivative bound |F̈| ≤ q; forces then start and end every
    /// stance at 0 with zero slope outside it.
    pub force_accel_max: Option<f64>,
    /// Imposed left–right symmetry: stance 2 is stance 1 shifted by half a
    /// stride (only for the symmetric structures `s1 f s2 f`, `s1 d s2 d`).
    pub symmetric: bool,
    /// Shortest allowed single-stance phase ε_t (time units), in (0, T/4). Default 0.01.
    pub min_stance_time: f64,
}

impl Default for Constraints {
    fn default() -> Self {
        Constraints {
            max_leg_force: DEFAULT_MAX_LEG_FORCE,
            max_leg_length: DEFAULT_MAX_LEG_LENGTH,
            min_leg_length: None,
            force_velocity: None,
            max_knee_moment: None,
            force_rate_max: None,
            force_accel_max: None,
            symmetric: false,
            min_stance_time: DEFAULT_MIN_STANCE_TIME,
        }
    }
}
