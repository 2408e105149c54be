//! A solved transition ([`gaitopt::transition`]) as the strides a stream
//! plays: each of its strides on a phase grid of its own, non-periodic,
//! its motion integrated from its forces to the next stride's start.

use super::grid::PhaseGrid;
use super::stride::{PhaseSpan, Reference};
use gaitopt::solution::{classify_samples, Samples};
use gaitopt::transition::Transition;

/// The strides of `t` as references; `knee` is the knee regularisation ε
/// of a kneed model. Each stride's cost fields are the transition's, pro
/// rata by duration (the NLP has one cost for the whole transition).
pub fn strides_of(t: &Transition, knee: Option<f64>) -> Vec<Reference> {
    let feet = swing_filled(&t.samples.t, &t.stance_foot_x);
    let per = t.phases.len() / t.strides.max(1);
    t.stride_samples
        .iter()
        .enumerate()
        .map(|(i, &[a, b])| {
            let s = slice(&t.samples, a, b);
            let (t0, x0) = (t.samples.t[a], t.samples.x[a]);
            let period = t.samples.t[b] - t0;
            let advance = s.x[s.x.len() - 1];
            let last = s.t.len() - 1;
            let end = [advance, s.y[last] - s.y[0], s.vx[last], s.vy[last]];
            let f: [Vec<f64>; 2] =
                [0, 1].map(|leg| feet[leg][a..=b].iter().map(|v| v - x0).collect());
            let grid = PhaseGrid::from_stride(&s, [&f[0], &f[1]], period, end);
            // (each stride has `per` phases, as the transition laid them out)
            let own = t.phases.get(i * per..(i + 1) * per).unwrap_or(&[]);
            let phases: Vec<PhaseSpan> = own
                .iter()
                .map(|p| PhaseSpan {
                    kind: p.kind,
                    start: (p.start - t0) / period,
                    duration: p.duration / period,
                })
                .collect();
            let spans: Vec<_> = own
                .iter()
                .map(|p| (p.kind, p.start - t0, p.duration))
                .collect();
            let share = period / t.duration;
            Reference {
                speed: advance / period,
                stride_length: advance,
                period,
                gait_class: classify_samples(&spans, &s, period),
                kneed: knee.is_some(),
                knee_regularization: knee,
                structure: t.structure.clone(),
                phases,
                foot_positions: [0, 1]
                    .map(|leg| first_stance(&t.stance_foot_x[leg][a..=b]).map_or(0.0, |v| v - x0)),
                metabolic_cost: t.metabolic_cost * share,
                cost: t.metabolic_cost * share,
                cost_of_transport: t.cost_of_transport,
                positive_work: t.positive_work * share,
                grid,
            }
        })
        .collect()
}

/// The first stance foot of a run of samples.
fn first_stance(feet: &[Option<f64>]) -> Option<f64> {
    feet.iter().flatten().next().copied()
}

/// Samples a..=b of `s`, t and x from sample a.
fn slice(s: &Samples, a: usize, b: usize) -> Samples {
    let (t0, x0) = (s.t[a], s.x[a]);
    let r = a..=b;
    let cut = |v: &Vec<f64>| {
        if v.is_empty() {
            Vec::new()
        } else {
            v[r.clone()].to_vec()
        }
    };
    Samples {
        t: s.t[r.clone()].iter().map(|v| v - t0).collect(),
        x: s.x[r.clone()].iter().map(|v| v - x0).collect(),
        y: cut(&s.y),
        vx: cut(&s.vx),
        vy: cut(&s.vy),
        leg_force_1: cut(&s.leg_force_1),
        leg_force_2: cut(&s.leg_force_2),
        leg_length_1: cut(&s.leg_length_1),
        leg_length_2: cut(&s.leg_length_2),
        knee_angle_1: cut(&s.knee_angle_1),
        knee_angle_2: cut(&s.knee_angle_2),
        knee_moment_1: cut(&s.knee_moment_1),
        knee_moment_2: cut(&s.knee_moment_2),
    }
}

/// Each leg's foot at every sample: its stance foot, and in swing a line in
/// time from the lift-off point to the next touchdown (held before the
/// first touchdown and after the last lift-off).
fn swing_filled(t: &[f64], feet: &[Vec<Option<f64>>; 2]) -> [Vec<f64>; 2] {
    [0, 1].map(|leg| {
        let f = &feet[leg];
        let known: Vec<usize> = (0..f.len()).filter(|&i| f[i].is_some()).collect();
        (0..f.len())
            .map(|i| {
                if let Some(v) = f[i] {
                    return v;
                }
                let prev = known.iter().rev().find(|&&k| k < i);
                let next = known.iter().find(|&&k| k > i);
                match (prev, next) {
                    (Some(&p), Some(&n)) => {
                        let (a, b) = (f[p].unwrap_or(0.0), f[n].unwrap_or(0.0));
                        let span = t[n] - t[p];
                        let w = if span > 0.0 {
                            (t[i] - t[p]) / span
                        } else {
                            0.0
                        };
                        a + w * (b - a)
                    }
                    (Some(&p), None) => f[p].unwrap_or(0.0),
                    (None, Some(&n)) => f[n].unwrap_or(0.0),
                    (None, None) => 0.0,
                }
            })
            .collect()
    })
}
