//! A robot's SI scaling of the non-dimensional model.
//!
//! gaitopt solves with leg length l, body mass m and gravity g all 1. A robot
//! with leg length `l` (m), mass `m` (kg) under gravity `g` (m/s²) turns a
//! non-dimensional quantity into SI by multiplying with its scale:
//!
//! | quantity      | scale        |
//! |---------------|--------------|
//! | length        | l            |
//! | time          | √(l/g)       |
//! | velocity      | √(g l)       |
//! | acceleration  | g            |
//! | force         | m g          |
//! | moment        | m g l        |
//! | work, energy  | m g l        |
//! | power         | m g √(g l)   |
//!
//! Angles and the cost of transport (work per weight and distance) are
//! dimensionless and need no scale.

use serde::{Deserialize, Serialize};

/// Why a robot's scaling was rejected; each variant names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitsError {
    /// `leg_length_m` is not a finite number > 0.
    #[error("invalid leg_length_m = {0}: must be a finite number > 0 (metres)")]
    LegLength(f64),
    /// `body_mass_kg` is not a finite number > 0.
    #[error("invalid body_mass_kg = {0}: must be a finite number > 0 (kilograms)")]
    BodyMass(f64),
    /// `gravity_mps2` is not a finite number > 0.
    #[error("invalid gravity_mps2 = {0}: must be a finite number > 0 (m/s²)")]
    Gravity(f64),
}

/// Standard gravity, the default of `gravity_mps2` (m/s²).
pub const DEFAULT_GRAVITY_MPS2: f64 = 9.81;

/// A robot: the three SI quantities the model is non-dimensionalised by.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// Leg length l (maximum leg length of the model), metres.
    pub leg_length_m: f64,
    /// Body mass m (the point mass at the centre of mass), kilograms.
    pub body_mass_kg: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity_mps2: f64,
}

fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl Robot {
    /// A robot from leg length (m), mass (kg) and gravity (m/s²); every field
    /// must be finite and > 0.
    pub fn new(
        leg_length_m: f64,
        body_mass_kg: f64,
        gravity_mps2: f64,
    ) -> Result<Robot, UnitsError> {
        let r = Robot {
            leg_length_m,
            body_mass_kg,
            gravity_mps2,
        };
        r.validate()?;
        Ok(r)
    }

    /// Check the fields (for a `Robot` built as a struct literal or read
    /// from disk).
    pub fn validate(&self) -> Result<(), UnitsError> {
        if !positive(self.leg_length_m) {
            return Err(UnitsError::LegLength(self.leg_length_m));
        }
        if !positive(self.body_mass_kg) {
            return Err(UnitsError::BodyMass(self.body_mass_kg));
        }
        if !positive(self.gravity_mps2) {
            return Err(UnitsError::Gravity(self.gravity_mps2));
        }
        Ok(())
    }

    /// Length scale l, m.
    pub fn length_m(&self) -> f64 {
        self.leg_length_m
    }

    /// Time scale √(l/g), s.
    pub fn time_s(&self) -> f64 {
        (self.leg_length_m / self.gravity_mps2).sqrt()
    }

    /// Velocity scale √(g l), m/s.
    pub fn velocity_mps(&self) -> f64 {
        (self.gravity_mps2 * self.leg_length_m).sqrt()
    }

    /// Acceleration scale g, m/s².
    pub fn acceleration_mps2(&self) -> f64 {
        self.gravity_mps2
    }

    /// Force scale m g (one body weight), N.
    pub fn force_n(&self) -> f64 {
        self.body_mass_kg * self.gravity_mps2
    }

    /// Moment scale m g l, N·m.
    pub fn moment_nm(&self) -> f64 {
        self.force_n() * self.leg_length_m
    }

    /// Work (energy) scale m g l, J.
    pub fn work_j(&self) -> f64 {
        self.force_n() * self.leg_length_m
    }

    /// Power scale m g √(g l), W.
    pub fn power_w(&self) -> f64 {
        self.force_n() * self.velocity_mps()
    }

    /// Angular velocity scale 1/√(l/g), rad/s.
    pub fn angular_velocity_radps(&self) -> f64 {
        1.0 / self.time_s()
    }

    /// A speed in m/s as the non-dimensional V = v/√(g l).
    pub fn speed_to_nondim(&self, speed_mps: f64) -> f64 {
        speed_mps / self.velocity_mps()
    }

    /// A length in m as the non-dimensional length over l.
    pub fn length_to_nondim(&self, length_m: f64) -> f64 {
        length_m / self.leg_length_m
    }

    /// Every scale factor, for output files (`units.scales`).
    pub fn scales(&self) -> Scales {
        Scales {
            length_m: self.length_m(),
            time_s: self.time_s(),
            velocity_mps: self.velocity_mps(),
            acceleration_mps2: self.acceleration_mps2(),
            force_n: self.force_n(),
            moment_nm: self.moment_nm(),
            work_j: self.work_j(),
            power_w: self.power_w(),
        }
    }
}

/// The scale factors of a [`Robot`]: SI value = non-dimensional value × scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scales {
    /// l, m.
    pub length_m: f64,
    /// √(l/g), s.
    pub time_s: f64,
    /// √(g l), m/s.
    pub velocity_mps: f64,
    /// g, m/s².
    pub acceleration_mps2: f64,
    /// m g, N.
    pub force_n: f64,
    /// m g l, N·m.
    pub moment_nm: f64,
    /// m g l, J.
    pub work_j: f64,
    /// m g √(g l), W.
    pub power_w: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_of_a_09_m_30_kg_robot() {
        let r = Robot::new(0.9, 30.0, 9.81).unwrap();
        let v = (9.81f64 * 0.9).sqrt();
        assert!((r.velocity_mps() - v).abs() < 1e-12);
        assert!((r.time_s() - (0.9f64 / 9.81).sqrt()).abs() < 1e-12);
        // velocity = length / time, power = work / time: the scales are consistent
        assert!((r.velocity_mps() - r.length_m() / r.time_s()).abs() < 1e-12);
        assert!((r.power_w() - r.work_j() / r.time_s()).abs() < 1e-9);
        assert!((r.force_n() - 294.3).abs() < 1e-9);
        assert!((r.moment_nm() - 264.87).abs() < 1e-9);
        // the README's worked example: 1.0 m/s is V ≈ 0.337
        assert!((r.speed_to_nondim(1.0) - 0.33655).abs() < 1e-4);
    }

    #[test]
    fn bad_fields_are_named() {
        assert_eq!(Robot::new(0.0, 1.0, 9.81), Err(UnitsError::LegLength(0.0)));
        assert!(matches!(
            Robot::new(1.0, f64::NAN, 9.81),
            Err(UnitsError::BodyMass(_))
        ));
        assert_eq!(
            Robot::new(1.0, 1.0, f64::INFINITY),
            Err(UnitsError::Gravity(f64::INFINITY))
        );
        assert!(Robot::new(1.0, -2.0, 9.81)
            .unwrap_err()
            .to_string()
            .contains("body_mass_kg"));
    }
}
