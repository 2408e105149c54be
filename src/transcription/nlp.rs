//! The transcribed gait NLP: trapezoidal direct collocation of eq. (2.1) in
//! every stance phase, exact ballistic arcs in flight, piecewise-linear leg
//! forces, and exact sparse derivatives.
//!
//! Derivatives: every nonlinear term is either a hand-differentiated
//! polynomial (defect kinematics, ballistic arcs, leg-length constraints) or a
//! per-(node, leg) function of five local variables (dx = x − x_c, y, vx, vy,
//! F) — accelerations and cost rate — differentiated by forward-mode dual
//! numbers (num-dual): first order for the Jacobian, second order for the
//! Lagrangian Hessian, one pass per node and leg.

// Index loops mirror the block formulas of the derivation.
#![allow(clippy::needless_range_loop)]

use super::layout::{Layout, PhaseLayout, STATE};
use crate::cost::CostModel;
use crate::model::{leg_length_and_rate, LegModel};
use crate::nlp::Nlp;
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualNum, DualSVec64};

/// Bounds and options the transcription needs besides the layout.
#[derive(Debug, Clone)]
pub struct TranscriptionOptions {
    /// F_max.
    pub max_leg_force: f64,
    /// l_max.
    pub max_leg_length: f64,
    /// ε_t, the shortest single stance.
    pub min_stance_time: f64,
}

/// Row offsets of one phase's constraint groups.
#[derive(Debug, Clone, Default)]
struct PhaseRows {
    /// 4 defects per interval: x, y, vx, vy.
    defects: usize,
    /// One leg-length row per node and contact.
    node_length: usize,
    /// One mid-interval leg-length row per interval and contact.
    mid_length: usize,
    /// 4 state-continuity rows into the next phase.
    continuity: usize,
    /// One force-continuity row per contact shared with the next phase.
    force_continuity: usize,
    /// (contact index here, contact index in the next phase).
    shared: Vec<(usize, usize)>,
}

/// The gait NLP for one structure.
#[derive(Debug, Clone)]
pub struct GaitNlp {
    /// Variable layout.
    pub layout: Layout,
    /// Leg model.
    pub model: LegModel,
    /// Cost model.
    pub cost: CostModel,
    /// Options.
    pub options: TranscriptionOptions,
    rows: Vec<PhaseRows>,
    duration_row: usize,
    m: usize,
    /// Starting point.
    pub x0: Vec<f64>,
}

/// Per-(node, contact) leg terms: horizontal and vertical acceleration
/// contributions (F dx/l, F y/l, eq. 2.1), the cost rate, and the muscle
/// force and velocity it came from.
#[inline]
fn leg_terms_full<T: DualNum<Primitive = f64> + Copy>(
    model: LegModel,
    cost: &CostModel,
    z: [T; 5],
) -> [T; 5] {
    let [dx, y, vx, vy, f] = z;
    let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
    let (fm, vm) = model.muscle(f, l, ldot);
    let il = l.recip();
    [f * dx * il, f * y * il, cost.rate(fm, vm), fm, vm]
}

/// [`leg_terms_full`] without the muscle quantities.
#[inline]
fn leg_terms<T: DualNum<Primitive = f64> + Copy>(
    model: LegModel,
    cost: &CostModel,
    z: [T; 5],
) -> [T; 3] {
    let [ax, ay, r, _, _] = leg_terms_full(model, cost, z);
    [ax, ay, r]
}

/// Values and gradients (w.r.t. dx, y, vx, vy, F) of the leg terms.
#[inline]
fn leg_terms_grad(model: LegModel, cost: &CostModel, v: [f64; 5]) -> [(f64, [f64; 5]); 3] {
    let z: [DualSVec64<5>; 5] =
        std::array::from_fn(|i| DualSVec64::<5>::from_re(v[i]).derivative(i));
    let out = leg_terms(model, cost, z);
    out.map(|o| {
        let g = o.eps.unwrap_generic(Const::<5>, U1);
        (o.re, std::array::from_fn(|i| g[i]))
    })
}

/// Second-order data of one node and contact: ∇ψ and ∇²ψ for
/// ψ = a·ax + b·ay + c·rate, and (value, gradient, Hessian) of F_m and v_m.
struct NodeSecond {
    g5: [f64; 5],
    h5: [[f64; 5]; 5],
    fm: (f64, [f64; 5], [[f64; 5]; 5]),
    vm: (f64, [f64; 5], [[f64; 5]; 5]),
}

