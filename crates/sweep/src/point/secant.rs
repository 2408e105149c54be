//! The secant predictor of numerical continuation: a warm start
//! extrapolated through the last two points of a block, where they lie on
//! one line with the next.

use super::StructureSeed;
use gaitopt::transcription::warm::warm_point;
use gaitopt::transcription::Seed;

/// Largest secant step ratio the predictor extrapolates by: beyond twice
/// the last step the secant is no better a guess than the neighbour.
pub const MAX_PREDICTOR_RATIO: f64 = 2.0;

/// The ratio r with `target − last = r (last − before)` when the three grid
/// points lie on one line in that order (0 < r ≤ [`MAX_PREDICTOR_RATIO`]),
/// e.g. r = 1 for three consecutive points of a linear axis; `None` at a
/// turn of the snake, where the last step and the next go along different
/// axes.
pub fn step_ratio(before: &[f64], last: &[f64], target: &[f64]) -> Option<f64> {
    if before.len() != last.len() || last.len() != target.len() || last.is_empty() {
        return None;
    }
    let d1: Vec<f64> = last.iter().zip(before).map(|(a, b)| a - b).collect();
    let d2: Vec<f64> = target.iter().zip(last).map(|(a, b)| a - b).collect();
    let (k, big) = d1
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    if !big.is_finite() || *big == 0.0 {
        return None;
    }
    let r = d2[k] / big;
    let scale: f64 = d1.iter().chain(&d2).map(|v| v.abs()).fold(0.0, f64::max);
    let collinear = d1
        .iter()
        .zip(&d2)
        .all(|(a, b)| (b - r * a).abs() <= 1e-9 * scale);
    (collinear && r > 0.0 && r <= MAX_PREDICTOR_RATIO).then_some(r)
}

/// The secant predictor of numerical continuation: from the converged
/// seeds of one structure at the last two points of a block, the seed
/// `last + r (last − before)`, extrapolated in the normalised-phase
/// representation of [`gaitopt::transcription::warm`] (`before` is first
/// resampled onto `last`'s layout, so the difference is of like variables
/// in like units, and the target's resampling then scales the sum). The
/// multipliers are `last`'s (the dual warm start still applies).
///
/// Measured, not assumed: on the bench-sweep map its warm starts took 7 %
/// fewer iterations than the plain neighbour's (19.5 against 20.9 on
/// average), but on the 1-D speed chain of `tests/sweep_warm.rs` more (72
/// against 60): a secant through a cold first point and its warm successor
/// can point off the branch. `None`
/// when the two seeds are of different structures, gait classes or
/// symmetry (a secant across a branch jump predicts nothing) or do not
/// resample.
pub fn predictor(last: &StructureSeed, before: &StructureSeed, r: f64) -> Option<Seed> {
    // a secant through a symmetric and an asymmetric optimum joins two
    // branches and points at neither ([`Net::Asymmetric`])
    if last.seed.structure != before.seed.structure
        || last.gait_class != before.gait_class
        || last.symmetric != before.symmetric
    {
        return None;
    }
    // forces are not clipped here: the target's resampling clips the sum
    let y = warm_point(&before.seed, &last.seed.layout(), f64::INFINITY).ok()?;
    if y.len() != last.seed.x.len() {
        return None;
    }
    let x: Vec<f64> = last
        .seed
        .x
        .iter()
        .zip(&y)
        .map(|(a, b)| a + r * (a - b))
        .collect();
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(Seed {
        x,
        ..last.seed.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_ratio_is_the_secant_step_on_a_line_and_none_at_a_turn() {
        // three consecutive points of a linear axis, either direction
        // (to round-off of the grid values: 0.5 − 0.4 ≠ 0.4 − 0.3 in f64)
        for (a, b, c) in [
            ([0.3, 1.0], [0.4, 1.0], [0.5, 1.0]),
            ([0.3, 1.2], [0.3, 0.9], [0.3, 0.6]),
        ] {
            let r = step_ratio(&a, &b, &c).unwrap();
            assert!((r - 1.0).abs() < 1e-12, "{r}");
        }
        // a log axis: the step grows by its ratio
        let r = step_ratio(&[1.0], &[2.0], &[4.0]).unwrap();
        assert!((r - 2.0).abs() < 1e-12);
        // a turn of the snake, a reversal, no step, too long a step,
        // values of another grid: no predictor
        assert_eq!(step_ratio(&[0.3, 1.2], &[0.3, 1.5], &[0.4, 1.5]), None);
        assert_eq!(step_ratio(&[0.3], &[0.4], &[0.3]), None);
        assert_eq!(step_ratio(&[0.4], &[0.4], &[0.5]), None);
        assert_eq!(step_ratio(&[0.0], &[0.1], &[0.4]), None);
        assert_eq!(step_ratio(&[], &[], &[]), None);
        assert_eq!(step_ratio(&[0.3, 1.0], &[0.4], &[0.5]), None);
    }
}
