//! The objective: the cost rate of §5.1 integrated over every stance by
//! Simpson's rule, with the midpoint evaluated at the average of the two
//! nodes' locals (so F̄ = (F_k + F_{k+1})/2). For the product P = F l̇ of two
//! near-linear signals this is exact to second order, so the optimiser
//! cannot hide work between nodes as a trapezoid lets it.
//!
//! Plus the control smoothing ρ Σ (u_{i+1} − 2u_i + u_{i−1})² on each
//! stance's controls (F, or Ḟ for springy legs): trapezoidal collocation is
//! blind to forces that alternate node to node (the impulse per interval is
//! unchanged), which leaves a null space wherever the cost is flat in F
//! (e.g. a straight leg with l̇ = 0). It is reported apart from the cost.
//!
//! The cost is a family without rows: its Hessian is the σ-weighted rate in
//! the fused node pass and the smoothing's constant block.
//!
//! With an exact work cost ([`crate::cost::ExactWork`]) the objective
//! also holds (b₁ + b₂) Σ W_q e_q over the slacks e_q ≥ τ [P]⁺ of every
//! quadrature point ([`super::work_slack`]), the Simpson weights W_q over
//! τ: linear in e.
//!
//! With a free stride length the objective is the cost per distance,
//! f = C(x)/D + R(x) (C the cost per stride, R the control smoothing). Per
//! stride is no objective then: C → 0 as D → 0 at any speed (T = D/V → 0),
//! while what a walker at a given speed pays is energy per distance, the
//! cost of transport C/D (for the work cost W/D, eq. 5.1 over one stride).
//! The stance cost does not depend on D itself (D enters only linear rows,
//! see `continuity`), so ∇²f = ∇²C/D (the node pass with σ/D, [`scale`])
//! plus a row and column for D: ∂²f/∂x∂D = −∇C/D², ∂²f/∂D² = 2C/D³. A
//! swing cost ([`super::swing_cost`]) is part of C and does depend on D;
//! its own terms, ∂²C/∂x∂D / D and ∂²C/∂D² / D − 2 ∂C/∂D / D², are
//! emitted there.

use super::{swing_cost, ConstraintFamily};
use crate::cost::CostModel;
use crate::model::leg_length_and_rate;
use crate::transcription::emit::Emit;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::{
    first_pass, node_weight, rate_and_gradient, NodeModel, NodeWeights, MID_WEIGHT, NLOC, NOUT,
};

/// The cost family (no rows).
#[derive(Debug)]
pub struct Cost;

impl ConstraintFamily for Cost {
    fn name(&self) -> &'static str {
        "cost"
    }

    fn node_weights(
        &self,
        nlp: &GaitNlp,
        p: usize,
        k: usize,
        _c: usize,
        sigma: f64,
        _lambda: &[f64],
        w: &mut NodeWeights,
    ) {
        let n = nlp.layout.phases[p].intervals;
        w.tau[2] += sigma * node_weight(k, n) / n as f64;
    }

    fn midpoint_rate_weight(&self, nlp: &GaitNlp, p: usize, sigma: f64) -> Option<f64> {
        Some(sigma * MID_WEIGHT / nlp.layout.phases[p].intervals as f64)
    }

    /// Control smoothing ρ (a − 2b + c)²: 2ρσ [1 −2 1]ᵀ[1 −2 1].
    fn hessian(
        &self,
        nlp: &GaitNlp,
        _x: &[f64],
        phase: Option<usize>,
        sigma: f64,
        _lambda: &[f64],
        e: &mut Emit,
    ) {
        if phase.is_some() {
            return;
        }
        free_stride_hessian(nlp, _x, sigma, e);
        swing_cost::hessian(nlp, _x, sigma, e);
        let rho = sigma * nlp.options.control_regularization;
        let c = [1.0, -2.0, 1.0];
        let h: [[f64; 3]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|j| 2.0 * rho * c[i] * c[j]));
        for chain in nlp.control_chains() {
            for w in chain.windows(3) {
                e.push_block(&[w[0], w[1], w[2]], &h);
            }
        }
    }
}

/// Simpson quadrature over every stance of `f(outputs, locals)` of the node
/// function `node`, at the nodes and at the averaged midpoints.
fn integrate(
    nlp: &GaitNlp,
    node: &NodeModel,
    x: &[f64],
    mut f: impl FnMut(f64, &[f64; NOUT], &[f64; NLOC]),
) {
    for ph in nlp.layout.phases.iter().filter(|p| p.is_collocated()) {
        let n = ph.intervals;
        let h = x[ph.duration] / n as f64;
        for c in 0..ph.contacts.len() {
            for k in 0..ph.nodes() {
                let (v, nl) = nlp.leg_locals(x, ph, k, c);
                f(node_weight(k, n) * h, &node.eval(&v[..nl]), &v);
            }
            for k in 0..n {
                let (v, nl) = nlp.mid_locals(x, ph, k, c);
                f(MID_WEIGHT * h, &node.eval(&v[..nl]), &v);
            }
        }
    }
}

