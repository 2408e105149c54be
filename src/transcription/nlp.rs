//! The transcribed gait NLP: trapezoidal direct collocation of eq. (2.1) in
//! every stance phase, exact ballistic arcs in flight, piecewise-linear leg
//! forces (springless legs) or piecewise-linear force rates (springy legs,
//! supplement §1.3), and exact sparse derivatives.
//!
//! Derivatives: every nonlinear term is either a hand-differentiated
//! polynomial (defect kinematics, ballistic arcs, leg-length constraints,
//! force-rate and second-derivative bounds) or a per-(node, leg) function of
//! the leg's local variables (dx = x − x_c, y, vx, vy, F[, Ḟ]) — accelerations,
//! muscle quantities, cost rate and force–velocity bounds — differentiated by
//! forward-mode dual numbers (num-dual): one vector-dual pass per node and leg
//! for the Jacobian, and hyper-dual passes over pairs of locals for the
//! multiplier-weighted Lagrangian Hessian.
//!
//! The cost integral uses Simpson's rule with the midpoint evaluated at the
//! average of the two nodes' local variables (so F̄ = (F_k + F_{k+1})/2): for
//! the product P = F l̇ of two near-linear signals it is exact to second order,
//! so the optimiser cannot hide work between nodes, as a trapezoid lets it.
//!
//! Trapezoidal collocation is blind to forces that alternate node to node
//! (the impulse per interval is unchanged), which leaves a null space wherever
//! the cost is flat in F (e.g. a straight leg with l̇ = 0). A tiny penalty
//! ρ Σ (u_{i+1} − 2u_i + u_{i−1})² on each stance's controls (F, or Ḟ for
//! springy legs) removes it; it is reported apart from the cost.

// Index loops mirror the block formulas of the derivation.
#![allow(clippy::needless_range_loop)]

use super::layout::{ChainNode, Layout, PhaseLayout, STATE};
use crate::cost::{smooth_positive, CostModel, MinettiAlexander};
use crate::model::{leg_length_and_rate, LegModel};
use crate::nlp::Nlp;
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualNum, DualSVec64, HyperDual64};

/// Smoothing of the positive part in the linear force–velocity capacity.
const FV_SMOOTHING: f64 = 0.01;
/// Largest number of per-node path constraints (force–velocity ×2, knee moment).
const MAX_PATH: usize = 3;
/// Outputs of the node function: ax, ay, rate, F_m, v_m, then path rows.
const NOUT: usize = 5 + MAX_PATH;
/// Leg locals: dx, y, vx, vy, F, Ḟ (Ḟ only for springy legs).
const NLOC: usize = 6;

/// Bounds and options the transcription needs besides the layout.
#[derive(Debug, Clone)]
pub struct TranscriptionOptions {
    /// F_max.
    pub max_leg_force: f64,
    /// l_max.
    pub max_leg_length: f64,
    /// l_min, if any.
    pub min_leg_length: Option<f64>,
    /// ε_t, the shortest single stance.
    pub min_stance_time: f64,
    /// |Ḟ| ≤ r: rows for springless legs, variable bounds for springy legs.
    pub force_rate_max: Option<f64>,
    /// |F̈| ≤ q.
    pub force_accel_max: Option<f64>,
    /// Linear force–velocity bound (F0, v_max) on the muscle.
    pub force_velocity_linear: Option<(f64, f64)>,
    /// Minetti–Alexander force–velocity capacity.
    pub force_velocity_ma: Option<MinettiAlexander>,
    /// |M| ≤ M_max for kneed legs.
    pub max_knee_moment: Option<f64>,
    /// Impose left–right symmetry (stance 2 = stance 1 shifted by D/2).
    pub symmetric: bool,
    /// ρ of the control smoothing penalty (0 to disable).
    pub control_regularization: f64,
}

/// Which per-node path constraint a path row is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathKind {
    /// F_m ≤ F0 [1 − v_m/v_max]⁺.
    LinearForceVelocity,
    /// F_m ≤ F0 [φ(v_m/v_max)]⁺.
    MinettiAlexanderForceVelocity,
    /// |M| ≤ M_max.
    KneeMoment,
}

/// The per-(node, leg) function: everything local to one leg at one node.
#[derive(Debug, Clone)]
pub struct NodeModel {
    /// Leg model.
    pub model: LegModel,
    /// Cost model.
    pub cost: CostModel,
    /// Path rows in order.
    pub path: Vec<PathKind>,
    fv_linear: Option<(f64, f64)>,
    fv_ma: Option<MinettiAlexander>,
    max_moment: f64,
}

impl NodeModel {
    fn new(model: LegModel, cost: CostModel, o: &TranscriptionOptions) -> Self {
        let mut path = Vec::new();
        if o.force_velocity_linear.is_some() {
            path.push(PathKind::LinearForceVelocity);
        }
        if o.force_velocity_ma.is_some() {
            path.push(PathKind::MinettiAlexanderForceVelocity);
        }
        if o.max_knee_moment.is_some() {
            path.push(PathKind::KneeMoment);
        }
        NodeModel {
            model,
            cost,
            path,
            fv_linear: o.force_velocity_linear,
            fv_ma: o.force_velocity_ma,
            max_moment: o.max_knee_moment.unwrap_or(f64::INFINITY),
        }
    }

    /// Outputs [ax, ay, rate, F_m, v_m, path...] for leg locals `z`
    /// (5 entries, or 6 with Ḟ for springy legs). Path rows are written as
    /// g ≤ 0.
    #[inline]
    pub fn eval<T: DualNum<Primitive = f64> + Copy>(&self, z: &[T]) -> [T; NOUT] {
        let mut out = [T::from(0.0); NOUT];
        self.visit(z, |j, v| out[j] = v);
        out
    }

    /// The weighted sums ψ_τ = w·(ax, ay, rate) and Σ w_path·path of the
    /// outputs, without materialising them (large dual numbers are costly to move).
    #[inline]
    fn eval_weighted<T: DualNum<Primitive = f64> + Copy>(
        &self,
        z: &[T],
        w_tau: [f64; 3],
        w_path: &[f64],
    ) -> (T, T) {
        let mut psi = T::from(0.0);
        let mut path = T::from(0.0);
        self.visit(z, |j, v| {
            if j < 3 {
                if w_tau[j] != 0.0 {
                    psi += v * w_tau[j];
                }
            } else if let Some(w) = j.checked_sub(5).and_then(|i| w_path.get(i)) {
                path += v * *w;
            }
        });
        (psi, path)
    }

