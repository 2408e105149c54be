//! The per-(node, leg) function and the fused second-order pass over it.
//!
//! Everything local to one leg at one node — accelerations (eq. 2.1), muscle
//! force and velocity (§5.2), cost rate (§5.1) and the path constraints — is
//! one function of the leg's locals (dx = x − x_c, y, vx, vy, F[, Ḟ]),
//! differentiated by forward-mode dual numbers. Several constraint families
//! read its outputs (the velocity defects read the accelerations, the
//! force–velocity rows their path outputs, the cost its rate), so the
//! Lagrangian Hessian of all of them is taken in one fused pass per node
//! and leg, weighted by what each family declares
//! ([`super::families::ConstraintFamily::node_weights`]): closed-form leg
//! geometry and accelerations, chained with hyper-dual numbers over the
//! few inputs (F, l, l̇, Ḟ) of the model- and cost-dependent rest
//! ([`second_pass`]; [`second_pass_ad`] is the all-locals reference).

// Index loops mirror the block formulas of the derivation.
#![allow(clippy::needless_range_loop)]

use super::emit::{with_buffer, Emit};
use super::nlp::GaitNlp;
use super::options::TranscriptionOptions;
use crate::cost::{smooth_positive, CostModel, MinettiAlexander};
use crate::model::{leg_length_and_rate, LegModel};
use nalgebra::{Const, U1};
use num_dual::{DualNum, DualSVec64, HyperDual64};

