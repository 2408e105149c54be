//! Leg models (§2, §5.2): how leg geometry, leg force and (for springy legs)
//! force rate map to the muscle force F_m and the signed muscle-shortening
//! velocity v_m that every cost model and force–velocity bound consumes.
//!
//! Sign convention (physics notes): P = F_m v_m is the muscle's mechanical
//! power output, positive for positive (concentric) work. For the telescoping
//! leg v_m = l̇; for the kneed leg v_m = −α̇ (knee extension rate) with
//! F_m = |M|, so F_m v_m = F l̇ (the moment arm cancels).
//!
//! Functions are generic over the scalar so that forward-mode dual numbers
//! (num-dual) give exact first and second derivatives per collocation node.

use num_dual::DualNum;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The four legs of fig. 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Springless telescoping actuator (fig. 1a).
    #[default]
    Telescoping,
    /// Two half-length segments with a knee extensor (fig. 1b).
    Kneed,
    /// Telescoping actuator with a linear series spring (fig. 1c).
    SpringyTelescoping,
    /// Kneed leg with a torsional series spring at the knee (fig. 1d).
    SpringyKneed,
}

impl ModelKind {
    /// Name as used on the command line and in TOML.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Telescoping => "telescoping",
            ModelKind::Kneed => "kneed",
            ModelKind::SpringyTelescoping => "springy-telescoping",
            ModelKind::SpringyKneed => "springy-kneed",
        }
    }

    /// All kinds.
    pub const ALL: [ModelKind; 4] = [
        ModelKind::Telescoping,
        ModelKind::Kneed,
        ModelKind::SpringyTelescoping,
        ModelKind::SpringyKneed,
    ];

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s.trim())
    }

    /// Whether the leg has a series spring (and so a stiffness).
    pub fn is_springy(self) -> bool {
        matches!(
            self,
            ModelKind::SpringyTelescoping | ModelKind::SpringyKneed
        )
    }

    /// Whether the leg has a knee (and so a knee regularisation and moment).
    pub fn is_kneed(self) -> bool {
        matches!(self, ModelKind::Kneed | ModelKind::SpringyKneed)
    }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Default series stiffness (non-dimensional): the paper's human-like k = 16.
pub const DEFAULT_STIFFNESS: f64 = 16.0;
/// Default ε of the knee-singularity regularisation (supplement §2.3, eq. 3).
pub const DEFAULT_KNEE_REGULARIZATION: f64 = 1e-6;

/// The model as written in a spec: `model = "kneed"` or a table
/// `[model] kind = "springy-telescoping", stiffness = 16`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ModelSpec {
    /// Which leg.
    pub kind: ModelKind,
    /// Series spring stiffness k (springy models), non-dimensional (m g / l).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// ε of the knee regularisation l_s = ((l−1) − √((l−1)² + ε))/2 + 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knee_regularization: Option<f64>,
}

impl<'de> Deserialize<'de> for ModelSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Table {
            kind: ModelKind,
            #[serde(default)]
            stiffness: Option<f64>,
            #[serde(default)]
            knee_regularization: Option<f64>,
        }
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Name(String),
            Table(Table),
        }
        match Either::deserialize(d)? {
            Either::Name(s) => ModelKind::parse(&s)
                .map(|kind| ModelSpec {
                    kind,
                    ..ModelSpec::default()
                })
                .ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "unknown model `{s}`, expected one of: telescoping, kneed, springy-telescoping, springy-kneed"
                    ))
                }),
            Either::Table(t) => Ok(ModelSpec {
                kind: t.kind,
                stiffness: t.stiffness,
                knee_regularization: t.knee_regularization,
            }),
        }
    }
}

impl ModelSpec {
    /// The resolved leg model (defaults filled in; ranges checked by the spec).
    pub fn leg_model(&self) -> LegModel {
        let k = self.stiffness.unwrap_or(DEFAULT_STIFFNESS);
        let eps = self
            .knee_regularization
            .unwrap_or(DEFAULT_KNEE_REGULARIZATION);
        match self.kind {
            ModelKind::Telescoping => LegModel::Telescoping,
            ModelKind::Kneed => LegModel::Kneed {
                regularization: eps,
            },
            ModelKind::SpringyTelescoping => LegModel::SpringyTelescoping { stiffness: k },
            ModelKind::SpringyKneed => LegModel::SpringyKneed {
                stiffness: k,
                regularization: eps,
            },
        }
    }
}

