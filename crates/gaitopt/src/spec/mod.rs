//! The problem spec: everything that defines one gait optimisation. It is
//! read from TOML ([`wire::FlatSpec`], the written form), set field by field
//! by a [`SpecPatch`] (CLI flags, ROS requests, sweep axes), and validated
//! field by field before anything is built from it.
//!
//! All quantities are non-dimensional (leg length, body mass and g are 1).

mod constraints;
mod cost;
mod de;
mod error;
mod load;
mod patch;
mod solver;
mod stride;
mod structure_choice;
mod validate;
mod warnings;
pub mod wire;

pub use constraints::{
    Constraints, ForceVelocityKind, MuscleSpec, DEFAULT_CURVATURE, DEFAULT_MAX_LEG_FORCE,
    DEFAULT_MAX_LEG_LENGTH, DEFAULT_MIN_STANCE_TIME, DEFAULT_SPRINGY_FORCE_RATE_MAX,
};
pub use cost::{
    CostSpec, SwingSpec, DEFAULT_BETA, DEFAULT_FORCE_REGULARIZATION, DEFAULT_SMOOTHING,
    DEFAULT_SWING_EXPONENT, DEFAULT_SWING_FOOT_MASS,
};
pub use error::SpecError;
pub use load::MAX_SPEC_BYTES;
pub use patch::SpecPatch;
pub use solver::{
    SolverSettings, DEFAULT_INTERVALS, DEFAULT_MAX_ITERATIONS, DEFAULT_STARTS, MAX_INTERVALS,
    MAX_STARTS,
};
pub use stride::{Stride, DEFAULT_STRIDE_LENGTH_MAX, DEFAULT_STRIDE_LENGTH_MIN};
pub use structure_choice::StructureChoice;

use crate::cost::{CostModel, MinettiAlexander};
use crate::gait::structure::Structure;
use crate::model::ModelSpec;
use serde::{Deserialize, Serialize};

/// Largest weight of a cost term, and largest |coefficient| of g(v).
pub const MAX_COST_WEIGHT: f64 = 1e3;
/// Most terms in a cost expression.
pub const MAX_COST_TERMS: usize = 16;
/// Most coefficients of a polynomial g(v) (degree ≤ 8).
pub const MAX_G_COEFFICIENTS: usize = 9;
/// Most distinct structures `auto` tries: the six primary structures.
pub const MAX_AUTO_STRUCTURES: usize = 6;
/// Longest stride period T = D/V a spec may ask for (dimensionless time,
/// units of sqrt(l/g): about 320 s for a 1 m leg). Slower than this is not
/// a gait the transcription can resolve, and a speed near zero would make
/// T overflow to infinity.
pub const MAX_PERIOD: f64 = 1e3;

/// Every field name a [`SpecError::Invalid`] may name: the written fields
/// ([`wire::FlatSpec::FIELDS`]), the keys of the `model` table, and the
/// command line's own settings.
pub const FIELD_NAMES: &[&str] = &{
    const FLAT: &[&str] = wire::FlatSpec::FIELDS;
    const EXTRA: [&str; 6] = [
        "model.kind",
        "model.stiffness",
        "model.knee_regularization",
        "threads",
        "config",
        "linger",
    ];
    let mut out = [""; wire::FlatSpec::FIELDS.len() + 6];
    let mut i = 0;
    while i < FLAT.len() {
        out[i] = FLAT[i];
        i += 1;
    }
    let mut j = 0;
    while j < EXTRA.len() {
        out[i + j] = EXTRA[j];
        j += 1;
    }
    out
};

/// Descriptive metadata of a preset case (paper figure and claim).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CaseMeta {
    /// Short name, e.g. `fig04a_walk`.
    #[serde(default)]
    pub name: String,
    /// The paper figure, e.g. `4a-c`.
    #[serde(default)]
    pub figure: String,
    /// The paper's claim about this case, in one sentence.
    #[serde(default)]
    pub claim: String,
}

/// One gait optimisation problem. Written and read as one flat table
/// ([`wire::FlatSpec`]); see there for the field names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "wire::FlatSpec", into = "wire::FlatSpec")]
pub struct ProblemSpec {
    /// Preset metadata; ignored by the optimiser.
    pub meta: Option<CaseMeta>,
    /// The leg (fig. 1).
    pub model: ModelSpec,
    /// What is minimised.
    pub cost: CostSpec,
    /// The muscle of the force–velocity bounds and the Minetti–Alexander cost.
    pub muscle: MuscleSpec,
    /// What the gait must satisfy beyond the dynamics.
    pub constraints: Constraints,
    /// Average forward speed V (non-dimensional, Froude-like), in (0, 10].
    pub speed: f64,
    /// The stride length D, fixed or free.
    pub stride: Stride,
    /// `auto` or one primary structure. Default `auto`.
    pub structure: StructureChoice,
    /// The structures that `auto` tries, at most six distinct ones. Default
    /// running, walking, skipping.
    pub auto_structures: Vec<Structure>,
    /// Resolution and effort of the solve.
    pub solver: SolverSettings,
}

