//! The problem spec: everything that defines one gait optimisation. It is
//! read from TOML, from CLI flags or from a service request, and validated
//! field by field before anything is built from it.
//!
//! All quantities are non-dimensional (leg length, body mass and g are 1).

use crate::cost::{CostExpr, CostModel, CostTerm, GFunction, MinettiAlexander, TermKind};
use crate::gait::structure::Structure;
use crate::model::{ModelKind, ModelSpec};
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

/// Largest accepted problem-spec text (a config file or a TOML string), in
/// bytes: 1 MiB. A spec is a few hundred bytes; the cap keeps `--config
/// /dev/zero` (or a huge request) from being read without limit.
pub const MAX_SPEC_BYTES: usize = 1 << 20;
/// Largest weight of a cost term, and largest |coefficient| of g(v).
pub const MAX_COST_WEIGHT: f64 = 1e3;
/// Most terms in a cost expression.
pub const MAX_COST_TERMS: usize = 16;
/// Most coefficients of a polynomial g(v) (degree ≤ 8).
pub const MAX_G_COEFFICIENTS: usize = 9;
/// Most distinct structures `auto` tries: the six primary structures.
pub const MAX_AUTO_STRUCTURES: usize = 6;
/// Solver settings: changing them keeps a preset's `[meta]` (the preset's
/// problem is still what is solved, at another resolution or effort). Any
/// other field changed drops it.
pub const SOLVER_SETTINGS: [&str; 6] = [
    "intervals",
    "double_intervals",
    "starts",
    "seed",
    "max_iterations",
    "time_limit_s",
];
/// Every field name a [`SpecError::Invalid`] may name.
pub const FIELD_NAMES: &[&str] = &[
    "meta",
    "model",
    "model.kind",
    "model.stiffness",
    "model.knee_regularization",
    "cost",
    "speed",
    "stride_length",
    "stride_length_min",
    "stride_length_max",
    "max_leg_force",
    "max_leg_length",
    "structure",
    "auto_structures",
    "intervals",
    "double_intervals",
    "starts",
    "seed",
    "smoothing",
    "b1",
    "b2",
    "beta",
    "g",
    "g_constant",
    "f0",
    "vmax",
    "curvature",
    "force_velocity",
    "max_knee_moment",
    "min_leg_length",
    "force_rate_max",
    "force_accel_max",
    "force_regularization",
    "symmetric",
    "min_stance_time",
    "max_iterations",
    "time_limit_s",
    "threads",
    "config",
    "linger",
];

/// Largest accepted number of collocation intervals per stance phase.
pub const MAX_INTERVALS: usize = 2000;
/// Force-rate bound of the springy models when none is given (the paper's 20).
pub const DEFAULT_SPRINGY_FORCE_RATE_MAX: f64 = 20.0;

/// Force–velocity relation of the muscle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceVelocityKind {
    /// F_m ≤ F0 (1 − v_m / v_max).
    Linear,
    /// F_m ≤ F0 φ(v_m / v_max) (Alexander–Minetti).
    MinettiAlexander,
}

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

/// Default lower bound of a free stride length (leg lengths).
pub const DEFAULT_STRIDE_LENGTH_MIN: f64 = 0.2;
/// Default upper bound of a free stride length (leg lengths).
pub const DEFAULT_STRIDE_LENGTH_MAX: f64 = 4.0;

/// Longest stride period T = D/V a spec may ask for (dimensionless time,
/// units of sqrt(l/g): about 320 s for a 1 m leg). Slower than this is not
/// a gait the transcription can resolve, and a speed near zero would make
/// T overflow to infinity.
pub const MAX_PERIOD: f64 = 1e3;

/// Bits of the NaN that stands for `stride_length = "free"` between the
/// field's deserialiser and [`ProblemSpec`]'s (never stored in a spec: a
/// free spec has [`ProblemSpec::free_stride`] set and a finite initial D).
const FREE_STRIDE_BITS: u64 = 0x7ff8_0000_0000_f4ee;

