//! The force thumbnail of a gallery card: both legs' forces over one
//! stride, thinned to a few dozen samples (a card shows the shape, the
//! gait's own page the numbers).

use gaitopt::solution::Samples;
use serde::Serialize;

/// At most about this many samples per thumbnail.
const MAX_SAMPLES: usize = 96;

/// Both legs' forces over one stride.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ForceThumbnail {
    /// Time as a fraction of the stride period, 0 to 1.
    pub t: Vec<f64>,
    /// Force of leg 1, m g.
    pub leg_force_1: Vec<f64>,
    /// Force of leg 2, m g.
    pub leg_force_2: Vec<f64>,
}

/// Four significant digits are plenty for a drawing 240 px wide.
fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

impl ForceThumbnail {
    /// The thumbnail of a gait's samples (one stride, from t = 0 to the
    /// period): every k-th sample, the last, and both sides of every jump
    /// (a touchdown's force step stays a step).
    pub fn of(s: &Samples) -> Self {
        let n = s.t.len();
        let period = s.t.last().copied().unwrap_or(0.0);
        if n == 0 || period.is_nan() || period <= 0.0 {
            return Self::default();
        }
        let step = n.div_ceil(MAX_SAMPLES).max(1);
        let jump =
            |i: usize| (i > 0 && s.t[i - 1] == s.t[i]) || (i + 1 < n && s.t[i + 1] == s.t[i]);
        let keep: Vec<usize> = (0..n)
            .filter(|&i| i % step == 0 || i + 1 == n || jump(i))
            .collect();
        let pick = |v: &[f64]| {
            keep.iter()
                .map(|&i| round4(v.get(i).copied().unwrap_or(0.0)))
                .collect()
        };
        ForceThumbnail {
            t: keep.iter().map(|&i| round4(s.t[i] / period)).collect(),
            leg_force_1: pick(&s.leg_force_1),
            leg_force_2: pick(&s.leg_force_2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_shape_the_ends_and_every_jump() {
        // 601 samples of a half-sine force on leg 1 over [0, 0.5], a
        // touchdown step on leg 2 at t = 0.5 (the sample repeated)
        let mut s = Samples::default();
        for i in 0..=600 {
            let t = i as f64 / 600.0 * 2.0;
            s.t.push(t);
            s.leg_force_1.push(if t <= 1.0 {
                (std::f64::consts::PI * t).sin()
            } else {
                0.0
            });
            s.leg_force_2.push(if t >= 1.0 { 1.5 } else { 0.0 });
            if i == 300 {
                s.t.push(t);
                s.leg_force_1.push(0.0);
                s.leg_force_2.push(1.5);
            }
        }
        s.leg_force_2[300] = 0.0; // the left limit of the step
        let th = ForceThumbnail::of(&s);
        assert!(th.t.len() <= MAX_SAMPLES + 4, "{}", th.t.len());
        assert_eq!((th.t[0], *th.t.last().unwrap()), (0.0, 1.0));
        // the step: both limits at t/T = 0.5
        let at: Vec<usize> = (0..th.t.len()).filter(|&i| th.t[i] == 0.5).collect();
        assert_eq!(at.len(), 2);
        assert_eq!((th.leg_force_2[at[0]], th.leg_force_2[at[1]]), (0.0, 1.5));
        // the peak of the half sine survives the thinning within 1 %
        let peak = th.leg_force_1.iter().cloned().fold(0.0, f64::max);
        assert!((peak - 1.0).abs() < 0.01, "{peak}");
    }
}
