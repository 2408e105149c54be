//! The exact work cost's slack rows (physics notes, "exact non-smooth
//! costs"): at every Simpson quadrature point of every stance (nodes and
//! interval midpoints) and contact, e − τ P ≥ 0 with e ≥ 0, where P =
//! F_m v_m is the muscle power there and τ the phase's duration. The
//! objective weighs e by (b₁ + b₂) W_q and τ P by −b₂ W_q
//! ([`crate::cost::ExactWork`]; W_q the Simpson weight over τ), so
//! b₁ [P]⁺ + b₂ [P]⁻ is minimised without smoothing its kink: at an
//! optimum e = τ [P]⁺.
//!
//! The slack is an energy (e = τ s), not a power s: the objective is then
//! linear in it. With s and a term τ s, a phase that shrinks to zero
//! length lets the interior-point method's relaxed bound τ ≥ −10⁻⁸ meet an
//! s bounded only below, an unbounded direction it follows.
//!
//! The midpoint rows use the averaged locals z̄ = (z_k + z_{k+1})/2, as the
//! objective's midpoints do, so each reaches both nodes with half its
//! gradient. Their Hessian −λ ∇²(τ P) joins the fused node pass as a
//! τ-scaled weight on P ([`NodeWeights::power`],
//! [`ConstraintFamily::midpoint_power_weight`]). With imposed symmetry the
//! second half has no rows: its slacks are tied to the first half's by the
//! symmetry family.

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::Rows;
use crate::transcription::layout::WorkSlacks;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::{first_pass, NodeFirst, NodeWeights, NLOC};

/// The rows e − τ P ≥ 0, per active phase: contact-major, nodes then midpoints.
#[derive(Debug)]
pub struct WorkSlack {
    start: PhaseStarts,
}

impl WorkSlack {
    /// Size the family for `setup`: rows only when the layout has slacks.
    pub fn new(setup: &Setup) -> Self {
        WorkSlack {
            start: vec![None; setup.layout.phases.len()],
        }
    }

    /// The row of contact `c` at quadrature point `q` of phase `p`.
    fn row(&self, nlp: &GaitNlp, p: usize, c: usize, q: usize) -> Option<usize> {
        let n = nlp.layout.phases[p].intervals;
        self.start[p].map(|s| s + c * WorkSlacks::points(n) + q)
    }
}

/// P = F_m v_m and its gradient over the leg locals, from the node
/// function's first-order data.
fn power(t: &NodeFirst) -> (f64, [f64; NLOC]) {
    let (fm, vm) = (t.val[3], t.val[4]);
    let g = std::array::from_fn(|i| vm * t.grad[3][i] + fm * t.grad[4][i]);
    (fm * vm, g)
}

impl ConstraintFamily for WorkSlack {
    fn name(&self) -> &'static str {
        "work_slack"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if setup.layout.work_slacks.is_none() {
            return;
        }
        if let Some(p) = phase.filter(|&p| setup.active[p]) {
            let ph = &setup.layout.phases[p];
            if ph.is_collocated() {
                self.start[p] =
                    Some(rows.take(ph.contacts.len() * WorkSlacks::points(ph.intervals)));
            }
        }
    }

    fn bounds(
        &self,
        nlp: &GaitNlp,
        x_l: &mut [f64],
        _x_u: &mut [f64],
        _g_l: &mut [f64],
        g_u: &mut [f64],
    ) {
        let Some(ws) = &nlp.layout.work_slacks else {
            return;
        };
        for (p, ph) in nlp.layout.phases.iter().enumerate() {
            let Some(first) = ws.first[p] else {
                continue;
            };
            let count = ph.contacts.len() * WorkSlacks::points(ph.intervals);
            x_l[first..first + count].fill(0.0);
            if let Some(s) = self.start[p] {
                g_u[s..s + count].fill(f64::INFINITY);
            }
        }
    }

    fn phase_rows(&self, nlp: &GaitNlp, x: &[f64], p: usize, nodes: &[NodeFirst], out: &mut Rows) {
        let (Some(ws), Some(_)) = (&nlp.layout.work_slacks, self.start[p]) else {
            return;
        };
        let ph = &nlp.layout.phases[p];
        let (n, nc) = (ph.intervals, ph.contacts.len());
        let want_jac = out.wants_jacobian();
        let tau = x[ph.duration];
        for c in 0..nc {
            // nodes: the pass the other families share
            for k in 0..ph.nodes() {
                let row = self.row(nlp, p, c, k).expect("active phase");
                let e = ws.index(&nlp.layout, p, c, k);
                let (pw, g) = power(&nodes[k * nc + c]);
                out.set(row, x[e] - tau * pw);
                if want_jac {
                    out.jac(row, e, 1.0);
                    out.jac(row, ph.duration, -pw);
                    emit_gradient(out, row, &nlp.leg_globals(ph, k, c), &g, -tau);
                }
            }
            // midpoints: P at the averaged locals, half its gradient to each node
            for k in 0..n {
                let q = n + 1 + k;
                let row = self.row(nlp, p, c, q).expect("active phase");
                let e = ws.index(&nlp.layout, p, c, q);
                let (v, nl) = nlp.mid_locals(x, ph, k, c);
                if want_jac {
                    let (pw, g) = power(&first_pass(&nlp.node, &v, nl));
                    out.set(row, x[e] - tau * pw);
                    out.jac(row, e, 1.0);
                    out.jac(row, ph.duration, -pw);
                    emit_gradient(out, row, &nlp.leg_globals(ph, k, c), &g, -0.5 * tau);
                    emit_gradient(out, row, &nlp.leg_globals(ph, k + 1, c), &g, -0.5 * tau);
                } else {
                    let o = nlp.node.eval(&v[..nl]);
                    out.set(row, x[e] - tau * o[3] * o[4]);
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
        if let Some(row) = self.row(nlp, p, c, k) {
            w.power -= lambda[row];
        }
    }

    fn midpoint_power_weight(
        &self,
        nlp: &GaitNlp,
        p: usize,
        k: usize,
        c: usize,
        lambda: &[f64],
    ) -> f64 {
        let n = nlp.layout.phases[p].intervals;
        self.row(nlp, p, c, n + 1 + k)
            .map_or(0.0, |row| -lambda[row])
    }
}

/// `scale` · ∇P over the leg locals, onto the globals (dx = x − x_c).
fn emit_gradient(out: &mut Rows, row: usize, gi: &[usize; 7], g: &[f64; NLOC], scale: f64) {
    out.jac(row, gi[0], scale * g[0]);
    out.jac(row, gi[6], -scale * g[0]);
    for i in 1..5 {
        out.jac(row, gi[i], scale * g[i]);
    }
    if gi[5] != usize::MAX {
        out.jac(row, gi[5], scale * g[5]);
    }
}
