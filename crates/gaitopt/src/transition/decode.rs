//! The solved transition, decoded: its phases, footfalls, trajectories,
//! cost and checks.

use super::TransitionProblem;
use crate::cost::CostFormulation;
use crate::nlp;
use crate::resimulate::Resimulation;
use crate::solution::{phases_of, samples, Phase, Samples};
use crate::transcription::GaitNlp;
use serde::{Deserialize, Serialize};

/// One footfall of a transition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footfall {
    /// Leg 1 or 2 (0 or 1 here).
    pub leg: usize,
    /// Horizontal position of the foot (x(0) = 0).
    pub x: f64,
}

/// One end of a transition: a periodic gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitEnd {
    /// Its structure.
    pub structure: String,
    /// V = D / T.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T.
    pub period: f64,
}

/// A solved transition, non-dimensional (l = m = g = 1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transition {
    /// The gait left.
    pub from: GaitEnd,
    /// The gait joined.
    pub to: GaitEnd,
    /// N.
    pub strides: usize,
    /// The structure of every stride (the joined gait's).
    pub structure: String,
    /// Each stride's length and period (D_i, T_i) as fixed.
    pub stride_plan: Vec<[f64; 2]>,
    /// Distance covered, Σ D_i.
    pub distance: f64,
    /// Duration, Σ T_i.
    pub duration: f64,
    /// How the cost was solved: `exact`, or `smoothed` with its ε.
    pub cost_formulation: CostFormulation,
    /// The smoothing width of a smoothed cost; 0 when exact.
    pub cost_smoothing: f64,
    /// The exact (unsmoothed) cost over the whole transition, m g l.
    pub metabolic_cost: f64,
    /// metabolic_cost / distance (dimensionless), beside the two gaits'.
    pub cost_of_transport: f64,
    /// Positive muscle work over the transition, m g l.
    pub positive_work: f64,
    /// Negative muscle work (positive number), m g l.
    pub negative_work: f64,
    /// Every phase, in time order, over all strides.
    pub phases: Vec<Phase>,
    /// Every footfall, in the order the feet touch down (the first ones
    /// are on the ground from the start).
    pub footfalls: Vec<Footfall>,
    /// Largest mismatch of the two ends against the two gaits' boundary
    /// states (y, ẋ, ẏ, and the offsets and forces of the legs on the
    /// ground across them), non-dimensional.
    pub boundary_error: f64,
    /// The re-integration of eq. (2.1) under the solved forces.
    pub resimulation: Resimulation,
    /// Largest leg force.
    pub peak_leg_force: f64,
    /// The trajectories over all strides (t from the start).
    pub samples: Samples,
    /// Per leg, the x of the foot it stands on at each sample (None in
    /// swing): with `samples`, the geometry of every leg force.
    pub stance_foot_x: [Vec<Option<f64>>; 2],
    /// Each stride's samples, [first, last] (the boundary sample is each
    /// side's own: a stride's last is its end state, the next one's first
    /// its start).
    pub stride_samples: Vec<[usize; 2]>,
    /// The solver's final status.
    pub solver_status: nlp::Status,
    /// Interior-point iterations.
    pub iterations: usize,
    /// Wall time of the solve, s.
    pub wall_time_s: f64,
}

