//! The spec as it is written: one flat TOML table (or JSON object), the
//! form of presets, sweep manifests, ROS requests' `options` and result
//! files. [`FlatSpec`] declares every field once; its serde attributes give
//! the defaults, aliases and parsers, and [`FlatSpec::FIELDS`] its names.
//! [`super::ProblemSpec`] is the typed form the code works with.

use super::constraints::{Constraints, ForceVelocityKind, MuscleSpec};
use super::cost::{CostSpec, SwingSpec};
use super::de::{self, StrideLength};
use super::solver::SolverSettings;
use super::stride::Stride;
use super::{CaseMeta, ProblemSpec, SpecError, StructureChoice};
use crate::cost::swing::SwingKind;
use crate::cost::{CostExpr, GFunction};
use crate::gait::structure::Structure;
use crate::model::ModelSpec;
use serde::{Deserialize, Serialize};

/// Declares a struct as written and the list of its fields' names.
macro_rules! named_fields {
    ($(#[$sm:meta])* $vis:vis struct $name:ident {
        $($(#[$fm:meta])* $fvis:vis $field:ident : $ty:ty),* $(,)?
    }) => {
        $(#[$sm])* $vis struct $name { $($(#[$fm])* $fvis $field: $ty),* }
        impl $name {
            /// The name of every field, as in TOML, in declaration order.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];
        }
    };
}

named_fields! {
    /// One gait optimisation problem as written. Every field but `speed`
    /// and `stride_length` has a default.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct FlatSpec {
        /// Preset metadata; ignored by the optimiser.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub meta: Option<CaseMeta>,
        /// Leg model: `telescoping`, `kneed`, `springy-telescoping`,
        /// `springy-kneed`, or a table with `kind`, `stiffness`,
        /// `knee_regularization`. Default `telescoping`.
        #[serde(default, deserialize_with = "de::model")]
        pub model: ModelSpec,
        /// Cost: a weighted sum of `work`, `generalized`, `minetti-alexander`,
        /// `force-power`, e.g. `"0.9*work + 0.1*force-power"`. Default `work`.
        #[serde(default)]
        pub cost: CostExpr,
        /// Average forward speed V (non-dimensional, Froude-like), in (0, 10].
        pub speed: f64,
        /// Stride length D (leg lengths), in (0, 10], or `"free"`.
        pub stride_length: StrideLength,
        /// Lower bound of a free stride length (leg lengths). Default 0.2.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub stride_length_min: Option<f64>,
        /// Upper bound of a free stride length (leg lengths). Default 4.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub stride_length_max: Option<f64>,
        /// Maximum compressive leg force F_max (body weights). Default 3.
        #[serde(default = "defaults::max_leg_force", alias = "F_max", alias = "fmax")]
        pub max_leg_force: f64,
        /// Maximum leg length l_max (leg lengths). Default 1.
        #[serde(default = "defaults::max_leg_length", alias = "l_max", alias = "lmax")]
        pub max_leg_length: f64,
        /// `auto` or a primary structure such as `"s1 d s2 d"`. Default `auto`.
        #[serde(default)]
        pub structure: StructureChoice,
        /// The structures that `auto` tries (read de-duplicated). Default
        /// running, walking, skipping.
        #[serde(
            default = "Structure::default_search_set",
            deserialize_with = "de::structures"
        )]
        pub auto_structures: Vec<Structure>,
        /// Collocation intervals per single-stance phase. Default 240.
        #[serde(default = "defaults::intervals")]
        pub intervals: usize,
        /// Collocation intervals per double-stance phase. Default max(4, intervals/4).
        #[serde(default)]
        pub double_intervals: Option<usize>,
        /// Starts per structure. Default 3.
        #[serde(default = "defaults::starts")]
        pub starts: usize,
        /// Seed of the perturbed starts.
        #[serde(default)]
        pub seed: u64,
        /// Smoothing ε of [P]±; 0 (default) is the exact cost.
        #[serde(default = "defaults::smoothing", alias = "epsilon")]
        pub smoothing: f64,
        /// Inverse efficiency of positive work. Default 1.
        #[serde(default = "defaults::one")]
        pub b1: f64,
        /// Inverse efficiency of negative work. Default 1.
        #[serde(default = "defaults::one")]
        pub b2: f64,
        /// β of the force-power cost. Default 2.
        #[serde(default = "defaults::beta")]
        pub beta: f64,
        /// g(v) of the generalized cost. Default `v^2`.
        #[serde(default, deserialize_with = "de::g", serialize_with = "de::ser_g")]
        pub g: GFunction,
        /// Constant added to g. Default 0.
        #[serde(default)]
        pub g_constant: f64,
        /// Muscle isometric force F0.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub f0: Option<f64>,
        /// Muscle maximum shortening velocity v_max.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub vmax: Option<f64>,
        /// Hill curvature G of the Minetti–Alexander muscle. Default 4.
        #[serde(default = "defaults::curvature")]
        pub curvature: f64,
        /// Force–velocity bound: `linear` or `minetti-alexander`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub force_velocity: Option<ForceVelocityKind>,
        /// Bound on the knee moment |M|.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub max_knee_moment: Option<f64>,
        /// Minimum leg length in stance.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub min_leg_length: Option<f64>,
        /// Force-rate bound |Ḟ| ≤ r.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub force_rate_max: Option<f64>,
        /// Second-derivative bound |F̈| ≤ q.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub force_accel_max: Option<f64>,
        /// ρ of the control smoothing. Default 1e-6.
        #[serde(default = "defaults::force_regularization")]
        pub force_regularization: f64,
        /// Additive leg-swing cost: `none` (default), `bang-coast-bang` or
        /// `power-law`.
        #[serde(default, skip_serializing_if = "defaults::no_swing")]
        pub swing_cost: SwingKind,
        /// m_f of the bang-coast-bang swing (body masses per leg). Default 0.05.
        #[serde(
            default = "defaults::swing_foot_mass",
            skip_serializing_if = "defaults::is_swing_foot_mass"
        )]
        pub swing_foot_mass: f64,
        /// c of the power-law swing cost c f^k. Default 0.
        #[serde(default, skip_serializing_if = "defaults::is_zero")]
        pub swing_coefficient: f64,
        /// k of the power-law swing cost. Default 4.
        #[serde(
            default = "defaults::swing_exponent",
            skip_serializing_if = "defaults::is_swing_exponent"
        )]
        pub swing_exponent: f64,
        /// Imposed left–right symmetry.
        #[serde(default)]
        pub symmetric: bool,
        /// Shortest single stance ε_t. Default 0.01.
        #[serde(default = "defaults::min_stance_time")]
        pub min_stance_time: f64,
        /// Interior-point iteration limit per start. Default 3000.
        #[serde(default = "defaults::max_iterations")]
        pub max_iterations: usize,
        /// Wall-time limit per start in seconds.
        #[serde(default)]
        pub time_limit_s: Option<f64>,
    }
}