/// Smoothing of the positive part in the linear force–velocity capacity.
const FV_SMOOTHING: f64 = 0.01;
/// Largest number of per-node path constraints (force–velocity ×2, knee moment).
pub const MAX_PATH: usize = 3;
/// Outputs of the node function: ax, ay, rate, F_m, v_m, then path rows.
pub const NOUT: usize = 5 + MAX_PATH;
/// Leg locals: dx, y, vx, vy, F, Ḟ (Ḟ only for springy legs).
pub const NLOC: usize = 6;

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
    /// The same function with another cost (e.g. its unsmoothed form).
    pub fn with_cost(&self, cost: CostModel) -> Self {
        NodeModel {
            cost,
            ..self.clone()
        }
    }

    /// The node function of `model` and `cost` with the path rows `o` asks for.
    pub fn new(model: LegModel, cost: CostModel, o: &TranscriptionOptions) -> Self {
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

    /// The weighted sums ψ_τ = w·(ax, ay, rate) + w_power·P (P = F_m v_m,
    /// for the exact work's rows) and Σ w_path·path of the outputs, without
    /// materialising them (large dual numbers are costly to move).
    #[inline]
    pub fn eval_weighted<T: DualNum<Primitive = f64> + Copy>(
        &self,
        z: &[T],
        w_tau: [f64; 3],
        w_path: &[f64],
        w_power: f64,
    ) -> (T, T) {
        let mut psi = T::from(0.0);
        let mut path = T::from(0.0);
        let (mut fm, mut vm) = (T::from(0.0), T::from(0.0));
        self.visit(z, |j, v| {
            if j < 3 {
                if w_tau[j] != 0.0 {
                    psi += v * w_tau[j];
                }
            } else if j == 3 {
                fm = v;
            } else if j == 4 {
                vm = v;
            } else if let Some(w) = j.checked_sub(5).and_then(|i| w_path.get(i)) {
                path += v * *w;
            }
        });
        if w_power != 0.0 {
            psi += fm * vm * w_power;
        }
        (psi, path)
    }

    /// Compute every output and hand it to `sink(index, value)`.
    #[inline]
    fn visit<T: DualNum<Primitive = f64> + Copy>(&self, z: &[T], mut sink: impl FnMut(usize, T)) {
        let (dx, y, vx, vy, f) = (z[0], z[1], z[2], z[3], z[4]);
        let fdot = if z.len() > 5 { z[5] } else { T::from(0.0) };
        let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
        let il = l.recip();
        sink(0, f * dx * il);
        sink(1, f * y * il);
        self.visit_muscle(f, fdot, l, ldot, sink);
    }

    /// The outputs past the accelerations (rate, F_m, v_m, path rows) as
    /// functions of q = (F, Ḟ, l, l̇) only: the part of the node function
    /// that depends on the leg and cost models. `sink` gets indices 2...
    #[inline]
    fn visit_muscle<T: DualNum<Primitive = f64> + Copy>(
        &self,
        f: T,
        fdot: T,
        l: T,
        ldot: T,
        mut sink: impl FnMut(usize, T),
    ) {
        let (fm, vm) = self.model.muscle(f, fdot, l, ldot);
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

    /// w_rate · rate + w_power · P and Σ w_path · path as functions of
    /// q = (F, l, l̇[, Ḟ]) (Ḟ only for springy legs): the outer function of
    /// [`second_pass`]'s chain rule.
    #[inline]
    fn muscle_weighted<T: DualNum<Primitive = f64> + Copy>(
        &self,
        q: &[T],
        w_rate: f64,
        w_path: &[f64],
        w_power: f64,
    ) -> (T, T) {
        let fdot = if q.len() > 3 { q[3] } else { T::from(0.0) };
        let mut psi = T::from(0.0);
        let mut path = T::from(0.0);
        let (mut fm, mut vm) = (T::from(0.0), T::from(0.0));
        self.visit_muscle(q[0], fdot, q[1], q[2], |j, v| {
            if j == 2 {
                if w_rate != 0.0 {
                    psi += v * w_rate;
                }
            } else if j == 3 {
                fm = v;
            } else if j == 4 {
                vm = v;
            } else if let Some(w) = j.checked_sub(5).and_then(|i| w_path.get(i)) {
                path += v * *w;
            }
        });
        if w_power != 0.0 {
            psi += fm * vm * w_power;
        }
        (psi, path)
    }
}

/// First-order data of one node and contact: values and gradients of every output.
pub struct NodeFirst {
    /// Output values.
    pub val: [f64; NOUT],
    /// Output gradients over the locals.
    pub grad: [[f64; NLOC]; NOUT],
}

/// Second-order data of one node and contact.
pub struct NodeSecond {
    /// ∇ψ_τ where ψ_τ = α ax + β ay + c rate (the τ-scaled part).
    pub g_tau: [f64; NLOC],
    /// ∇²ψ_τ, to be scaled by τ, plus the Simpson midpoint contributions.
    pub h_tau: [[f64; NLOC]; NLOC],
    /// ∇² of the path rows' multiplier-weighted sum (not τ-scaled).
    pub h_path: [[f64; NLOC]; NLOC],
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

/// Values and gradients of every node output at locals `v` (the first `nloc`
/// entries used): one vector-dual pass.
pub fn first_pass(node: &NodeModel, v: &[f64; NLOC], nloc: usize) -> NodeFirst {
    if nloc == 6 {
        first_pass6(node, v)
    } else {
        first_pass5(node, &v[..5])
    }
}

/// The rate (output 2) and its gradient over the leg locals in closed
/// form, for a springless telescoping leg and a cost without a
/// Minetti–Alexander term (`None` otherwise): rate(F, l̇) with
/// ∇l̇ = (P v/l, n) over (u, v), as in [`second_pass`]. The cost gradient's
/// node and midpoint passes need only this output, not the whole
/// [`first_pass`].
pub fn rate_and_gradient(node: &NodeModel, v: &[f64]) -> Option<(f64, [f64; NLOC])> {
    if node.model != LegModel::Telescoping {
        return None;
    }
    let (dx, y, vx, vy, f) = (v[0], v[1], v[2], v[3], v[4]);
    let (l, ldot) = leg_length_and_rate(dx, y, vx, vy);
    let (val, g, _) = node.cost.rate_second(f, ldot)?;
    let il = 1.0 / l;
    let nu = [dx * il, y * il];
    // P v / l with P = I − n nᵀ
    let nv = nu[0] * vx + nu[1] * vy;
    let pv = [vx - nu[0] * nv, vy - nu[1] * nv];
    let mut grad = [0.0; NLOC];
    grad[0] = g[1] * pv[0] * il;
    grad[1] = g[1] * pv[1] * il;
    grad[2] = g[1] * nu[0];
    grad[3] = g[1] * nu[1];
    grad[4] = g[0];
    Some((val, grad))
}

/// Gradient and Hessian of ψ_τ and the Hessian of the path sum by the
/// chain rule through q = (F, l, l̇[, Ḟ]): the leg geometry l = √(dx² + y²),
/// l̇ = (dx vx + y vy)/l and the accelerations (ax, ay) = F (dx, y)/l have
/// closed-form first and second derivatives, and only the model- and
/// cost-dependent rest ([`NodeModel::muscle_weighted`], a function of 3 or
/// 4 variables) is differentiated by hyper-dual numbers:
///
/// ```text
///   ∇²ψ = Jᵀ ∇²_q Φ J + ∂Φ/∂l ∇²l + ∂Φ/∂l̇ ∇²l̇ + ∇²(w_x ax + w_y ay),   J = ∂q/∂z.
/// ```
///
/// With u = (dx, y), n = u/l, P = I − n nᵀ: ∇_u l = n, ∇²_u l = P/l;
/// ∇_u l̇ = P v/l, ∇_v l̇ = n, ∇²_uv l̇ = P/l,
/// ∇²_uu (n·a) = −[(n·a) P + n (Pa)ᵀ + (Pa) nᵀ]/l² for a constant a.
/// [`second_pass_ad`] is the same quantity by hyper-dual numbers over every
/// local, the reference that `tests/derivatives.rs` checks this against.
pub fn second_pass(
    node: &NodeModel,
    v: &[f64],
    w_tau: [f64; 3],
    w_path: &[f64],
    w_power: f64,
) -> NodeSecond {
    debug_assert!(v.len() == 5 || v.len() == 6, "{} leg locals", v.len());
    if v.len() == 6 {
        second_pass_n::<6>(node, v, w_tau, w_path, w_power)
    } else {
        second_pass_n::<5>(node, v, w_tau, w_path, w_power)
    }
}

/// The ψ channel's ∇_q and ∇²_q in closed form, where they exist: a
/// springless telescoping leg's (F_m, v_m) = (F, l̇) is linear in q, so
/// with no path row weighted ∇²_q Φ = w_rate Jₘᵀ ∇²rate Jₘ, and the rate's
/// derivatives over (F_m, v_m) are closed-form for every cost but
/// Minetti–Alexander's ([`CostModel::rate_second`]); 7 % off a fig. 4a or
/// 4d start. A springy leg's v_m = l̇ + Ḟ/k is linear too, but its searches
/// turn on rounding: the closed form, exact as well, took springy-k16's
/// starts from 365, 213, 250 to 555, 293, 414 iterations, so they keep the
/// hyper-dual pass. Returns whether `g` and `h` were filled.
fn closed_form_q(
    node: &NodeModel,
    q: &[f64; 4],
    w_rate: f64,
    w_path: &[f64],
    w_power: f64,
    g: &mut [f64; 4],
    h: &mut [[f64; 4]; 4],
) -> bool {
    if node.model != LegModel::Telescoping || w_path.iter().any(|&w| w != 0.0) {
        return false;
    }
    let Some((_, g2, h2)) = node.cost.rate_second(q[0], q[2]) else {
        return false;
    };
    // F_m = q₀ = F and v_m = q₂ = l̇: ∇_q and ∇²_q are the rate's own,
    // placed at those two indices
    let at = [0, 2];
    for (a, &i) in at.iter().enumerate() {
        g[i] = w_rate * g2[a];
        for (b, &j) in at.iter().enumerate() {
            h[i][j] = w_rate * h2[a][b];
        }
    }
    if w_power != 0.0 {
        // P = F l̇: ∇_q P = (l̇, F) at (0, 2), ∇²_q P = [[0, 1], [1, 0]]
        g[0] += w_power * q[2];
        g[2] += w_power * q[0];
        h[0][2] += w_power;
        h[2][0] += w_power;
    }
    true
}

/// [`second_pass`] for `N` leg locals (5, or 6 with Ḟ). With the sizes
/// known at compile time the small dense loops unroll: the same operations
/// in the same order (bit-identical), about 3 % off a fig. 4a or 4d start.
fn second_pass_n<const N: usize>(
    node: &NodeModel,
    v: &[f64],
    w_tau: [f64; 3],
    w_path: &[f64],
    w_power: f64,
) -> NodeSecond {
    let n = N;
    let (dx, y, vx, vy, f) = (v[0], v[1], v[2], v[3], v[4]);
    let l = (dx * dx + y * y).sqrt();
    let il = 1.0 / l;
    let nu = [dx * il, y * il];
    let ldot = (dx * vx + y * vy) / l;
    let pm = [
        [1.0 - nu[0] * nu[0], -nu[0] * nu[1]],
        [-nu[0] * nu[1], 1.0 - nu[1] * nu[1]],
    ];
    let pmul = |a: [f64; 2]| {
        [
            pm[0][0] * a[0] + pm[0][1] * a[1],
            pm[1][0] * a[0] + pm[1][1] * a[1],
        ]
    };
    // ∇²_uu (n·a) for a constant vector a
    let huu = |a: [f64; 2]| -> [[f64; 2]; 2] {
        let pa = pmul(a);
        let na = nu[0] * a[0] + nu[1] * a[1];
        std::array::from_fn(|i| {
            std::array::from_fn(|j| -(na * pm[i][j] + nu[i] * pa[j] + pa[i] * nu[j]) * il * il)
        })
    };
    let pv = pmul([vx, vy]);
    // q = (F, l, l̇, Ḟ) and J = ∂q/∂z over z = (dx, y, vx, vy, F, Ḟ)
    let nq = if n > 5 { 4 } else { 3 };
    let q = [f, l, ldot, if n > 5 { v[5] } else { 0.0 }];
    let mut jac = [[0.0; NLOC]; 4];
    jac[0][4] = 1.0;
    jac[1][0] = nu[0];
    jac[1][1] = nu[1];
    jac[2] = [pv[0] * il, pv[1] * il, nu[0], nu[1], 0.0, 0.0];
    jac[3][5] = 1.0;
    // the outer function by hyper-dual pairs over the q it depends on: the
    // telescoping legs' muscle quantities do not depend on l (3 pairs of
    // (F, l̇) instead of 6 for a springless telescoping leg)
    let mut act = [0usize, 2, 1, 3];
    let nact = match (node.model.is_kneed(), nq == 4) {
        (true, true) => 4,
        (true, false) => 3,
        (false, true) => {
            act[2] = 3;
            3
        }
        (false, false) => 2,
    };
    let act = &act[..nact];
    let mut gq = [[0.0; 4]; 2]; // [ψ, path][q]
    let mut hq = [[[0.0; 4]; 4]; 2];
    let closed = closed_form_q(node, &q, w_tau[2], w_path, w_power, &mut gq[0], &mut hq[0]);
    let mut z = [HyperDual64::from_re(0.0); 4];
    for (ai, &i) in act.iter().enumerate().filter(|_| !closed) {
        for &j in &act[ai..] {
            for k in 0..nq {
                z[k] = HyperDual64::new(q[k], 0.0, 0.0, 0.0);
            }
            z[i].eps1 = 1.0;
            z[j].eps2 = 1.0;
            let (psi, path) = node.muscle_weighted(&z[..nq], w_tau[2], w_path, w_power);
            for (s, o) in [psi, path].iter().enumerate() {
                hq[s][i][j] = o.eps1eps2;
                hq[s][j][i] = o.eps1eps2;
                if j == i {
                    gq[s][i] = o.eps1;
                }
            }
        }
    }
    // ∇²l and ∇²l̇ over z (only their (u, u) and (u, v) blocks are nonzero)
    let hl = [
        [pm[0][0] * il, pm[0][1] * il],
        [pm[1][0] * il, pm[1][1] * il],
    ];
    let hldot_uu = huu([vx, vy]);
    let mut out = [[[0.0; NLOC]; NLOC]; 2];
    let mut grad = [[0.0; NLOC]; 2];
    for s in 0..2 {
        let (g, h) = (&gq[s], &hq[s]);
        let o = &mut out[s];
        // Jᵀ ∇²Φ J
        for a in 0..n {
            for b in a..n {
                let mut acc = 0.0;
                for i in 0..nq {
                    if jac[i][a] == 0.0 {
                        continue;
                    }
                    let mut t = 0.0;
                    for j in 0..nq {
                        t += h[i][j] * jac[j][b];
                    }
                    acc += jac[i][a] * t;
                }
                o[a][b] = acc;
            }
        }
        // ∂Φ/∂l ∇²l + ∂Φ/∂l̇ ∇²l̇
        for i in 0..2 {
            for j in 0..2 {
                o[i][j] += g[1] * hl[i][j] + g[2] * hldot_uu[i][j];
            }
            // (u, v) block of ∇²l̇ is P/l; o is filled on a ≤ b
            for j in 0..2 {
                o[i][2 + j] += g[2] * hl[i][j];
            }
        }
        for a in 0..n {
            for i in 0..nq {
                grad[s][a] += g[i] * jac[i][a];
            }
        }
    }
    // the accelerations' part of ψ_τ: F (w·n), w = (w_ax, w_ay)
    let w = [w_tau[0], w_tau[1]];
    if w != [0.0, 0.0] {
        let pw = pmul(w);
        let hw = huu(w);
        let o = &mut out[0];
        for i in 0..2 {
            for j in i..2 {
                o[i][j] += f * hw[i][j];
            }
            o[i][4] += pw[i] * il;
            grad[0][i] += f * pw[i] * il;
        }
        grad[0][4] += nu[0] * w[0] + nu[1] * w[1];
    }
    let mut r = NodeSecond {
        g_tau: [0.0; NLOC],
        h_tau: [[0.0; NLOC]; NLOC],
        h_path: [[0.0; NLOC]; NLOC],
    };
    r.g_tau[..n].copy_from_slice(&grad[0][..n]);
    for a in 0..n {
        for b in a..n {
            r.h_tau[a][b] = out[0][a][b];
            r.h_tau[b][a] = out[0][a][b];
            r.h_path[a][b] = out[1][a][b];
            r.h_path[b][a] = out[1][a][b];
        }
    }
    r
}

/// [`second_pass`] by hyper-dual numbers over every local: one evaluation
/// of the whole node function per pair i ≤ j of locals, with z_i + ε1 and
/// z_j + ε2, gives ∂²/∂z_i∂z_j in ε1ε2 and ∂/∂z_i in ε1. Kept as the checked
/// reference of the chain rule (it is 2–3× slower).
pub fn second_pass_ad(
    node: &NodeModel,
    v: &[f64],
    w_tau: [f64; 3],
    w_path: &[f64],
    w_power: f64,
) -> NodeSecond {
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
            let (psi, path) = node.eval_weighted(&z[..n], w_tau, w_path, w_power);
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

/// Map a block over leg locals (dx, y, vx, vy, F, Ḟ) to one over
/// (x, y, vx, vy, F, Ḟ, x_c): dx = x − x_c, so dx's rows and columns go to x
/// with +1 and to x_c with −1.
pub fn fold_foot(h: &[[f64; NLOC]; NLOC]) -> [[f64; 7]; 7] {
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
pub fn fold_foot_gradient(g: &[f64; NLOC]) -> [f64; 7] {
    let mut out = [0.0; 7];
    out[..NLOC].copy_from_slice(g);
    out[6] = -g[0];
    out
}

/// Simpson weight of node k out of n intervals (times h): each interval
/// contributes h/6 at both ends and 4h/6 at its midpoint.
#[inline]
pub fn node_weight(k: usize, n: usize) -> f64 {
    if k == 0 || k == n {
        1.0 / 6.0
    } else {
        1.0 / 3.0
    }
}

/// Simpson weight of an interval midpoint (times h).
pub const MID_WEIGHT: f64 = 2.0 / 3.0;

/// What the families ask of the fused pass at one node and contact: weights
/// of the outputs (ax, ay, rate), which are scaled by the phase duration τ,
/// and the multipliers of the path rows, which are not.
#[derive(Debug, Clone, Copy, Default)]
pub struct NodeWeights {
    /// Weights of ax, ay and the cost rate in ψ_τ (τ-scaled).
    pub tau: [f64; 3],
    /// Multipliers of the path rows.
    pub path: [f64; MAX_PATH],
    /// Multiplier of a row (x − x_c)² + y² at the node (the leg-length
    /// family's): its constant Hessian joins the node block.
    pub length: f64,
    /// Weight of the muscle power P = F_m v_m in ψ_τ (τ-scaled: an exact
    /// work cost's slack rows e − τ P ≥ 0, minus their multipliers).
    pub power: f64,
}

/// The Hessian blocks of every node function in every stance phase: at each
/// node and contact, τ∇²ψ_τ + ∇²(path sum) over the locals, folded onto the
/// globals (x, y, vx, vy, F, Ḟ, x_c) and bordered by τ (whose row is ∇ψ_τ);
/// plus, where a family declares a Simpson midpoint weight, the midpoint
/// terms c·τ·R(z̄) with z̄ = (z_k + z_{k+1})/2, which reach both nodes and
/// couple them.
pub(super) fn hessian(
    nlp: &GaitNlp,
    x: &[f64],
    p: usize,
    sigma: f64,
    lambda: &[f64],
    e: &mut Emit,
) {
    let npath = nlp.node.path.len();
    let ph = &nlp.layout.phases[p];
    {
        if !ph.is_collocated() {
            return;
        }
        let nc = ph.contacts.len();
        let n = ph.intervals;
        let tau = x[ph.duration];
        thread_local! {
            static SECOND: std::cell::Cell<Vec<NodeSecond>> = const { std::cell::Cell::new(Vec::new()) };
            static LENGTH: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
            static CROSS: std::cell::Cell<Vec<[[f64; NLOC]; NLOC]>> = const { std::cell::Cell::new(Vec::new()) };
        }
        with_buffer(&SECOND, |second| {
            with_buffer(&LENGTH, |length| {
                with_buffer(&CROSS, |cross| {
                    for k in 0..ph.nodes() {
                        for c in 0..nc {
                            let mut w = NodeWeights::default();
                            for f in nlp.families() {
                                f.node_weights(nlp, p, k, c, sigma, lambda, &mut w);
                            }
                            let (v, nl) = nlp.leg_locals(x, ph, k, c);
                            second.push(second_pass(
                                &nlp.node,
                                &v[..nl],
                                w.tau,
                                &w.path[..npath],
                                w.power,
                            ));
                            length.push(w.length);
                        }
                    }
                    // midpoint terms: one pass at z̄; each node gets ∇/2 and ∇²/4, the pair ∇²/4
                    // (emitted whenever a family has midpoint terms, whatever their
                    // weight, so that the pattern never depends on values)
                    let cm: Option<f64> = nlp
                        .families()
                        .filter_map(|f| f.midpoint_rate_weight(nlp, p, sigma))
                        .reduce(|a, b| a + b);
                    if let Some(cm) = cm {
                        for k in 0..n {
                            for c in 0..nc {
                                let (v, nl) = nlp.mid_locals(x, ph, k, c);
                                let wp: f64 = nlp
                                    .families()
                                    .map(|f| f.midpoint_power_weight(nlp, p, k, c, lambda))
                                    .sum();
                                let md = second_pass(&nlp.node, &v[..nl], [0.0, 0.0, cm], &[], wp);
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
                    }
                    for k in 0..ph.nodes() {
                        for c in 0..nc {
                            let nd = &second[k * nc + c];
                            let gi = nlp.leg_globals(ph, k, c);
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
                            // λ (dx² + y²), dx = x − x_c
                            let lam = 2.0 * length[k * nc + c];
                            h8[0][0] += lam;
                            h8[6][6] += lam;
                            h8[6][0] -= lam;
                            h8[1][1] += lam;
                            let globals =
                                [gi[0], gi[1], gi[2], gi[3], gi[4], gi[5], gi[6], ph.duration];
                            e.push_block(&globals, &h8);
                        }
                    }
                    // node-to-node blocks of the midpoint terms
                    for (kc, hab) in cross.iter().enumerate() {
                        let (k, c) = (kc / nc, kc % nc);
                        let ga = nlp.leg_globals(ph, k, c);
                        let gb = nlp.leg_globals(ph, k + 1, c);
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
                })
            })
        });
    }
}