pub(super) fn decode(
    problem: &TransitionProblem,
    nlp: &GaitNlp,
    report: &nlp::Report,
    resimulation: Resimulation,
    wall_time_s: f64,
) -> Transition {
    let x = &report.x;
    let lay = &nlp.layout;
    let phases = phases_of(nlp, x);
    let (s, peak) = samples(nlp, x, &phases);
    let (wp, wn) = nlp.work(x);
    let metabolic_cost = nlp.metabolic_cost(x);
    let (cost_formulation, cost_smoothing) = nlp.cost.formulation();
    let end = |seed: &crate::transcription::Seed| GaitEnd {
        structure: seed.structure.to_string(),
        speed: seed.stride_length / seed.period,
        stride_length: seed.stride_length,
        period: seed.period,
    };
    Transition {
        from: end(problem.from),
        to: end(problem.to),
        strides: problem.strides,
        structure: lay.structure.to_string(),
        stride_plan: problem.strides().iter().map(|&(d, t)| [d, t]).collect(),
        distance: lay.stride_length,
        duration: lay.period,
        cost_formulation,
        cost_smoothing,
        metabolic_cost,
        cost_of_transport: metabolic_cost / lay.stride_length,
        positive_work: wp,
        negative_work: wn,
        phases,
        footfalls: lay
            .footfalls()
            .into_iter()
            .map(|(leg, i, _)| Footfall { leg, x: x[i] })
            .collect(),
        boundary_error: boundary_error(nlp, x),
        resimulation,
        peak_leg_force: peak,
        stance_foot_x: stance_feet(nlp, x),
        stride_samples: stride_samples(nlp, problem.strides),
        samples: s,
        solver_status: report.status,
        iterations: report.stats.iterations,
        wall_time_s,
    }
}

/// The stance foot of each leg at each sample, in the order
/// [`crate::solution::samples`] writes them (every node of a collocated
/// phase, 17 points of each flight).
fn stance_feet(nlp: &GaitNlp, x: &[f64]) -> [Vec<Option<f64>>; 2] {
    let mut out: [Vec<Option<f64>>; 2] = Default::default();
    for (ph, count) in nlp.layout.phases.iter().zip(phase_samples(nlp)) {
        for (leg, feet) in out.iter_mut().enumerate() {
            let foot = ph.contact_index(leg).map(|c| ph.contacts[c].position(x));
            feet.extend(std::iter::repeat_n(foot, count));
        }
    }
    out
}

/// The sample count of each phase, as [`crate::solution::samples`] writes.
fn phase_samples(nlp: &GaitNlp) -> impl Iterator<Item = usize> + '_ {
    nlp.layout.phases.iter().map(|ph| {
        if ph.is_collocated() {
            ph.nodes()
        } else {
            crate::solution::FLIGHT_SAMPLES
        }
    })
}

/// [first, last] sample of each of the `strides` strides.
fn stride_samples(nlp: &GaitNlp, strides: usize) -> Vec<[usize; 2]> {
    let counts: Vec<usize> = phase_samples(nlp).collect();
    let per = counts.len() / strides.max(1);
    let mut first = 0;
    counts
        .chunks(per)
        .map(|c| {
            let n: usize = c.iter().sum();
            let r = [first, first + n - 1];
            first += n;
            r
        })
        .collect()
}

/// Largest mismatch of the ends against the junctions' targets.
fn boundary_error(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let lay = &nlp.layout;
    let Some(j) = lay.junctions() else {
        return 0.0;
    };
    let first = &lay.phases[0];
    let last = &lay.phases[lay.phases.len() - 1];
    let b = first.node(0);
    let e = last.end_state(x);
    let mut err: f64 = 0.0;
    for i in 0..3 {
        err = err.max((x[b + 1 + i] - j.start.state[i]).abs());
        err = err.max((e[1 + i] - j.end.state[i]).abs());
    }
    err = err.max((e[0] - j.distance).abs());
    let legs = |ph: &crate::transcription::PhaseLayout,
                k: usize,
                bx: f64,
                other: &crate::transcription::Boundary| {
        let mut m: f64 = 0.0;
        if !ph.is_collocated() {
            return m;
        }
        for (c, ct) in ph.contacts.iter().enumerate() {
            if let Some(t) = other.leg(ct.leg) {
                m = m.max((bx - ct.position(x) - t.offset).abs());
                m = m.max((x[ph.force(k, c)] - t.force).abs());
                if let (Some(i), Some(r)) = (ph.force_rate(k, c), t.force_rate) {
                    m = m.max((x[i] - r).abs());
                }
            }
        }
        m
    };
    err = err.max(legs(first, 0, x[b], &j.start));
    err.max(legs(last, last.intervals, e[0], &j.end))
}
