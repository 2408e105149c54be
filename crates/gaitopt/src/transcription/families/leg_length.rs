//! Leg length and force bounds: l_min² ≤ (x − x_c)² + y² ≤ l_max² at every
//! stance node and at every interval midpoint (Hermite cubic position, so a
//! leg cannot overextend between nodes), and the variable bounds
//! 0 ≤ F ≤ F_max and 0 ≤ y ≤ 3.

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::{Emit, Rows};
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::{NodeFirst, NodeWeights};

/// Per stance phase: one row per node and contact, then one per interval and
/// contact.
#[derive(Debug)]
pub struct LegLength {
    node_start: PhaseStarts,
    mid_start: PhaseStarts,
}

impl LegLength {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let n = setup.layout.phases.len();
        LegLength {
            node_start: vec![None; n],
            mid_start: vec![None; n],
        }
    }
}

impl ConstraintFamily for LegLength {
    fn name(&self) -> &'static str {
        "leg_length"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if let Some(p) = phase.filter(|&p| setup.active[p]) {
            let ph = &setup.layout.phases[p];
            let nc = ph.contacts.len();
            let nodes = if ph.is_collocated() { ph.nodes() } else { 0 };
            self.node_start[p] = Some(rows.take(nc * nodes));
            self.mid_start[p] = Some(rows.take(nc * ph.intervals));
        }
    }

    fn bounds(
        &self,
        nlp: &GaitNlp,
        x_l: &mut [f64],
        x_u: &mut [f64],
        g_l: &mut [f64],
        g_u: &mut [f64],
    ) {
        let o = &nlp.options;
        for ph in &nlp.layout.phases {
            for k in 0..ph.nodes() {
                let b = ph.node(k);
                // the body stays above ground and below three leg lengths
                x_l[b + 1] = 0.0;
                x_u[b + 1] = 3.0;
                for c in 0..ph.contacts.len() {
                    x_l[ph.force(k, c)] = 0.0;
                    x_u[ph.force(k, c)] = o.max_leg_force;
                }
            }
        }
        let l2 = o.max_leg_length.powi(2);
        let lmin2 = o.min_leg_length.map_or(f64::NEG_INFINITY, |l| l * l);
        for (p, ph) in nlp.layout.phases.iter().enumerate() {
            let nc = ph.contacts.len();
            let nodes = if ph.is_collocated() { ph.nodes() } else { 0 };
            for (start, count) in [
                (self.node_start[p], nc * nodes),
                (self.mid_start[p], nc * ph.intervals),
            ] {
                if let Some(s) = start {
                    g_l[s..s + count].fill(lmin2);
                    g_u[s..s + count].fill(l2);
                }
            }
        }
    }

    fn phase_rows(&self, nlp: &GaitNlp, x: &[f64], p: usize, _nodes: &[NodeFirst], out: &mut Rows) {
        let ph = &nlp.layout.phases[p];
        let (Some(node_start), Some(mid_start)) = (self.node_start[p], self.mid_start[p]) else {
            return;
        };
        if !ph.is_collocated() {
            return;
        }
        let nc = ph.contacts.len();
        // at nodes: (x − x_c)² + y²
        for k in 0..ph.nodes() {
            for c in 0..nc {
                let row = node_start + k * nc + c;
                let (v, _) = nlp.leg_locals(x, ph, k, c);
                let gi = nlp.leg_globals(ph, k, c);
                out.set(row, v[0] * v[0] + v[1] * v[1]);
                out.jac(row, gi[0], 2.0 * v[0]);
                out.jac(row, gi[6], -2.0 * v[0]);
                out.jac(row, gi[1], 2.0 * v[1]);
            }
        }
        // at interval midpoints: (x_m − x_c)² + y_m²
        let n = ph.intervals;
        let tau = x[ph.duration];
        let inv8n = 1.0 / (8.0 * n as f64);
        for k in 0..n {
            let (a, b) = (ph.node(k), ph.node(k + 1));
            let (xm, ym) = nlp.midpoint(x, ph, k);
            for c in 0..nc {
                let row = mid_start + k * nc + c;
                let dxm = xm - nlp.foot(x, ph, c);
                out.set(row, dxm * dxm + ym * ym);
                let (ex, ey) = (2.0 * dxm, 2.0 * ym);
                out.jac(row, a, 0.5 * ex);
                out.jac(row, b, 0.5 * ex);
                out.jac(row, a + 2, tau * inv8n * ex);
                out.jac(row, b + 2, -tau * inv8n * ex);
                out.jac(row, ph.contacts[c].foot, -ex);
                out.jac(row, a + 1, 0.5 * ey);
                out.jac(row, b + 1, 0.5 * ey);
                out.jac(row, a + 3, tau * inv8n * ey);
                out.jac(row, b + 3, -tau * inv8n * ey);
                out.jac(
                    row,
                    ph.duration,
                    inv8n * (ex * (x[a + 2] - x[b + 2]) + ey * (x[a + 3] - x[b + 3])),
                );
            }
        }
    }

    /// The node rows' multipliers, for the fused node block.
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
        if let Some(s) = self.node_start[p].filter(|_| nlp.layout.phases[p].is_collocated()) {
            w.length += lambda[s + k * nlp.layout.phases[p].contacts.len() + c];
        }
    }

    fn hessian(
        &self,
        nlp: &GaitNlp,
        x: &[f64],
        phase: Option<usize>,
        _sigma: f64,
        lambda: &[f64],
        e: &mut Emit,
    ) {
        let lay = &nlp.layout;
        for (p, ph) in lay.phases.iter().enumerate() {
            if phase != Some(p) {
                continue;
            }
            let Some(mid_start) = self.mid_start[p] else {
                continue;
            };
            if !ph.is_collocated() {
                continue;
            }
            let nc = ph.contacts.len();
            // midpoint rows: λ [(x_m − x_c)² + y_m²]
            let n = ph.intervals;
            let tau = x[ph.duration];
            let inv8n = 1.0 / (8.0 * n as f64);
            for k in 0..n {
                let (a, b) = (ph.node(k), ph.node(k + 1));
                let (xm, ym) = nlp.midpoint(x, ph, k);
                for c in 0..nc {
                    let lam = lambda[mid_start + k * nc + c];
                    let dxm = xm - nlp.foot(x, ph, c);
                    let foot = ph.contacts[c].foot;
                    // ∇(x_m − x_c) over [x_a, x_b, vx_a, vx_b, x_c, τ]
                    let gx = [
                        0.5,
                        0.5,
                        tau * inv8n,
                        -tau * inv8n,
                        -1.0,
                        inv8n * (x[a + 2] - x[b + 2]),
                    ];
                    let ix = [a, b, a + 2, b + 2, foot, ph.duration];
                    let gy = [
                        0.5,
                        0.5,
                        tau * inv8n,
                        -tau * inv8n,
                        inv8n * (x[a + 3] - x[b + 3]),
                    ];
                    let iy = [a + 1, b + 1, a + 3, b + 3, ph.duration];
                    for i in 0..6 {
                        for j in 0..=i {
                            e.push_sym(ix[i], ix[j], 2.0 * lam * gx[i] * gx[j]);
                        }
                    }
                    for i in 0..5 {
                        for j in 0..=i {
                            e.push_sym(iy[i], iy[j], 2.0 * lam * gy[i] * gy[j]);
                        }
                    }
                    // second derivatives of x_m, y_m: ∂²/∂τ∂v = ±1/(8N)
                    e.push_sym(ph.duration, a + 2, 2.0 * lam * dxm * inv8n);
                    e.push_sym(ph.duration, b + 2, -2.0 * lam * dxm * inv8n);
                    e.push_sym(ph.duration, a + 3, 2.0 * lam * ym * inv8n);
                    e.push_sym(ph.duration, b + 3, -2.0 * lam * ym * inv8n);
                }
            }
        }
    }
}