fn unpack2(d: &Dual2SVec64<5>) -> (f64, [f64; 5], [[f64; 5]; 5]) {
    let g = d.v1.unwrap_generic(U1, Const::<5>);
    let h = d.v2.unwrap_generic(Const::<5>, Const::<5>);
    (
        d.re,
        std::array::from_fn(|i| g[i]),
        std::array::from_fn(|i| std::array::from_fn(|j| h[(i, j)])),
    )
}

/// One second-order dual pass per node and contact (five locals).
#[inline]
fn node_second(model: LegModel, cost: &CostModel, v: [f64; 5], w: [f64; 3]) -> NodeSecond {
    let z: [Dual2SVec64<5>; 5] =
        std::array::from_fn(|i| Dual2SVec64::<5>::from_re(v[i]).derivative(i));
    let [ax, ay, r, fm, vm] = leg_terms_full(model, cost, z);
    let psi = ax * w[0] + ay * w[1] + r * w[2];
    let (_, g5, h5) = unpack2(&psi);
    NodeSecond {
        g5,
        h5,
        fm: unpack2(&fm),
        vm: unpack2(&vm),
    }
}

/// Gradient and Hessian of the cost rate R(F_m, v_m).
#[inline]
fn rate_second(cost: &CostModel, fm: f64, vm: f64) -> ([f64; 2], [[f64; 2]; 2]) {
    let f = Dual2SVec64::<2>::from_re(fm).derivative(0);
    let v = Dual2SVec64::<2>::from_re(vm).derivative(1);
    let r = cost.rate(f, v);
    let g = r.v1.unwrap_generic(U1, Const::<2>);
    let h = r.v2.unwrap_generic(Const::<2>, Const::<2>);
    (
        [g[0], g[1]],
        [[h[(0, 0)], h[(0, 1)]], [h[(1, 0)], h[(1, 1)]]],
    )
}

/// A sink for sparse entries: records the pattern, or writes values in order.
enum Emit<'a> {
    Pattern(&'a mut Vec<(usize, usize)>),
    Values(&'a mut [f64], usize),
}

impl Emit<'_> {
    #[inline]
    fn push(&mut self, row: usize, col: usize, value: f64) {
        match self {
            Emit::Pattern(p) => p.push((row, col)),
            Emit::Values(v, k) => {
                v[*k] = value;
                *k += 1;
            }
        }
    }
    /// Hessian entry: stored in the lower triangle.
    #[inline]
    fn push_sym(&mut self, i: usize, j: usize, value: f64) {
        if i >= j {
            self.push(i, j, value)
        } else {
            self.push(j, i, value)
        }
    }
}

/// Simpson weight of node k out of n intervals (times h): each interval
/// contributes h/6 at both ends and 4h/6 at its midpoint.
#[inline]
fn node_weight(k: usize, n: usize) -> f64 {
    if k == 0 || k == n {
        1.0 / 6.0
    } else {
        1.0 / 3.0
    }
}

/// Simpson weight of an interval midpoint (times h).
const MID_WEIGHT: f64 = 2.0 / 3.0;

/// Muscle force and velocity at a node from the five leg locals.
#[inline]
fn node_muscle<T: DualNum<Primitive = f64> + Copy>(model: LegModel, z: [T; 5]) -> (T, T) {
    let [dx, y, vx, vy, f] = z;
    let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
    model.muscle(f, l, ldot)
}

/// Cost rate at an interval midpoint from the two nodes' leg locals: the
/// muscle force and velocity are averaged, so that for piecewise-linear F
/// and v_m the midpoint power is exact and Simpson's rule integrates
/// P = F_m v_m exactly. (A trapezoid rule would let the optimiser hide work
/// between nodes, e.g. F at a node where l̇ = 0 and l̇ at the next where F = 0.)
#[inline]
fn mid_rate<T: DualNum<Primitive = f64> + Copy>(
    model: LegModel,
    cost: &CostModel,
    z: [T; 10],
) -> T {
    let (fa, va) = node_muscle(model, [z[0], z[1], z[2], z[3], z[4]]);
    let (fb, vb) = node_muscle(model, [z[5], z[6], z[7], z[8], z[9]]);
    cost.rate((fa + fb) * 0.5, (va + vb) * 0.5)
}

