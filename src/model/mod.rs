//! Leg models: how leg geometry and leg force map to the muscle force F_m and
//! the muscle-shortening velocity v_m that every cost model consumes (§5.2).
//!
//! Functions are generic over the scalar so that forward-mode dual numbers
//! (num-dual) give exact first and second derivatives per collocation node.

use num_dual::DualNum;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The biped's leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LegModel {
    /// Springless telescoping actuator (fig. 1a): F_m = F, v_m = l̇ (§5.2).
    #[default]
    Telescoping,
}

impl LegModel {
    /// Muscle force and signed shortening velocity (positive when the muscle
    /// does positive work) from the compressive leg force `force`, the leg
    /// length `length` and its rate `length_rate`.
    pub fn muscle<T: DualNum<Primitive = f64> + Copy>(
        &self,
        force: T,
        _length: T,
        length_rate: T,
    ) -> (T, T) {
        match self {
            // §5.2: the actuator is the muscle; it does positive work while the
            // leg lengthens against its compressive force.
            LegModel::Telescoping => (force, length_rate),
        }
    }

    /// Name as used on the command line and in TOML.
    pub fn name(&self) -> &'static str {
        match self {
            LegModel::Telescoping => "telescoping",
        }
    }
}

impl fmt::Display for LegModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Leg length and lengthening rate for a foot at horizontal offset
/// `dx = x − x_c` below a body at height `y` moving with (vx, vy).
/// l = sqrt(dx² + y²), l̇ = (dx·vx + y·vy)/l (physics notes, eq. 2.1 context).
#[inline]
pub fn leg_length_and_rate<T: DualNum<Primitive = f64> + Copy>(
    dx: T,
    y: T,
    vx: T,
    vy: T,
) -> (T, T) {
    let l = (dx * dx + y * y).sqrt();
    (l, (dx * vx + y * vy) / l)
}