/// One gait optimisation problem.
///
/// (De)serialised through the derived code (`remote = "Self"`) plus one
/// step: `stride_length = "free"` sets [`ProblemSpec::free_stride`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ProblemSpec {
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
    /// Stride length D (leg lengths), in (0, 10]. The period is T = D/V.
    /// In TOML also `"free"` ([`ProblemSpec::free_stride`]): D is then a
    /// decision variable in [`ProblemSpec::stride_length_min`],
    /// [`ProblemSpec::stride_length_max`], and this field holds the initial
    /// D ([`ProblemSpec::initial_stride_length`]).
    #[serde(
        deserialize_with = "de::stride_length",
        serialize_with = "de::ser_stride_length"
    )]
    pub stride_length: f64,
    /// With a free stride: D is optimised at the given speed (so the period
    /// T = D/V is free too) and the objective is the cost per distance, the
    /// cost of transport. Written `stride_length = "free"` in TOML and
    /// `--stride free` on the command line.
    #[serde(skip)]
    pub free_stride: bool,
    /// Lower bound of a free stride length (leg lengths), in (0, 10].
    /// Default 0.2. Only with `stride_length = "free"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stride_length_min: Option<f64>,
    /// Upper bound of a free stride length (leg lengths), in (0, 10].
    /// Default 4. Only with `stride_length = "free"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stride_length_max: Option<f64>,
    /// Maximum compressive leg force F_max (body weights), in (0, 100]. Default 3.
    #[serde(default = "defaults::max_leg_force", alias = "F_max", alias = "fmax")]
    pub max_leg_force: f64,
    /// Maximum leg length l_max (leg lengths), in [0.5, 1]. Default 1.
    #[serde(default = "defaults::max_leg_length", alias = "l_max", alias = "lmax")]
    pub max_leg_length: f64,
    /// `auto` or a primary structure such as `"s1 d s2 d"`. Default `auto`.
    #[serde(default = "defaults::structure")]
    pub structure: StructureChoice,
    /// The structures that `auto` tries, at most six distinct ones (read
    /// de-duplicated). Default running, walking, skipping.
    #[serde(
        default = "Structure::default_search_set",
        deserialize_with = "de::structures"
    )]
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
    /// Exponent β of the force-power cost ∫ F_m^β, in [1, 4]. Default 2.
    #[serde(default = "defaults::beta")]
    pub beta: f64,
    /// g(v) of the generalized cost: `v^2`, `(v-c)^2`, a polynomial such as
    /// `0.5 + v^2` (or its coefficient list), or `minetti-alexander`. Default `v^2`.
    #[serde(default, deserialize_with = "de::g", serialize_with = "de::ser_g")]
    pub g: GFunction,
    /// Constant added to g of the generalized and Minetti–Alexander costs
    /// (a linear force cost). Default 0.
    #[serde(default)]
    pub g_constant: f64,
    /// Muscle isometric force F0 (force–velocity bounds and C_AM).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f0: Option<f64>,
    /// Muscle maximum shortening velocity v_max (force–velocity bounds and C_AM).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vmax: Option<f64>,
    /// Hill curvature G of the Minetti–Alexander muscle, in (0, 20]. Default 4.
    #[serde(default = "defaults::curvature")]
    pub curvature: f64,
    /// Force–velocity bound on the muscle: `linear` (F_m ≤ F0 (1 − v_m/v_max);
    /// for a kneed leg this is eq. 8.1 on the knee moment) or
    /// `minetti-alexander` (F_m ≤ F0 φ(v_m/v_max)). The Minetti–Alexander cost
    /// always applies its own bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_velocity: Option<ForceVelocityKind>,
    /// Bound on the knee moment |M| (kneed models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_knee_moment: Option<f64>,
    /// Minimum leg length l_min during stance (springy optima drift to deep
    /// crouches without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_leg_length: Option<f64>,
    /// Force-rate bound |Ḟ| ≤ r (body weights per time unit); forces then start
    /// and end every stance at 0. Springy models always have one (default 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_rate_max: Option<f64>,
    /// Second-derivative bound |F̈| ≤ q; forces then start and end every
    /// stance at 0 with zero slope outside it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_accel_max: Option<f64>,
    /// ρ of the control smoothing ρ Σ (u_{i+1} − 2u_i + u_{i−1})² that removes
    /// trapezoidal collocation's alternating-force null space (u = F, or Ḟ for
    /// springy legs), in [0, 1e-2]. Reported apart from the cost. Default 1e-6.
    #[serde(default = "defaults::force_regularization")]
    pub force_regularization: f64,
    /// Impose left–right symmetry: stance 2 is stance 1 shifted by half a
    /// stride (only for the symmetric structures `s1 f s2 f`, `s1 d s2 d`).
    #[serde(default)]
    pub symmetric: bool,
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

impl Serialize for ProblemSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.free_stride {
            let mut marked = self.clone();
            marked.stride_length = f64::from_bits(FREE_STRIDE_BITS);
            ProblemSpec::serialize(&marked, s)
        } else {
            ProblemSpec::serialize(self, s)
        }
    }
}

impl<'de> Deserialize<'de> for ProblemSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut spec = ProblemSpec::deserialize(d)?;
        if spec.stride_length.to_bits() == FREE_STRIDE_BITS {
            spec.free_stride = true;
            spec.stride_length = spec.initial_stride_length();
        }
        Ok(spec)
    }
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
    pub fn beta() -> f64 {
        2.0
    }
    pub fn force_regularization() -> f64 {
        1e-6
    }
    pub fn curvature() -> f64 {
        4.0
    }
}

/// Deserialisers of the fields whose errors would otherwise be serde's
/// generic "data did not match any variant of untagged enum".
mod de {
    use super::*;
    use serde::de::{Error, MapAccess, SeqAccess, Visitor};
    use std::fmt;

    const MODEL_NAMES: &str = "telescoping, kneed, springy-telescoping, springy-kneed";
    const MODEL_KEYS: &str = "kind, stiffness, knee_regularization";