/// Every slack of an exact work cost as (phase, Simpson weight W_q over
/// τ, index): its term in the cost per stride is (b₁ + b₂) W_q e.
fn for_each_slack(nlp: &GaitNlp, mut f: impl FnMut(usize, f64, usize)) {
    let Some(ws) = &nlp.layout.work_slacks else {
        return;
    };
    for (p, ph) in nlp.layout.phases.iter().enumerate() {
        if !ph.is_collocated() {
            continue;
        }
        let n = ph.intervals;
        for c in 0..ph.contacts.len() {
            for q in 0..=n {
                f(
                    p,
                    node_weight(q, n) / n as f64,
                    ws.index(&nlp.layout, p, c, q),
                );
            }
            for k in 0..n {
                f(
                    p,
                    MID_WEIGHT / n as f64,
                    ws.index(&nlp.layout, p, c, n + 1 + k),
                );
            }
        }
    }
}

/// The exact work's slack part of the cost per stride, (b₁ + b₂) Σ W_q e_q.
fn slack_cost(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let mut f = 0.0;
    for_each_slack(nlp, |_, w, e| f += w * x[e]);
    f * nlp.work_slack_weight
}

/// The objective: cost (smoothed, or exact through the work slacks) plus
/// control smoothing; with a free stride, cost per distance plus control
/// smoothing.
pub fn objective(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let mut f = 0.0;
    integrate(nlp, &nlp.node, x, |w, out, _| f += w * out[2]);
    if nlp.layout.work_slacks.is_some() {
        f += slack_cost(nlp, x);
    }
    f += swing_cost::value(nlp, x);
    f * scale(nlp, x) + regularization(nlp, x)
}

/// The factor of the cost in the objective: 1/D with a free stride, else 1.
pub fn scale(nlp: &GaitNlp, x: &[f64]) -> f64 {
    nlp.layout.free_stride.map_or(1.0, |f| 1.0 / x[f.index])
}

/// The D row of the Hessian of C/D (free stride): −σ ∇C/D² at every
/// variable C can depend on (a fixed pattern, whatever the values), and
/// 2σC/D³ at (D, D).
fn free_stride_hessian(nlp: &GaitNlp, x: &[f64], sigma: f64, e: &mut Emit) {
    let Some(f) = nlp.layout.free_stride else {
        return;
    };
    let d = x[f.index];
    let mut g = vec![0.0; x.len()];
    let c = cost_gradient(nlp, x, &mut g);
    let mut seen = vec![false; x.len()];
    for ph in nlp.layout.phases.iter().filter(|p| p.is_collocated()) {
        let mut mark = |i: usize| {
            if i != usize::MAX && !seen[i] {
                seen[i] = true;
                e.push_sym(f.index, i, -sigma * g[i] / (d * d));
            }
        };
        mark(ph.duration);
        for k in 0..ph.nodes() {
            for c in 0..ph.contacts.len() {
                nlp.leg_globals(ph, k, c).into_iter().for_each(&mut mark);
            }
        }
    }
    for_each_slack(nlp, |_, _, s| {
        e.push_sym(f.index, s, -sigma * g[s] / (d * d))
    });
    e.push_sym(f.index, f.index, 2.0 * sigma * c / (d * d * d));
}

/// The exact cost of `cost` (the model's cost, unsmoothed) per stride.
pub fn exact_cost(nlp: &GaitNlp, cost: CostModel, x: &[f64]) -> f64 {
    let node = nlp.node.with_cost(cost);
    let mut f = 0.0;
    integrate(nlp, &node, x, |w, out, _| f += w * out[2]);
    f
}

/// Positive and negative parts of a power force × velocity, integrated as
/// the objective is.
pub fn power(
    nlp: &GaitNlp,
    x: &[f64],
    fv: impl Fn(&[f64; NOUT], &[f64; NLOC]) -> (f64, f64),
) -> (f64, f64) {
    let (mut wp, mut wn) = (0.0, 0.0);
    integrate(nlp, &nlp.node, x, |w, out, v| {
        let (f, vel) = fv(out, v);
        let p = f * vel;
        wp += w * p.max(0.0);
        wn += w * (-p).max(0.0);
    });
    (wp, wn)
}

