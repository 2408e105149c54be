//! What a gait is, by its actual phases rather than by the structure
//! template it was found through: a phase shorter than a tolerance is not a
//! phase. `f s1 d s2` with a zero-length flight is a walk, and `s1 f s2 f`
//! whose single stances sit at the ε_t bound is a two-legged hop.
//!
//! Beyond the phase sequence, the shape of a single stance separates gaits
//! with the same phases: a walk without double support from a grounded run
//! (the body highest or lowest at mid-stance), and a pendular run from a
//! bouncing run ([`GaitClass::PendularRun`]: Srinivasan & Ruina 2006 find
//! it between walking and impulsive running at long strides).

use super::structure::PhaseKind;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Share of the period below which a phase is dropped before classifying.
pub const PHASE_TOLERANCE: f64 = 0.01;

/// Largest spread (max − min) of a leg's length over the middle half of a
/// single stance, relative to its longest there, for the leg to count as
/// straight. A vault on a leg of fixed length measures 0.05 % at fig. 5;
/// the bouncing runs of the figure cases vary by 1.7 % (fig. 4d) to 20 %.
pub const STRAIGHT_LEG_TOLERANCE: f64 = 0.005;

/// The shape of one single stance, as [`classify`] needs it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StanceShape {
    /// The body is higher at the middle of the stance than the mean of its
    /// heights at the stance's start and end: it vaults over the leg.
    pub vaults: bool,
    /// The leg keeps one length through the middle half of the stance
    /// (from 25 % to 75 % of its duration), within
    /// [`STRAIGHT_LEG_TOLERANCE`]: a circular arc about the foot.
    pub straight_leg: bool,
}

/// A gait class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GaitClass {
    /// No flight; the body vaults over the stance leg (highest at
    /// mid-stance), with or without double support.
    Walk,
    /// Alternating single stances separated by two flights (`s1 f s2 f`),
    /// the leg compressing and the body lowest near mid-stance: a bounce.
    Run,
    /// Pendular running (Srinivasan & Ruina 2006): the phases of a run
    /// (two single stances, two flights, no double support), but every
    /// single stance is a vault on a straight leg, as in walking. The rule:
    /// each single stance [`StanceShape::vaults`] (the body higher at
    /// mid-stance than the mean of its touchdown and lift-off heights) and
    /// has a [`StanceShape::straight_leg`] (the leg's length spread over the
    /// middle half of stance below [`STRAIGHT_LEG_TOLERANCE`]). The leg need
    /// not be at l_max: with a finite F_max the heel-strike compresses it
    /// by about W⁻/(2 F_max) before the vault (6 % at fig. 5, the
    /// non-impulsive analogue of pendular running); it then stays straight.
    PendularRun,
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
            GaitClass::PendularRun => "pendular_run",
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

impl GaitClass {
    /// Every class, in the order the maps' legends list them.
    pub const ALL: [GaitClass; 8] = [
        GaitClass::Walk,
        GaitClass::PendularRun,
        GaitClass::Run,
        GaitClass::GroundedRun,
        GaitClass::Skip,
        GaitClass::Gallop,
        GaitClass::Hop,
        GaitClass::Other,
    ];

    /// The class of a snake-case name (`None` for an unknown name).
    pub fn from_name(name: &str) -> Option<GaitClass> {
        GaitClass::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// Classify a stride from its phases (kind, start, duration) in stride
/// order. `stance(kind, start, duration)` tells the shape of that single
/// stance ([`stance_shape`] measures it from sampled trajectories); it is
/// asked only where the phases alone leave two classes: a walk without
/// double support or a grounded run, a run or a pendular run.
pub fn classify(
    phases: &[(PhaseKind, f64, f64)],
    period: f64,
    stance: impl Fn(PhaseKind, f64, f64) -> StanceShape,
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
            let (kind, start, dur) = real
                .iter()
                .find(|p| p.0.is_single_stance())
                .copied()
                .expect("a single stance");
            if stance(kind, start, dur).vaults {
                GaitClass::Walk
            } else {
                GaitClass::GroundedRun
            }
        }
        (2, 0, 2) => {
            let pendular = real.iter().filter(|p| p.0.is_single_stance()).all(|p| {
                let shape = stance(p.0, p.1, p.2);
                shape.vaults && shape.straight_leg
            });
            if pendular {
                GaitClass::PendularRun
            } else {
                GaitClass::Run
            }
        }
        (_, 0, 1) => GaitClass::Skip,
        (_, d, f) if d > 0 && f > 0 => GaitClass::Gallop,
        _ => GaitClass::Other,
    }
}

/// The value of the samples `(ts, vs)` at `t`, linear between samples (the
/// ends held outside them).
fn value_at(ts: &[f64], vs: &[f64], t: f64) -> f64 {
    match ts.iter().position(|&ti| ti >= t) {
        None => vs.last().copied().unwrap_or(0.0),
        Some(0) => vs.first().copied().unwrap_or(0.0),
        Some(i) if ts[i] <= ts[i - 1] => vs[i],
        Some(i) => vs[i - 1] + (vs[i] - vs[i - 1]) * (t - ts[i - 1]) / (ts[i] - ts[i - 1]),
    }
}

