//! The problem spec: everything that defines one gait optimisation. It is
//! read from TOML, from CLI flags or from a service request, and validated
//! field by field before anything is built from it.
//!
//! All quantities are non-dimensional (leg length, body mass and g are 1).

use crate::cost::{CostKind, CostModel};
use crate::gait::structure::Structure;
use crate::model::LegModel;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest accepted number of collocation intervals per stance phase.
pub const MAX_INTERVALS: usize = 2000;
/// Largest accepted number of starts per structure.
pub const MAX_STARTS: usize = 256;

/// Which gait structures to search.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StructureChoice {
    /// Try every structure of [`ProblemSpec::auto_structures`] and keep the cheapest.
    Auto,
    /// Only this primary structure.
    Fixed(Structure),
}

impl Serialize for StructureChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            StructureChoice::Auto => s.serialize_str("auto"),
            StructureChoice::Fixed(st) => st.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for StructureChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

impl std::str::FromStr for StructureChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.trim().eq_ignore_ascii_case("auto") {
            Ok(StructureChoice::Auto)
        } else {
            s.parse::<Structure>()
                .map(StructureChoice::Fixed)
                .map_err(|e| format!("structure `{s}`: {e} (or use `auto`)"))
        }
    }
}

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

/// One gait optimisation problem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// Preset metadata; ignored by the optimiser.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub meta: Option<CaseMeta>,
    /// Leg model. Default `telescoping`.
    #[serde(default)]
    pub model: LegModel,
    /// Cost model. Default `work`.
    #[serde(default)]
    pub cost: CostKind,
    /// Average forward speed V (non-dimensional, Froude-like), in (0, 10].
    pub speed: f64,
    /// Stride length D (leg lengths), in (0, 10]. The period is T = D/V.
    pub stride_length: f64,
    /// Maximum compressive leg force F_max (body weights), in (0, 100]. Default 3.
    #[serde(default = "defaults::max_leg_force", alias = "F_max", alias = "fmax")]
    pub max_leg_force: f64,
    /// Maximum leg length l_max (leg lengths), in [0.5, 1]. Default 1.
    #[serde(default = "defaults::max_leg_length", alias = "l_max", alias = "lmax")]
    pub max_leg_length: f64,
    /// `auto` or a primary structure such as `"s1 d s2 d"`. Default `auto`.
    #[serde(default = "defaults::structure")]
    pub structure: StructureChoice,
    /// The structures that `auto` tries. Default running, walking, skipping.
    #[serde(default = "Structure::default_search_set")]
    pub auto_structures: Vec<Structure>,
    /// Collocation intervals per single-stance phase, in [4, 2000]. Default 240.
    #[serde(default = "defaults::intervals")]
    pub intervals: usize,
    /// Collocation intervals per double-stance phase. Default max(4, intervals/4).
    #[serde(default)]
    pub double_intervals: Option<usize>,
    /// Starts per structure, in [1, 256]. Default 3 (pendular, bouncing, level).
    #[serde(default = "defaults::starts")]
    pub starts: usize,
    /// Seed for the random perturbation of starts beyond the physical ones.
    #[serde(default)]
    pub seed: u64,
    /// Smoothing ε of [P]± (supplement §2.1), in (0, 1]. Default 0.01.
    #[serde(default = "defaults::smoothing", alias = "epsilon")]
    pub smoothing: f64,
    /// Inverse efficiency of positive work b1, ≥ 0. Default 1.
    #[serde(default = "defaults::one")]
    pub b1: f64,
    /// Inverse efficiency of negative work b2, ≥ 0. Default 1.
    #[serde(default = "defaults::one")]
    pub b2: f64,
    /// Shortest allowed single-stance phase ε_t (time units), in (0, T/4). Default 0.01.
    #[serde(default = "defaults::min_stance_time")]
    pub min_stance_time: f64,
    /// Interior-point iteration limit per start. Default 3000.
    #[serde(default = "defaults::max_iterations")]
    pub max_iterations: usize,
    /// Wall-time limit per start in seconds; absent means none.
    #[serde(default)]
    pub time_limit_s: Option<f64>,
}

mod defaults {
    use super::*;
    pub fn max_leg_force() -> f64 {
        3.0
    }
    pub fn max_leg_length() -> f64 {
        1.0
    }
    pub fn structure() -> StructureChoice {
        StructureChoice::Auto
    }
    pub fn intervals() -> usize {
        240
    }
    pub fn starts() -> usize {
        3
    }
    pub fn smoothing() -> f64 {
        0.01
    }
    pub fn one() -> f64 {
        1.0
    }
    pub fn min_stance_time() -> f64 {
        0.01
    }
    pub fn max_iterations() -> usize {
        3000
    }
}

/// A field of the spec that failed validation, or a spec that failed to load.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// A field is out of its allowed range or not a number.
    #[error("invalid `{field}` = {value}: {allowed}")]
    Invalid {
        /// The field's name as in TOML.
        field: &'static str,
        /// The offending value, printed.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The config file could not be read.
    #[error("cannot read config `{path}`: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The config file is not valid TOML for a problem spec.
    #[error("config `{path}`: {message}")]
    Parse {
        /// The path given.
        path: String,
        /// The TOML parser's message (names the key and line).
        message: String,
    },
}

fn check_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<(), SpecError> {
    let ok = value.is_finite() && (if lo_open { value > lo } else { value >= lo }) && value <= hi;
    if ok {
        Ok(())
    } else {
        let open = if lo_open { "(" } else { "[" };
        Err(SpecError::Invalid {
            field,
            value: format!("{value}"),
            allowed: format!("must be a finite number in {open}{lo}, {hi}]"),
        })
    }
}