    /// Compute every output and hand it to `sink(index, value)`.
    #[inline]
    fn visit<T: DualNum<Primitive = f64> + Copy>(&self, z: &[T], mut sink: impl FnMut(usize, T)) {
        let (dx, y, vx, vy, f) = (z[0], z[1], z[2], z[3], z[4]);
        let fdot = if z.len() > 5 { z[5] } else { T::from(0.0) };
        let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
        let (fm, vm) = self.model.muscle(f, fdot, l, ldot);
        let il = l.recip();
        sink(0, f * dx * il);
        sink(1, f * y * il);
        sink(2, self.cost.rate(fm, vm));
        sink(3, fm);
        sink(4, vm);
        for (j, kind) in self.path.iter().enumerate() {
            let g = match kind {
                PathKind::LinearForceVelocity => {
                    let (f0, vmax) = self.fv_linear.expect("set with the row");
                    fm - smooth_positive(-(vm / vmax) + 1.0, FV_SMOOTHING) * f0
                }
                PathKind::MinettiAlexanderForceVelocity => {
                    fm - self.fv_ma.expect("set with the row").capacity(vm)
                }
                PathKind::KneeMoment => fm - self.max_moment,
            };
            sink(5 + j, g);
        }
    }
}

/// First-order data of one node and contact: values and gradients of every output.
struct NodeFirst {
    val: [f64; NOUT],
    grad: [[f64; NLOC]; NOUT],
}

/// Second-order data of one node and contact.
struct NodeSecond {
    /// ∇ψ_τ where ψ_τ = α ax + β ay + c rate (the τ-scaled part).
    g_tau: [f64; NLOC],
    /// ∇²ψ_τ, to be scaled by τ, plus the Simpson midpoint contributions.
    h_tau: [[f64; NLOC]; NLOC],
    /// ∇² of the path rows' multiplier-weighted sum (not τ-scaled).
    h_path: [[f64; NLOC]; NLOC],
}

macro_rules! first_pass {
    ($name:ident, $n:literal) => {
        fn $name(node: &NodeModel, v: &[f64]) -> NodeFirst {
            let z: [DualSVec64<$n>; $n] =
                std::array::from_fn(|i| DualSVec64::<$n>::from_re(v[i]).derivative(i));
            let out = node.eval(&z);
            let mut r = NodeFirst {
                val: [0.0; NOUT],
                grad: [[0.0; NLOC]; NOUT],
            };
            for (j, o) in out.iter().enumerate() {
                r.val[j] = o.re;
                let g = o.eps.unwrap_generic(Const::<$n>, U1);
                for i in 0..$n {
                    r.grad[j][i] = g[i];
                }
            }
            r
        }
    };
}
first_pass!(first_pass5, 5);
first_pass!(first_pass6, 6);

/// Gradient and Hessian of ψ_τ and the Hessian of the path sum by
/// hyper-dual numbers: one evaluation per pair i ≤ j of locals, with
/// z_i + ε1 and z_j + ε2, gives ∂²/∂z_i∂z_j in ε1ε2 and ∂/∂z_i in ε1. The
/// numbers stay four floats wide, so the n(n+1)/2 passes run in registers
/// (a vector second-order dual of n locals is n² + n + 1 floats wide and its
/// arithmetic is dominated by moving it around).
fn second_pass(node: &NodeModel, v: &[f64], w_tau: [f64; 3], w_path: &[f64]) -> NodeSecond {
    let n = v.len();
    let mut r = NodeSecond {
        g_tau: [0.0; NLOC],
        h_tau: [[0.0; NLOC]; NLOC],
        h_path: [[0.0; NLOC]; NLOC],
    };
    let mut z = [HyperDual64::from_re(0.0); NLOC];
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                z[k] = HyperDual64::new(v[k], 0.0, 0.0, 0.0);
            }
            z[i].eps1 = 1.0;
            z[j].eps2 = 1.0;
            let (psi, path) = node.eval_weighted(&z[..n], w_tau, w_path);
            r.h_tau[i][j] = psi.eps1eps2;
            r.h_tau[j][i] = psi.eps1eps2;
            r.h_path[i][j] = path.eps1eps2;
            r.h_path[j][i] = path.eps1eps2;
            if j == i {
                r.g_tau[i] = psi.eps1;
            }
        }
    }
    r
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
    /// The lower triangle of a local symmetric block `h` over global indices
    /// `g` (entries with `usize::MAX` are absent). Two locals may share one
    /// global (then their cross term lands on the diagonal twice).
    fn push_block<const N: usize>(&mut self, g: &[usize; N], h: &[[f64; N]; N]) {
        for a in 0..N {
            if g[a] == usize::MAX {
                continue;
            }
            for b in 0..=a {
                if g[b] == usize::MAX {
                    continue;
                }
                let v = if a != b && g[a] == g[b] {
                    2.0 * h[a][b]
                } else {
                    h[a][b]
                };
                self.push_sym(g[a], g[b], v);
            }
        }
    }
}

/// Map a block over leg locals (dx, y, vx, vy, F, Ḟ) to one over
/// (x, y, vx, vy, F, Ḟ, x_c): dx = x − x_c, so dx's rows and columns go to x
/// with +1 and to x_c with −1.
fn fold_foot(h: &[[f64; NLOC]; NLOC]) -> [[f64; 7]; 7] {
    let map = |i: usize| -> &'static [(usize, f64)] {
        const DX: [(usize, f64); 2] = [(0, 1.0), (6, -1.0)];
        const IDS: [[(usize, f64); 1]; NLOC] = [
            [(0, 1.0)],
            [(1, 1.0)],
            [(2, 1.0)],
            [(3, 1.0)],
            [(4, 1.0)],
            [(5, 1.0)],
        ];
        if i == 0 {
            &DX
        } else {
            &IDS[i]
        }
    };
    let mut out = [[0.0; 7]; 7];
    for i in 0..NLOC {
        for &(a, sa) in map(i) {
            for j in 0..NLOC {
                for &(b, sb) in map(j) {
                    out[a][b] += sa * sb * h[i][j];
                }
            }
        }
    }
    out
}