impl ProblemSpec {
    /// A spec with every default and the given speed and stride length.
    pub fn new(speed: f64, stride_length: f64) -> Self {
        ProblemSpec {
            meta: None,
            model: ModelSpec::default(),
            cost: CostSpec::default(),
            muscle: MuscleSpec::default(),
            constraints: Constraints::default(),
            speed,
            stride: Stride::Fixed(stride_length),
            structure: StructureChoice::Auto,
            auto_structures: Structure::default_search_set(),
            solver: SolverSettings::default(),
        }
    }

    /// The built-in default case: fig. 4a walking, V = 0.39, D = 1.36.
    pub fn default_case() -> Self {
        let mut s = ProblemSpec::new(0.39, 1.36);
        s.meta = Some(CaseMeta {
            name: "fig04a_walk".into(),
            figure: "4a-c".into(),
            claim: "Inverted-pendulum walking on circular arcs; negligible double support; \
                    push-off and heel-strike near F_max."
                .into(),
        });
        s
    }

    /// The written form, as a TOML table.
    pub fn to_table(&self) -> toml::Table {
        match toml::Value::try_from(wire::FlatSpec::from(self)) {
            Ok(toml::Value::Table(t)) => t,
            // a FlatSpec is a struct of plain values: always a table
            _ => unreachable!("a spec serialises to a table"),
        }
    }

    /// The stride length D, or for a free stride the D a solve starts from
    /// ([`Stride::initial`]).
    pub fn stride_length(&self) -> f64 {
        self.stride.initial(self.speed)
    }

    /// Stride period T = D/V (with a free stride, of the initial D).
    pub fn period(&self) -> f64 {
        self.stride_length() / self.speed
    }

    /// Intervals used for a double-stance phase.
    pub fn double_stance_intervals(&self) -> usize {
        self.solver.double_stance_intervals()
    }

    /// The structures to solve: the fixed one, or the distinct
    /// `auto_structures` (with `symmetric`, only those it applies to).
    pub fn structures(&self) -> Vec<Structure> {
        match &self.structure {
            StructureChoice::Auto => {
                let mut out: Vec<Structure> = Vec::new();
                for s in &self.auto_structures {
                    let applies = !self.constraints.symmetric || s.half_stride_swap().is_some();
                    if applies && !out.contains(s) {
                        out.push(s.clone());
                    }
                }
                out
            }
            StructureChoice::Fixed(s) => vec![s.clone()],
        }
    }

    /// Whether `other` poses the same problem, solver settings
    /// ([`SolverSettings`]) and `meta` aside.
    pub fn same_problem(&self, other: &ProblemSpec) -> bool {
        let strip = |s: &ProblemSpec| ProblemSpec {
            meta: None,
            solver: SolverSettings::default(),
            ..s.clone()
        };
        strip(self) == strip(other)
    }

    /// The Minetti–Alexander muscle, if F0 and v_max are set.
    pub fn muscle(&self) -> Option<MinettiAlexander> {
        self.muscle.minetti_alexander()
    }

    /// The cost model with its parameters (call after [`ProblemSpec::validate`]).
    pub fn cost_model(&self) -> CostModel {
        self.cost.model(self.muscle())
    }

    /// The force–velocity bounds in force (linear: F0, v_max) and the
    /// Minetti–Alexander capacity, as they apply (the C_AM cost implies its own).
    pub fn force_velocity_bounds(&self) -> (Option<(f64, f64)>, Option<MinettiAlexander>) {
        let fv = self.constraints.force_velocity;
        let linear = match (fv, self.muscle.f0, self.muscle.vmax) {
            (Some(ForceVelocityKind::Linear), Some(f0), Some(v)) => Some((f0, v)),
            _ => None,
        };
        let ma = if fv == Some(ForceVelocityKind::MinettiAlexander)
            || self.cost.uses_minetti_alexander()
        {
            self.muscle()
        } else {
            None
        };
        (linear, ma)
    }

    /// The force-rate bound in effect: the spec's, or 20 for springy models.
    pub fn effective_force_rate_max(&self) -> Option<f64> {
        let r = self.constraints.force_rate_max;
        if self.model.kind.is_springy() {
            Some(r.unwrap_or(DEFAULT_SPRINGY_FORCE_RATE_MAX))
        } else {
            r
        }
    }
}

#[cfg(test)]
mod tests;