impl ProblemSpec {
    /// A spec with every default and the given speed and stride length.
    pub fn new(speed: f64, stride_length: f64) -> Self {
        ProblemSpec {
            meta: None,
            model: LegModel::default(),
            cost: CostKind::default(),
            speed,
            stride_length,
            max_leg_force: defaults::max_leg_force(),
            max_leg_length: defaults::max_leg_length(),
            structure: defaults::structure(),
            auto_structures: Structure::default_search_set(),
            intervals: defaults::intervals(),
            double_intervals: None,
            starts: defaults::starts(),
            seed: 0,
            smoothing: defaults::smoothing(),
            b1: 1.0,
            b2: 1.0,
            min_stance_time: defaults::min_stance_time(),
            max_iterations: defaults::max_iterations(),
            time_limit_s: None,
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

    /// Parse a spec from TOML text. `origin` names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, SpecError> {
        toml::from_str(text).map_err(|e| SpecError::Parse {
            path: origin.to_string(),
            message: e.to_string().trim().to_string(),
        })
    }

    /// Read and parse a TOML file (not yet validated).
    pub fn from_toml_file(path: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Stride period T = D/V.
    pub fn period(&self) -> f64 {
        self.stride_length / self.speed
    }

    /// Intervals used for a double-stance phase.
    pub fn double_stance_intervals(&self) -> usize {
        self.double_intervals
            .unwrap_or_else(|| (self.intervals / 4).max(4))
    }

    /// The structures to solve.
    pub fn structures(&self) -> Vec<Structure> {
        match &self.structure {
            StructureChoice::Auto => self.auto_structures.clone(),
            StructureChoice::Fixed(s) => vec![s.clone()],
        }
    }

    /// The cost model with its parameters.
    pub fn cost_model(&self) -> CostModel {
        match self.cost {
            CostKind::Work => CostModel::Work {
                b1: self.b1,
                b2: self.b2,
                smoothing: self.smoothing,
            },
        }
    }

    /// Check every field; the first failure names the field and its range.
    pub fn validate(&self) -> Result<(), SpecError> {
        check_range("speed", self.speed, 0.0, 10.0, true)?;
        check_range("stride_length", self.stride_length, 0.0, 10.0, true)?;
        check_range("max_leg_force", self.max_leg_force, 0.0, 100.0, true)?;
        check_range("max_leg_length", self.max_leg_length, 0.5, 1.0, false)?;
        check_range("smoothing", self.smoothing, 0.0, 1.0, true)?;
        check_range("b1", self.b1, 0.0, 1e3, false)?;
        check_range("b2", self.b2, 0.0, 1e3, false)?;
        if self.b1 + self.b2 == 0.0 {
            return Err(SpecError::Invalid {
                field: "b1",
                value: "0".into(),
                allowed: "b1 and b2 cannot both be zero (nothing to minimise)".into(),
            });
        }
        let t = self.period();
        check_range("min_stance_time", self.min_stance_time, 0.0, t / 4.0, true)?;
        if !(4..=MAX_INTERVALS).contains(&self.intervals) {
            return Err(SpecError::Invalid {
                field: "intervals",
                value: self.intervals.to_string(),
                allowed: format!("must be an integer in [4, {MAX_INTERVALS}]"),
            });
        }
        if let Some(d) = self.double_intervals {
            if !(2..=MAX_INTERVALS).contains(&d) {
                return Err(SpecError::Invalid {
                    field: "double_intervals",
                    value: d.to_string(),
                    allowed: format!("must be an integer in [2, {MAX_INTERVALS}]"),
                });
            }
        }
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return Err(SpecError::Invalid {
                field: "starts",
                value: self.starts.to_string(),
                allowed: format!("must be an integer in [1, {MAX_STARTS}]"),
            });
        }
        if self.max_iterations == 0 {
            return Err(SpecError::Invalid {
                field: "max_iterations",
                value: "0".into(),
                allowed: "must be at least 1".into(),
            });
        }
        if let Some(tl) = self.time_limit_s {
            check_range("time_limit_s", tl, 0.0, 1e6, true)?;
        }
        if matches!(self.structure, StructureChoice::Auto) && self.auto_structures.is_empty() {
            return Err(SpecError::Invalid {
                field: "auto_structures",
                value: "[]".into(),
                allowed: "`auto` needs at least one structure to try".into(),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_fields_are_named() {
        ProblemSpec::default_case().validate().unwrap();
        let mut s = ProblemSpec::new(-1.0, 1.0);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("(0, 10]"), "{e}");
        s.speed = 0.5;
        s.stride_length = f64::NAN;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stride_length"));
        s.stride_length = 1.0;
        s.max_leg_force = 0.0;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("max_leg_force"));
        s.max_leg_force = 3.0;
        s.intervals = MAX_INTERVALS + 1;
        assert!(s.validate().unwrap_err().to_string().contains("intervals"));
    }

    #[test]
    fn toml_round_trip_and_unknown_model_is_a_clear_error() {
        let s = ProblemSpec::default_case();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(ProblemSpec::from_toml_str(&text, "x").unwrap(), s);
        let e = ProblemSpec::from_toml_str("model = \"wheel\"\nspeed = 1\nstride_length = 2", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("wheel") && e.contains("telescoping"), "{e}");
        let e =
            ProblemSpec::from_toml_str("speed = 1\nstride_length = 2\nstructure = \"s1 q\"", "x")
                .unwrap_err()
                .to_string();
        assert!(e.contains("unknown phase"), "{e}");
    }
}
