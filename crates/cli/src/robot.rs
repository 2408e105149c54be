//! Robot flags of `gaitopt solve` and `gaitopt library build`: the robot's
//! leg length, mass and gravity, the units of what is printed, and (for
//! `solve`) the speed and stride in SI.

use super::problem::PointArgs;
use clap::{Args, ValueEnum};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::reference::units::{Robot, DEFAULT_GRAVITY_MPS2};

/// Units of what is printed (the `solve` summary, the `library` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Units {
    /// SI for the robot given (needs --leg-length-m and --body-mass-kg).
    Si,
    /// Non-dimensional only (l = m = g = 1).
    Nondim,
}

/// The robot flags, flattened into `solve` and `library build`.
#[derive(Debug, Args, Clone, Default)]
#[command(next_help_heading = "Robot (SI units)")]
pub struct RobotArgs {
    /// Robot leg length l, metres. With --body-mass-kg it makes a robot:
    /// values are printed in SI (see --units) and the SI flags are accepted.
    #[arg(long, allow_hyphen_values = true, value_name = "M")]
    pub leg_length_m: Option<f64>,
    /// Robot body mass m, kilograms (with --leg-length-m).
    #[arg(long, allow_hyphen_values = true, value_name = "KG")]
    pub body_mass_kg: Option<f64>,
    /// Gravity g, m/s² (only with a robot). [default: 9.81]
    #[arg(long, allow_hyphen_values = true, value_name = "MPS2")]
    pub gravity_mps2: Option<f64>,
    /// Units of what is printed: si (needs a robot) or nondim. Files keep
    /// non-dimensional values whatever this says. [default: si with a
    /// robot, else nondim]
    #[arg(long, value_enum)]
    pub units: Option<Units>,
}

/// The speed and stride in SI, flattened into `solve` (a library takes its
/// speeds and stride law instead).
#[derive(Debug, Args, Clone, Default)]
#[command(next_help_heading = "Robot (SI units)")]
pub struct SiPointArgs {
    /// Speed in m/s (needs a robot; instead of the non-dimensional --speed).
    #[arg(long, allow_hyphen_values = true, value_name = "M/S")]
    pub speed_mps: Option<f64>,
    /// Stride length in metres (needs a robot; instead of the non-dimensional --stride).
    #[arg(long, allow_hyphen_values = true, value_name = "M")]
    pub stride_m: Option<f64>,
}

