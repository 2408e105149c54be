//! What a gait is, by its actual phases rather than by the structure
//! template it was found through: a phase shorter than a tolerance is not a
//! phase. `f s1 d s2` with a zero-length flight is a walk, and `s1 f s2 f`
//! whose single stances sit at the ε_t bound is a two-legged hop.

use super::structure::PhaseKind;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Share of the period below which a phase is dropped before classifying.
pub const PHASE_TOLERANCE: f64 = 0.01;

/// A gait class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitClass {
    /// No flight; the body vaults over the stance leg (highest at
    /// mid-stance), with or without double support.
    Walk,
    /// Alternating single stances separated by two flights (`s1 f s2 f`).
    Run,
    /// Alternating single stances with neither flight nor double support,
    /// the body lowest at mid-stance: a bouncing gait without flight.
    GroundedRun,
    /// Both single stances back to back, then one flight (`s1 s2 f`).
    Skip,
    /// Double support and a flight in one stride (`f s1 d s2`): the same leg
    /// always leads, as in a bipedal gallop or unilateral skip.
    Gallop,
    /// Both legs together: double stance and flight only, no single stance.
    Hop,
    /// Anything else (e.g. double stance all stride long).
    Other,
}

impl GaitClass {
    /// The snake-case name used in JSON, CSV and ROS messages.
    pub fn name(self) -> &'static str {
        match self {
            GaitClass::Walk => "walk",
            GaitClass::Run => "run",
            GaitClass::GroundedRun => "grounded_run",
            GaitClass::Skip => "skip",
            GaitClass::Gallop => "gallop",
            GaitClass::Hop => "hop",
            GaitClass::Other => "other",
        }
    }
}

impl fmt::Display for GaitClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The phases of a stride that last at least `tolerance` × `period`, with
/// cyclically adjacent equal kinds merged: (kind, start, duration).
pub fn actual_phases(
    phases: &[(PhaseKind, f64, f64)],
    period: f64,
    tolerance: f64,
) -> Vec<(PhaseKind, f64, f64)> {
    let mut out: Vec<(PhaseKind, f64, f64)> = Vec::new();
    for &(k, start, dur) in phases {
        if dur < tolerance * period {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.0 == k => last.2 = start + dur - last.1,
            _ => out.push((k, start, dur)),
        }
    }
    if out.len() > 1 && out[0].0 == out[out.len() - 1].0 {
        // the stride's last phase continues into its first
        let last = out.pop().expect("len > 1");
        out[0].1 = last.1;
        out[0].2 += last.2;
    }
    out
}

/// Classify a stride from its phases (kind, start, duration) in stride
/// order. `pendular(start, duration)` tells whether the body is higher at
/// the middle of that single stance than at its ends; it is asked only to
/// tell a walk without double support from a grounded run.
pub fn classify(
    phases: &[(PhaseKind, f64, f64)],
    period: f64,
    pendular: impl Fn(f64, f64) -> bool,
) -> GaitClass {
    let real = actual_phases(phases, period, PHASE_TOLERANCE);
    let count = |k: PhaseKind| real.iter().filter(|p| p.0 == k).count();
    let flights = count(PhaseKind::Flight);
    let doubles = count(PhaseKind::Double);
    let singles = count(PhaseKind::Stance1) + count(PhaseKind::Stance2);
    match (singles, doubles, flights) {
        (0, _, f) if f > 0 => GaitClass::Hop,
        (0, _, _) => GaitClass::Other,
        (_, d, 0) if d > 0 => GaitClass::Walk,
        (_, 0, 0) => {
            let (_, start, dur) = real
                .iter()
                .find(|p| matches!(p.0, PhaseKind::Stance1 | PhaseKind::Stance2))
                .copied()
                .expect("a single stance");
            if pendular(start, dur) {
                GaitClass::Walk
            } else {
                GaitClass::GroundedRun
            }
        }
        (2, 0, 2) => GaitClass::Run,
        (_, 0, 1) => GaitClass::Skip,
        (_, d, f) if d > 0 && f > 0 => GaitClass::Gallop,
        _ => GaitClass::Other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use PhaseKind::*;

    fn stride(ph: &[(PhaseKind, f64)]) -> (Vec<(PhaseKind, f64, f64)>, f64) {
        let mut t = 0.0;
        let mut out = Vec::new();
        for &(k, d) in ph {
            out.push((k, t, d));
            t += d;
        }
        (out, t)
    }

    #[test]
    fn templates_are_classified_by_their_real_phases() {
        let up = |_: f64, _: f64| true;
        let down = |_: f64, _: f64| false;
        let c = |ph: &[(PhaseKind, f64)], pendular: bool| {
            let (p, t) = stride(ph);
            classify(&p, t, if pendular { up } else { down })
        };
        // fig. 4a: double support 0.5 % of T is no phase, the arc decides
        let walk = [
            (Stance1, 1.0),
            (Double, 0.01),
            (Stance2, 1.0),
            (Double, 0.01),
        ];
        assert_eq!(c(&walk, true), GaitClass::Walk);
        assert_eq!(c(&walk, false), GaitClass::GroundedRun);
        let walk_ds = [(Stance1, 1.0), (Double, 0.3), (Stance2, 1.0), (Double, 0.3)];
        assert_eq!(c(&walk_ds, false), GaitClass::Walk);
        assert_eq!(
            c(
                &[(Stance1, 0.5), (Flight, 0.6), (Stance2, 0.5), (Flight, 0.6)],
                false
            ),
            GaitClass::Run
        );
        // a skipping template whose flight vanished is a walk
        assert_eq!(
            c(
                &[(Flight, 0.0), (Stance1, 1.0), (Double, 0.3), (Stance2, 1.0)],
                false
            ),
            GaitClass::Walk
        );
        assert_eq!(
            c(
                &[(Flight, 0.4), (Stance1, 1.0), (Double, 0.3), (Stance2, 1.0)],
                false
            ),
            GaitClass::Gallop
        );
        // running template with single stances at the ε_t bound, and both
        // legs down together in between: a two-legged hop
        assert_eq!(
            c(
                &[
                    (Stance1, 0.01),
                    (Double, 0.8),
                    (Stance2, 0.01),
                    (Flight, 1.2)
                ],
                true
            ),
            GaitClass::Hop
        );
        // one of the two flights vanished: a skip
        assert_eq!(
            c(
                &[(Stance1, 0.5), (Flight, 0.0), (Stance2, 0.5), (Flight, 0.9)],
                false
            ),
            GaitClass::Skip
        );
        assert_eq!(c(&[(Double, 2.0)], false), GaitClass::Other);
    }

    #[test]
    fn merged_phases_wrap_around_the_stride_end() {
        let (p, t) = stride(&[
            (Stance1, 0.4),
            (Flight, 0.0),
            (Stance1, 0.0),
            (Flight, 1.0),
            (Stance1, 0.6),
        ]);
        let real = actual_phases(&p, t, PHASE_TOLERANCE);
        assert_eq!(real.len(), 2);
        assert_eq!(real[0].0, Stance1);
        assert!((real[0].2 - 1.0).abs() < 1e-12, "{real:?}");
    }
}
