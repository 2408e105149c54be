//! How a library chooses the stride length at each speed: fixed, a power
//! law, or the optimal (free) stride of each speed.

use super::library::LibraryError;
use gaitopt::spec::Stride;
use serde::{Deserialize, Serialize};

/// How a library chooses the stride length D at each speed V
/// (non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StrideLaw {
    /// The same D at every speed.
    Fixed(f64),
    /// D = coefficient · V^exponent, e.g. the human-like D = 2.5 V^0.6 the
    /// paper's fig. 5 uses.
    Power {
        /// c in D = c V^e.
        coefficient: f64,
        /// e in D = c V^e.
        exponent: f64,
    },
    /// The optimal D at each speed: a free stride in [min, max], the one
    /// of least cost of transport. It needs a swing cost in the base spec
    /// (`swing_cost`): without one every optimum is the lower bound.
    Optimal {
        /// Lower bound of D.
        min: f64,
        /// Upper bound of D.
        max: f64,
    },
}

impl StrideLaw {
    /// The stride of a library gait at speed `speed`: fixed by the law, or
    /// free for [`StrideLaw::Optimal`].
    pub fn stride(&self, speed: f64) -> Stride {
        match *self {
            StrideLaw::Optimal { min, max } => Stride::free(Some(min), Some(max)),
            _ => Stride::Fixed(self.stride_length(speed)),
        }
    }

    /// The stride length at speed `speed`; for [`StrideLaw::Optimal`] the
    /// D its solve starts from ([`Stride::initial`]), not the optimum.
    pub fn stride_length(&self, speed: f64) -> f64 {
        match *self {
            StrideLaw::Fixed(d) => d,
            StrideLaw::Power {
                coefficient,
                exponent,
            } => coefficient * speed.powf(exponent),
            StrideLaw::Optimal { .. } => self.stride(speed).initial(speed),
        }
    }

    /// Check the law's numbers (finite; D > 0; bounds in order).
    pub fn validate(&self) -> Result<(), LibraryError> {
        let ok = match *self {
            StrideLaw::Fixed(d) => d.is_finite() && d > 0.0,
            StrideLaw::Power {
                coefficient,
                exponent,
            } => coefficient.is_finite() && coefficient > 0.0 && exponent.is_finite(),
            StrideLaw::Optimal { min, max } => {
                min.is_finite() && max.is_finite() && 0.0 < min && min < max
            }
        };
        if ok {
            Ok(())
        } else {
            Err(LibraryError::StrideLaw(format!(
                "{self:?}: D must be finite and > 0 (coefficient > 0, finite exponent; optimal: 0 < min < max)"
            )))
        }
    }
}

impl std::fmt::Display for StrideLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StrideLaw::Fixed(d) => write!(f, "D = {d}"),
            StrideLaw::Power {
                coefficient,
                exponent,
            } => write!(f, "D = {coefficient} V^{exponent}"),
            StrideLaw::Optimal { min, max } => write!(f, "D optimal in [{min}, {max}]"),
        }
    }
}