/// Measure the shape of the single stance (start, duration) of a stride of
/// `period` from sampled body heights `y` and the stance leg's lengths
/// `leg_length` (0 off the ground) at times `t`. A stance may wrap the
/// stride's end (its start + duration past `period`).
pub fn stance_shape(
    t: &[f64],
    y: &[f64],
    leg_length: &[f64],
    period: f64,
    start: f64,
    duration: f64,
) -> StanceShape {
    let at = |tt: f64| value_at(t, y, if tt > period { tt - period } else { tt });
    let vaults = at(start + 0.5 * duration) > 0.5 * (at(start) + at(start + duration));
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (i, &l) in leg_length.iter().enumerate() {
        let s = (t[i] - start).rem_euclid(period) / duration;
        if l > 0.0 && (0.25..=0.75).contains(&s) {
            lo = lo.min(l);
            hi = hi.max(l);
        }
    }
    StanceShape {
        vaults,
        straight_leg: hi > 0.0 && hi - lo <= STRAIGHT_LEG_TOLERANCE * hi,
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
        let c = |ph: &[(PhaseKind, f64)], vaults: bool| {
            let (p, t) = stride(ph);
            classify(&p, t, |_, _, _| StanceShape {
                vaults,
                straight_leg: false,
            })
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
    fn a_run_that_vaults_on_straight_legs_is_a_pendular_run() {
        let (p, t) = stride(&[(Stance1, 0.8), (Flight, 0.4), (Stance2, 0.8), (Flight, 0.4)]);
        let shape = |vaults, straight_leg| {
            move |_: PhaseKind, _: f64, _: f64| StanceShape {
                vaults,
                straight_leg,
            }
        };
        assert_eq!(classify(&p, t, shape(true, true)), GaitClass::PendularRun);
        // a bounce (body lowest at mid-stance), or a vault on a leg that
        // keeps compressing, is a run
        assert_eq!(classify(&p, t, shape(false, true)), GaitClass::Run);
        assert_eq!(classify(&p, t, shape(true, false)), GaitClass::Run);
        // both stances must vault: one bounce makes the stride a run
        let one = |k: PhaseKind, _: f64, _: f64| StanceShape {
            vaults: k == Stance1,
            straight_leg: true,
        };
        assert_eq!(classify(&p, t, one), GaitClass::Run);
        // the phases of a walk stay a walk whatever the stance looks like
        let (w, tw) = stride(&[(Stance1, 1.0), (Double, 0.3), (Stance2, 1.0), (Double, 0.3)]);
        assert_eq!(classify(&w, tw, shape(true, true)), GaitClass::Walk);
        assert_eq!(
            GaitClass::from_name("pendular_run"),
            Some(GaitClass::PendularRun)
        );
        assert!(GaitClass::ALL
            .iter()
            .all(|c| GaitClass::from_name(c.name()) == Some(*c)));
    }

    #[test]
    fn stance_shape_tells_a_vault_on_a_straight_leg_from_a_bounce() {
        // a stance from t = 1 to 2 of a stride of 3 about a foot at x = 0:
        // the body moves at unit speed from x = −0.4 to 0.4
        let n = 200;
        let t: Vec<f64> = (0..=n).map(|i| 3.0 * i as f64 / n as f64).collect();
        let on = |ti: f64| (1.0..=2.0).contains(&ti);
        let x = |ti: f64| 0.8 * (ti - 1.5);
        // vault: a circle of radius 0.94 (fig. 5's leg after heel-strike)
        let l_vault: Vec<f64> = t
            .iter()
            .map(|&ti| if on(ti) { 0.94 } else { 0.0 })
            .collect();
        let y_vault: Vec<f64> = t
            .iter()
            .map(|&ti| (0.94f64.powi(2) - x(ti.clamp(1.0, 2.0)).powi(2)).sqrt())
            .collect();
        let v = stance_shape(&t, &y_vault, &l_vault, 3.0, 1.0, 1.0);
        assert_eq!(
            v,
            StanceShape {
                vaults: true,
                straight_leg: true
            }
        );
        // bounce: the leg compresses to 0.9 at mid-stance, the body dips
        let l_bounce: Vec<f64> = t
            .iter()
            .map(|&ti| {
                if on(ti) {
                    1.0 - 0.1 * (std::f64::consts::PI * (ti - 1.0)).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let y_bounce: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &ti)| {
                if on(ti) {
                    (l_bounce[i].powi(2) - x(ti).powi(2)).sqrt()
                } else {
                    0.95
                }
            })
            .collect();
        let b = stance_shape(&t, &y_bounce, &l_bounce, 3.0, 1.0, 1.0);
        assert_eq!(
            b,
            StanceShape {
                vaults: false,
                straight_leg: false
            }
        );
        // the same vault read as a stance that wraps the stride end
        let shifted: Vec<f64> = t.iter().map(|&ti| (ti + 1.5).rem_euclid(3.0)).collect();
        let mut idx: Vec<usize> = (0..t.len()).collect();
        idx.sort_by(|&a, &b| shifted[a].total_cmp(&shifted[b]));
        let ts: Vec<f64> = idx.iter().map(|&i| shifted[i]).collect();
        let ys: Vec<f64> = idx.iter().map(|&i| y_vault[i]).collect();
        let ls: Vec<f64> = idx.iter().map(|&i| l_vault[i]).collect();
        let w = stance_shape(&ts, &ys, &ls, 3.0, 2.5, 1.0);
        assert!(w.straight_leg && w.vaults, "{w:?}");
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