/// Muscle (F_m v_m) and leg (F l̇) power, for [`power`].
pub fn muscle_power(out: &[f64; NOUT], _v: &[f64; NLOC]) -> (f64, f64) {
    (out[3], out[4])
}

/// Leg power F l̇ (includes the springs' work for springy legs).
pub fn leg_power(_out: &[f64; NOUT], v: &[f64; NLOC]) -> (f64, f64) {
    let (_, ldot) = leg_length_and_rate(v[0], v[1], v[2], v[3]);
    (v[4], ldot)
}

/// ρ Σ (u_{i+1} − 2u_i + u_{i−1})² over every control chain.
pub fn regularization(nlp: &GaitNlp, x: &[f64]) -> f64 {
    let rho = nlp.options.control_regularization;
    if rho == 0.0 {
        return 0.0;
    }
    nlp.control_chains()
        .iter()
        .flat_map(|c| c.windows(3))
        .map(|w| (x[w[0]] - 2.0 * x[w[1]] + x[w[2]]).powi(2))
        .sum::<f64>()
        * rho
}

/// ∇ of [`objective`].
pub fn gradient(nlp: &GaitNlp, x: &[f64], grad: &mut [f64]) {
    grad.fill(0.0);
    let c = cost_gradient(nlp, x, grad);
    if let Some(f) = nlp.layout.free_stride {
        let d = x[f.index];
        grad.iter_mut().for_each(|g| *g /= d);
        // C's own ∂C/∂D (the swing cost's), over D, and −C/D²
        grad[f.index] -= c / (d * d);
    }
    let rho = nlp.options.control_regularization;
    if rho > 0.0 {
        for chain in nlp.control_chains() {
            for w in chain.windows(3) {
                let d = x[w[0]] - 2.0 * x[w[1]] + x[w[2]];
                grad[w[0]] += 2.0 * rho * d;
                grad[w[1]] -= 4.0 * rho * d;
                grad[w[2]] += 2.0 * rho * d;
            }
        }
    }
}

/// Add ∇C, the gradient of the cost per stride as minimised (the smoothed
/// or slack stance cost, plus the swing cost), to `grad`, and return C.
fn cost_gradient(nlp: &GaitNlp, x: &[f64], grad: &mut [f64]) -> f64 {
    let mut total = 0.0;
    // the rate and its gradient: closed-form where it exists
    // ([`rate_and_gradient`]), else the node's full first pass
    let rate_of = |v: &[f64; NLOC], nl: usize| {
        rate_and_gradient(&nlp.node, &v[..nl]).unwrap_or_else(|| {
            let nf = first_pass(&nlp.node, v, nl);
            (nf.val[2], nf.grad[2])
        })
    };
    for ph in nlp.layout.phases.iter().filter(|p| p.is_collocated()) {
        let n = ph.intervals;
        let tau = x[ph.duration];
        for c in 0..ph.contacts.len() {
            // the node passes are independent: no buffer needed, one node at a time
            let scatter = |grad: &mut [f64], k: usize, g: &[f64; NLOC], s: f64| {
                let gi = nlp.leg_globals(ph, k, c);
                grad[gi[0]] += s * g[0];
                grad[gi[6]] -= s * g[0];
                for i in 1..5 {
                    grad[gi[i]] += s * g[i];
                }
                if gi[5] != usize::MAX {
                    grad[gi[5]] += s * g[5];
                }
            };
            for k in 0..ph.nodes() {
                let (v, nl) = nlp.leg_locals(x, ph, k, c);
                let (val, g) = rate_of(&v, nl);
                let w = node_weight(k, n) / n as f64;
                scatter(grad, k, &g, w * tau);
                grad[ph.duration] += w * val;
                total += w * tau * val;
            }
            let w = MID_WEIGHT / n as f64;
            for k in 0..n {
                let (v, nl) = nlp.mid_locals(x, ph, k, c);
                let (val, g) = rate_of(&v, nl);
                let half: [f64; NLOC] = std::array::from_fn(|i| 0.5 * g[i]);
                scatter(grad, k, &half, w * tau);
                scatter(grad, k + 1, &half, w * tau);
                grad[ph.duration] += w * val;
                total += w * tau * val;
            }
        }
    }
    let b = nlp.work_slack_weight;
    for_each_slack(nlp, |_, w, e| {
        grad[e] += b * w;
        total += b * w * x[e];
    });
    total + swing_cost::add_gradient(nlp, x, grad)
}
