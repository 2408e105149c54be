//! The transition's starting point: stride i is the blend (1 − w) a + w b,
//! w = (i + 1)/(N + 1), of the two gaits resampled onto the joined gait's
//! structure at that stride's D_i and T_i (the gait left mapped across
//! structures when the two differ), laid end to end.

use super::TransitionProblem;
use crate::transcription::cross::cross_point;
use crate::transcription::{warm_point, Layout};

/// The starting point of `problem` on its open `layout` (work slacks, if
/// any, are added and set later).
pub(super) fn initial_point(problem: &TransitionProblem, layout: &Layout) -> Vec<f64> {
    let spec = problem.spec;
    let to = problem.to;
    let max_force = spec.constraints.max_leg_force;
    let per_stride = to.structure.phases().len();
    let mut x = vec![0.0; layout.n];
    let mut offset = 0.0;
    for (i, &(d, t)) in problem.strides().iter().enumerate() {
        let local = Layout::new(
            &to.structure,
            spec.solver.intervals,
            spec.double_stance_intervals(),
            d,
            t,
            to.per_contact,
        );
        let w = (i + 1) as f64 / (problem.strides + 1) as f64;
        let b = warm_point(to, &local, max_force).ok();
        let a = if problem.from.structure == to.structure {
            warm_point(problem.from, &local, max_force).ok()
        } else {
            cross_point(
                problem.from,
                &local,
                max_force,
                spec.constraints.min_stance_time,
            )
            .ok()
        };
        let xs = match (a, b) {
            (Some(a), Some(b)) => a.iter().zip(&b).map(|(p, q)| p + w * (q - p)).collect(),
            (None, Some(b)) => b,
            (Some(a), None) => a,
            // neither resamples (a bug upstream): a still stride at the
            // gait's height, for the solver to move
            (None, None) => still(&local, problem.to.x[local.phases[0].node(0) + 1]),
        };
        place(layout, &local, &xs, i * per_stride, offset, &mut x);
        offset += d;
    }
    x
}

/// Copy stride `xs` (on the periodic `local` layout) into the open
/// `layout` from phase `first` on, shifted `offset` forward; each footfall
/// starting in these phases takes its contact's position there.
fn place(layout: &Layout, local: &Layout, xs: &[f64], first: usize, offset: f64, x: &mut [f64]) {
    for (p, lp) in local.phases.iter().enumerate() {
        let op = &layout.phases[first + p];
        x[op.duration] = xs[lp.duration];
        for k in 0..lp.nodes() {
            let (a, b) = (lp.node(k), op.node(k));
            let w = lp.node_stride();
            x[b..b + w].copy_from_slice(&xs[a..a + w]);
            x[b] += offset;
        }
    }
    for (_, foot, p) in layout.footfalls() {
        if !(first..first + local.phases.len()).contains(&p) {
            continue;
        }
        let (lp, op) = (&local.phases[p - first], &layout.phases[p]);
        if let Some(c) = op.contacts.iter().position(|c| c.foot == foot) {
            x[foot] = lp.contacts[c].position(xs) + offset;
        }
    }
}

/// A stride standing still at height `y`: a last resort.
fn still(local: &Layout, y: f64) -> Vec<f64> {
    let mut x = vec![0.0; local.n];
    for ph in &local.phases {
        x[ph.duration] = local.period / local.phases.len() as f64;
        for k in 0..ph.nodes() {
            x[ph.node(k) + 1] = y;
        }
    }
    x
}