/// A bad combination or value of the robot flags (exit code 2).
#[derive(Debug, thiserror::Error)]
pub enum RobotArgsError {
    /// An SI value or option was given without a robot.
    #[error("`--{flag}` needs a robot: {why}; give --leg-length-m and --body-mass-kg")]
    NeedsRobot {
        /// The flag.
        flag: &'static str,
        /// Why it needs one.
        why: &'static str,
    },
    /// Only one of the two robot fields was given.
    #[error("`--{given}` without `--{missing}`: a robot needs both its leg length and its mass")]
    Incomplete {
        /// The flag given.
        given: &'static str,
        /// The flag missing.
        missing: &'static str,
    },
    /// A quantity given twice, non-dimensionally and in SI.
    #[error(
        "`--{nondim}` and `--{si}` both given: give the {what} once, non-dimensional or in SI"
    )]
    Both {
        /// The non-dimensional flag.
        nondim: &'static str,
        /// The SI flag.
        si: &'static str,
        /// What it is.
        what: &'static str,
    },
    /// A robot field out of range.
    #[error(transparent)]
    Units(#[from] gaitopt_sweep::reference::UnitsError),
    /// An SI speed or stride that is not a finite number > 0.
    #[error("invalid `{field}` = {value}: must be a finite number > 0")]
    Value {
        /// The flag.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The converted spec fails validation.
    #[error(transparent)]
    Spec(#[from] gaitopt::spec::SpecError),
}

impl RobotArgs {
    /// The robot, if one was given (both fields, checked).
    pub fn robot(&self) -> Result<Option<Robot>, RobotArgsError> {
        match (self.leg_length_m, self.body_mass_kg) {
            (Some(l), Some(m)) => Ok(Some(Robot::new(
                l,
                m,
                self.gravity_mps2.unwrap_or(DEFAULT_GRAVITY_MPS2),
            )?)),
            (Some(_), None) => Err(RobotArgsError::Incomplete {
                given: "leg-length-m",
                missing: "body-mass-kg",
            }),
            (None, Some(_)) => Err(RobotArgsError::Incomplete {
                given: "body-mass-kg",
                missing: "leg-length-m",
            }),
            (None, None) => {
                let why = "the model is non-dimensional (l = m = g = 1)";
                if self.gravity_mps2.is_some() {
                    return Err(RobotArgsError::NeedsRobot {
                        flag: "gravity-mps2",
                        why,
                    });
                }
                if self.units == Some(Units::Si) {
                    return Err(RobotArgsError::NeedsRobot {
                        flag: "units si",
                        why: "SI values are the model's scaled by the robot's l, m and g",
                    });
                }
                Ok(None)
            }
        }
    }

    /// Whether what is printed is in SI.
    pub fn si_summary(&self, robot: Option<&Robot>) -> bool {
        robot.is_some() && self.units != Some(Units::Nondim)
    }
}

/// Why `--speed-mps` needs a robot.
const SPEED_NEEDS_ROBOT: &str =
    "a speed in m/s becomes the model's V = v/√(g l) only for a leg length l";
/// Why `--stride-m` needs a robot.
const STRIDE_NEEDS_ROBOT: &str =
    "a stride in metres becomes the model's D = stride/l only for a leg length l";

/// A stride in metres as the model's D for `robot`: `field` names the flag
/// in the error (exit 2) when there is no robot or the value is not a
/// finite number > 0.
pub fn stride_to_nondim(
    field: &'static str,
    stride_m: f64,
    robot: Option<&Robot>,
) -> Result<f64, RobotArgsError> {
    let Some(r) = robot else {
        return Err(RobotArgsError::NeedsRobot {
            flag: "stride-m",
            why: STRIDE_NEEDS_ROBOT,
        });
    };
    if !(stride_m.is_finite() && stride_m > 0.0) {
        return Err(RobotArgsError::Value {
            field,
            value: stride_m,
        });
    }
    Ok(r.length_to_nondim(stride_m))
}

impl SiPointArgs {
    /// Check the SI flags against the robot and the non-dimensional flags,
    /// convert them into `spec` and validate it again. Returns the robot
    /// of `robot_args`, if any.
    pub fn apply(
        &self,
        robot_args: &RobotArgs,
        point: &PointArgs,
        spec: &mut ProblemSpec,
    ) -> Result<Option<Robot>, RobotArgsError> {
        if point.speed.is_some() && self.speed_mps.is_some() {
            return Err(RobotArgsError::Both {
                nondim: "speed",
                si: "speed-mps",
                what: "speed",
            });
        }
        if point.stride.is_some() && self.stride_m.is_some() {
            return Err(RobotArgsError::Both {
                nondim: "stride",
                si: "stride-m",
                what: "stride length",
            });
        }
        let robot = robot_args.robot()?;
        let before = spec.clone();
        if let Some(v) = self.speed_mps {
            let Some(r) = robot else {
                return Err(RobotArgsError::NeedsRobot {
                    flag: "speed-mps",
                    why: SPEED_NEEDS_ROBOT,
                });
            };
            if !(v.is_finite() && v > 0.0) {
                return Err(RobotArgsError::Value {
                    field: "speed_mps",
                    value: v,
                });
            }
            spec.speed = r.speed_to_nondim(v);
        }
        if let Some(d) = self.stride_m {
            let d = stride_to_nondim("stride_m", d, robot.as_ref())?;
            spec.stride = gaitopt::spec::Stride::Fixed(d);
        }
        if robot.is_none() {
            return Ok(None);
        }
        spec.validate()?;
        if spec.meta.is_some() && !spec.same_problem(&before) {
            spec.meta = None;
        }
        Ok(robot)
    }
}