/// [`fold_foot`] for a gradient.
fn fold_foot_gradient(g: &[f64; NLOC]) -> [f64; 7] {
    let mut out = [0.0; 7];
    out[..NLOC].copy_from_slice(g);
    out[6] = -g[0];
    out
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

/// Row offsets of one phase's constraint groups.
#[derive(Debug, Clone, Default)]
struct PhaseRows {
    /// Per interval: x, y, vx, vy defects, then one F defect per contact (springy).
    defects: usize,
    defects_per_interval: usize,
    /// Path rows per node and contact.
    path: usize,
    /// One leg-length row per node and contact.
    node_length: usize,
    /// One mid-interval leg-length row per interval and contact.
    mid_length: usize,
    /// Two force-rate rows per interval and contact (springless with |Ḟ| ≤ r).
    force_rate: usize,
    force_rate_rows: usize,
    /// 4 state-continuity rows into the next phase.
    continuity: usize,
    /// Force (and force-rate) continuity rows per contact shared with the next phase.
    force_continuity: usize,
    /// (contact index here, contact index in the next phase).
    shared: Vec<(usize, usize)>,
    /// False for the second half of a symmetric gait: no rows of its own.
    active: bool,
}

/// A second-derivative row: neighbours a (or a virtual zero), b, c (or zero)
/// along a stance chain, with the durations and interval counts of the
/// phases holding the intervals before and after b.
#[derive(Debug, Clone)]
struct AccelRow {
    fa: Option<usize>,
    fb: usize,
    fc: Option<usize>,
    tau1: usize,
    n1: f64,
    tau2: usize,
    n2: f64,
}

impl AccelRow {
    /// Globals of the locals (F_a, F_b, F_c, τ1, τ2); absent neighbours are MAX.
    fn globals(&self) -> [usize; 5] {
        [
            self.fa.unwrap_or(usize::MAX),
            self.fb,
            self.fc.unwrap_or(usize::MAX),
            self.tau1,
            self.tau2,
        ]
    }

    fn locals(&self, x: &[f64]) -> [f64; 5] {
        [
            self.fa.map_or(0.0, |k| x[k]),
            x[self.fb],
            self.fc.map_or(0.0, |k| x[k]),
            x[self.tau1],
            x[self.tau2],
        ]
    }

    /// F̈ ≈ 2[(F_c − F_b)/h2 − (F_b − F_a)/h1]/(h1 + h2); a missing neighbour
    /// is a virtual zero force (the force and its slope start from zero).
    fn eval<T: DualNum<Primitive = f64> + Copy>(&self, z: [T; 5]) -> T {
        let h1 = z[3] / self.n1;
        let h2 = z[4] / self.n2;
        ((z[2] - z[1]) / h2 - (z[1] - z[0]) / h1) * 2.0 / (h1 + h2)
    }

    fn first(&self, x: &[f64]) -> (f64, [f64; 5]) {
        let v = self.locals(x);
        let z: [DualSVec64<5>; 5] =
            std::array::from_fn(|i| DualSVec64::<5>::from_re(v[i]).derivative(i));
        let r = self.eval(z);
        let g = r.eps.unwrap_generic(Const::<5>, U1);
        (r.re, std::array::from_fn(|i| g[i]))
    }

    fn second(&self, x: &[f64], lambda: f64) -> [[f64; 5]; 5] {
        let v = self.locals(x);
        let z: [Dual2SVec64<5>; 5] =
            std::array::from_fn(|i| Dual2SVec64::<5>::from_re(v[i]).derivative(i));
        let r = self.eval(z);
        let h = r.v2.unwrap_generic(Const::<5>, Const::<5>);
        std::array::from_fn(|i| std::array::from_fn(|j| lambda * h[(i, j)]))
    }
}

/// The gait NLP for one structure.
#[derive(Debug, Clone)]
pub struct GaitNlp {
    /// Variable layout.
    pub layout: Layout,
    /// The per-node leg function (model, cost, path constraints).
    pub node: NodeModel,
    /// Leg model.
    pub model: LegModel,
    /// Cost model.
    pub cost: CostModel,
    /// Options.
    pub options: TranscriptionOptions,
    rows: Vec<PhaseRows>,
    /// Per leg, the control variables (F, or Ḟ for springy legs) along its stance.
    control_chains: Vec<Vec<usize>>,
    accel: Vec<AccelRow>,
    accel_row: usize,
    symmetry_row: usize,
    symmetry_rows: usize,
    duration_row: usize,
    m: usize,
    /// All-zero multipliers for the row-less second half of a symmetric gait
    /// (allocated once, not per Hessian evaluation).
    zero_multipliers: Vec<f64>,
    /// Starting point.
    pub x0: Vec<f64>,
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
        let node = NodeModel::new(model, cost.clone(), &options);
        let npath = node.path.len();
        let springy = model.has_force_rate();
        let mut rows = Vec::with_capacity(layout.phases.len());
        let mut r = 0usize;
        for (p, ph) in layout.phases.iter().enumerate() {
            let mut pr = PhaseRows::default();
            let nc = ph.contacts.len();
            // With imposed symmetry the second half's rows are images of the
            // first half's; keeping them would make the Jacobian rank-deficient.
            pr.active = !(options.symmetric && p >= layout.phases.len() / 2);
            if !pr.active {
                rows.push(pr);
                continue;
            }
            pr.defects = r;
            pr.defects_per_interval = STATE + if springy { nc } else { 0 };
            r += pr.defects_per_interval * ph.intervals;
            let collocated_nodes = if ph.is_collocated() { ph.nodes() } else { 0 };
            pr.path = r;
            r += npath * nc * collocated_nodes;
            pr.node_length = r;
            r += nc * collocated_nodes;
            pr.mid_length = r;
            r += nc * ph.intervals;
            pr.force_rate = r;
            pr.force_rate_rows = if !springy && options.force_rate_max.is_some() {
                2 * nc * ph.intervals
            } else {
                0
            };
            r += pr.force_rate_rows;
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
            r += pr.shared.len() * layout.per_contact;
            rows.push(pr);
        }
        // second-derivative rows along each leg's stance chain
        let mut accel = Vec::new();
        if options.force_accel_max.is_some() {
            // with imposed symmetry leg 2's stance is the image of leg 1's
            let legs = if options.symmetric { 1 } else { 2 };
            for leg in 0..legs {
                let chain = layout.stance_chain(leg);
                let force = |n: &ChainNode| layout.phases[n.0].force(n.1, n.2);
                // the interval before chain node i lies in the phase of node i
                // (for i > 0), the one after in the phase of node i + 1
                let dur = |n: &ChainNode| {
                    let ph = &layout.phases[n.0];
                    (ph.duration, ph.intervals as f64)
                };
                for i in 0..chain.len() {
                    let (t2, n2) = if i + 1 < chain.len() {
                        dur(&chain[i + 1])
                    } else {
                        dur(&chain[i])
                    };
                    let (t1, n1) = if i > 0 { dur(&chain[i]) } else { (t2, n2) };
                    accel.push(AccelRow {
                        fa: (i > 0).then(|| force(&chain[i - 1])),
                        fb: force(&chain[i]),
                        fc: (i + 1 < chain.len()).then(|| force(&chain[i + 1])),
                        tau1: t1,
                        n1,
                        tau2: t2,
                        n2,
                    });
                }
            }
        }
        let accel_row = r;
        r += accel.len();
        let control_chains = (0..2)
            .map(|leg| {
                layout
                    .stance_chain(leg)
                    .iter()
                    .map(|n| {
                        let ph = &layout.phases[n.0];
                        ph.force_rate(n.1, n.2)
                            .unwrap_or_else(|| ph.force(n.1, n.2))
                    })
                    .collect()
            })
            .collect();
        let symmetry_row = r;
        let symmetry_rows = if options.symmetric {
            symmetry_row_count(&layout)
        } else {
            0
        };
        r += symmetry_rows;
        let duration_row = r;
        r += 1;
        let zero_multipliers = if options.symmetric {
            vec![0.0; r]
        } else {
            Vec::new()
        };
        assert_eq!(x0.len(), layout.n);
        GaitNlp {
            layout,
            node,
            model,
            cost,
            options,
            rows,
            control_chains,
            accel,
            accel_row,
            symmetry_row,
            symmetry_rows,
            duration_row,
            m: r,
            zero_multipliers,
            x0,
        }
    }

    /// Whether forces start and end each stance at zero.
    pub fn force_ends_zero(&self) -> bool {
        self.model.has_force_rate()
            || self.options.force_rate_max.is_some()
            || self.options.force_accel_max.is_some()
    }

    /// Foot position of contact `c` in phase `ph`.
    #[inline]
    fn foot(&self, x: &[f64], ph: &PhaseLayout, c: usize) -> f64 {
        let contact = ph.contacts[c];
        x[self.layout.foot[contact.leg]] + contact.foot_shift
    }

    /// Leg locals at node k, contact c: dx, y, vx, vy, F (, Ḟ). Returns the
    /// array and how many entries are used.
    #[inline]
    pub fn leg_locals(
        &self,
        x: &[f64],
        ph: &PhaseLayout,
        k: usize,
        c: usize,
    ) -> ([f64; NLOC], usize) {
        let b = ph.node(k);
        let mut v = [
            x[b] - self.foot(x, ph, c),
            x[b + 1],
            x[b + 2],
            x[b + 3],
            x[ph.force(k, c)],
            0.0,
        ];
        match ph.force_rate(k, c) {
            Some(i) => {
                v[5] = x[i];
                (v, 6)
            }
            None => (v, 5),
        }
    }

    /// Leg locals at the midpoint of interval k: the average of both nodes'.
    #[inline]
    fn mid_locals(&self, x: &[f64], ph: &PhaseLayout, k: usize, c: usize) -> ([f64; NLOC], usize) {
        let (a, n) = self.leg_locals(x, ph, k, c);
        let (b, _) = self.leg_locals(x, ph, k + 1, c);
        (std::array::from_fn(|i| 0.5 * (a[i] + b[i])), n)
    }

    /// Global indices of (x, y, vx, vy, F, Ḟ or MAX, x_c) for node k, contact c.
    #[inline]
    fn leg_globals(&self, ph: &PhaseLayout, k: usize, c: usize) -> [usize; 7] {
        let b = ph.node(k);
        [
            b,
            b + 1,
            b + 2,
            b + 3,
            ph.force(k, c),
            ph.force_rate(k, c).unwrap_or(usize::MAX),
            self.layout.foot[ph.contacts[c].leg],
        ]
    }

    fn first(&self, v: &[f64; NLOC], nloc: usize) -> NodeFirst {
        if nloc == 6 {
            first_pass6(&self.node, v)
        } else {
            first_pass5(&self.node, &v[..5])
        }
    }

    fn second(&self, v: &[f64; NLOC], nloc: usize, w: [f64; 3], wp: &[f64]) -> NodeSecond {
        second_pass(&self.node, &v[..nloc], w, wp)
    }

    /// Node function outputs at plain values (no derivatives).
    pub fn node_values(&self, x: &[f64], ph: &PhaseLayout, k: usize, c: usize) -> [f64; NOUT] {
        let (v, n) = self.leg_locals(x, ph, k, c);
        self.node.eval(&v[..n])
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
        let npath = self.node.path.len();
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
            if !pr.active {
                continue;
            }
            let nc = ph.contacts.len();
            let tau = x[ph.duration];
            if ph.is_collocated() {
                let n = ph.intervals;
                let inv2n = 0.5 / n as f64;
                let h2 = tau * inv2n;
                // node functions at every node, once (plain values when no
                // Jacobian is wanted: line-search trial points)
                let want_jac = jac.is_some();
                let terms: Vec<NodeFirst> = (0..ph.nodes())
                    .flat_map(|k| (0..nc).map(move |c| (k, c)))
                    .map(|(k, c)| {
                        let (v, nl) = self.leg_locals(x, ph, k, c);
                        if want_jac {
                            self.first(&v, nl)
                        } else {
                            NodeFirst {
                                val: self.node.eval(&v[..nl]),
                                grad: [[0.0; NLOC]; NOUT],
                            }
                        }
                    })
                    .collect();
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    let r = pr.defects + pr.defects_per_interval * k;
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
                                acc += terms[kk * nc + c].val[d];
                            }
                        }
                        set(r + 2 + d, x[b + 2 + d] - x[a + 2 + d] - h2 * acc);
                        j!(r + 2 + d, b + 2 + d, 1.0);
                        j!(r + 2 + d, a + 2 + d, -1.0);
                        for kk in [k, k + 1] {
                            for c in 0..nc {
                                let gi = self.leg_globals(ph, kk, c);
                                let gr = &terms[kk * nc + c].grad[d];
                                // accelerations depend on dx (→ x, −x_c), y and F only
                                j!(r + 2 + d, gi[0], -h2 * gr[0]);
                                j!(r + 2 + d, gi[6], h2 * gr[0]);
                                j!(r + 2 + d, gi[1], -h2 * gr[1]);
                                j!(r + 2 + d, gi[4], -h2 * gr[4]);
                            }
                        }
                        j!(r + 2 + d, ph.duration, -inv2n * acc);
                    }
                    // force defects (springy): F_{k+1} − F_k − h/2 (Ḟ_k + Ḟ_{k+1})
                    if pr.defects_per_interval > STATE {
                        for c in 0..nc {
                            let row = r + STATE + c;
                            let (fa, fb) = (ph.force(k, c), ph.force(k + 1, c));
                            let (ra, rb) = (
                                ph.force_rate(k, c).expect("springy"),
                                ph.force_rate(k + 1, c).expect("springy"),
                            );
                            let rs = x[ra] + x[rb];
                            set(row, x[fb] - x[fa] - h2 * rs);
                            j!(row, fb, 1.0);
                            j!(row, fa, -1.0);
                            j!(row, ra, -h2);
                            j!(row, rb, -h2);
                            j!(row, ph.duration, -inv2n * rs);
                        }
                    }
                }
                // path rows (force–velocity, knee moment) at nodes
                for k in 0..ph.nodes() {
                    for c in 0..nc {
                        let t = &terms[k * nc + c];
                        let gi = self.leg_globals(ph, k, c);
                        for j in 0..npath {
                            let row = pr.path + (k * nc + c) * npath + j;
                            let gr = &t.grad[5 + j];
                            set(row, t.val[5 + j]);
                            j!(row, gi[0], gr[0]);
                            j!(row, gi[6], -gr[0]);
                            for i in 1..5 {
                                j!(row, gi[i], gr[i]);
                            }
                            if gi[5] != usize::MAX {
                                j!(row, gi[5], gr[5]);
                            }
                        }
                    }
                }
                // leg length at nodes: l_min² ≤ (x − x_c)² + y² ≤ l_max²
                for k in 0..ph.nodes() {
                    for c in 0..nc {
                        let row = pr.node_length + k * nc + c;
                        let (v, _) = self.leg_locals(x, ph, k, c);
                        let gi = self.leg_globals(ph, k, c);
                        set(row, v[0] * v[0] + v[1] * v[1]);
                        j!(row, gi[0], 2.0 * v[0]);
                        j!(row, gi[6], -2.0 * v[0]);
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
                // force-rate bound of piecewise-linear forces: ±(F_{k+1} − F_k) − r τ/N ≤ 0
                if pr.force_rate_rows > 0 {
                    let rmax = self.options.force_rate_max.expect("rows exist");
                    for k in 0..n {
                        for c in 0..nc {
                            let (fa, fb) = (ph.force(k, c), ph.force(k + 1, c));
                            for (s, sign) in [1.0f64, -1.0].iter().enumerate() {
                                let row = pr.force_rate + 2 * (k * nc + c) + s;
                                set(row, sign * (x[fb] - x[fa]) - rmax * tau / n as f64);
                                j!(row, fb, *sign);
                                j!(row, fa, -sign);
                                j!(row, ph.duration, -rmax / n as f64);
                            }
                        }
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
            // force (and force-rate) continuity within a leg's stance
            for (i, &(c, cq)) in pr.shared.iter().enumerate() {
                let nq = &lay.phases[q];
                let pairs = [
                    (nq.force(0, cq), ph.force(ph.intervals, c)),
                    (
                        nq.force_rate(0, cq).unwrap_or(usize::MAX),
                        ph.force_rate(ph.intervals, c).unwrap_or(usize::MAX),
                    ),
                ];
                for (s, &(fq, fp)) in pairs.iter().take(lay.per_contact).enumerate() {
                    let row = pr.force_continuity + i * lay.per_contact + s;
                    set(row, x[fq] - x[fp]);
                    j!(row, fq, 1.0);
                    j!(row, fp, -1.0);
                }
            }
        }
        // second-derivative bound: F̈ ≈ 2[(F_c − F_b)/h2 − (F_b − F_a)/h1]/(h1 + h2) ∈ [−q, q]
        for (i, a) in self.accel.iter().enumerate() {
            let row = self.accel_row + i;
            let (v, g) = a.first(x);
            set(row, v);
            for (k, gi) in a.globals().iter().enumerate() {
                if *gi != usize::MAX {
                    j!(row, *gi, g[k]);
                }
            }
        }
        // left–right symmetry: phase i + n/2 is phase i with legs swapped, shifted by D/2
        if self.symmetry_rows > 0 {
            let mut row = self.symmetry_row;
            self.for_each_symmetry_pair(|a, b, rhs| {
                set(row, x[b] - a.map_or(0.0, |a| x[a]) - rhs);
                j!(row, b, 1.0);
                if let Some(a) = a {
                    j!(row, a, -1.0);
                }
                row += 1;
            });
        }
        // Σ τ = T
        let mut sum = 0.0;
        for ph in &lay.phases {
            sum += x[ph.duration];
            j!(self.duration_row, ph.duration, 1.0);
        }
        set(self.duration_row, sum);
    }

    /// Visit the symmetry equalities x[b] − x[a] = rhs (a = None: x[b] = rhs).
    fn for_each_symmetry_pair(&self, mut f: impl FnMut(Option<usize>, usize, f64)) {
        let lay = &self.layout;
        let n = lay.phases.len();
        let half = n / 2;
        let d2 = 0.5 * lay.stride_length;
        let mut foot_done = false;
        for i in 0..half {
            let (pa, pb) = (&lay.phases[i], &lay.phases[i + half]);
            f(Some(pa.duration), pb.duration, 0.0);
            for k in 0..pa.nodes() {
                let (a, b) = (pa.node(k), pb.node(k));
                for s in 0..STATE {
                    f(Some(a + s), b + s, if s == 0 { d2 } else { 0.0 });
                }
                for (c, ct) in pa.contacts.iter().enumerate() {
                    let cb = pb
                        .contact_index(1 - ct.leg)
                        .expect("swapped leg in contact");
                    f(Some(pa.force(k, c)), pb.force(k, cb), 0.0);
                    if let (Some(ra), Some(rb)) = (pa.force_rate(k, c), pb.force_rate(k, cb)) {
                        f(Some(ra), rb, 0.0);
                    }
                    if !foot_done && k == 0 {
                        // foot of the swapped leg in b = foot of this leg in a + D/2
                        let sb = pb.contacts[cb].foot_shift;
                        let (fa, fb) = (lay.foot[ct.leg], lay.foot[1 - ct.leg]);
                        f(Some(fa), fb, ct.foot_shift + d2 - sb);
                        foot_done = true;
                    }
                }
            }
        }
    }

    /// Lagrangian Hessian entries (values or pattern).
    fn traverse_hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], mut e: Emit) {
        let lay = &self.layout;
        let npath = self.node.path.len();
        let mut wp = [0.0f64; MAX_PATH];
        // rows of inactive (symmetric second-half) phases don't exist: zero multipliers
        let all_lambda = lambda;
        for (p, ph) in lay.phases.iter().enumerate() {
            let pr = &self.rows[p];
            let lambda: &[f64] = if pr.active {
                all_lambda
            } else {
                &self.zero_multipliers
            };
            let nc = ph.contacts.len();
            let tau = x[ph.duration];
            if ph.is_collocated() {
                let n = ph.intervals;
                let inv2n = 0.5 / n as f64;
                let dpi = pr.defects_per_interval;
                // Per node and contact: ψ_τ = α ax + β ay + σ w/N rate, where α, β
                // collect the velocity-defect multipliers of the two intervals
                // sharing the node; ψ_τ contributes τ∇²ψ_τ (zz) and ∇ψ_τ (zτ).
                // Path rows add λ∇²g. The Simpson midpoint terms
                // σ (2/3)(τ/N) R(F̄_m, v̄_m) are added by the chain rule through
                // the nodes' F_m and v_m.
                let cm = sigma * MID_WEIGHT / n as f64;
                let mut second: Vec<NodeSecond> = Vec::with_capacity(ph.nodes() * nc);
                for k in 0..ph.nodes() {
                    let (mut al, mut be) = (0.0, 0.0);
                    if k > 0 {
                        al -= lambda[pr.defects + dpi * (k - 1) + 2] * inv2n;
                        be -= lambda[pr.defects + dpi * (k - 1) + 3] * inv2n;
                    }
                    if k < n {
                        al -= lambda[pr.defects + dpi * k + 2] * inv2n;
                        be -= lambda[pr.defects + dpi * k + 3] * inv2n;
                    }
                    let cw = sigma * node_weight(k, n) / n as f64;
                    for c in 0..nc {
                        for j in 0..npath {
                            wp[j] = lambda[pr.path + (k * nc + c) * npath + j];
                        }
                        let (v, nl) = self.leg_locals(x, ph, k, c);
                        second.push(self.second(&v, nl, [al, be, cw], &wp[..npath]));
                    }
                }
                // midpoint terms σ (2/3)(τ/N) R(z̄), z̄ = (z_k + z_{k+1})/2: one pass
                // at z̄; each node gets ∇/2 and ∇²/4, and the node pair ∇²/4
                let mut cross: Vec<[[f64; NLOC]; NLOC]> = Vec::with_capacity(n * nc);
                for k in 0..n {
                    for c in 0..nc {
                        let (v, nl) = self.mid_locals(x, ph, k, c);
                        let md = self.second(&v, nl, [0.0, 0.0, cm], &[]);
                        for side in [k * nc + c, (k + 1) * nc + c] {
                            let nd = &mut second[side];
                            for i in 0..NLOC {
                                nd.g_tau[i] += 0.5 * md.g_tau[i];
                                for j in 0..NLOC {
                                    nd.h_tau[i][j] += 0.25 * md.h_tau[i][j];
                                }
                            }
                        }
                        let mut hab = md.h_tau;
                        hab.iter_mut().flatten().for_each(|h| *h *= 0.25);
                        cross.push(hab);
                    }
                }
                for k in 0..ph.nodes() {
                    for c in 0..nc {
                        let nd = &second[k * nc + c];
                        let lam_len = lambda[pr.node_length + k * nc + c];
                        let gi = self.leg_globals(ph, k, c);
                        let h7 = fold_foot(&std::array::from_fn(|i| {
                            std::array::from_fn(|j| tau * nd.h_tau[i][j] + nd.h_path[i][j])
                        }));
                        let g7 = fold_foot_gradient(&nd.g_tau);
                        // (x, y, vx, vy, F, Ḟ, x_c) plus τ, whose row is ∇ψ_τ
                        let mut h8 = [[0.0f64; 8]; 8];
                        for a in 0..7 {
                            h8[a][..7].copy_from_slice(&h7[a]);
                            h8[7][a] = g7[a];
                        }
                        // node leg-length row: λ (dx² + y²)
                        h8[0][0] += 2.0 * lam_len;
                        h8[6][6] += 2.0 * lam_len;
                        h8[6][0] -= 2.0 * lam_len;
                        h8[1][1] += 2.0 * lam_len;
                        let globals =
                            [gi[0], gi[1], gi[2], gi[3], gi[4], gi[5], gi[6], ph.duration];
                        e.push_block(&globals, &h8);
                    }
                }
                // node-to-node blocks of the midpoint terms
                for k in 0..n {
                    for c in 0..nc {
                        let ga = self.leg_globals(ph, k, c);
                        let gb = self.leg_globals(ph, k + 1, c);
                        let hab = &cross[k * nc + c];
                        let h7 = fold_foot(&std::array::from_fn(|i| {
                            std::array::from_fn(|j| tau * hab[i][j])
                        }));
                        for a in 0..7 {
                            if ga[a] == usize::MAX {
                                continue;
                            }
                            for b in 0..7 {
                                if gb[b] == usize::MAX {
                                    continue;
                                }
                                if a == 6 && b == 6 {
                                    // x_c with itself: H_ab and H_ba both land on the diagonal
                                    e.push_sym(ga[6], gb[6], 2.0 * h7[6][6]);
                                } else {
                                    e.push_sym(ga[a], gb[b], h7[a][b]);
                                }
                            }
                        }
                    }
                }
                // bilinear defects −λ/(2N) τ (v_k + v_{k+1}) and (springy) −λ/(2N) τ (Ḟ_k + Ḟ_{k+1})
                for k in 0..n {
                    let (a, b) = (ph.node(k), ph.node(k + 1));
                    for d in 0..2 {
                        let l = -lambda[pr.defects + dpi * k + d] * inv2n;
                        e.push_sym(ph.duration, a + 2 + d, l);
                        e.push_sym(ph.duration, b + 2 + d, l);
                    }
                    if dpi > STATE {
                        for c in 0..nc {
                            let l = -lambda[pr.defects + dpi * k + STATE + c] * inv2n;
                            e.push_sym(ph.duration, ph.force_rate(k, c).expect("springy"), l);
                            e.push_sym(ph.duration, ph.force_rate(k + 1, c).expect("springy"), l);
                        }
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
        // second-derivative rows
        for (i, a) in self.accel.iter().enumerate() {
            let h = a.second(x, lambda[self.accel_row + i]);
            e.push_block(&a.globals(), &h);
        }
        // control smoothing ρ (a − 2b + c)²: Hessian 2ρσ [1 −2 1]ᵀ[1 −2 1]
        let rho = sigma * self.options.control_regularization;
        for chain in &self.control_chains {
            for w in chain.windows(3) {
                let c = [1.0, -2.0, 1.0];
                let h: [[f64; 3]; 3] =
                    std::array::from_fn(|i| std::array::from_fn(|j| 2.0 * rho * c[i] * c[j]));
                e.push_block(&[w[0], w[1], w[2]], &h);
            }
        }
    }

    /// Positive and negative muscle work per stride, unsmoothed, by the same
    /// Simpson quadrature as the objective: (W⁺, W⁻).
    pub fn work(&self, x: &[f64]) -> (f64, f64) {
        self.integrate_power(x, |out, _| (out[3], out[4]))
    }

    /// Positive and negative work of the legs on the body (P = F l̇), which
    /// for springy legs includes the springs' work: (W⁺, W⁻).
    pub fn leg_work(&self, x: &[f64]) -> (f64, f64) {
        self.integrate_power(x, |_, v| {
            let (_, ldot) = leg_length_and_rate(v[0], v[1], v[2], v[3]);
            (v[4], ldot)
        })
    }

    /// Simpson quadrature of the positive and negative parts of a power
    /// force × velocity, evaluated at the nodes and at the averaged midpoint
    /// state (as in the objective).
    fn integrate_power(
        &self,
        x: &[f64],
        power: impl Fn(&[f64; NOUT], &[f64; NLOC]) -> (f64, f64),
    ) -> (f64, f64) {
        let (mut wp, mut wn) = (0.0, 0.0);
        let mut add = |w: f64, (f, v): (f64, f64)| {
            let p = f * v;
            wp += w * p.max(0.0);
            wn += w * (-p).max(0.0);
        };
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let h = x[ph.duration] / n as f64;
            for c in 0..ph.contacts.len() {
                for k in 0..ph.nodes() {
                    let (v, nl) = self.leg_locals(x, ph, k, c);
                    add(node_weight(k, n) * h, power(&self.node.eval(&v[..nl]), &v));
                }
                for k in 0..n {
                    let (v, nl) = self.mid_locals(x, ph, k, c);
                    add(MID_WEIGHT * h, power(&self.node.eval(&v[..nl]), &v));
                }
            }
        }
        (wp, wn)
    }

    /// The exact (unsmoothed, [`CostModel::unsmoothed`]) cost per stride,
    /// by the same Simpson quadrature as the objective, without the control
    /// smoothing: b1 W⁺ + b2 W⁻ for the work cost.
    pub fn metabolic_cost(&self, x: &[f64]) -> f64 {
        let exact = NodeModel {
            cost: self.cost.unsmoothed(),
            ..self.node.clone()
        };
        let mut f = 0.0;
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let h = x[ph.duration] / n as f64;
            for c in 0..ph.contacts.len() {
                for k in 0..ph.nodes() {
                    let (v, nl) = self.leg_locals(x, ph, k, c);
                    f += node_weight(k, n) * h * exact.eval(&v[..nl])[2];
                }
                for k in 0..n {
                    let (v, nl) = self.mid_locals(x, ph, k, c);
                    f += MID_WEIGHT * h * exact.eval(&v[..nl])[2];
                }
            }
        }
        f
    }

    /// Per leg, the control variable indices along its stance (F, or Ḟ for
    /// springy legs), in time order, shared phase boundaries once.
    pub fn control_chains(&self) -> &[Vec<usize>] {
        &self.control_chains
    }

    /// The control-smoothing term ρ Σ (u_{i+1} − 2u_i + u_{i−1})² included in
    /// the objective (not part of the physical cost).
    pub fn regularization(&self, x: &[f64]) -> f64 {
        let rho = self.options.control_regularization;
        if rho == 0.0 {
            return 0.0;
        }
        self.control_chains
            .iter()
            .flat_map(|c| c.windows(3))
            .map(|w| (x[w[0]] - 2.0 * x[w[1]] + x[w[2]]).powi(2))
            .sum::<f64>()
            * rho
    }

    /// Fraction of stance nodes (over all legs) at which each constraint is
    /// active within a relative tolerance `tol`, by name.
    pub fn active_constraints(&self, x: &[f64], tol: f64) -> Vec<(String, f64)> {
        let mut counts: Vec<(String, usize)> = Vec::new();
        let mut add = |name: &str, active: bool| {
            if let Some(e) = counts.iter_mut().find(|e| e.0 == name) {
                e.1 += active as usize;
            } else {
                counts.push((name.to_string(), active as usize));
            }
        };
        let mut total = 0usize;
        let o = &self.options;
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            for k in 0..ph.nodes() {
                for c in 0..ph.contacts.len() {
                    total += 1;
                    let (v, nl) = self.leg_locals(x, ph, k, c);
                    let out = self.node.eval(&v[..nl]);
                    let f = v[4];
                    let at_fmax = f >= o.max_leg_force * (1.0 - tol);
                    add("max_leg_force", at_fmax);
                    let mut on_bound = at_fmax;
                    let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
                    add("max_leg_length", l >= o.max_leg_length * (1.0 - tol));
                    if let Some(lmin) = o.min_leg_length {
                        add("min_leg_length", l <= lmin * (1.0 + tol));
                    }
                    for (j, kind) in self.node.path.iter().enumerate() {
                        let name = match kind {
                            PathKind::LinearForceVelocity => "force_velocity_linear",
                            PathKind::MinettiAlexanderForceVelocity => {
                                "force_velocity_minetti_alexander"
                            }
                            PathKind::KneeMoment => "max_knee_moment",
                        };
                        // g = F_m − capacity ≤ 0, active when within tol of the capacity
                        let cap = out[3] - out[5 + j];
                        let active = out[5 + j] >= -tol * cap.abs().max(tol);
                        on_bound |= active;
                        add(name, active);
                    }
                    // the force rides some force bound (F_max, force–velocity, knee moment)
                    add("any_force_bound", on_bound);
                    if let Some(r) = o.force_rate_max {
                        let rate = match ph.force_rate(k, c) {
                            Some(i) => x[i].abs(),
                            None if k < ph.intervals => {
                                (x[ph.force(k + 1, c)] - x[ph.force(k, c)]).abs()
                                    * ph.intervals as f64
                                    / x[ph.duration].max(1e-300)
                            }
                            None => 0.0,
                        };
                        add("force_rate_max", rate >= r * (1.0 - tol));
                    }
                }
            }
        }
        counts
            .into_iter()
            .map(|(n, c)| (n, c as f64 / total.max(1) as f64))
            .collect()
    }
}