impl fmt::Display for ModelSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.kind.name())
    }
}

/// A resolved leg model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegModel {
    /// F_m = F, v_m = l̇.
    Telescoping,
    /// F_m = |M| = (F/2) sin(α/2), v_m = −α̇ = 2 l̇ / sin(α/2).
    Kneed {
        /// ε of the singularity regularisation.
        regularization: f64,
    },
    /// F_m = F, v_m = l̇ + Ḟ/k.
    SpringyTelescoping {
        /// Series stiffness k.
        stiffness: f64,
    },
    /// F_m = |M|, v_m = −(α̇ − α̇_spring).
    SpringyKneed {
        /// Torsional stiffness k.
        stiffness: f64,
        /// ε of the singularity regularisation.
        regularization: f64,
    },
}

impl LegModel {
    /// Springy legs carry the leg force as a state and its rate Ḟ as the
    /// (piecewise-linear) control (supplement §1.3).
    pub fn has_force_rate(&self) -> bool {
        matches!(
            self,
            LegModel::SpringyTelescoping { .. } | LegModel::SpringyKneed { .. }
        )
    }

    /// Whether the leg has a knee (muscle quantities act on the knee moment).
    pub fn is_kneed(&self) -> bool {
        matches!(self, LegModel::Kneed { .. } | LegModel::SpringyKneed { .. })
    }

    /// Muscle force F_m and signed shortening velocity v_m (positive when the
    /// muscle does positive work) from the compressive leg force `force`, its
    /// rate `force_rate` (springy legs), the leg length `l` and its rate `ldot`.
    #[inline]
    pub fn muscle<T: DualNum<Primitive = f64> + Copy>(
        &self,
        force: T,
        force_rate: T,
        l: T,
        ldot: T,
    ) -> (T, T) {
        match *self {
            // §5.2: the actuator is the muscle.
            LegModel::Telescoping => (force, ldot),
            // §5.2 with the erratum's ½: M = −(F/2) sin(α/2), l̇ = −sin(α/2) α̇/2.
            LegModel::Kneed { regularization } => {
                let s = knee_sin(l, regularization);
                (force * s * 0.5, ldot * 2.0 / s)
            }
            // §5.2: l̇_spring = −Ḟ/k, v_m = l̇ − l̇_spring.
            LegModel::SpringyTelescoping { stiffness } => (force, ldot + force_rate / stiffness),
            // §5.2: α̇_spring = (Ḟ/2k) sin(α/2) + (F α̇/4k) cos(α/2), cos(α/2) = l,
            // α̇ = −2 l̇ / sin(α/2); v_m = −(α̇ − α̇_spring).
            LegModel::SpringyKneed {
                stiffness,
                regularization,
            } => {
                let s = knee_sin(l, regularization);
                let alpha_dot = -(ldot * 2.0) / s;
                let spring =
                    force_rate * s / (2.0 * stiffness) + force * alpha_dot * l / (4.0 * stiffness);
                (force * s * 0.5, spring - alpha_dot)
            }
        }
    }

    /// Name of the model kind.
    pub fn name(&self) -> &'static str {
        match self {
            LegModel::Telescoping => "telescoping",
            LegModel::Kneed { .. } => "kneed",
            LegModel::SpringyTelescoping { .. } => "springy-telescoping",
            LegModel::SpringyKneed { .. } => "springy-kneed",
        }
    }

    /// Knee angle α = 2 acos(l) and knee moment M = −(F/2) sin(α/2) for a
    /// kneed leg (None otherwise). The angle uses the exact acos of the
    /// clamped length; the moment the regularised sine the optimiser saw.
    pub fn knee(&self, force: f64, l: f64) -> Option<(f64, f64)> {
        let eps = match *self {
            LegModel::Kneed { regularization } => regularization,
            LegModel::SpringyKneed { regularization, .. } => regularization,
            _ => return None,
        };
        let alpha = 2.0 * l.clamp(-1.0, 1.0).acos();
        Some((alpha, -0.5 * force * knee_sin(l, eps)))
    }

    /// Spring potential energy for a leg force F (springy legs), else 0.
    pub fn spring_energy(&self, force: f64, l: f64) -> f64 {
        match *self {
            LegModel::SpringyTelescoping { stiffness } => force * force / (2.0 * stiffness),
            LegModel::SpringyKneed {
                stiffness,
                regularization,
            } => {
                let m = 0.5 * force * knee_sin(l, regularization);
                m * m / (2.0 * stiffness)
            }
            _ => 0.0,
        }
    }
}

