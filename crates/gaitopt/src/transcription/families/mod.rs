//! Constraint families of the gait NLP, one per file, each with its rows,
//! their bounds, Jacobian and Hessian together; and the registry that orders
//! them.
//!
//! Adding a constraint means one new file implementing [`ConstraintFamily`]
//! and one line in [`registry`]. Rows are allocated phase by phase in
//! registry order (so one phase's rows stay together), then the families'
//! global rows, also in registry order.
//!
//! Terms that live in the per-(node, leg) function (accelerations, path
//! constraints, cost rate) are not differentiated here: a family declares
//! its weights on them in [`ConstraintFamily::node_weights`] and the fused
//! pass in [`super::node::hessian`] takes their Hessian for all families at
//! once.

pub mod continuity;
pub mod cost;
pub mod defects;
pub mod force_rate;
pub mod force_velocity;
pub mod junction;
pub mod leg_length;
pub mod swing_cost;
pub mod symmetry;
pub mod work_slack;

use super::emit::{Emit, Rows};
use super::layout::Layout;
use super::nlp::GaitNlp;
use super::node::{NodeFirst, NodeModel, NodeWeights};
use super::options::TranscriptionOptions;
use super::TranscriptionError;

/// What a family may read while it sizes itself and allocates its rows.
pub struct Setup<'a> {
    /// The variable layout.
    pub layout: &'a Layout,
    /// Bounds and switches.
    pub options: &'a TranscriptionOptions,
    /// The per-node function (its path rows).
    pub node: &'a NodeModel,
    /// Per phase, whether it has rows of its own: false for the second half
    /// of an imposed-symmetric gait, whose rows would be images of the first
    /// half's and make the Jacobian rank-deficient.
    pub active: &'a [bool],
}

/// Hands out consecutive constraint rows.
#[derive(Debug, Default)]
pub struct RowCounter {
    next: usize,
}

impl RowCounter {
    /// Reserve `count` rows; returns the first.
    pub fn take(&mut self, count: usize) -> usize {
        let first = self.next;
        self.next += count;
        first
    }
    /// Rows handed out so far.
    pub fn total(&self) -> usize {
        self.next
    }
}

/// One family of constraints (or the cost, a family without rows).
///
/// Every method has a do-nothing default, so a family implements only what
/// it has. Indices are global: rows as allocated, variables as in the layout.
pub trait ConstraintFamily: std::fmt::Debug + Send + Sync {
    /// Name, for diagnostics.
    fn name(&self) -> &'static str;

    /// Reserve this family's rows of phase `p` (`Some`) or its global rows
    /// (`None`). Called once per phase in phase order, then once with `None`.
    fn allocate(&mut self, _setup: &Setup, _phase: Option<usize>, _rows: &mut RowCounter) {}

    /// Set the bounds this family owns: of its rows (`g_l`, `g_u`, preset
    /// to 0 = equality) and of variables (`x_l`, `x_u`, preset to ±∞; later
    /// families in the registry override earlier ones).
    fn bounds(
        &self,
        _nlp: &GaitNlp,
        _x_l: &mut [f64],
        _x_u: &mut [f64],
        _g_l: &mut [f64],
        _g_u: &mut [f64],
    ) {
    }

    /// Values and Jacobian entries of this family's rows in phase `p`.
    /// `nodes` holds the node function at every node and contact of the phase
    /// (`k * contacts + c`), with gradients when Jacobian entries are wanted;
    /// it is empty for phases without rows.
    fn phase_rows(
        &self,
        _nlp: &GaitNlp,
        _x: &[f64],
        _p: usize,
        _nodes: &[NodeFirst],
        _out: &mut Rows,
    ) {
    }

    /// Values and Jacobian entries of this family's global rows.
    fn global_rows(&self, _nlp: &GaitNlp, _x: &[f64], _out: &mut Rows) {}

    /// Add this family's weights on the node function at node `k`, contact
    /// `c` of phase `p` (multipliers λ of its rows, or σ for the cost).
    #[allow(clippy::too_many_arguments)]
    fn node_weights(
        &self,
        _nlp: &GaitNlp,
        _p: usize,
        _k: usize,
        _c: usize,
        _sigma: f64,
        _lambda: &[f64],
        _w: &mut NodeWeights,
    ) {
    }

    /// Weight c of Simpson midpoint terms c τ R(z̄) of the cost rate in phase
    /// `p`, if the family has such terms (only the cost has them). `Some`
    /// or `None` must not depend on σ: the Hessian pattern may not change
    /// between evaluations (σ = 0 in feasibility restoration).
    fn midpoint_rate_weight(&self, _nlp: &GaitNlp, _p: usize, _sigma: f64) -> Option<f64> {
        None
    }

    /// Weight of the muscle power P = F_m v_m at the midpoint of interval
    /// `k`, contact `c`, of phase `p` (an exact work cost's slack rows: minus
    /// their multipliers), not τ-scaled. Only the exact work family has one.
    fn midpoint_power_weight(
        &self,
        _nlp: &GaitNlp,
        _p: usize,
        _k: usize,
        _c: usize,
        _lambda: &[f64],
    ) -> f64 {
        0.0
    }

    /// Hessian entries of σ f + λᵀ g outside the node function: those of
    /// phase `p` (`Some`), called right after the fused node pass of that
    /// phase, or the global ones (`None`), called last. (Phase-major order
    /// keeps duplicate entries summed in a fixed, local order.)
    fn hessian(
        &self,
        _nlp: &GaitNlp,
        _x: &[f64],
        _phase: Option<usize>,
        _sigma: f64,
        _lambda: &[f64],
        _e: &mut Emit,
    ) {
    }
}

/// Every family, in allocation and bounds order. Per phase: defects,
/// force–velocity, leg length, force rate, continuity, the exact work's
/// slack rows; globally: second-derivative bounds, symmetry, Σ τ = T, an
/// open layout's junctions. (`bench`'s CasADi re-implementation follows
/// this row order; it has no open layouts.)
pub fn registry(setup: &Setup) -> Result<Vec<Box<dyn ConstraintFamily>>, TranscriptionError> {
    Ok(vec![
        Box::new(defects::Defects::new(setup)),
        Box::new(force_velocity::ForceVelocity::new(setup)),
        Box::new(leg_length::LegLength::new(setup)),
        Box::new(force_rate::ForceRate::new(setup)),
        Box::new(symmetry::Symmetry::new(setup)?),
        Box::new(continuity::Continuity::new(setup)),
        Box::new(junction::Junction::new(setup)),
        Box::new(work_slack::WorkSlack::new(setup)),
        Box::new(cost::Cost),
    ])
}

/// Per-phase row starts of a family (`None` where the phase has none).
pub(crate) type PhaseStarts = Vec<Option<usize>>;
