//! Force–velocity and knee-moment bounds at every stance node: the node
//! function's path outputs g ≤ 0 (linear F_m ≤ F0 [1 − v_m/v_max]⁺, eq. 8.1
//! on the knee moment for kneed legs; Minetti–Alexander F_m ≤ F0 [φ]⁺;
//! |M| ≤ M_max), see [`crate::transcription::node::PathKind`].

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::Rows;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::{NodeFirst, NodeWeights};

/// Path rows: per node and contact, one row per path constraint.
#[derive(Debug)]
pub struct ForceVelocity {
    start: PhaseStarts,
    per_node: usize,
}

impl ForceVelocity {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        ForceVelocity {
            start: vec![None; setup.layout.phases.len()],
            per_node: setup.node.path.len(),
        }
    }

    fn row(&self, p: usize, k: usize, c: usize, nc: usize) -> Option<usize> {
        self.start[p].map(|s| s + (k * nc + c) * self.per_node)
    }
}

impl ConstraintFamily for ForceVelocity {
    fn name(&self) -> &'static str {
        "force_velocity"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if let Some(p) = phase.filter(|&p| setup.active[p]) {
            let ph = &setup.layout.phases[p];
            let nodes = if ph.is_collocated() { ph.nodes() } else { 0 };
            self.start[p] = Some(rows.take(self.per_node * ph.contacts.len() * nodes));
        }
    }

    fn bounds(
        &self,
        nlp: &GaitNlp,
        _x_l: &mut [f64],
        _x_u: &mut [f64],
        g_l: &mut [f64],
        _g_u: &mut [f64],
    ) {
        for (p, ph) in nlp.layout.phases.iter().enumerate() {
            let Some(s) = self.start[p].filter(|_| ph.is_collocated()) else {
                continue;
            };
            let count = self.per_node * ph.contacts.len() * ph.nodes();
            g_l[s..s + count].fill(f64::NEG_INFINITY);
        }
    }

    fn phase_rows(&self, nlp: &GaitNlp, _x: &[f64], p: usize, nodes: &[NodeFirst], out: &mut Rows) {
        let ph = &nlp.layout.phases[p];
        if self.per_node == 0 || !ph.is_collocated() {
            return;
        }
        let nc = ph.contacts.len();
        for k in 0..ph.nodes() {
            for c in 0..nc {
                let Some(r0) = self.row(p, k, c, nc) else {
                    return;
                };
                let t = &nodes[k * nc + c];
                let gi = nlp.leg_globals(ph, k, c);
                for j in 0..self.per_node {
                    let row = r0 + j;
                    let gr = &t.grad[5 + j];
                    out.set(row, t.val[5 + j]);
                    out.jac(row, gi[0], gr[0]);
                    out.jac(row, gi[6], -gr[0]);
                    for i in 1..5 {
                        out.jac(row, gi[i], gr[i]);
                    }
                    if gi[5] != usize::MAX {
                        out.jac(row, gi[5], gr[5]);
                    }
                }
            }
        }
    }

    fn node_weights(
        &self,
        nlp: &GaitNlp,
        p: usize,
        k: usize,
        c: usize,
        _sigma: f64,
        lambda: &[f64],
        w: &mut NodeWeights,
    ) {
        let nc = nlp.layout.phases[p].contacts.len();
        if let Some(r0) = self.row(p, k, c, nc) {
            for j in 0..self.per_node {
                w.path[j] += lambda[r0 + j];
            }
        }
    }
}
