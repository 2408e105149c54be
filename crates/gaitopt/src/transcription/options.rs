//! Bounds and switches of the transcription that are not part of the layout.

use crate::cost::swing::SwingCost;
use crate::cost::MinettiAlexander;

/// Bounds and options the transcription needs besides the layout.
#[derive(Debug, Clone)]
pub struct TranscriptionOptions {
    /// F_max.
    pub max_leg_force: f64,
    /// l_max.
    pub max_leg_length: f64,
    /// l_min, if any.
    pub min_leg_length: Option<f64>,
    /// ε_t, the shortest single stance.
    pub min_stance_time: f64,
    /// |Ḟ| ≤ r: rows for springless legs, variable bounds for springy legs.
    pub force_rate_max: Option<f64>,
    /// |F̈| ≤ q.
    pub force_accel_max: Option<f64>,
    /// Linear force–velocity bound (F0, v_max) on the muscle.
    pub force_velocity_linear: Option<(f64, f64)>,
    /// Minetti–Alexander force–velocity capacity.
    pub force_velocity_ma: Option<MinettiAlexander>,
    /// |M| ≤ M_max for kneed legs.
    pub max_knee_moment: Option<f64>,
    /// Impose left–right symmetry (stance 2 = stance 1 shifted by D/2).
    pub symmetric: bool,
    /// ρ of the control smoothing penalty (0 to disable).
    pub control_regularization: f64,
    /// The additive leg-swing cost, if any ([`super::families::swing_cost`]).
    pub swing_cost: Option<SwingCost>,
    /// The average speed V (the swing cost's hip speed).
    pub speed: f64,
}