impl GaitNlp {
    /// Build the NLP. `x0` is the starting point (length `layout.n`).
    pub fn new(
        layout: Layout,
        model: LegModel,
        cost: CostModel,
        options: TranscriptionOptions,
        x0: Vec<f64>,
    ) -> Self {
        let mut rows = Vec::with_capacity(layout.phases.len());
        let mut r = 0usize;
        for (p, ph) in layout.phases.iter().enumerate() {
            let mut pr = PhaseRows::default();
            let nc = ph.contacts.len();
            pr.defects = r;
            r += STATE * ph.intervals;
            pr.node_length = r;
            r += if ph.is_collocated() {
                nc * ph.nodes()
            } else {
                0
            };
            pr.mid_length = r;
            r += nc * ph.intervals;
            pr.continuity = r;
            r += STATE;
            pr.force_continuity = r;
            let (q, _) = layout.successor(p);
            let next = &layout.phases[q];
            for (c, contact) in ph.contacts.iter().enumerate() {
                if let Some(cq) = next.contact_index(contact.leg) {
                    pr.shared.push((c, cq));
                }
            }
            r += pr.shared.len();
            rows.push(pr);
        }
        let duration_row = r;
        r += 1;
        assert_eq!(x0.len(), layout.n);
        GaitNlp {
            layout,
            model,
            cost,
            options,
            rows,
            duration_row,
            m: r,
            x0,
        }
    }

    /// Foot position of contact `c` in phase `ph`.
    #[inline]
    fn foot(&self, x: &[f64], ph: &PhaseLayout, c: usize) -> f64 {
        let contact = ph.contacts[c];
        x[self.layout.foot[contact.leg]] + contact.foot_shift
    }

    /// The five leg-local values at node k, contact c.
    #[inline]
    fn leg_locals(&self, x: &[f64], ph: &PhaseLayout, k: usize, c: usize) -> [f64; 5] {
        let b = ph.node(k);
        [
            x[b] - self.foot(x, ph, c),
            x[b + 1],
            x[b + 2],
            x[b + 3],
            x[ph.force(k, c)],
        ]
    }

    /// Global indices of (x, y, vx, vy, F, x_c) for node k, contact c.
    #[inline]
    fn leg_globals(&self, ph: &PhaseLayout, k: usize, c: usize) -> [usize; 6] {
        let b = ph.node(k);
        [
            b,
            b + 1,
            b + 2,
            b + 3,
            ph.force(k, c),
            self.layout.foot[ph.contacts[c].leg],
        ]
    }

    /// The ten locals of interval k, contact c: node k's then node k+1's leg locals.
    #[inline]
    fn mid_locals(&self, x: &[f64], ph: &PhaseLayout, k: usize, c: usize) -> [f64; 10] {
        let a = self.leg_locals(x, ph, k, c);
        let b = self.leg_locals(x, ph, k + 1, c);
        [a[0], a[1], a[2], a[3], a[4], b[0], b[1], b[2], b[3], b[4]]
    }

    /// Globals of [`Self::mid_locals`] (x in place of dx), then x_c.
    #[inline]
    fn mid_globals(&self, ph: &PhaseLayout, k: usize, c: usize) -> [usize; 11] {
        let a = self.leg_globals(ph, k, c);
        let b = self.leg_globals(ph, k + 1, c);
        [
            a[0], a[1], a[2], a[3], a[4], b[0], b[1], b[2], b[3], b[4], a[5],
        ]
    }

    /// Midpoint (Hermite cubic) position of interval k: x_m, y_m.
    #[inline]
    fn midpoint(&self, x: &[f64], ph: &PhaseLayout, k: usize) -> (f64, f64) {
        let (a, b) = (ph.node(k), ph.node(k + 1));
        let h8 = x[ph.duration] / (8.0 * ph.intervals as f64);
        (
            0.5 * (x[a] + x[b]) + h8 * (x[a + 2] - x[b + 2]),
            0.5 * (x[a + 1] + x[b + 1]) + h8 * (x[a + 3] - x[b + 3]),
        )
    }