/// The other names a field of [`FlatSpec`] is read under (its serde
/// aliases, and the flag spellings a sweep axis accepts), with the field.
pub const ALIASES: &[(&str, &str)] = &[
    ("F_max", "max_leg_force"),
    ("fmax", "max_leg_force"),
    ("l_max", "max_leg_length"),
    ("lmax", "max_leg_length"),
    ("epsilon", "smoothing"),
    ("stride", "stride_length"),
    ("D", "stride_length"),
    ("V", "speed"),
    ("lmin", "min_leg_length"),
    ("k", "model.stiffness"),
    ("stiffness", "model.stiffness"),
    ("knee_regularization", "model.knee_regularization"),
];

/// The fields of the `model` table, by their full names.
pub const MODEL_FIELDS: [&str; 3] = ["model.kind", "model.stiffness", "model.knee_regularization"];

/// The canonical name of a field given by any of its names.
pub fn canonical(field: &str) -> &str {
    ALIASES
        .iter()
        .find(|(a, _)| *a == field)
        .map_or(field, |(_, f)| f)
}

mod defaults {
    use super::super::{constraints, cost, solver};
    use crate::cost::swing::SwingKind;
    pub fn max_leg_force() -> f64 {
        constraints::DEFAULT_MAX_LEG_FORCE
    }
    pub fn max_leg_length() -> f64 {
        constraints::DEFAULT_MAX_LEG_LENGTH
    }
    pub fn intervals() -> usize {
        solver::DEFAULT_INTERVALS
    }
    pub fn starts() -> usize {
        solver::DEFAULT_STARTS
    }
    pub fn smoothing() -> f64 {
        cost::DEFAULT_SMOOTHING
    }
    pub fn one() -> f64 {
        1.0
    }
    pub fn min_stance_time() -> f64 {
        constraints::DEFAULT_MIN_STANCE_TIME
    }
    pub fn max_iterations() -> usize {
        solver::DEFAULT_MAX_ITERATIONS
    }
    pub fn beta() -> f64 {
        cost::DEFAULT_BETA
    }
    pub fn force_regularization() -> f64 {
        cost::DEFAULT_FORCE_REGULARIZATION
    }
    pub fn no_swing(k: &SwingKind) -> bool {
        *k == SwingKind::None
    }
    pub fn swing_foot_mass() -> f64 {
        cost::DEFAULT_SWING_FOOT_MASS
    }
    pub fn is_swing_foot_mass(m: &f64) -> bool {
        *m == cost::DEFAULT_SWING_FOOT_MASS
    }
    pub fn is_zero(c: &f64) -> bool {
        *c == 0.0
    }
    pub fn swing_exponent() -> f64 {
        cost::DEFAULT_SWING_EXPONENT
    }
    pub fn is_swing_exponent(k: &f64) -> bool {
        *k == cost::DEFAULT_SWING_EXPONENT
    }
    pub fn curvature() -> f64 {
        super::super::constraints::DEFAULT_CURVATURE
    }
}

