//! Collocation defects of eq. (2.1): trapezoidal rule on every stance
//! interval for position and velocity, and (springy legs, supplement §1.3)
//! for the force, whose rate Ḟ is the control.

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::{Emit, Rows};
use crate::transcription::layout::STATE;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::{NodeFirst, NodeWeights};

/// Rows per interval: x, y, vx, vy defects, then one F defect per contact
/// (springy legs).
#[derive(Debug)]
pub struct Defects {
    start: PhaseStarts,
    per_interval: Vec<usize>,
}

impl Defects {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let springy = setup.layout.per_contact == 2;
        Defects {
            start: vec![None; setup.layout.phases.len()],
            per_interval: setup
                .layout
                .phases
                .iter()
                .map(|ph| STATE + if springy { ph.contacts.len() } else { 0 })
                .collect(),
        }
    }
}

impl ConstraintFamily for Defects {
    fn name(&self) -> &'static str {
        "defects"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if let Some(p) = phase.filter(|&p| setup.active[p]) {
            let n = setup.layout.phases[p].intervals;
            self.start[p] = Some(rows.take(self.per_interval[p] * n));
        }
    }

    fn phase_rows(&self, nlp: &GaitNlp, x: &[f64], p: usize, nodes: &[NodeFirst], out: &mut Rows) {
        let Some(start) = self.start[p] else { return };
        let ph = &nlp.layout.phases[p];
        let nc = ph.contacts.len();
        let n = ph.intervals;
        let inv2n = 0.5 / n.max(1) as f64;
        let h2 = x[ph.duration] * inv2n;
        let dpi = self.per_interval[p];
        for k in 0..n {
            let (a, b) = (ph.node(k), ph.node(k + 1));
            let r = start + dpi * k;
            // position defects: x_{k+1} − x_k − h/2 (v_k + v_{k+1})
            for d in 0..2 {
                let vs = x[a + 2 + d] + x[b + 2 + d];
                out.set(r + d, x[b + d] - x[a + d] - h2 * vs);
                out.jac(r + d, b + d, 1.0);
                out.jac(r + d, a + d, -1.0);
                out.jac(r + d, a + 2 + d, -h2);
                out.jac(r + d, b + 2 + d, -h2);
                out.jac(r + d, ph.duration, -inv2n * vs);
            }
            // velocity defects: v_{k+1} − v_k − h/2 (a_k + a_{k+1}), eq. (2.1)
            for d in 0..2 {
                let gravity = if d == 1 { -1.0 } else { 0.0 };
                let mut acc = 2.0 * gravity;
                for kk in [k, k + 1] {
                    for c in 0..nc {
                        acc += nodes[kk * nc + c].val[d];
                    }
                }
                out.set(r + 2 + d, x[b + 2 + d] - x[a + 2 + d] - h2 * acc);
                out.jac(r + 2 + d, b + 2 + d, 1.0);
                out.jac(r + 2 + d, a + 2 + d, -1.0);
                for kk in [k, k + 1] {
                    for c in 0..nc {
                        let gi = nlp.leg_globals(ph, kk, c);
                        let gr = &nodes[kk * nc + c].grad[d];
                        // accelerations depend on dx (→ x, −x_c), y and F only
                        out.jac(r + 2 + d, gi[0], -h2 * gr[0]);
                        out.jac(r + 2 + d, gi[6], h2 * gr[0]);
                        out.jac(r + 2 + d, gi[1], -h2 * gr[1]);
                        out.jac(r + 2 + d, gi[4], -h2 * gr[4]);
                    }
                }
                out.jac(r + 2 + d, ph.duration, -inv2n * acc);
            }
            // force defects (springy): F_{k+1} − F_k − h/2 (Ḟ_k + Ḟ_{k+1})
            if dpi > STATE {
                for c in 0..nc {
                    let row = r + STATE + c;
                    let (fa, fb) = (ph.force(k, c), ph.force(k + 1, c));
                    let (Some(ra), Some(rb)) = (ph.force_rate(k, c), ph.force_rate(k + 1, c))
                    else {
                        continue;
                    };
                    let rs = x[ra] + x[rb];
                    out.set(row, x[fb] - x[fa] - h2 * rs);
                    out.jac(row, fb, 1.0);
                    out.jac(row, fa, -1.0);
                    out.jac(row, ra, -h2);
                    out.jac(row, rb, -h2);
                    out.jac(row, ph.duration, -inv2n * rs);
                }
            }
        }
    }

    /// The velocity defects of the two intervals sharing node k weigh its
    /// accelerations by −λ/(2N) (times τ, applied by the fused pass).
    fn node_weights(
        &self,
        nlp: &GaitNlp,
        p: usize,
        k: usize,
        _c: usize,
        _sigma: f64,
        lambda: &[f64],
        w: &mut NodeWeights,
    ) {
        let Some(start) = self.start[p] else { return };
        let n = nlp.layout.phases[p].intervals;
        let inv2n = 0.5 / n as f64;
        let dpi = self.per_interval[p];
        for interval in [k.checked_sub(1), (k < n).then_some(k)]
            .into_iter()
            .flatten()
        {
            w.tau[0] -= lambda[start + dpi * interval + 2] * inv2n;
            w.tau[1] -= lambda[start + dpi * interval + 3] * inv2n;
        }
    }

    /// Bilinear terms −λ/(2N) τ (v_k + v_{k+1}) and, springy,
    /// −λ/(2N) τ (Ḟ_k + Ḟ_{k+1}).
    fn hessian(
        &self,
        nlp: &GaitNlp,
        _x: &[f64],
        phase: Option<usize>,
        _sigma: f64,
        lambda: &[f64],
        e: &mut Emit,
    ) {
        for (p, ph) in nlp.layout.phases.iter().enumerate() {
            if phase != Some(p) {
                continue;
            }
            let Some(start) = self.start[p] else { continue };
            let n = ph.intervals;
            let inv2n = 0.5 / n.max(1) as f64;
            let dpi = self.per_interval[p];
            for k in 0..n {
                let (a, b) = (ph.node(k), ph.node(k + 1));
                for d in 0..2 {
                    let l = -lambda[start + dpi * k + d] * inv2n;
                    e.push_sym(ph.duration, a + 2 + d, l);
                    e.push_sym(ph.duration, b + 2 + d, l);
                }
                if dpi > STATE {
                    for c in 0..ph.contacts.len() {
                        let l = -lambda[start + dpi * k + STATE + c] * inv2n;
                        for r in [ph.force_rate(k, c), ph.force_rate(k + 1, c)]
                            .into_iter()
                            .flatten()
                        {
                            e.push_sym(ph.duration, r, l);
                        }
                    }
                }
            }
        }
    }
}