    /// End state of phase `ph`: the last node, or the ballistic arc of flight.
    fn end_state(&self, x: &[f64], ph: &PhaseLayout) -> [f64; 4] {
        if ph.is_collocated() {
            let b = ph.last_node();
            [x[b], x[b + 1], x[b + 2], x[b + 3]]
        } else {
            let b = ph.node(0);
            let t = x[ph.duration];
            [
                x[b] + x[b + 2] * t,
                x[b + 1] + x[b + 3] * t - 0.5 * t * t,
                x[b + 2],
                x[b + 3] - t,
            ]
        }
    }

    /// Constraint values and/or Jacobian entries, in one traversal so that the
    /// pattern and the values can never disagree.
    fn traverse_constraints(&self, x: &[f64], mut g: Option<&mut [f64]>, mut jac: Option<Emit>) {
        let lay = &self.layout;
        let mut set = |row: usize, v: f64| {
            if let Some(g) = g.as_deref_mut() {
                g[row] = v;
            }
        };
        macro_rules! j {
            ($r:expr, $c:expr, $v:expr) => {
                if let Some(e) = jac.as_mut() {
                    e.push($r, $c, $v);
                }
            };
        }
        for (p, ph) in lay.phases.iter().enumerate() {
            let pr = &self.rows[p];
            let nc = ph.contacts.len();
            let tau = x[ph.duration];
            if ph.is_collocated() {
                let n = ph.intervals;
                let inv2n = 0.5 / n as f64;
                let h2 = tau * inv2n;
                // leg terms at every node, once
                let terms: Vec<[(f64, [f64; 5]); 3]> = (0..ph.nodes())
                    .flat_map(|k| (0..nc).map(move |c| (k, c)))
                    .map(|(k, c)| {
                        leg_terms_grad(self.model, &self.cost, self.leg_locals(x, ph, k, c))
                    })
                    .collect();
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    let r = pr.defects + STATE * k;
                    // position defects: x_{k+1} − x_k − h/2 (v_k + v_{k+1})
                    for d in 0..2 {
                        let vs = x[a + 2 + d] + x[b + 2 + d];
                        set(r + d, x[b + d] - x[a + d] - h2 * vs);
                        j!(r + d, b + d, 1.0);
                        j!(r + d, a + d, -1.0);
                        j!(r + d, a + 2 + d, -h2);
                        j!(r + d, b + 2 + d, -h2);
                        j!(r + d, ph.duration, -inv2n * vs);
                    }
                    // velocity defects: v_{k+1} − v_k − h/2 (a_k + a_{k+1}), eq. (2.1)
                    for d in 0..2 {
                        let gravity = if d == 1 { -1.0 } else { 0.0 };
                        let mut acc = 2.0 * gravity;
                        for kk in [k, k + 1] {
                            for c in 0..nc {
                                acc += terms[kk * nc + c][d].0;
                            }
                        }
                        set(r + 2 + d, x[b + 2 + d] - x[a + 2 + d] - h2 * acc);
                        j!(r + 2 + d, b + 2 + d, 1.0);
                        j!(r + 2 + d, a + 2 + d, -1.0);
                        for kk in [k, k + 1] {
                            for c in 0..nc {
                                let gi = self.leg_globals(ph, kk, c);
                                let gr = &terms[kk * nc + c][d].1;
                                // locals: dx(→x, −x_c), y, F (accelerations don't depend on v)
                                j!(r + 2 + d, gi[0], -h2 * gr[0]);
                                j!(r + 2 + d, gi[5], h2 * gr[0]);
                                j!(r + 2 + d, gi[1], -h2 * gr[1]);
                                j!(r + 2 + d, gi[4], -h2 * gr[4]);
                            }
                        }
                        j!(r + 2 + d, ph.duration, -inv2n * acc);
                    }
                }
                // leg length at nodes: (x − x_c)² + y² ≤ l_max²
                for k in 0..ph.nodes() {
                    for c in 0..nc {
                        let row = pr.node_length + k * nc + c;
                        let v = self.leg_locals(x, ph, k, c);
                        let gi = self.leg_globals(ph, k, c);
                        set(row, v[0] * v[0] + v[1] * v[1]);
                        j!(row, gi[0], 2.0 * v[0]);
                        j!(row, gi[5], -2.0 * v[0]);
                        j!(row, gi[1], 2.0 * v[1]);
                    }
                }
                // leg length at interval midpoints (Hermite cubic position)
                let inv8n = 1.0 / (8.0 * n as f64);
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    let (xm, ym) = self.midpoint(x, ph, k);
                    for c in 0..nc {
                        let row = pr.mid_length + k * nc + c;
                        let dxm = xm - self.foot(x, ph, c);
                        set(row, dxm * dxm + ym * ym);
                        let (ex, ey) = (2.0 * dxm, 2.0 * ym);
                        j!(row, a, 0.5 * ex);
                        j!(row, b, 0.5 * ex);
                        j!(row, a + 2, tau * inv8n * ex);
                        j!(row, b + 2, -tau * inv8n * ex);
                        j!(row, lay.foot[ph.contacts[c].leg], -ex);
                        j!(row, a + 1, 0.5 * ey);
                        j!(row, b + 1, 0.5 * ey);
                        j!(row, a + 3, tau * inv8n * ey);
                        j!(row, b + 3, -tau * inv8n * ey);
                        j!(
                            row,
                            ph.duration,
                            inv8n * (ex * (x[a + 2] - x[b + 2]) + ey * (x[a + 3] - x[b + 3]))
                        );
                    }
                }
            }
            // state continuity into the next phase: start_q − end_p = (−shift, 0, 0, 0)
            let (q, _) = lay.successor(p);
            let sq = lay.phases[q].node(0);
            let end = self.end_state(x, ph);
            for i in 0..STATE {
                let row = pr.continuity + i;
                set(row, x[sq + i] - end[i]);
                j!(row, sq + i, 1.0);
            }
            if ph.is_collocated() {
                let e = ph.last_node();
                for i in 0..STATE {
                    j!(pr.continuity + i, e + i, -1.0);
                }
            } else {
                let b = ph.node(0);
                let r = pr.continuity;
                // x + vx τ
                j!(r, b, -1.0);
                j!(r, b + 2, -tau);
                j!(r, ph.duration, -x[b + 2]);
                // y + vy τ − τ²/2
                j!(r + 1, b + 1, -1.0);
                j!(r + 1, b + 3, -tau);
                j!(r + 1, ph.duration, -(x[b + 3] - tau));
                // vx
                j!(r + 2, b + 2, -1.0);
                // vy − τ
                j!(r + 3, b + 3, -1.0);
                j!(r + 3, ph.duration, 1.0);
            }
            // force continuity within a leg's stance across the boundary
            for (i, &(c, cq)) in pr.shared.iter().enumerate() {
                let row = pr.force_continuity + i;
                let fq = lay.phases[q].force(0, cq);
                let fp = ph.force(ph.intervals, c);
                set(row, x[fq] - x[fp]);
                j!(row, fq, 1.0);
                j!(row, fp, -1.0);
            }
        }
        // Σ τ = T
        let mut sum = 0.0;
        for ph in &lay.phases {
            sum += x[ph.duration];
            j!(self.duration_row, ph.duration, 1.0);
        }
        set(self.duration_row, sum);
    }

    /// Lagrangian Hessian entries (values or pattern).
    fn traverse_hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], mut e: Emit) {
        let lay = &self.layout;
        for (p, ph) in lay.phases.iter().enumerate() {
            let pr = &self.rows[p];
            let nc = ph.contacts.len();
            let tau = x[ph.duration];
            if ph.is_collocated() {
                let n = ph.intervals;
                let inv2n = 0.5 / n as f64;
                // Per node and contact: ψ = α ax + β ay + σ w/N rate, where α, β
                // collect the velocity-defect multipliers of the two intervals
                // sharing the node; ψ contributes τ∇²ψ (zz) and ∇ψ (zτ). The
                // Simpson midpoint terms σ (2/3)(τ/N) R(F̄_m, v̄_m) are added by
                // the chain rule through the nodes' F_m and v_m.
                let cm = sigma * MID_WEIGHT / n as f64;
                let mut second: Vec<NodeSecond> = Vec::with_capacity(ph.nodes() * nc);
                for k in 0..ph.nodes() {
                    let (mut al, mut be) = (0.0, 0.0);
                    if k > 0 {
                        al -= lambda[pr.defects + STATE * (k - 1) + 2] * inv2n;
                        be -= lambda[pr.defects + STATE * (k - 1) + 3] * inv2n;
                    }
                    if k < n {
                        al -= lambda[pr.defects + STATE * k + 2] * inv2n;
                        be -= lambda[pr.defects + STATE * k + 3] * inv2n;
                    }
                    let cw = sigma * node_weight(k, n) / n as f64;
                    for c in 0..nc {
                        let v = self.leg_locals(x, ph, k, c);
                        second.push(node_second(self.model, &self.cost, v, [al, be, cw]));
                    }
                }
                let mut cross: Vec<[[f64; 5]; 5]> = Vec::with_capacity(n * nc);
                for k in 0..n {
                    for c in 0..nc {
                        let (ia, ib) = (k * nc + c, (k + 1) * nc + c);
                        let fbar = 0.5 * (second[ia].fm.0 + second[ib].fm.0);
                        let vbar = 0.5 * (second[ia].vm.0 + second[ib].vm.0);
                        let (rg, rh) = rate_second(&self.cost, fbar, vbar);
                        let rg = [cm * rg[0], cm * rg[1]];
                        let rh = [
                            [cm * rh[0][0], cm * rh[0][1]],
                            [cm * rh[1][0], cm * rh[1][1]],
                        ];
                        for side in [ia, ib] {
                            let nd = &mut second[side];
                            for i in 0..5 {
                                let ji = [nd.fm.1[i], nd.vm.1[i]];
                                nd.g5[i] += 0.5 * (rg[0] * nd.fm.1[i] + rg[1] * nd.vm.1[i]);
                                for j in 0..5 {
                                    let jj = [nd.fm.1[j], nd.vm.1[j]];
                                    let mut q = 0.0;
                                    for u in 0..2 {
                                        for w in 0..2 {
                                            q += ji[u] * rh[u][w] * jj[w];
                                        }
                                    }
                                    nd.h5[i][j] += 0.25 * q
                                        + 0.5 * (rg[0] * nd.fm.2[i][j] + rg[1] * nd.vm.2[i][j]);
                                }
                            }
                        }
                        let (a, b) = (&second[ia], &second[ib]);
                        let mut hab = [[0.0; 5]; 5];
                        for (i, row) in hab.iter_mut().enumerate() {
                            let ji = [a.fm.1[i], a.vm.1[i]];
                            for (j, h) in row.iter_mut().enumerate() {
                                let jj = [b.fm.1[j], b.vm.1[j]];
                                let mut q = 0.0;
                                for u in 0..2 {
                                    for w in 0..2 {
                                        q += ji[u] * rh[u][w] * jj[w];
                                    }
                                }
                                *h = 0.25 * q;
                            }
                        }
                        cross.push(hab);
                    }
                }
                // dx maps to (x, +1) and (x_c, −1); local 7 is x, y, vx, vy, F, x_c, τ
                let map: [&[(usize, f64)]; 5] = [
                    &[(0, 1.0), (5, -1.0)],
                    &[(1, 1.0)],
                    &[(2, 1.0)],
                    &[(3, 1.0)],
                    &[(4, 1.0)],
                ];
                for k in 0..ph.nodes() {
                    for c in 0..nc {
                        let nd = &second[k * nc + c];
                        let lam_len = lambda[pr.node_length + k * nc + c];
                        let gi = self.leg_globals(ph, k, c);
                        let mut h7 = [[0.0f64; 7]; 7];
                        for i in 0..5 {
                            for &(a, sa) in map[i] {
                                for j in 0..5 {
                                    for &(b, sb) in map[j] {
                                        h7[a][b] += sa * sb * tau * nd.h5[i][j];
                                    }
                                }
                                h7[6][a] += sa * nd.g5[i];
                            }
                        }
                        // node leg-length row: λ (dx² + y²)
                        h7[0][0] += 2.0 * lam_len;
                        h7[5][5] += 2.0 * lam_len;
                        h7[5][0] -= 2.0 * lam_len;
                        h7[1][1] += 2.0 * lam_len;
                        let globals = [gi[0], gi[1], gi[2], gi[3], gi[4], gi[5], ph.duration];
                        for a in 0..7 {
                            for b in 0..=a {
                                e.push_sym(globals[a], globals[b], h7[a][b]);
                            }
                        }
                    }
                }
                // node-to-node blocks of the midpoint terms
                for k in 0..n {
                    for c in 0..nc {
                        let ga = self.leg_globals(ph, k, c);
                        let gb = self.leg_globals(ph, k + 1, c);
                        let hab = &cross[k * nc + c];
                        let la = [ga[0], ga[1], ga[2], ga[3], ga[4], ga[5]];
                        let lb = [gb[0], gb[1], gb[2], gb[3], gb[4], gb[5]];
                        // fold x_c into a 6×6 block over (x, y, vx, vy, F, x_c)
                        let mut h6 = [[0.0f64; 6]; 6];
                        for i in 0..5 {
                            for &(a, sa) in map[i] {
                                for j in 0..5 {
                                    for &(b, sb) in map[j] {
                                        h6[a][b] += sa * sb * tau * hab[i][j];
                                    }
                                }
                            }
                        }
                        for a in 0..6 {
                            for b in 0..6 {
                                if a == 5 && b == 5 {
                                    // x_c with itself: both H_ab and H_ba land on the diagonal
                                    e.push_sym(la[5], lb[5], 2.0 * h6[5][5]);
                                } else {
                                    e.push_sym(la[a], lb[b], h6[a][b]);
                                }
                            }
                        }
                    }
                }
                // position defects: −λ/(2N) τ (v_k + v_{k+1}) → cross terms (τ, v)
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    for d in 0..2 {
                        let l = -lambda[pr.defects + STATE * k + d] * inv2n;
                        e.push_sym(ph.duration, a + 2 + d, l);
                        e.push_sym(ph.duration, b + 2 + d, l);
                    }
                }
                // midpoint leg length: λ [(x_m − x_c)² + y_m²]
                let inv8n = 1.0 / (8.0 * n as f64);
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    let (xm, ym) = self.midpoint(x, ph, k);
                    for c in 0..nc {
                        let lam = lambda[pr.mid_length + k * nc + c];
                        let dxm = xm - self.foot(x, ph, c);
                        let foot = lay.foot[ph.contacts[c].leg];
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
            } else {
                // ballistic continuity: rows −(x + vx τ), −(y + vy τ − τ²/2)
                let b = ph.node(0);
                let lx = lambda[pr.continuity];
                let ly = lambda[pr.continuity + 1];
                e.push_sym(ph.duration, b + 2, -lx);
                e.push_sym(ph.duration, b + 3, -ly);
                e.push_sym(ph.duration, ph.duration, ly);
            }
        }
    }

    /// Positive and negative work per stride, unsmoothed, by the same
    /// Simpson quadrature as the objective: (W⁺, W⁻).
    pub fn work(&self, x: &[f64]) -> (f64, f64) {
        let (mut wp, mut wn) = (0.0, 0.0);
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let h = x[ph.duration] / n as f64;
            for k in 0..ph.nodes() {
                for c in 0..ph.contacts.len() {
                    let [dx, y, vx, vy, f] = self.leg_locals(x, ph, k, c);
                    let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
                    let (fm, vm) = self.model.muscle(f, l, ldot);
                    let pw = fm * vm;
                    let w = node_weight(k, n) * h;
                    wp += w * pw.max(0.0);
                    wn += w * (-pw).max(0.0);
                }
            }
            for k in 0..n {
                for c in 0..ph.contacts.len() {
                    let z = self.mid_locals(x, ph, k, c);
                    let (fa, va) = node_muscle(self.model, [z[0], z[1], z[2], z[3], z[4]]);
                    let (fb, vb) = node_muscle(self.model, [z[5], z[6], z[7], z[8], z[9]]);
                    let pw = 0.25 * (fa + fb) * (va + vb);
                    wp += MID_WEIGHT * h * pw.max(0.0);
                    wn += MID_WEIGHT * h * (-pw).max(0.0);
                }
            }
        }
        (wp, wn)
    }
}

