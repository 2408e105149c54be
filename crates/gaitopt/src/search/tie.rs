//! When two optima are a tie: costs too close for the formulation and the
//! discretisation to order them. A tie is reported as a tie, never
//! settled by which start happened to finish lower.

/// Relative part of the tie window: 0.05 % of the best cost, half the
/// [`super::SAME_OPTIMUM_TOLERANCE`] within which two starts count as the
/// same optimum, and 100 times the interior point's cost accuracy (a warm
/// restart of an exact optimum moved its cost by 5e-6 relative).
pub const TIE_RELATIVE: f64 = 5e-4;

/// Absolute floor of the tie window, in units of the cost (m g l per
/// stride): twice the residual work an exact interior-point optimum keeps
/// at a work-free gait (1.1e-5 and 1.2e-5 for fig. 14's run and gallop at
/// 60 intervals), so work-free gaits tie with each other.
pub const TIE_ABSOLUTE: f64 = 2e-5;

/// Whether `cost` ties with the best cost `best`:
/// |cost − best| ≤ max([`TIE_ABSOLUTE`], [`TIE_RELATIVE`] · |best|).
pub fn is_tie(cost: f64, best: f64) -> bool {
    (cost - best).abs() <= TIE_ABSOLUTE.max(TIE_RELATIVE * best.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_is_relative_above_and_absolute_near_zero() {
        assert!(is_tie(0.08004, 0.08));
        assert!(!is_tie(0.08005, 0.08));
        assert!(is_tie(2e-5, 1e-6));
        assert!(!is_tie(3e-5, 1e-6));
    }
}