    /// `model = "kneed"` or `model = { kind = "…", stiffness = …, knee_regularization = … }`.
    pub fn model<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ModelSpec, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ModelSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "`model`: a model name ({MODEL_NAMES}) or a table with keys {MODEL_KEYS}"
                )
            }
            fn visit_str<E: Error>(self, s: &str) -> Result<ModelSpec, E> {
                kind(s).map(|kind| ModelSpec {
                    kind,
                    ..ModelSpec::default()
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<ModelSpec, A::Error> {
                let mut out = ModelSpec::default();
                let mut has_kind = false;
                while let Some(key) = m.next_key::<String>()? {
                    let dup = || A::Error::custom(format!("`model.{key}` is given twice"));
                    match key.as_str() {
                        "kind" => {
                            if has_kind {
                                return Err(dup());
                            }
                            let s: String = m.next_value().map_err(|e| {
                                A::Error::custom(format!("`model.kind`: {e}; expected one of: {MODEL_NAMES}"))
                            })?;
                            out.kind = kind(&s)?;
                            has_kind = true;
                        }
                        "stiffness" | "knee_regularization" => {
                            let v: f64 = m.next_value().map_err(|e| {
                                A::Error::custom(format!("`model.{key}`: {e}"))
                            })?;
                            let slot = if key == "stiffness" {
                                &mut out.stiffness
                            } else {
                                &mut out.knee_regularization
                            };
                            if slot.replace(v).is_some() {
                                return Err(dup());
                            }
                        }
                        other => {
                            return Err(A::Error::custom(format!(
                                "unknown key `model.{}` in the `model` table; allowed keys: {MODEL_KEYS}",
                                clip(other)
                            )))
                        }
                    }
                }
                if !has_kind {
                    return Err(A::Error::custom(format!(
                        "the `model` table needs `kind` (one of: {MODEL_NAMES})"
                    )));
                }
                Ok(out)
            }
        }
        d.deserialize_any(V)
    }

    fn kind<E: Error>(s: &str) -> Result<ModelKind, E> {
        ModelKind::parse(s).ok_or_else(|| {
            E::custom(format!(
                "unknown model `{}`, expected one of: {MODEL_NAMES}",
                clip(s)
            ))
        })
    }

    /// `g = "v^2"` or `g = [0, 0, 1]`.
    pub fn g<'de, D: serde::Deserializer<'de>>(d: D) -> Result<GFunction, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = GFunction;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "`g`: a function of v such as \"v^2\", \"(v-0.5)^2\", \"0.1 + v^2\", \
                     \"minetti-alexander\", or a list of polynomial coefficients",
                )
            }
            fn visit_str<E: Error>(self, s: &str) -> Result<GFunction, E> {
                s.parse()
                    .map_err(|e: String| E::custom(format!("`g`: {}", clip(&e))))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut q: A) -> Result<GFunction, A::Error> {
                let mut c = Vec::new();
                while let Some(v) = q
                    .next_element::<f64>()
                    .map_err(|e| A::Error::custom(format!("`g` coefficient: {e}")))?
                {
                    if c.len() == MAX_G_COEFFICIENTS {
                        return Err(A::Error::custom(format!(
                            "`g`: at most {MAX_G_COEFFICIENTS} coefficients (degree ≤ 8)"
                        )));
                    }
                    c.push(v);
                }
                // trailing zeros are no coefficients (as in the text form)
                while c.len() > 1 && c.last() == Some(&0.0) {
                    c.pop();
                }
                Ok(GFunction::Polynomial(c))
            }
        }
        d.deserialize_any(V)
    }

    /// `g` as its text form when that reads back exactly, else as the list
    /// of coefficients (the text form of e.g. `[1, -1e-300]` does not re-parse).
    pub fn ser_g<S: serde::Serializer>(g: &GFunction, s: S) -> Result<S::Ok, S::Error> {
        match g {
            GFunction::Polynomial(c) if text_form_differs(g, c) => c.serialize(s),
            _ => g.serialize(s),
        }
    }

    fn text_form_differs(g: &GFunction, c: &[f64]) -> bool {
        let mut c = c.to_vec();
        while c.len() > 1 && c.last() == Some(&0.0) {
            c.pop();
        }
        match g.to_string().parse::<GFunction>() {
            Ok(GFunction::Polynomial(mut back)) => {
                while back.len() > 1 && back.last() == Some(&0.0) {
                    back.pop();
                }
                back != c
            }
            _ => true,
        }
    }

    /// `auto_structures = ["s1 f s2 f", …]`, de-duplicated (first occurrence
    /// kept) and capped at [`MAX_AUTO_STRUCTURES`] distinct entries.
    pub fn structures<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Structure>, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Vec<Structure>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`auto_structures`: a list of structures such as [\"s1 f s2 f\", \"s1 d s2 d\"]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut q: A) -> Result<Vec<Structure>, A::Error> {
                let mut out: Vec<Structure> = Vec::new();
                while let Some(s) = q
                    .next_element::<String>()
                    .map_err(|e| A::Error::custom(format!("`auto_structures`: {e}")))?
                {
                    let st: Structure = s.parse().map_err(|e| {
                        A::Error::custom(format!("`auto_structures`: `{}`: {e}", clip(&s)))
                    })?;
                    if !out.contains(&st) {
                        if out.len() == MAX_AUTO_STRUCTURES {
                            return Err(A::Error::custom(format!(
                                "`auto_structures`: at most {MAX_AUTO_STRUCTURES} distinct structures (the primary ones: {})",
                                primary_list()
                            )));
                        }
                        out.push(st);
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V)
    }

    /// `stride_length = 1.4` or `stride_length = "free"` (then the NaN of
    /// [`FREE_STRIDE_BITS`], which [`ProblemSpec`]'s deserialiser turns
    /// into [`ProblemSpec::free_stride`]).
    pub fn stride_length<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = f64;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`stride_length`: a number (leg lengths) or \"free\"")
            }
            fn visit_f64<E: Error>(self, v: f64) -> Result<f64, E> {
                // a NaN read from input stays an invalid number, never "free"
                Ok(if v.to_bits() == FREE_STRIDE_BITS {
                    f64::NAN
                } else {
                    v
                })
            }
            fn visit_i64<E: Error>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E: Error>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_str<E: Error>(self, s: &str) -> Result<f64, E> {
                if s == "free" {
                    Ok(f64::from_bits(FREE_STRIDE_BITS))
                } else {
                    Err(E::custom(format!(
                        "`stride_length`: `{}` is neither a number (leg lengths) nor \"free\"",
                        clip(s)
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }

    /// `stride_length` as a number, or `"free"` for the free-stride marker.
    pub fn ser_stride_length<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.to_bits() == FREE_STRIDE_BITS {
            s.serialize_str("free")
        } else {
            s.serialize_f64(*v)
        }
    }

    /// At most 80 characters of `s`, for error messages that echo input.
    pub fn clip(s: &str) -> String {
        if s.chars().count() <= 80 {
            s.to_string()
        } else {
            let head: String = s.chars().take(80).collect();
            format!("{head}…")
        }
    }
}

/// A parser message with every line clipped to 160 characters and at most
/// 20 lines (its excerpt quotes the input line, which may be huge).
fn short_message(m: &str) -> String {
    let mut out: Vec<String> = m
        .trim()
        .lines()
        .take(20)
        .map(|l| {
            if l.chars().count() > 160 {
                let head: String = l.chars().take(160).collect();
                format!("{head}…")
            } else {
                l.to_string()
            }
        })
        .collect();
    if m.trim().lines().count() > 20 {
        out.push("…".into());
    }
    out.join("\n")
}

fn primary_list() -> String {
    Structure::all_primary()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(", ")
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
    /// The config text is larger than [`MAX_SPEC_BYTES`].
    #[error(
        "config `{path}`: larger than {limit} bytes (1 MiB); a problem spec is a small TOML file"
    )]
    TooLarge {
        /// The path given.
        path: String,
        /// The cap in bytes.
        limit: usize,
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
            model: ModelSpec::default(),
            cost: CostExpr::default(),
            speed,
            stride_length,
            free_stride: false,
            stride_length_min: None,
            stride_length_max: None,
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
            beta: 2.0,
            g: GFunction::default(),
            g_constant: 0.0,
            f0: None,
            vmax: None,
            curvature: 4.0,
            force_velocity: None,
            max_knee_moment: None,
            min_leg_length: None,
            force_rate_max: None,
            force_accel_max: None,
            force_regularization: defaults::force_regularization(),
            symmetric: false,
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

    /// Parse a spec from TOML text (at most [`MAX_SPEC_BYTES`]). `origin`
    /// names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, SpecError> {
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooLarge {
                path: origin.to_string(),
                limit: MAX_SPEC_BYTES,
            });
        }
        toml::from_str(text).map_err(|e| SpecError::Parse {
            path: origin.to_string(),
            message: short_message(&e.to_string()),
        })
    }

    /// Read and parse a TOML file (not yet validated). At most
    /// [`MAX_SPEC_BYTES`] are read, whatever the file is (`/dev/zero` too).
    pub fn from_toml_file(path: &Path) -> Result<Self, SpecError> {
        let shown = path.display().to_string();
        let io = |e| SpecError::Io {
            path: shown.clone(),
            source: e,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(MAX_SPEC_BYTES as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooLarge {
                path: shown,
                limit: MAX_SPEC_BYTES,
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| SpecError::Parse {
            path: shown.clone(),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_toml_str(&text, &shown)
    }

    /// Stride period T = D/V (with a free stride, of the initial D).
    pub fn period(&self) -> f64 {
        self.stride_length / self.speed
    }

    /// Make the stride free in [min, max] (`None`: the defaults) and set
    /// the initial D ([`ProblemSpec::initial_stride_length`]).
    pub fn set_free_stride(&mut self, min: Option<f64>, max: Option<f64>) {
        self.free_stride = true;
        self.stride_length_min = min;
        self.stride_length_max = max;
        self.stride_length = self.initial_stride_length();
    }

    /// The bounds [D_min, D_max] of a free stride, defaults filled in
    /// (0.2 and 4 leg lengths).
    pub fn stride_length_bounds(&self) -> (f64, f64) {
        (
            self.stride_length_min.unwrap_or(DEFAULT_STRIDE_LENGTH_MIN),
            self.stride_length_max.unwrap_or(DEFAULT_STRIDE_LENGTH_MAX),
        )
    }

    /// The D a free-stride solve starts from: the human preferred stride
    /// D = 2.5 V^0.6 (Alexander; physics notes) clipped to the bounds,
    /// kept 5 % of the range inside them so the start is interior. With a
    /// fixed stride, `stride_length`.
    pub fn initial_stride_length(&self) -> f64 {
        if !self.free_stride {
            return self.stride_length;
        }
        let (lo, hi) = self.stride_length_bounds();
        let d = 2.5 * self.speed.max(0.0).powf(0.6);
        let margin = 0.05 * (hi - lo).abs();
        if d.is_finite() && lo.is_finite() && hi.is_finite() && lo < hi {
            d.clamp(lo + margin, hi - margin)
        } else {
            d
        }
    }

    /// Intervals used for a double-stance phase.
    pub fn double_stance_intervals(&self) -> usize {
        self.double_intervals
            .unwrap_or_else(|| (self.intervals / 4).max(4))
    }

    /// The structures to solve: the fixed one, or the distinct
    /// `auto_structures` (with `symmetric`, only those it applies to).
    pub fn structures(&self) -> Vec<Structure> {
        match &self.structure {
            // with imposed symmetry, `auto` tries only the symmetric-capable structures
            StructureChoice::Auto => {
                let mut out: Vec<Structure> = Vec::new();
                for s in &self.auto_structures {
                    if (!self.symmetric || s.half_stride_swap().is_some()) && !out.contains(s) {
                        out.push(s.clone());
                    }
                }
                out
            }
            StructureChoice::Fixed(s) => vec![s.clone()],
        }
    }

    /// Whether `other` poses the same problem, solver settings
    /// ([`SOLVER_SETTINGS`]) and `meta` aside.
    pub fn same_problem(&self, other: &ProblemSpec) -> bool {
        let strip = |s: &ProblemSpec| {
            let mut s = s.clone();
            let d = ProblemSpec::new(s.speed, s.stride_length);
            s.meta = None;
            s.intervals = d.intervals;
            s.double_intervals = d.double_intervals;
            s.starts = d.starts;
            s.seed = d.seed;
            s.max_iterations = d.max_iterations;
            s.time_limit_s = d.time_limit_s;
            s
        };
        strip(self) == strip(other)
    }

    /// Fields that have no effect on this problem, with the reason.
    pub fn inert_fields(&self) -> Vec<(&'static str, String)> {
        let mut out: Vec<(&'static str, String)> = Vec::new();
        let cost = self.cost.to_string();
        let uses_ma_g =
            self.cost.uses(TermKind::Generalized) && self.g == GFunction::MinettiAlexander;
        let uses_muscle = self.force_velocity.is_some()
            || self.cost.uses(TermKind::MinettiAlexander)
            || uses_ma_g;
        if !self.cost.uses(TermKind::ForcePower) {
            out.push((
                "beta",
                format!("only the force-power cost uses it (cost = `{cost}`)"),
            ));
        }
        if !self.cost.uses(TermKind::Generalized) {
            out.push((
                "g",
                format!("only the generalized cost uses it (cost = `{cost}`)"),
            ));
        }
        if !self.cost.uses(TermKind::Generalized) && !self.cost.uses(TermKind::MinettiAlexander) {
            out.push((
                "g_constant",
                format!(
                    "only the generalized and minetti-alexander costs use it (cost = `{cost}`)"
                ),
            ));
        }
        if !self.cost.uses(TermKind::Work) {
            for f in ["b1", "b2", "smoothing"] {
                out.push((f, format!("only the work cost uses it (cost = `{cost}`)")));
            }
        }
        if !uses_muscle {
            for f in ["f0", "vmax", "curvature"] {
                out.push((
                    f,
                    "only a force–velocity bound or the Minetti–Alexander cost uses it".to_string(),
                ));
            }
        }
        if matches!(self.structure, StructureChoice::Fixed(_)) {
            out.push((
                "auto_structures",
                format!("`structure` is fixed to `{}`", self.structure_name()),
            ));
        }
        let structures = self.structures();
        if !structures.is_empty()
            && !structures.iter().any(|s| {
                s.phases()
                    .contains(&crate::gait::structure::PhaseKind::Double)
            })
        {
            out.push((
                "double_intervals",
                "no structure to solve has a double stance".to_string(),
            ));
        }
        out
    }

    fn structure_name(&self) -> String {
        match &self.structure {
            StructureChoice::Auto => "auto".into(),
            StructureChoice::Fixed(s) => s.to_string(),
        }
    }

    /// Non-fatal notes on a valid spec, each naming a field: fields set to a
    /// non-default value that have no effect, and the structures `auto`
    /// skips under `symmetric`. `explicit` names fields given explicitly
    /// (e.g. as CLI flags), which are reported even at their default value.
    pub fn warnings(&self, explicit: &[&str]) -> Vec<String> {
        let d = ProblemSpec::new(self.speed, self.stride_length);
        let non_default = |f: &str| match f {
            "beta" => self.beta != d.beta,
            "g" => self.g != d.g,
            "g_constant" => self.g_constant != d.g_constant,
            "b1" => self.b1 != d.b1,
            "b2" => self.b2 != d.b2,
            "smoothing" => self.smoothing != d.smoothing,
            "f0" => self.f0.is_some(),
            "vmax" => self.vmax.is_some(),
            "curvature" => self.curvature != d.curvature,
            "auto_structures" => self.auto_structures != d.auto_structures,
            "double_intervals" => self.double_intervals.is_some(),
            _ => false,
        };
        let mut out: Vec<String> = self
            .inert_fields()
            .into_iter()
            .filter(|(f, _)| explicit.contains(f) || non_default(f))
            .map(|(f, why)| format!("`{f}` has no effect: {why}"))
            .collect();
        if self.symmetric && matches!(self.structure, StructureChoice::Auto) {
            let skipped: Vec<String> = self
                .auto_structures
                .iter()
                .filter(|s| s.half_stride_swap().is_none())
                .map(|s| s.to_string())
                .collect();
            if !skipped.is_empty() {
                out.push(format!(
                    "`symmetric` applies only to s1 f s2 f and s1 d s2 d: `auto` skips {}",
                    skipped.join(", ")
                ));
            }
        }
        out
    }

    /// The Minetti–Alexander muscle, if F0 and v_max are set.
    pub fn muscle(&self) -> Option<MinettiAlexander> {
        match (self.f0, self.vmax) {
            (Some(f0), Some(vmax)) => Some(MinettiAlexander::new(f0, vmax, self.curvature)),
            _ => None,
        }
    }

    /// The cost model with its parameters (call after [`ProblemSpec::validate`]).
    pub fn cost_model(&self) -> CostModel {
        let muscle = self
            .muscle()
            .unwrap_or_else(|| MinettiAlexander::new(1.0, 1.0, 4.0));
        let terms = self
            .cost
            .terms
            .iter()
            .map(|&(w, kind)| {
                let term = match kind {
                    TermKind::Work => CostTerm::Work {
                        b1: self.b1,
                        b2: self.b2,
                        smoothing: self.smoothing,
                    },
                    TermKind::Generalized => match &self.g {
                        GFunction::Polynomial(c) => CostTerm::Polynomial {
                            coeffs: c.clone(),
                            constant: self.g_constant,
                        },
                        GFunction::MinettiAlexander => CostTerm::MinettiAlexander {
                            muscle,
                            constant: self.g_constant,
                        },
                    },
                    TermKind::MinettiAlexander => CostTerm::MinettiAlexander {
                        muscle,
                        constant: self.g_constant,
                    },
                    TermKind::ForcePower => CostTerm::ForcePower { beta: self.beta },
                };
                (w, term)
            })
            .collect();
        CostModel { terms }
    }

    /// The force–velocity bounds in force (linear: F0, v_max) and the
    /// Minetti–Alexander capacity, as they apply (the C_AM cost implies its own).
    pub fn force_velocity_bounds(&self) -> (Option<(f64, f64)>, Option<MinettiAlexander>) {
        let linear = match (self.force_velocity, self.f0, self.vmax) {
            (Some(ForceVelocityKind::Linear), Some(f0), Some(v)) => Some((f0, v)),
            _ => None,
        };
        let uses_ma_cost = self.cost.uses(TermKind::MinettiAlexander)
            || (self.cost.uses(TermKind::Generalized) && self.g == GFunction::MinettiAlexander);
        let ma = if self.force_velocity == Some(ForceVelocityKind::MinettiAlexander) || uses_ma_cost
        {
            self.muscle()
        } else {
            None
        };
        (linear, ma)
    }

    /// The force-rate bound in effect: the spec's, or 20 for springy models.
    pub fn effective_force_rate_max(&self) -> Option<f64> {
        match self.model.kind {
            ModelKind::SpringyTelescoping | ModelKind::SpringyKneed => Some(
                self.force_rate_max
                    .unwrap_or(DEFAULT_SPRINGY_FORCE_RATE_MAX),
            ),
            _ => self.force_rate_max,
        }
    }

    /// The bounds of a free stride: each in (0, 10], min below max; and
    /// none without a free stride (they would be ignored).
    fn validate_stride_bounds(&self) -> Result<(), SpecError> {
        let fields = [
            ("stride_length_min", self.stride_length_min),
            ("stride_length_max", self.stride_length_max),
        ];
        if !self.free_stride {
            if let Some((field, Some(v))) = fields.iter().find(|(_, v)| v.is_some()) {
                return Err(SpecError::Invalid {
                    field,
                    value: v.to_string(),
                    allowed: format!(
                        "bounds a free stride only: set stride_length = \"free\" (--stride free), or drop `{field}` (stride_length = {} is fixed)",
                        self.stride_length
                    ),
                });
            }
            return Ok(());
        }
        for (field, v) in fields {
            if let Some(v) = v {
                check_range(field, v, 0.0, 10.0, true)?;
            }
        }
        let (lo, hi) = self.stride_length_bounds();
        if lo >= hi {
            let (field, value) = if self.stride_length_min.is_some() {
                ("stride_length_min", lo)
            } else {
                ("stride_length_max", hi)
            };
            return Err(SpecError::Invalid {
                field,
                value: value.to_string(),
                allowed: format!(
                    "stride_length_min = {lo} must be below stride_length_max = {hi} (for one stride length, give stride_length = D instead of \"free\")"
                ),
            });
        }
        if self.symmetric {
            return Err(SpecError::Invalid {
                field: "symmetric",
                value: "true with stride_length = \"free\"".into(),
                allowed: "imposed symmetry is not implemented for a free stride length; drop `symmetric` or fix stride_length".into(),
            });
        }
        Ok(())
    }

    /// Check every field; the first failure names the field and its range.
    pub fn validate(&self) -> Result<(), SpecError> {
        let invalid = |field: &'static str, value: String, allowed: String| {
            Err(SpecError::Invalid {
                field,
                value,
                allowed,
            })
        };
        check_range("speed", self.speed, 0.0, 10.0, true)?;
        check_range("stride_length", self.stride_length, 0.0, 10.0, true)?;
        self.validate_stride_bounds()?;
        // the longest stride allowed sets the longest period
        let longest = if self.free_stride {
            self.stride_length_bounds().1
        } else {
            self.stride_length
        };
        let period = longest / self.speed;
        if !period.is_finite() || period > MAX_PERIOD {
            return invalid(
                "speed",
                self.speed.to_string(),
                format!(
                    "is too slow: the period T = {} / speed must be at most {MAX_PERIOD} (dimensionless), i.e. speed ≥ {:.3e}",
                    if self.free_stride { "stride_length_max" } else { "stride_length" },
                    longest / MAX_PERIOD
                ),
            );
        }
        let cost = de::clip(&self.cost.to_string());
        if self.cost.terms.is_empty() || self.cost.terms.len() > MAX_COST_TERMS {
            return invalid(
                "cost",
                cost,
                format!("must have 1 to {MAX_COST_TERMS} terms"),
            );
        }
        for &(w, kind) in &self.cost.terms {
            if !(w.is_finite() && (0.0..=MAX_COST_WEIGHT).contains(&w)) {
                return invalid(
                    "cost",
                    format!("{w:e}*{}", kind.name()),
                    format!("every weight must be a finite number in [0, {MAX_COST_WEIGHT}]"),
                );
            }
        }
        if self.cost.terms.iter().all(|&(w, _)| w == 0.0) {
            return invalid("cost", cost, "needs a positive weight".into());
        }
        check_range("max_leg_force", self.max_leg_force, 0.0, 100.0, true)?;
        check_range("max_leg_length", self.max_leg_length, 0.5, 1.0, false)?;
        check_range("smoothing", self.smoothing, 0.0, 1.0, true)?;
        check_range("b1", self.b1, 0.0, 1e3, false)?;
        check_range("b2", self.b2, 0.0, 1e3, false)?;
        if self.b1 + self.b2 == 0.0 {
            return invalid(
                "b1",
                "0".into(),
                "b1 and b2 cannot both be zero (nothing to minimise)".into(),
            );
        }
        check_range("min_stance_time", self.min_stance_time, 0.0, 1e3, true)?;
        if self.free_stride {
            // the shortest stride allowed must leave room for both single stances
            let (lo, _) = self.stride_length_bounds();
            let t = lo / self.speed;
            if self.min_stance_time >= t / 4.0 {
                let need = 4.0 * self.min_stance_time * self.speed;
                return invalid(
                    if self.stride_length_min.is_some() {
                        "stride_length_min"
                    } else {
                        "min_stance_time"
                    },
                    self.stride_length_min.unwrap_or(lo).to_string(),
                    format!(
                        "the shortest free stride is too short for the stance-time bound: stride_length_min / speed = {t:.4} must exceed 4 × min_stance_time = {:.4}, i.e. stride_length_min > {need:.4} at speed {} (or lower min_stance_time)",
                        4.0 * self.min_stance_time,
                        self.speed
                    ),
                );
            }
        }
        let t = self.period();
        if !self.free_stride && self.min_stance_time >= t / 4.0 {
            // the two single stances need ≥ ε_t each, with room to spare:
            // T > 4 ε_t; say which one the user most likely got wrong
            let need = 4.0 * self.min_stance_time * self.speed;
            let why = format!(
                "the stride is too short for the stance-time bound: the period T = stride_length / speed = {t:.4} must exceed 4 × min_stance_time = {:.4}, i.e. stride_length > {need:.4} at speed {}",
                4.0 * self.min_stance_time,
                self.speed
            );
            return if self.min_stance_time == defaults::min_stance_time() {
                invalid("stride_length", self.stride_length.to_string(), why)
            } else {
                invalid(
                    "min_stance_time",
                    self.min_stance_time.to_string(),
                    format!(
                        "{why} (or lower min_stance_time below T/4 = {:.4})",
                        t / 4.0
                    ),
                )
            };
        }
        if !(4..=MAX_INTERVALS).contains(&self.intervals) {
            return invalid(
                "intervals",
                self.intervals.to_string(),
                format!("must be an integer in [4, {MAX_INTERVALS}]"),
            );
        }
        if let Some(d) = self.double_intervals {
            if !(2..=MAX_INTERVALS).contains(&d) {
                return invalid(
                    "double_intervals",
                    d.to_string(),
                    format!("must be an integer in [2, {MAX_INTERVALS}]"),
                );
            }
        }
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return invalid(
                "starts",
                self.starts.to_string(),
                format!("must be an integer in [1, {MAX_STARTS}]"),
            );
        }
        if self.max_iterations == 0 || self.max_iterations > 1_000_000 {
            return invalid(
                "max_iterations",
                self.max_iterations.to_string(),
                "must be an integer in [1, 1000000]".into(),
            );
        }
        if let Some(tl) = self.time_limit_s {
            check_range("time_limit_s", tl, 0.0, 1e6, true)?;
        }
        check_range("beta", self.beta, 1.0, 4.0, false)?;
        check_range(
            "force_regularization",
            self.force_regularization,
            0.0,
            1e-2,
            false,
        )?;
        check_range("g_constant", self.g_constant, -1e3, 1e3, false)?;
        check_range("curvature", self.curvature, 0.0, 20.0, true)?;
        if let GFunction::Polynomial(c) = &self.g {
            if c.is_empty()
                || c.len() > MAX_G_COEFFICIENTS
                || c.iter()
                    .any(|v| !(v.is_finite() && v.abs() <= MAX_COST_WEIGHT))
            {
                return invalid(
                    "g",
                    de::clip(&self.g.to_string()),
                    format!(
                        "a polynomial of degree ≤ 8: 1 to {MAX_G_COEFFICIENTS} coefficients, each finite with |c| ≤ {MAX_COST_WEIGHT}"
                    ),
                );
            }
        }
        if let Some(f0) = self.f0 {
            check_range("f0", f0, 0.0, 100.0, true)?;
        }
        if let Some(v) = self.vmax {
            check_range("vmax", v, 0.0, 100.0, true)?;
        }
        let needs_muscle = self.force_velocity.is_some()
            || self.cost.uses(TermKind::MinettiAlexander)
            || (self.cost.uses(TermKind::Generalized) && self.g == GFunction::MinettiAlexander);
        if needs_muscle && (self.f0.is_none() || self.vmax.is_none()) {
            return invalid(
                if self.f0.is_none() { "f0" } else { "vmax" },
                "unset".into(),
                "force–velocity bounds and the Minetti–Alexander cost need both f0 and vmax".into(),
            );
        }
        let kind = self.model.kind;
        let springy = matches!(
            kind,
            ModelKind::SpringyTelescoping | ModelKind::SpringyKneed
        );
        let kneed = matches!(kind, ModelKind::Kneed | ModelKind::SpringyKneed);
        if let Some(k) = self.model.stiffness {
            check_range("model.stiffness", k, 0.0, 1e5, true)?;
            if !springy {
                return invalid(
                    "model.stiffness",
                    k.to_string(),
                    format!(
                        "only applies to the springy models (springy-telescoping, springy-kneed), not to `{kind}`"
                    ),
                );
            }
        }
        if let Some(e) = self.model.knee_regularization {
            check_range("model.knee_regularization", e, 0.0, 1e-2, true)?;
            if !kneed {
                return invalid(
                    "model.knee_regularization",
                    e.to_string(),
                    format!(
                        "only applies to the kneed models (kneed, springy-kneed), not to `{kind}`"
                    ),
                );
            }
        }
        if let Some(m) = self.max_knee_moment {
            check_range("max_knee_moment", m, 0.0, 100.0, true)?;
            if !kneed {
                return invalid(
                    "max_knee_moment",
                    m.to_string(),
                    "only applies to the kneed models".into(),
                );
            }
        }
        if let Some(l) = self.min_leg_length {
            check_range("min_leg_length", l, 0.1, self.max_leg_length, true)?;
            if l >= self.max_leg_length {
                return invalid(
                    "min_leg_length",
                    l.to_string(),
                    format!("must be below max_leg_length = {}", self.max_leg_length),
                );
            }
        }
        if let Some(r) = self.force_rate_max {
            check_range("force_rate_max", r, 0.0, 1e4, true)?;
        }
        if let Some(q) = self.force_accel_max {
            check_range("force_accel_max", q, 0.0, 1e6, true)?;
        }
        if self.auto_structures.is_empty() {
            return invalid(
                "auto_structures",
                "[]".into(),
                format!(
                    "needs at least one structure for `auto` to try (at most {MAX_AUTO_STRUCTURES}: {})",
                    primary_list()
                ),
            );
        }
        let mut distinct: Vec<&Structure> = Vec::new();
        for s in &self.auto_structures {
            if !distinct.contains(&s) {
                distinct.push(s);
                if distinct.len() > MAX_AUTO_STRUCTURES {
                    return invalid(
                        "auto_structures",
                        format!("{} distinct structures", self.auto_structures.len().min(999)),
                        format!(
                            "at most {MAX_AUTO_STRUCTURES} distinct structures (the primary ones: {})",
                            primary_list()
                        ),
                    );
                }
            }
        }
        if self.symmetric {
            const APPLIES: &str = "imposed left–right symmetry (stance 2 = stance 1 shifted by half a stride) applies only to the structures that map onto themselves under a leg swap and a half-stride shift: s1 f s2 f, s1 d s2 d";
            match &self.structure {
                StructureChoice::Fixed(st) if st.half_stride_swap().is_none() => {
                    return invalid(
                        "symmetric",
                        format!("true with structure `{st}`"),
                        format!("{APPLIES}; drop `symmetric` or choose one of these"),
                    );
                }
                StructureChoice::Auto if self.structures().is_empty() => {
                    return invalid(
                        "symmetric",
                        format!(
                            "true with auto_structures = [{}]",
                            self.auto_structures
                                .iter()
                                .map(|s| format!("\"{s}\""))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                        format!("{APPLIES}; `auto` has none of them to try"),
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_speed_whose_period_overflows_is_named() {
        // D/V = 3.1/1e-308 is +inf: found by the spec fuzzer
        let s = ProblemSpec::new(1.059056028895825e-308, 3.131815874641468);
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("`speed`") && e.contains("period"), "{e}");
        // the bound itself is allowed, a free stride is bounded by its longest D
        ProblemSpec::new(1e-3, 1.0).validate().unwrap();
        let mut free = ProblemSpec::new(1e-3, 1.0);
        free.set_free_stride(None, None);
        let e = free.validate().unwrap_err().to_string();
        assert!(e.contains("stride_length_max"), "{e}");
    }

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
        assert!(e.contains("wheel") && e.contains("springy-kneed"), "{e}");
        let e =
            ProblemSpec::from_toml_str("speed = 1\nstride_length = 2\nstructure = \"s1 q\"", "x")
                .unwrap_err()
                .to_string();
        assert!(e.contains("unknown phase"), "{e}");
    }

    #[test]
    fn every_preset_is_valid_and_warns_of_nothing() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/cases");
        let mut n = 0;
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                let s = ProblemSpec::from_toml_file(&p).unwrap();
                s.validate()
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                assert!(
                    s.warnings(&[]).is_empty(),
                    "{}: {:?}",
                    p.display(),
                    s.warnings(&[])
                );
                n += 1;
            }
        }
        assert!(n >= 20);
    }

    #[test]
    fn symmetric_applies_to_running_and_walking_only() {
        for st in Structure::all_primary() {
            let mut s = ProblemSpec::new(1.0, 2.0);
            s.symmetric = true;
            s.structure = StructureChoice::Fixed(st.clone());
            let r = s.validate();
            if st.half_stride_swap().is_some() {
                r.unwrap();
            } else {
                assert!(
                    matches!(
                        r,
                        Err(SpecError::Invalid {
                            field: "symmetric",
                            ..
                        })
                    ),
                    "{st}"
                );
            }
        }
        let mut s = ProblemSpec::new(1.0, 2.0);
        s.symmetric = true;
        s.auto_structures = vec![Structure::skipping()];
        assert!(matches!(
            s.validate(),
            Err(SpecError::Invalid {
                field: "symmetric",
                ..
            })
        ));
        s.auto_structures = Structure::default_search_set();
        s.validate().unwrap();
        assert_eq!(s.structures(), [Structure::running(), Structure::walking()]);
        assert!(s
            .warnings(&[])
            .iter()
            .any(|w| w.contains("skips f s1 d s2")));
    }

    #[test]
    fn free_stride_reads_and_round_trips() {
        let text = "speed = 1\nstride_length = \"free\"\nstride_length_min = 0.5\n";
        let s = ProblemSpec::from_toml_str(text, "x").unwrap();
        assert!(s.free_stride);
        s.validate().unwrap();
        // initial D: 2.5 V^0.6 = 2.5 at V = 1, inside [0.5, 4]
        assert_eq!(s.stride_length, 2.5);
        assert_eq!(s.stride_length_bounds(), (0.5, DEFAULT_STRIDE_LENGTH_MAX));
        let t = toml::to_string(&s).unwrap();
        assert!(t.contains("stride_length = \"free\""), "{t}");
        assert_eq!(ProblemSpec::from_toml_str(&t, "x").unwrap(), s);
        let j = serde_json::to_value(&s).unwrap();
        assert_eq!(j["stride_length"], "free");
        assert_eq!(serde_json::from_value::<ProblemSpec>(j).unwrap(), s);
        // a NaN read from input is an invalid number, never "free"
        let n = ProblemSpec::from_toml_str("speed = 1\nstride_length = nan\n", "x").unwrap();
        assert!(!n.free_stride);
        assert!(n
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stride_length"));
    }

    #[test]
    fn solver_settings_keep_the_problem_other_fields_change_it() {
        let a = ProblemSpec::default_case();
        let mut b = a.clone();
        b.intervals = 20;
        b.starts = 1;
        b.seed = 7;
        b.time_limit_s = Some(3.0);
        assert!(a.same_problem(&b));
        b.beta = 3.0;
        assert!(!a.same_problem(&b));
    }

    #[test]
    fn overflowing_weights_and_coefficients_are_named() {
        let mut s = ProblemSpec::new(1.0, 2.0);
        s.cost = "1e308*work".parse().unwrap();
        assert!(matches!(
            s.validate(),
            Err(SpecError::Invalid { field: "cost", .. })
        ));
        s.cost = "generalized".parse().unwrap();
        s.g = GFunction::Polynomial(vec![0.0, 1e300]);
        assert!(matches!(
            s.validate(),
            Err(SpecError::Invalid { field: "g", .. })
        ));
    }
}
