//! The transcribed gait NLP: trapezoidal direct collocation of eq. (2.1) in
//! every stance phase, exact ballistic arcs in flight, piecewise-linear leg
//! forces (springless legs) or piecewise-linear force rates (springy legs,
//! supplement §1.3), and exact sparse derivatives.
//!
//! [`GaitNlp`] owns the layout and the per-node function and implements
//! [`Nlp`] by delegating to its constraint families
//! ([`super::families`], one per file), which own their rows.
//!
//! Derivatives: every nonlinear term is either hand-differentiated in its
//! family (defect kinematics, ballistic arcs, leg-length rows, force-rate
//! and second-derivative bounds) or a term of the per-(node, leg) function
//! ([`super::node`]) — accelerations, muscle quantities, cost rate and
//! force–velocity bounds — differentiated by forward-mode dual numbers: one
//! vector-dual pass per node and leg for the Jacobian, and for the
//! multiplier-weighted Lagrangian Hessian the chain rule through the leg
//! geometry (closed form) with hyper-dual pairs over the muscle/cost inputs
//! (F, l, l̇, Ḟ) only ([`super::node::second_pass`]).

use super::emit::{with_buffer, Emit, Rows};
use super::families::{self, cost, ConstraintFamily, RowCounter, Setup};
use super::layout::{Layout, PhaseLayout, WorkSlacks};
use super::node::{self, first_pass, NodeFirst, NodeModel, PathKind, NLOC, NOUT};
use super::options::TranscriptionOptions;
use super::pattern::{self, Which};
use super::TranscriptionError;
use crate::cost::{smooth_positive, CostModel};
use crate::model::LegModel;
use crate::nlp::Nlp;

/// The ε (power, m g √(g l)) whose smoothed [P]⁺ places an unset work slack
/// at the start: the figure presets' ε. A slack laid on τ [P]⁺ starts on
/// the kink, and a start whose power changes sign where the optimum's does
/// not can then crawl along it at a small μ for many iterations.
pub const SLACK_INIT_SMOOTHING: f64 = 0.01;

