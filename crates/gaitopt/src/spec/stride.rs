//! The stride length: fixed, or free between two bounds.

/// Default lower bound of a free stride length (leg lengths).
pub const DEFAULT_STRIDE_LENGTH_MIN: f64 = 0.2;
/// Default upper bound of a free stride length (leg lengths).
pub const DEFAULT_STRIDE_LENGTH_MAX: f64 = 4.0;

/// The stride length D of a problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stride {
    /// D is given (leg lengths); the period is T = D/V.
    Fixed(f64),
    /// D is a decision variable in [min, max] at the given speed, so the
    /// period T = D/V is free too, and the objective is the cost per
    /// distance (cost of transport). Written `stride_length = "free"` in
    /// TOML (bounds `stride_length_min`, `stride_length_max`) and
    /// `--stride free` on the command line.
    Free {
        /// Lower bound of D (leg lengths).
        min: f64,
        /// Upper bound of D (leg lengths).
        max: f64,
    },
}

impl Stride {
    /// A free stride in [min, max], each bound defaulting to
    /// [`DEFAULT_STRIDE_LENGTH_MIN`] and [`DEFAULT_STRIDE_LENGTH_MAX`].
    pub fn free(min: Option<f64>, max: Option<f64>) -> Self {
        Stride::Free {
            min: min.unwrap_or(DEFAULT_STRIDE_LENGTH_MIN),
            max: max.unwrap_or(DEFAULT_STRIDE_LENGTH_MAX),
        }
    }

    /// Whether D is optimised.
    pub fn is_free(&self) -> bool {
        matches!(self, Stride::Free { .. })
    }

    /// The bounds of a free stride; `None` for a fixed one.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match *self {
            Stride::Free { min, max } => Some((min, max)),
            Stride::Fixed(_) => None,
        }
    }

    /// The longest stride the problem allows: D, or the upper bound.
    pub fn longest(&self) -> f64 {
        match *self {
            Stride::Fixed(d) => d,
            Stride::Free { max, .. } => max,
        }
    }

    /// The D a solve starts from at `speed`: a fixed D, or for a free
    /// stride the human preferred stride D = 2.5 V^0.6 (Alexander; physics
    /// notes) clipped to the bounds, kept 5 % of the range inside them so
    /// the start is interior.
    pub fn initial(&self, speed: f64) -> f64 {
        match *self {
            Stride::Fixed(d) => d,
            Stride::Free { min, max } => {
                let d = 2.5 * speed.max(0.0).powf(0.6);
                let margin = 0.05 * (max - min).abs();
                if d.is_finite() && min.is_finite() && max.is_finite() && min < max {
                    d.clamp(min + margin, max - margin)
                } else {
                    d
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_free_stride_starts_at_the_human_stride_inside_its_bounds() {
        // 2.5 V^0.6 = 2.5 at V = 1, inside [0.2, 4]
        assert_eq!(Stride::free(None, None).initial(1.0), 2.5);
        // clipped 5 % of the range inside [0.5, 1.5]
        let s = Stride::free(Some(0.5), Some(1.5));
        assert!((s.initial(1.0) - 1.45).abs() < 1e-12);
        assert_eq!(Stride::Fixed(1.36).initial(0.39), 1.36);
    }
}
