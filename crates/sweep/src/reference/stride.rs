//! One reference stride: a periodic gait resampled onto the common phase
//! grid ([`super::grid`]), non-dimensional, as a library holds it (or a
//! blend of two library gaits, or a stride solved between them).

use super::grid::{sample_point, PhaseGrid, StrideSample, PHASE_INTERVALS};
use gaitopt::gait::structure::PhaseKind;
use gaitopt::gait::GaitClass;
use gaitopt::solution::Gait;
use serde::{Deserialize, Serialize};

/// A phase of a reference stride, in normalised time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseSpan {
    /// `s1`, `s2`, `d` or `f`.
    pub kind: PhaseKind,
    /// Start as a share of the period.
    pub start: f64,
    /// Duration as a share of the period.
    pub duration: f64,
}

/// One periodic stride, non-dimensional (l = m = g = 1), resampled in
/// normalised phase: a library gait or a blend of two.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T = D / V.
    pub period: f64,
    /// The gait class by the actual phases.
    pub gait_class: GaitClass,
    /// Whether the legs have knees (knee angle, velocity and moment defined).
    pub kneed: bool,
    /// ε of the knee regularisation (kneed models), for the knee moment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knee_regularization: Option<f64>,
    /// The structure the gait was solved as (the nearer one's for a blend).
    pub structure: String,
    /// Phases in normalised time (blended only between equal structures,
    /// else the nearer gait's).
    pub phases: Vec<PhaseSpan>,
    /// Horizontal foot positions x_c1, x_c2 (x(0) = 0).
    pub foot_positions: [f64; 2],
    /// Exact metabolic cost per stride of the library's cost model (for a
    /// blend, interpolated log–log in speed between the two gaits').
    pub metabolic_cost: f64,
    /// Smoothed cost per stride, as minimised (log–log interpolated for a blend).
    pub cost: f64,
    /// Cost of transport, metabolic cost / D (dimensionless).
    pub cost_of_transport: f64,
    /// Positive muscle work per stride (log–log interpolated for a blend).
    pub positive_work: f64,
    /// The trajectories on the common phase grid.
    pub grid: PhaseGrid,
}

impl Reference {
    /// A library gait from a solved gait at speed `speed`, stride `d`,
    /// period `t`; `knee_regularization` for kneed models.
    pub fn from_gait(
        gait: &Gait,
        speed: f64,
        d: f64,
        t: f64,
        knee_regularization: Option<f64>,
    ) -> Reference {
        Reference {
            speed,
            stride_length: d,
            period: t,
            gait_class: gait.gait_class,
            kneed: knee_regularization.is_some(),
            knee_regularization,
            structure: gait.structure.clone(),
            phases: gait
                .phases
                .iter()
                .map(|p| PhaseSpan {
                    kind: p.kind,
                    start: p.start / t,
                    duration: p.duration / t,
                })
                .collect(),
            foot_positions: gait.foot_positions,
            metabolic_cost: gait.metabolic_cost,
            cost: gait.cost,
            cost_of_transport: gait.cost_of_transport,
            positive_work: gait.positive_work,
            grid: PhaseGrid::from_gait(gait, d, t),
        }
    }

    /// The non-dimensional state at `phase` ∈ [0, 1] (clamped): body
    /// position (x from the stride start), velocity, acceleration from the
    /// leg forces (eq. 2.1), and per leg the force vector, foot, length,
    /// contact and knee.
    pub fn sample(&self, phase: f64) -> StrideSample {
        let p = if phase.is_finite() {
            phase.clamp(0.0, 1.0)
        } else {
            0.0
        };
        sample_point(&self.grid.at(p, self.period), p, self.knee_regularization)
    }

    /// The blend (1 − w) a + w b of two gaits of the same class (w outside
    /// [0, 1] extrapolates; forces are clamped at 0 when sampled): phase
    /// grids, speed, stride length, phases and feet with weight w, T = D / V,
    /// costs log–log in speed.
    pub(crate) fn blend(a: &Reference, b: &Reference, w: f64) -> Reference {
        let w = w.clamp(-0.5, 1.5);
        let mix = |p: f64, q: f64| (1.0 - w) * p + w * q;
        let near = if w < 0.5 { a } else { b };
        let same_phases = a.phases.len() == b.phases.len()
            && a.phases
                .iter()
                .zip(&b.phases)
                .all(|(p, q)| p.kind == q.kind);
        let phases = if same_phases {
            a.phases
                .iter()
                .zip(&b.phases)
                .map(|(p, q)| PhaseSpan {
                    kind: p.kind,
                    start: mix(p.start, q.start),
                    duration: mix(p.duration, q.duration),
                })
                .collect()
        } else {
            near.phases.clone()
        };
        let speed = mix(a.speed, b.speed);
        let d = mix(a.stride_length, b.stride_length);
        // Costs grow like powers of V (W⁺ ≈ V²D²/16 for a pendular walk,
        // Appendix C), so they are interpolated linearly in log–log, exact
        // for a power law; linearly where a cost is not positive.
        let u = (speed.ln() - a.speed.ln()) / (b.speed.ln() - a.speed.ln());
        let loglog = |p: f64, q: f64| {
            if p > 0.0 && q > 0.0 {
                ((1.0 - u) * p.ln() + u * q.ln()).exp()
            } else {
                mix(p, q)
            }
        };
        let cost = loglog(a.metabolic_cost, b.metabolic_cost);
        Reference {
            speed,
            stride_length: d,
            period: d / speed,
            gait_class: a.gait_class,
            kneed: a.kneed,
            knee_regularization: a.knee_regularization,
            structure: near.structure.clone(),
            phases,
            foot_positions: [
                mix(a.foot_positions[0], b.foot_positions[0]),
                mix(a.foot_positions[1], b.foot_positions[1]),
            ],
            metabolic_cost: cost,
            cost: loglog(a.cost, b.cost),
            cost_of_transport: cost / d,
            positive_work: loglog(a.positive_work, b.positive_work),
            grid: PhaseGrid::blend(&a.grid, &b.grid, w),
        }
    }

    pub(crate) fn defect(&self) -> Option<String> {
        let finite = [
            self.speed,
            self.stride_length,
            self.period,
            self.metabolic_cost,
            self.cost_of_transport,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite || self.speed <= 0.0 || self.stride_length <= 0.0 || self.period <= 0.0 {
            return Some(format!(
                "gait at V = {}: speed, stride length and period must be finite and > 0",
                self.speed
            ));
        }
        if (self.period * self.speed - self.stride_length).abs() > 1e-6 * self.stride_length {
            return Some(format!("gait at V = {}: T ≠ D / V", self.speed));
        }
        if self.kneed != self.knee_regularization.is_some() {
            return Some(format!("gait at V = {}: kneed without ε", self.speed));
        }
        if self.grid.len() != PHASE_INTERVALS + 1 {
            return Some(format!(
                "gait at V = {}: phase grid of {} points, expected {}",
                self.speed,
                self.grid.len(),
                PHASE_INTERVALS + 1
            ));
        }
        self.grid
            .defect()
            .map(|e| format!("gait at V = {}: {e}", self.speed))
    }
}