/// The gait NLP for one structure.
#[derive(Debug)]
pub struct GaitNlp {
    /// Variable layout.
    pub layout: Layout,
    /// The per-node leg function (model, cost, path constraints).
    pub node: NodeModel,
    /// Leg model.
    pub model: LegModel,
    /// Cost model.
    pub cost: CostModel,
    /// With an exact work cost, the weight b₁ + b₂ of its slacks in the
    /// objective ([`crate::cost::ExactWork`]); 0 otherwise.
    pub work_slack_weight: f64,
    /// Options.
    pub options: TranscriptionOptions,
    /// Per leg, the duration indices of the phases it swings in (the
    /// swing cost's t_sw; [`families::swing_cost::swing_durations`]).
    pub swing_durations: [Vec<usize>; 2],
    /// Per phase, whether it has rows of its own ([`Setup::active`]).
    active: Vec<bool>,
    families: Vec<Box<dyn ConstraintFamily>>,
    /// Per leg, the control variables (F, or Ḟ for springy legs) along its stance.
    control_chains: Vec<Vec<usize>>,
    m: usize,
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
    ) -> Result<Self, TranscriptionError> {
        if x0.len() != layout.n {
            return Err(TranscriptionError::StartLength {
                expected: layout.n,
                got: x0.len(),
            });
        }
        // an exact work cost: the node function keeps its smooth part, the
        // kink goes to the slack rows ([`families::work_slack`])
        let (node_cost, work_slack_weight) = match (&layout.work_slacks, cost.exact_work()) {
            (Some(_), Some(e)) => (e.smooth, e.slack_weight),
            (None, None) => (cost.clone(), 0.0),
            _ => return Err(TranscriptionError::ExactWorkLayout),
        };
        let node = NodeModel::new(model, node_cost, &options);
        let nphases = layout.phases.len();
        // With imposed symmetry the second half's rows are images of the
        // first half's; keeping them would make the Jacobian rank-deficient.
        let active: Vec<bool> = (0..nphases)
            .map(|p| !(options.symmetric && p >= nphases / 2))
            .collect();
        let setup = Setup {
            layout: &layout,
            options: &options,
            node: &node,
            active: &active,
        };
        let mut families = families::registry(&setup)?;
        let mut rows = RowCounter::default();
        for p in 0..nphases {
            for f in &mut families {
                f.allocate(&setup, Some(p), &mut rows);
            }
        }
        for f in &mut families {
            f.allocate(&setup, None, &mut rows);
        }
        let control_chains = layout
            .stance_chains()
            .into_iter()
            .map(|chain| {
                chain
                    .iter()
                    .map(|n| {
                        let ph = &layout.phases[n.0];
                        ph.force_rate(n.1, n.2)
                            .unwrap_or_else(|| ph.force(n.1, n.2))
                    })
                    .collect()
            })
            .collect();
        let swing_durations =
            std::array::from_fn(|leg| families::swing_cost::swing_durations(&layout, leg));
        let mut nlp = GaitNlp {
            m: rows.total(),
            swing_durations,
            layout,
            node,
            model,
            cost,
            work_slack_weight,
            options,
            active,
            families,
            control_chains,
            x0,
        };
        let x0 = std::mem::take(&mut nlp.x0);
        nlp.x0 = nlp.with_work_slacks(x0);
        Ok(nlp)
    }

    /// `x` with every slack of an exact work cost feasible for e ≥ 0 and
    /// e ≥ τ P at its quadrature point: an unset slack (NaN, as cold and
    /// cross-structure starts leave them) starts at τ times the smoothed
    /// [P]⁺ of ε = [`SLACK_INIT_SMOOTHING`], strictly inside both bounds; a
    /// set one (a warm start's) is raised to τ [P]⁺ if below it. Keeping a
    /// warm slack keeps the warm point on its optimum, where each slack sits
    /// on its row or on e = 0.
    pub fn with_work_slacks(&self, mut x: Vec<f64>) -> Vec<f64> {
        let Some(ws) = &self.layout.work_slacks else {
            return x;
        };
        for (p, ph) in self.layout.phases.iter().enumerate() {
            if !ph.is_collocated() {
                continue;
            }
            let n = ph.intervals;
            for c in 0..ph.contacts.len() {
                for q in 0..WorkSlacks::points(n) {
                    let (v, nl) = if q <= n {
                        self.leg_locals(&x, ph, q, c)
                    } else {
                        self.mid_locals(&x, ph, q - n - 1, c)
                    };
                    let o = self.node.eval(&v[..nl]);
                    let tau = x[ph.duration];
                    let power = o[3] * o[4];
                    let e = &mut x[ws.index(&self.layout, p, c, q)];
                    *e = if e.is_nan() {
                        tau * smooth_positive(power, SLACK_INIT_SMOOTHING)
                    } else {
                        e.max(tau * power.max(0.0))
                    };
                }
            }
        }
        x
    }

    /// The Jacobian pattern built by traversal, bypassing the
    /// cache ([`super::pattern`]) that [`Nlp::jacobian_structure`] serves.
    pub fn jacobian_structure_uncached(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        self.traverse_constraints(&self.x0, Rows::new(None, Some(Emit::Pattern(&mut p))));
        p
    }

    /// The Hessian pattern built by traversal, bypassing the
    /// cache ([`super::pattern`]) that [`Nlp::hessian_structure`] serves.
    pub fn hessian_structure_uncached(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        let lambda = vec![0.0; self.m];
        self.traverse_hessian(&self.x0, 1.0, &lambda, Emit::Pattern(&mut p));
        p
    }

    /// The pattern cache's key: everything the sparsity patterns depend on
    /// (all but the starting point), rendered exactly.
    fn pattern_key(&self) -> String {
        format!(
            "{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{:?}\n{}",
            self.layout,
            self.node,
            self.model,
            self.cost,
            self.options,
            self.active,
            self.families,
            self.control_chains,
            self.m
        )
    }

    /// The constraint families, in registry order.
    pub(super) fn families(&self) -> impl Iterator<Item = &dyn ConstraintFamily> {
        self.families.iter().map(|f| f.as_ref())
    }

    /// Whether forces start and end each stance at zero.
    pub fn force_ends_zero(&self) -> bool {
        self.model.has_force_rate()
            || self.options.force_rate_max.is_some()
            || self.options.force_accel_max.is_some()
    }

    /// Foot position of contact `c` in phase `ph`.
    #[inline]
    pub(super) fn foot(&self, x: &[f64], ph: &PhaseLayout, c: usize) -> f64 {
        ph.contacts[c].position(x)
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
    pub fn mid_locals(
        &self,
        x: &[f64],
        ph: &PhaseLayout,
        k: usize,
        c: usize,
    ) -> ([f64; NLOC], usize) {
        let (a, n) = self.leg_locals(x, ph, k, c);
        let (b, _) = self.leg_locals(x, ph, k + 1, c);
        (std::array::from_fn(|i| 0.5 * (a[i] + b[i])), n)
    }

    /// Global indices of (x, y, vx, vy, F, Ḟ or MAX, x_c) for node k, contact c.
    #[inline]
    pub(super) fn leg_globals(&self, ph: &PhaseLayout, k: usize, c: usize) -> [usize; 7] {
        let b = ph.node(k);
        [
            b,
            b + 1,
            b + 2,
            b + 3,
            ph.force(k, c),
            ph.force_rate(k, c).unwrap_or(usize::MAX),
            ph.contacts[c].foot,
        ]
    }

    /// Node function outputs at plain values (no derivatives).
    pub fn node_values(&self, x: &[f64], ph: &PhaseLayout, k: usize, c: usize) -> [f64; NOUT] {
        let (v, n) = self.leg_locals(x, ph, k, c);
        self.node.eval(&v[..n])
    }

    /// Midpoint (Hermite cubic) position of interval k: x_m, y_m.
    #[inline]
    pub(super) fn midpoint(&self, x: &[f64], ph: &PhaseLayout, k: usize) -> (f64, f64) {
        let (a, b) = (ph.node(k), ph.node(k + 1));
        let h8 = x[ph.duration] / (8.0 * ph.intervals as f64);
        (
            0.5 * (x[a] + x[b]) + h8 * (x[a + 2] - x[b + 2]),
            0.5 * (x[a + 1] + x[b + 1]) + h8 * (x[a + 3] - x[b + 3]),
        )
    }

    /// End state of phase `ph`: the last node, or the ballistic arc of flight.
    pub(super) fn end_state(&self, x: &[f64], ph: &PhaseLayout) -> [f64; 4] {
        ph.end_state(x)
    }

    /// Constraint values and/or Jacobian entries: every family's rows, phase
    /// by phase, then the global ones, in one traversal so that the pattern
    /// and the values can never disagree.
    fn traverse_constraints(&self, x: &[f64], mut out: Rows) {
        thread_local! {
            static NODES: std::cell::Cell<Vec<NodeFirst>> = const { std::cell::Cell::new(Vec::new()) };
        }
        let want_jac = out.wants_jacobian();
        with_buffer(&NODES, |nodes| {
            for (p, ph) in self.layout.phases.iter().enumerate() {
                if !self.active[p] {
                    continue;
                }
                // the node function at every node, once per phase (plain values
                // when no Jacobian is wanted: line-search trial points)
                nodes.clear();
                if ph.is_collocated() {
                    for k in 0..ph.nodes() {
                        for c in 0..ph.contacts.len() {
                            let (v, nl) = self.leg_locals(x, ph, k, c);
                            nodes.push(if want_jac {
                                first_pass(&self.node, &v, nl)
                            } else {
                                NodeFirst {
                                    val: self.node.eval(&v[..nl]),
                                    grad: [[0.0; NLOC]; NOUT],
                                }
                            });
                        }
                    }
                }
                for f in &self.families {
                    f.phase_rows(self, x, p, nodes, &mut out);
                }
            }
        });
        for f in &self.families {
            f.global_rows(self, x, &mut out);
        }
    }

    /// Lagrangian Hessian entries (values or pattern), phase by phase: the
    /// fused node pass, then each family's own terms; then the global terms.
    fn traverse_hessian(&self, x: &[f64], sigma: f64, lambda: &[f64], mut e: Emit) {
        // the cost's weight in the node pass: σ/D for a free stride's C/D
        let sigma_cost = sigma * cost::scale(self, x);
        for p in 0..self.layout.phases.len() {
            node::hessian(self, x, p, sigma_cost, lambda, &mut e);
            for f in &self.families {
                f.hessian(self, x, Some(p), sigma, lambda, &mut e);
            }
        }
        for f in &self.families {
            f.hessian(self, x, None, sigma, lambda, &mut e);
        }
    }

    /// Positive and negative muscle work per stride, unsmoothed, by the same
    /// Simpson quadrature as the objective: (W⁺, W⁻).
    pub fn work(&self, x: &[f64]) -> (f64, f64) {
        cost::power(self, x, cost::muscle_power)
    }

    /// Positive and negative work of the legs on the body (P = F l̇), which
    /// for springy legs includes the springs' work: (W⁺, W⁻).
    pub fn leg_work(&self, x: &[f64]) -> (f64, f64) {
        cost::power(self, x, cost::leg_power)
    }

    /// The exact (unsmoothed, [`CostModel::unsmoothed`]) cost per stride,
    /// by the same Simpson quadrature as the objective, without the control
    /// smoothing: b1 W⁺ + b2 W⁻ for the work cost; plus the swing cost
    /// ([`GaitNlp::swing_cost`]), if there is one.
    pub fn metabolic_cost(&self, x: &[f64]) -> f64 {
        cost::exact_cost(self, self.cost.unsmoothed(), x) + self.swing_cost(x)
    }

    /// The additive leg-swing cost per stride ([`families::swing_cost`]);
    /// 0 without one.
    pub fn swing_cost(&self, x: &[f64]) -> f64 {
        families::swing_cost::value(self, x)
    }

    /// Per leg, the control variable indices along its stance (F, or Ḟ for
    /// springy legs), in time order, shared phase boundaries once.
    pub fn control_chains(&self) -> &[Vec<usize>] {
        &self.control_chains
    }

    /// The control-smoothing term ρ Σ (u_{i+1} − 2u_i + u_{i−1})² included in
    /// the objective (not part of the physical cost).
    pub fn regularization(&self, x: &[f64]) -> f64 {
        cost::regularization(self, x)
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

impl Nlp for GaitNlp {
    fn num_variables(&self) -> usize {
        self.layout.n
    }

    fn num_constraints(&self) -> usize {
        self.m
    }

    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.fill(f64::NEG_INFINITY);
        x_u.fill(f64::INFINITY);
        g_l.fill(0.0);
        g_u.fill(0.0);
        for f in &self.families {
            f.bounds(self, x_l, x_u, g_l, g_u);
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }

    fn objective(&self, x: &[f64]) -> f64 {
        cost::objective(self, x)
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        cost::gradient(self, x, grad);
    }

    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.traverse_constraints(x, Rows::new(Some(g), None));
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        pattern::cached(&self.pattern_key(), Which::Jacobian, || {
            self.jacobian_structure_uncached()
        })
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.traverse_constraints(x, Rows::new(None, Some(Emit::Values(values, 0))));
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        pattern::cached(&self.pattern_key(), Which::Hessian, || {
            self.hessian_structure_uncached()
        })
    }

    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        self.traverse_hessian(x, obj_factor, lambda, Emit::Values(values, 0));
    }
}