impl From<&ProblemSpec> for FlatSpec {
    fn from(s: &ProblemSpec) -> Self {
        let (stride_length, stride_length_min, stride_length_max) = match s.stride {
            Stride::Fixed(d) => (StrideLength::Value(d), None, None),
            Stride::Free { min, max } => (StrideLength::Free, Some(min), Some(max)),
        };
        let (c, k, m, o) = (&s.cost, &s.constraints, &s.muscle, &s.solver);
        FlatSpec {
            meta: s.meta.clone(),
            model: s.model,
            cost: c.expr.clone(),
            speed: s.speed,
            stride_length,
            stride_length_min,
            stride_length_max,
            max_leg_force: k.max_leg_force,
            max_leg_length: k.max_leg_length,
            structure: s.structure.clone(),
            auto_structures: s.auto_structures.clone(),
            intervals: o.intervals,
            double_intervals: o.double_intervals,
            starts: o.starts,
            seed: o.seed,
            smoothing: c.smoothing,
            b1: c.b1,
            b2: c.b2,
            beta: c.beta,
            g: c.g.clone(),
            g_constant: c.g_constant,
            f0: m.f0,
            vmax: m.vmax,
            curvature: m.curvature,
            force_velocity: k.force_velocity,
            max_knee_moment: k.max_knee_moment,
            min_leg_length: k.min_leg_length,
            force_rate_max: k.force_rate_max,
            force_accel_max: k.force_accel_max,
            force_regularization: c.force_regularization,
            swing_cost: c.swing.kind,
            swing_foot_mass: c.swing.foot_mass,
            swing_coefficient: c.swing.coefficient,
            swing_exponent: c.swing.exponent,
            symmetric: k.symmetric,
            min_stance_time: k.min_stance_time,
            max_iterations: o.max_iterations,
            time_limit_s: o.time_limit_s,
        }
    }
}

impl From<ProblemSpec> for FlatSpec {
    fn from(s: ProblemSpec) -> Self {
        FlatSpec::from(&s)
    }
}

impl TryFrom<FlatSpec> for ProblemSpec {
    type Error = SpecError;

    /// Fails only where the flat form says what the typed one cannot hold:
    /// bounds of a stride that is not free.
    fn try_from(f: FlatSpec) -> Result<Self, SpecError> {
        let stride = match f.stride_length {
            StrideLength::Free => Stride::free(f.stride_length_min, f.stride_length_max),
            StrideLength::Value(d) => {
                let bounds = [
                    ("stride_length_min", f.stride_length_min),
                    ("stride_length_max", f.stride_length_max),
                ];
                if let Some((field, Some(v))) = bounds.into_iter().find(|(_, v)| v.is_some()) {
                    return Err(SpecError::Invalid {
                        field,
                        value: v.to_string(),
                        allowed: format!(
                            "bounds a free stride only: set stride_length = \"free\" (--stride free), or drop `{field}` (stride_length = {d} is fixed)"
                        ),
                    });
                }
                Stride::Fixed(d)
            }
        };
        Ok(ProblemSpec {
            meta: f.meta,
            model: f.model,
            cost: CostSpec {
                expr: f.cost,
                b1: f.b1,
                b2: f.b2,
                smoothing: f.smoothing,
                beta: f.beta,
                g: f.g,
                g_constant: f.g_constant,
                force_regularization: f.force_regularization,
                swing: SwingSpec {
                    kind: f.swing_cost,
                    foot_mass: f.swing_foot_mass,
                    coefficient: f.swing_coefficient,
                    exponent: f.swing_exponent,
                },
            },
            muscle: MuscleSpec {
                f0: f.f0,
                vmax: f.vmax,
                curvature: f.curvature,
            },
            constraints: Constraints {
                max_leg_force: f.max_leg_force,
                max_leg_length: f.max_leg_length,
                min_leg_length: f.min_leg_length,
                force_velocity: f.force_velocity,
                max_knee_moment: f.max_knee_moment,
                force_rate_max: f.force_rate_max,
                force_accel_max: f.force_accel_max,
                symmetric: f.symmetric,
                min_stance_time: f.min_stance_time,
            },
            speed: f.speed,
            stride,
            structure: f.structure,
            auto_structures: f.auto_structures,
            solver: SolverSettings {
                intervals: f.intervals,
                double_intervals: f.double_intervals,
                starts: f.starts,
                seed: f.seed,
                max_iterations: f.max_iterations,
                time_limit_s: f.time_limit_s,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_alias_reads_as_its_field() {
        let base = "speed = 1\nstride_length = 2\n";
        for &(alias, field) in ALIASES {
            assert!(
                FlatSpec::FIELDS.contains(&field) || MODEL_FIELDS.contains(&field),
                "{field}"
            );
            // the serde aliases: a config may use them
            if FlatSpec::FIELDS.contains(&field) && !["stride", "D", "V", "lmin"].contains(&alias) {
                let t: FlatSpec = toml::from_str(&format!("{base}{alias} = 0.75\n"))
                    .unwrap_or_else(|e| panic!("{alias}: {e}"));
                let v = toml::Value::try_from(&t).unwrap();
                assert_eq!(v[field].as_float(), Some(0.75), "{alias}");
            }
        }
    }

    #[test]
    fn the_solver_settings_are_fields() {
        for f in SolverSettings::FIELDS {
            assert!(FlatSpec::FIELDS.contains(&f), "{f}");
        }
    }
}