impl fmt::Display for LegModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Regularised sin(α/2) for a kneed leg of length l (supplement §2.3, eqs 3–4):
/// l_s = ((l − 1) − √((l − 1)² + ε))/2 + 1, sin(α/2) ≈ √(1 − l_s²). Real and
/// never zero, also for l ≥ 1.
#[inline]
pub fn knee_sin<T: DualNum<Primitive = f64> + Copy>(l: T, eps: f64) -> T {
    let d = l - 1.0;
    let ls = (d - (d * d + eps).sqrt()) * 0.5 + 1.0;
    (-(ls * ls) + 1.0).sqrt()
}

/// Knee angular velocity α̇ of a leg lengthening at l̇, given sin(α/2):
/// l = cos(α/2) (§8) gives l̇ = −(α̇/2) sin(α/2), so α̇ = −2 l̇ / sin(α/2).
/// With the regularised [`knee_sin`] (the knee moment's own), M α̇ = F l̇
/// holds exactly: the knee does all the leg's work. 0 where sin(α/2) is
/// not positive (a straight leg).
#[inline]
pub fn knee_velocity(leg_length_rate: f64, sin_half: f64) -> f64 {
    if sin_half > 0.0 {
        -2.0 * leg_length_rate / sin_half
    } else {
        0.0
    }
}

/// Leg length and lengthening rate for a foot at horizontal offset
/// `dx = x − x_c` below a body at height `y` moving with (vx, vy):
/// l = √(dx² + y²), l̇ = (dx·vx + y·vy)/l.
#[inline]
pub fn leg_length_and_rate<T: DualNum<Primitive = f64> + Copy>(
    dx: T,
    y: T,
    vx: T,
    vy: T,
) -> (T, T) {
    let l = (dx * dx + y * y).sqrt();
    (l, (dx * vx + y * vy) / l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn muscle_power_equals_leg_power_plus_spring_energy_rate() {
        // P_m = F l̇ + d/dt(spring energy), checked by a finite difference in time
        let (f, fdot, l, ldot) = (1.7, -2.3, 0.93, 0.21);
        for m in [
            LegModel::Telescoping,
            LegModel::Kneed {
                regularization: 1e-9,
            },
            LegModel::SpringyTelescoping { stiffness: 16.0 },
            LegModel::SpringyKneed {
                stiffness: 5.0,
                regularization: 1e-9,
            },
        ] {
            let (fm, vm) = m.muscle(f, if m.has_force_rate() { fdot } else { 0.0 }, l, ldot);
            let dt = 1e-6;
            let e = |t: f64| m.spring_energy(f + fdot * t, l + ldot * t);
            let de = if m.has_force_rate() {
                (e(dt) - e(-dt)) / (2.0 * dt)
            } else {
                0.0
            };
            assert!(
                (fm * vm - (f * ldot + de)).abs() < 1e-6,
                "{m}: {} vs {}",
                fm * vm,
                f * ldot + de
            );
        }
    }

    #[test]
    fn knee_regularisation_is_exact_away_from_the_singularity_and_positive_at_it() {
        let s: f64 = knee_sin(0.8, 1e-9);
        assert!((s - (1.0f64 - 0.64).sqrt()).abs() < 1e-6);
        let s1: f64 = knee_sin(1.0, 1e-6);
        assert!(s1 > 0.0 && s1 < 0.05);
        let s2: f64 = knee_sin(1.05, 1e-6);
        assert!(s2 > 0.0 && s2.is_finite());
        // knee moment of a kneed leg: M = −(F/2) sin(α/2)
        let m = LegModel::Kneed {
            regularization: 1e-12,
        };
        let (alpha, moment) = m.knee(2.0, 0.8).unwrap();
        assert!((alpha - 2.0 * 0.8f64.acos()).abs() < 1e-12);
        assert!((moment + (alpha / 2.0).sin()).abs() < 1e-5);
    }
}