impl Nlp for GaitNlp {
    fn num_variables(&self) -> usize {
        self.layout.n
    }

    fn num_constraints(&self) -> usize {
        self.m
    }

    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        let lay = &self.layout;
        let t = lay.period;
        x_l.fill(f64::NEG_INFINITY);
        x_u.fill(f64::INFINITY);
        for ph in &lay.phases {
            x_l[ph.duration] = if ph.kind.is_single_stance() {
                self.options.min_stance_time
            } else {
                0.0
            };
            x_u[ph.duration] = t;
            for k in 0..ph.nodes() {
                let b = ph.node(k);
                // the body stays above ground and below three leg lengths
                x_l[b + 1] = 0.0;
                x_u[b + 1] = 3.0;
                for c in 0..ph.contacts.len() {
                    x_l[ph.force(k, c)] = 0.0;
                    x_u[ph.force(k, c)] = self.options.max_leg_force;
                }
            }
        }
        // remove the sliding symmetry: x(0) = 0
        let x0 = lay.phases[0].node(0);
        x_l[x0] = 0.0;
        x_u[x0] = 0.0;

        g_l.fill(0.0);
        g_u.fill(0.0);
        let l2 = self.options.max_leg_length.powi(2);
        for (p, ph) in lay.phases.iter().enumerate() {
            let pr = &self.rows[p];
            let nc = ph.contacts.len();
            let nlen = if ph.is_collocated() {
                nc * ph.nodes()
            } else {
                0
            };
            for r in pr.node_length..pr.node_length + nlen {
                g_l[r] = f64::NEG_INFINITY;
                g_u[r] = l2;
            }
            for r in pr.mid_length..pr.mid_length + nc * ph.intervals {
                g_l[r] = f64::NEG_INFINITY;
                g_u[r] = l2;
            }
            // start_q.x − end_p.x = −D across the stride end (periodicity)
            let (_, shift) = lay.successor(p);
            g_l[pr.continuity] = -shift;
            g_u[pr.continuity] = -shift;
        }
        g_l[self.duration_row] = t;
        g_u[self.duration_row] = t;
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }

    fn objective(&self, x: &[f64]) -> f64 {
        let mut f = 0.0;
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let h = x[ph.duration] / n as f64;
            for k in 0..ph.nodes() {
                for c in 0..ph.contacts.len() {
                    let [_, _, r] = leg_terms(self.model, &self.cost, self.leg_locals(x, ph, k, c));
                    f += node_weight(k, n) * h * r;
                }
            }
            for k in 0..n {
                for c in 0..ph.contacts.len() {
                    f += MID_WEIGHT
                        * h
                        * mid_rate(self.model, &self.cost, self.mid_locals(x, ph, k, c));
                }
            }
        }
        f
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        grad.fill(0.0);
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let tau = x[ph.duration];
            for k in 0..ph.nodes() {
                let w = node_weight(k, n) / n as f64;
                for c in 0..ph.contacts.len() {
                    let [_, _, (r, g)] =
                        leg_terms_grad(self.model, &self.cost, self.leg_locals(x, ph, k, c));
                    let gi = self.leg_globals(ph, k, c);
                    grad[gi[0]] += w * tau * g[0];
                    grad[gi[5]] -= w * tau * g[0];
                    for i in 1..5 {
                        grad[gi[i]] += w * tau * g[i];
                    }
                    grad[ph.duration] += w * r;
                }
            }
            let w = MID_WEIGHT / n as f64;
            for k in 0..n {
                for c in 0..ph.contacts.len() {
                    let v = self.mid_locals(x, ph, k, c);
                    let z: [DualSVec64<10>; 10] =
                        std::array::from_fn(|i| DualSVec64::<10>::from_re(v[i]).derivative(i));
                    let r = mid_rate(self.model, &self.cost, z);
                    let g = r.eps.unwrap_generic(Const::<10>, U1);
                    let gi = self.mid_globals(ph, k, c);
                    for i in 0..10 {
                        grad[gi[i]] += w * tau * g[i];
                    }
                    // dx_k and dx_{k+1} also move with −x_c
                    grad[gi[10]] -= w * tau * (g[0] + g[5]);
                    grad[ph.duration] += w * r.re;
                }
            }
        }
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.traverse_constraints(x, Some(g), None);
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        self.traverse_constraints(&self.x0, None, Some(Emit::Pattern(&mut p)));
        p
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.traverse_constraints(x, None, Some(Emit::Values(values, 0)));
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        let lambda = vec![0.0; self.m];
        self.traverse_hessian(&self.x0, 1.0, &lambda, Emit::Pattern(&mut p));
        p
    }

    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        self.traverse_hessian(x, obj_factor, lambda, Emit::Values(values, 0));
    }
}
