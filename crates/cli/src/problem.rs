//! The problem flags every command that poses a problem shares, and the
//! spec they describe: `--config` (or the built-in default case) with each
//! given flag set through a [`SpecPatch`].

use clap::Args;
use gaitopt::model::ModelKind;
use gaitopt::spec::{ProblemSpec, SpecError, SpecPatch};
use std::path::{Path, PathBuf};

/// Problem flags shared by every command that poses a problem: `solve` and
/// `sweep` take them with the speed and stride ([`ProblemArgs`]), `library
/// build` without (a library sets each gait's speed and stride itself).
/// Each overrides the same field of `--config`.
#[derive(Debug, Args, Clone, Default)]
#[command(next_help_heading = "Problem")]
pub struct SpecArgs {
    /// TOML problem spec (e.g. config/cases/fig04a_walk.toml). Flags override its fields.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Leg model: telescoping, kneed, springy-telescoping, springy-kneed. [default: telescoping]
    #[arg(long)]
    pub model: Option<String>,
    /// Series spring stiffness k of the springy models, in m·g/l (leg force per
    /// unit compression; for springy-kneed, knee moment per radian). [default: 16]
    #[arg(long, allow_hyphen_values = true, visible_alias = "k")]
    pub stiffness: Option<f64>,
    /// ε of the knee-singularity regularisation (supplement §2.3). [default: 1e-6]
    #[arg(long, allow_hyphen_values = true)]
    pub knee_regularization: Option<f64>,
    /// Cost: work, generalized, minetti-alexander, force-power, or a weighted
    /// sum such as "0.9*work + 0.1*force-power". [default: work]
    #[arg(long)]
    pub cost: Option<String>,
    /// Exponent β of the force-power cost ∫ F_m^β dt (on |M| for kneed legs). [default: 2]
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// g(v) of the generalized cost ∫ F_m g(v_m) dt: "v^2", "(v-0.5)^2", a
    /// polynomial like "0.1 + v^2", or "minetti-alexander". [default: v^2]
    #[arg(long)]
    pub g: Option<String>,
    /// Constant added to g (a linear force cost), per unit force. [default: 0]
    #[arg(long, allow_hyphen_values = true)]
    pub g_constant: Option<f64>,
    /// Additive leg-swing cost: none, bang-coast-bang (a point-mass foot
    /// swung relative to the hip, appendix B) or power-law (c f^k of the
    /// stride frequency). [default: none]
    #[arg(long)]
    pub swing_cost: Option<String>,
    /// m_f of the bang-coast-bang swing cost, body masses per leg. [default: 0.05]
    #[arg(long, allow_hyphen_values = true)]
    pub swing_foot_mass: Option<f64>,
    /// c of the power-law swing cost c f^k (per unit time). [no default]
    #[arg(long, allow_hyphen_values = true)]
    pub swing_coefficient: Option<f64>,
    /// k of the power-law swing cost c f^k. [default: 4]
    #[arg(long, allow_hyphen_values = true)]
    pub swing_exponent: Option<f64>,
    /// Muscle isometric force F0 (body weights; knee moment for kneed legs). [no default]
    #[arg(long, allow_hyphen_values = true)]
    pub f0: Option<f64>,
    /// Muscle maximum shortening velocity v_max (√(g l); rad·√(g/l) for kneed legs). [no default]
    #[arg(long, allow_hyphen_values = true)]
    pub vmax: Option<f64>,
    /// Hill curvature G of the Minetti–Alexander muscle. [default: 4]
    #[arg(long, allow_hyphen_values = true)]
    pub curvature: Option<f64>,
    /// Force–velocity bound: linear (F_m ≤ F0 (1 − v_m/v_max); eq. 8.1 for the
    /// knee) or minetti-alexander. Needs --f0 and --vmax. [default: none]
    #[arg(long)]
    pub force_velocity: Option<String>,
    /// Bound on the knee moment |M| (kneed models), body weight × leg length. [default: none]
    #[arg(long, allow_hyphen_values = true)]
    pub max_knee_moment: Option<f64>,
    /// Minimum leg length l_min during stance, leg lengths. [default: none]
    #[arg(long, allow_hyphen_values = true, visible_alias = "min-leg-length")]
    pub lmin: Option<f64>,
    /// Force-rate bound |Ḟ| ≤ r, body weights per √(l/g); forces then start and
    /// end each stance at 0. [default: none; 20 for springy models]
    #[arg(long, allow_hyphen_values = true)]
    pub force_rate_max: Option<f64>,
    /// Second-derivative bound |F̈| ≤ q, body weights per (l/g). [default: none]
    #[arg(long, allow_hyphen_values = true)]
    pub force_accel_max: Option<f64>,
    /// Impose left–right symmetry (stance 2 = stance 1 shifted by D/2).
    #[arg(long)]
    pub symmetric: bool,
    /// Maximum leg force F_max in body weights, in (0, 100]. [default: 3]
    #[arg(long, allow_hyphen_values = true, visible_alias = "max-leg-force")]
    pub fmax: Option<f64>,
    /// Maximum leg length l_max in leg lengths, in [0.5, 1]. [default: 1]
    #[arg(long, allow_hyphen_values = true, visible_alias = "max-leg-length")]
    pub lmax: Option<f64>,
    /// Gait structure: auto (the config's auto_structures, else s1 f s2 f,
    /// s1 d s2 d and f s1 d s2), or a primary structure such as "s1 d s2 d".
    /// [default: auto]
    #[arg(long)]
    pub structure: Option<String>,
    /// Collocation intervals per single-stance phase, in [4, 2000]. [default: 240]
    #[arg(long)]
    pub intervals: Option<usize>,
    /// Collocation intervals per double-stance phase. [default: max(4, intervals/4)]
    #[arg(long)]
    pub double_intervals: Option<usize>,
    /// Cold starts per structure, in [1, 256]; the cross-structure polish
    /// may add starts of its own. [default: 3]
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed for the perturbed starts beyond the first three. [default: 0]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Smoothing ε of [P]± (dimensionless power), in [0, 1]; 0 solves the exact work cost (slack variables, no smoothing). [default: 0; the paper's presets use 0.01]
    #[arg(long, allow_hyphen_values = true, visible_alias = "epsilon")]
    pub smoothing: Option<f64>,
    /// Inverse efficiency of positive work, ≥ 0. [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub b1: Option<f64>,
    /// Inverse efficiency of negative work, ≥ 0. [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub b2: Option<f64>,
    /// Shortest single stance ε_t in √(l/g). [default: 0.01]
    #[arg(long, allow_hyphen_values = true)]
    pub min_stance_time: Option<f64>,
    /// Interior-point iteration limit per start. [default: 3000]
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// Wall-time limit per start, seconds. [default: none]
    #[arg(long, allow_hyphen_values = true, value_name = "SECS")]
    pub time_limit: Option<f64>,
}

/// The speed and stride of one gait (non-dimensional).
#[derive(Debug, Args, Clone, Default)]
#[command(next_help_heading = "Speed and stride")]
pub struct PointArgs {
    /// Average speed V in √(g·l), in (0, 10]. [default: 0.39 without --config]
    #[arg(long, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Stride length D in leg lengths, in (0, 10]; or `free`: D is optimised
    /// at the given speed (in [--stride-min, --stride-max]) and the cost of
    /// transport (cost / D) is minimised. [default: 1.36 without --config]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length")]
    pub stride: Option<String>,
    /// Lower bound of a free stride length (--stride free), leg lengths. [default: 0.2]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length-min")]
    pub stride_min: Option<f64>,
    /// Upper bound of a free stride length (--stride free), leg lengths. [default: 4]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length-max")]
    pub stride_max: Option<f64>,
}

/// The problem flags of a command that solves at one speed and stride:
/// the spec and the point.
#[derive(Debug, Args, Clone, Default)]
pub struct ProblemArgs {
    /// Model, cost, constraints and solver settings.
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Speed and stride.
    #[command(flatten)]
    pub point: PointArgs,
}

fn bad(field: &'static str, value: &str, allowed: &str) -> SpecError {
    SpecError::Invalid {
        field,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

impl ProblemArgs {
    /// The spec these flags describe: `--config` (or the built-in default
    /// case) with every given flag applied, validated.
    pub fn to_spec(&self) -> Result<ProblemSpec, SpecError> {
        self.to_spec_with_warnings().map(|(s, _)| s)
    }

    /// As [`ProblemArgs::to_spec`], with the warnings to print: flags and
    /// config fields that have no effect, and what the flags dropped.
    ///
    /// A preset's `[meta]` (its name, figure and claim) survives only if the
    /// flags leave its problem unchanged: solver settings
    /// ([`gaitopt::spec::SolverSettings`]) may change, anything else drops it.
    pub fn to_spec_with_warnings(&self) -> Result<(ProblemSpec, Vec<String>), SpecError> {
        self.spec.spec_with(Some(&self.point))
    }
}

impl SpecArgs {
    /// As [`ProblemArgs::to_spec_with_warnings`], with the speed and stride
    /// of `--config` (or of the default case): for a caller that sets them
    /// itself.
    pub fn to_spec_with_warnings(&self) -> Result<(ProblemSpec, Vec<String>), SpecError> {
        self.spec_with(None)
    }

    /// The spec fields the given flags set, and `config` if `--config` is
    /// given: for a caller that solves nothing and must refuse them.
    pub fn given(&self) -> Result<Vec<&'static str>, SpecError> {
        let mut v: Vec<&'static str> = self.config.iter().map(|_| "config").collect();
        v.extend(self.patch(None)?.fields());
        Ok(v)
    }

    fn spec_with(
        &self,
        point: Option<&PointArgs>,
    ) -> Result<(ProblemSpec, Vec<String>), SpecError> {
        let base = base_spec(self.config.as_deref())?;
        let leg = self.model.as_deref().and_then(ModelKind::parse);
        spec_from_patch(&base, leg, &self.patch(point)?)
    }

    /// Every given flag, as the spec field it sets.
    fn patch(&self, point: Option<&PointArgs>) -> Result<SpecPatch, SpecError> {
        let mut p = SpecPatch::new();
        macro_rules! set {
            ($field:literal, $flag:expr) => {
                if let Some(v) = $flag.clone() {
                    p.set($field, v)?;
                }
            };
        }
        if let Some(m) = &self.model {
            if ModelKind::parse(m).is_none() {
                return Err(bad(
                    "model",
                    m,
                    "must be one of: telescoping, kneed, springy-telescoping, springy-kneed",
                ));
            }
            p.set("model.kind", m.trim())?;
        }
        set!("model.stiffness", self.stiffness);
        set!("model.knee_regularization", self.knee_regularization);
        set!("cost", self.cost.as_deref());
        set!("beta", self.beta);
        set!("g", self.g.as_deref());
        set!("g_constant", self.g_constant);
        set!("swing_cost", self.swing_cost.as_deref().map(str::trim));
        set!("swing_foot_mass", self.swing_foot_mass);
        set!("swing_coefficient", self.swing_coefficient);
        set!("swing_exponent", self.swing_exponent);
        set!("f0", self.f0);
        set!("vmax", self.vmax);
        set!("curvature", self.curvature);
        set!(
            "force_velocity",
            self.force_velocity.as_deref().map(str::trim)
        );
        set!("max_knee_moment", self.max_knee_moment);
        set!("min_leg_length", self.lmin);
        set!("force_rate_max", self.force_rate_max);
        set!("force_accel_max", self.force_accel_max);
        if self.symmetric {
            p.set("symmetric", true)?;
        }
        if let Some(pt) = point {
            pt.patch(&mut p)?;
        }
        set!("max_leg_force", self.fmax);
        set!("max_leg_length", self.lmax);
        set!("structure", self.structure.as_deref());
        set!("intervals", self.intervals.map(integer));
        set!("double_intervals", self.double_intervals.map(integer));
        set!("starts", self.starts.map(integer));
        if let Some(seed) = self.seed {
            let v = i64::try_from(seed).map_err(|_| {
                bad(
                    "seed",
                    &seed.to_string(),
                    &format!("must be at most {}", i64::MAX),
                )
            })?;
            p.set("seed", v)?;
        }
        set!("smoothing", self.smoothing);
        set!("b1", self.b1);
        set!("b2", self.b2);
        set!("min_stance_time", self.min_stance_time);
        set!("max_iterations", self.max_iter.map(integer));
        set!("time_limit_s", self.time_limit);
        Ok(p)
    }
}

impl PointArgs {
    /// Set the given speed and stride flags in `p`.
    fn patch(&self, p: &mut SpecPatch) -> Result<(), SpecError> {
        if let Some(v) = self.speed {
            p.set("speed", v)?;
        }
        if let Some(d) = &self.stride {
            if d.trim() == "free" {
                p.set("stride_length", "free")?;
            } else {
                let v = d.trim().parse::<f64>().map_err(|_| {
                    bad(
                        "stride_length",
                        d,
                        "must be a number in (0, 10] (leg lengths) or `free`",
                    )
                })?;
                p.set("stride_length", v)?;
            }
        }
        if let Some(v) = self.stride_min {
            p.set("stride_length_min", v)?;
        }
        if let Some(v) = self.stride_max {
            p.set("stride_length_max", v)?;
        }
        Ok(())
    }
}

/// The spec a problem starts from: `config` (a TOML file), or the
/// built-in default case.
pub fn base_spec(config: Option<&Path>) -> Result<ProblemSpec, SpecError> {
    match config {
        Some(p) => ProblemSpec::from_toml_file(p),
        None => Ok(ProblemSpec::default_case()),
    }
}

/// `base` with `patch` applied and validated, with the warnings to print:
/// what the flags give ([`ProblemArgs::to_spec_with_warnings`]), for a
/// patch made by any front end (the Python module's keyword arguments).
/// `leg` is the model kind the patch sets, if it sets one: the spring or
/// knee setting of `base` that this leg lacks is dropped with a warning,
/// unless the patch sets it too (then validation refuses it).
///
/// A preset's `[meta]` survives only if the patch leaves its problem
/// unchanged (solver settings aside).
pub fn spec_from_patch(
    base: &ProblemSpec,
    leg: Option<ModelKind>,
    patch: &SpecPatch,
) -> Result<(ProblemSpec, Vec<String>), SpecError> {
    let mut warnings = Vec::new();
    let explicit: Vec<&str> = patch.fields().collect();
    let kept = drop_parts_of_another_leg(base, leg, &explicit, &mut warnings);
    let mut s = patch.apply(&kept)?;
    s.validate()?;
    if s.meta.is_some() && !s.same_problem(base) {
        s.meta = None;
    }
    warnings.extend(s.warnings(&explicit));
    Ok((s, warnings))
}

/// `base` without the spring or knee setting of the config that `leg`
/// lacks, dropped loudly; the same setting given explicitly is an error
/// (of validation).
fn drop_parts_of_another_leg(
    base: &ProblemSpec,
    leg: Option<ModelKind>,
    explicit: &[&str],
    warnings: &mut Vec<String>,
) -> ProblemSpec {
    let mut s = base.clone();
    let Some(kind) = leg else {
        return s;
    };
    if !kind.is_springy() && !explicit.contains(&"model.stiffness") {
        if let Some(k) = s.model.stiffness.take() {
            warnings.push(format!(
                "`--model {kind}` drops the config's `model.stiffness` = {k} (a {kind} leg has no spring)"
            ));
        }
    }
    if !kind.is_kneed() && !explicit.contains(&"model.knee_regularization") {
        if let Some(e) = s.model.knee_regularization.take() {
            warnings.push(format!(
                "`--model {kind}` drops the config's `model.knee_regularization` = {e} (a {kind} leg has no knee)"
            ));
        }
    }
    s
}

/// A count as a TOML integer (counts beyond i64 saturate, and are then out
/// of every field's range).
fn integer(n: usize) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}