/// Number of symmetry equalities for `layout`.
fn symmetry_row_count(layout: &Layout) -> usize {
    let half = layout.phases.len() / 2;
    let mut n = 1; // feet
    for ph in &layout.phases[..half] {
        n += 1 + ph.nodes() * (STATE + layout.per_contact * ph.contacts.len());
    }
    n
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
        let o = &self.options;
        let t = lay.period;
        x_l.fill(f64::NEG_INFINITY);
        x_u.fill(f64::INFINITY);
        for ph in &lay.phases {
            x_l[ph.duration] = if ph.kind.is_single_stance() {
                o.min_stance_time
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
                    x_u[ph.force(k, c)] = o.max_leg_force;
                    if let Some(i) = ph.force_rate(k, c) {
                        let r = o.force_rate_max.unwrap_or(f64::INFINITY);
                        x_l[i] = -r;
                        x_u[i] = r;
                    }
                }
            }
        }
        // forces rise from and return to zero in every stance
        if self.force_ends_zero() {
            for leg in 0..2 {
                let chain = lay.stance_chain(leg);
                for n in [chain.first(), chain.last()].into_iter().flatten() {
                    let i = lay.phases[n.0].force(n.1, n.2);
                    x_l[i] = 0.0;
                    x_u[i] = 0.0;
                }
            }
        }
        // remove the sliding symmetry: x(0) = 0
        let x0 = lay.phases[0].node(0);
        x_l[x0] = 0.0;
        x_u[x0] = 0.0;

        g_l.fill(0.0);
        g_u.fill(0.0);
        let l2 = o.max_leg_length.powi(2);
        let lmin2 = o.min_leg_length.map_or(f64::NEG_INFINITY, |l| l * l);
        let npath = self.node.path.len();
        for (p, ph) in lay.phases.iter().enumerate() {
            let pr = &self.rows[p];
            if !pr.active {
                continue;
            }
            let nc = ph.contacts.len();
            let nodes = if ph.is_collocated() { ph.nodes() } else { 0 };
            for r in pr.path..pr.path + npath * nc * nodes {
                g_l[r] = f64::NEG_INFINITY;
            }
            for r in pr.node_length..pr.node_length + nc * nodes {
                g_l[r] = lmin2;
                g_u[r] = l2;
            }
            for r in pr.mid_length..pr.mid_length + nc * ph.intervals {
                g_l[r] = lmin2;
                g_u[r] = l2;
            }
            for r in pr.force_rate..pr.force_rate + pr.force_rate_rows {
                g_l[r] = f64::NEG_INFINITY;
            }
            // start_q.x − end_p.x = −D across the stride end (periodicity)
            let (_, shift) = lay.successor(p);
            g_l[pr.continuity] = -shift;
            g_u[pr.continuity] = -shift;
        }
        if let Some(q) = o.force_accel_max {
            for r in self.accel_row..self.accel_row + self.accel.len() {
                g_l[r] = -q;
                g_u[r] = q;
            }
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
            for c in 0..ph.contacts.len() {
                for k in 0..ph.nodes() {
                    f += node_weight(k, n) * h * self.node_values(x, ph, k, c)[2];
                }
                for k in 0..n {
                    let (v, nl) = self.mid_locals(x, ph, k, c);
                    f += MID_WEIGHT * h * self.node.eval(&v[..nl])[2];
                }
            }
        }
        f + self.regularization(x)
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        grad.fill(0.0);
        for ph in self.layout.phases.iter().filter(|p| p.is_collocated()) {
            let n = ph.intervals;
            let tau = x[ph.duration];
            for c in 0..ph.contacts.len() {
                let firsts: Vec<NodeFirst> = (0..ph.nodes())
                    .map(|k| {
                        let (v, nl) = self.leg_locals(x, ph, k, c);
                        self.first(&v, nl)
                    })
                    .collect();
                let scatter = |grad: &mut [f64], k: usize, g: &[f64; NLOC], s: f64| {
                    let gi = self.leg_globals(ph, k, c);
                    grad[gi[0]] += s * g[0];
                    grad[gi[6]] -= s * g[0];
                    for i in 1..5 {
                        grad[gi[i]] += s * g[i];
                    }
                    if gi[5] != usize::MAX {
                        grad[gi[5]] += s * g[5];
                    }
                };
                for (k, nf) in firsts.iter().enumerate() {
                    let w = node_weight(k, n) / n as f64;
                    scatter(grad, k, &nf.grad[2], w * tau);
                    grad[ph.duration] += w * nf.val[2];
                }
                let w = MID_WEIGHT / n as f64;
                for k in 0..n {
                    let (v, nl) = self.mid_locals(x, ph, k, c);
                    let md = self.first(&v, nl);
                    let half: [f64; NLOC] = std::array::from_fn(|i| 0.5 * md.grad[2][i]);
                    scatter(grad, k, &half, w * tau);
                    scatter(grad, k + 1, &half, w * tau);
                    grad[ph.duration] += w * md.val[2];
                }
            }
        }
        // control smoothing: ρ Σ (u_{i+1} − 2u_i + u_{i−1})²
        let rho = self.options.control_regularization;
        if rho > 0.0 {
            for chain in &self.control_chains {
                for w in chain.windows(3) {
                    let d = x[w[0]] - 2.0 * x[w[1]] + x[w[2]];
                    grad[w[0]] += 2.0 * rho * d;
                    grad[w[1]] -= 4.0 * rho * d;
                    grad[w[2]] += 2.0 * rho * d;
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
