//! Field-by-field validation of a spec: the first failure names the field
//! (as in TOML) and its allowed range.

use super::de::{clip, primary_list};
use super::error::{check_range, invalid};
use super::solver::{MAX_INTERVALS, MAX_STARTS};
use super::stride::Stride;
use super::{
    ProblemSpec, SpecError, StructureChoice, DEFAULT_MIN_STANCE_TIME, MAX_AUTO_STRUCTURES,
    MAX_COST_TERMS, MAX_COST_WEIGHT, MAX_G_COEFFICIENTS, MAX_PERIOD,
};
use crate::cost::swing::SwingKind;
use crate::cost::GFunction;
use crate::gait::structure::Structure;

impl ProblemSpec {
    /// Check every field; the first failure names the field and its range.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_motion()?;
        self.validate_cost()?;
        self.validate_swing()?;
        self.validate_limits()?;
        self.validate_stance_time()?;
        self.validate_solver()?;
        self.validate_muscle()?;
        self.validate_model()?;
        self.validate_leg_bounds()?;
        self.validate_structures()
    }

    /// Speed, stride length (or a free stride's bounds) and the period.
    fn validate_motion(&self) -> Result<(), SpecError> {
        check_range("speed", self.speed, 0.0, 10.0, true)?;
        match self.stride {
            Stride::Fixed(d) => check_range("stride_length", d, 0.0, 10.0, true)?,
            Stride::Free { min, max } => {
                check_range("stride_length_min", min, 0.0, 10.0, true)?;
                check_range("stride_length_max", max, 0.0, 10.0, true)?;
                if min >= max {
                    return invalid(
                        "stride_length_min",
                        min,
                        format!(
                            "stride_length_min = {min} must be below stride_length_max = {max} (for one stride length, give stride_length = D instead of \"free\")"
                        ),
                    );
                }
                if self.constraints.symmetric {
                    return invalid(
                        "symmetric",
                        "true with stride_length = \"free\"",
                        "imposed symmetry is not implemented for a free stride length; drop `symmetric` or fix stride_length",
                    );
                }
            }
        }
        // the longest stride allowed sets the longest period
        let longest = self.stride.longest();
        let period = longest / self.speed;
        if !period.is_finite() || period > MAX_PERIOD {
            return invalid(
                "speed",
                self.speed,
                format!(
                    "is too slow: the period T = {} / speed must be at most {MAX_PERIOD} (dimensionless), i.e. speed ≥ {:.3e}",
                    if self.stride.is_free() { "stride_length_max" } else { "stride_length" },
                    longest / MAX_PERIOD
                ),
            );
        }
        Ok(())
    }

    /// The cost expression and the parameters of its terms.
    fn validate_cost(&self) -> Result<(), SpecError> {
        let c = &self.cost;
        let text = clip(&c.expr.to_string());
        if c.expr.terms.is_empty() || c.expr.terms.len() > MAX_COST_TERMS {
            return invalid(
                "cost",
                text,
                format!("must have 1 to {MAX_COST_TERMS} terms"),
            );
        }
        for &(w, kind) in &c.expr.terms {
            if !(w.is_finite() && (0.0..=MAX_COST_WEIGHT).contains(&w)) {
                return invalid(
                    "cost",
                    format!("{w:e}*{}", kind.name()),
                    format!("every weight must be a finite number in [0, {MAX_COST_WEIGHT}]"),
                );
            }
        }
        if c.expr.terms.iter().all(|&(w, _)| w == 0.0) {
            return invalid("cost", text, "needs a positive weight");
        }
        Ok(())
    }

    /// The swing cost's parameters: each in range, and a power law with a
    /// positive coefficient.
    fn validate_swing(&self) -> Result<(), SpecError> {
        let w = &self.cost.swing;
        check_range("swing_foot_mass", w.foot_mass, 0.0, 1.0, false)?;
        check_range("swing_coefficient", w.coefficient, 0.0, 1e3, false)?;
        check_range("swing_exponent", w.exponent, 0.0, 8.0, true)?;
        if w.kind == SwingKind::PowerLaw && w.coefficient == 0.0 {
            return invalid(
                "swing_coefficient",
                "0",
                "must be positive with swing_cost = \"power-law\" (the cost rate is swing_coefficient × f^swing_exponent)",
            );
        }
        Ok(())
    }

    /// Force and length limits, the work-cost parameters.
    fn validate_limits(&self) -> Result<(), SpecError> {
        let (k, c) = (&self.constraints, &self.cost);
        check_range("max_leg_force", k.max_leg_force, 0.0, 100.0, true)?;
        check_range("max_leg_length", k.max_leg_length, 0.5, 1.0, false)?;
        check_range("smoothing", c.smoothing, 0.0, 1.0, false)?;
        check_range("b1", c.b1, 0.0, 1e3, false)?;
        check_range("b2", c.b2, 0.0, 1e3, false)?;
        if c.b1 + c.b2 == 0.0 {
            return invalid(
                "b1",
                "0",
                "b1 and b2 cannot both be zero (nothing to minimise)",
            );
        }
        Ok(())
    }

    /// ε_t, and room for both single stances in the shortest stride.
    fn validate_stance_time(&self) -> Result<(), SpecError> {
        let eps = self.constraints.min_stance_time;
        check_range("min_stance_time", eps, 0.0, 1e3, true)?;
        let need = 4.0 * eps * self.speed;
        match self.stride {
            Stride::Free { min, .. } => {
                let t = min / self.speed;
                if eps >= t / 4.0 {
                    return invalid(
                        "stride_length_min",
                        min,
                        format!(
                            "the shortest free stride is too short for the stance-time bound: stride_length_min / speed = {t:.4} must exceed 4 × min_stance_time = {:.4}, i.e. stride_length_min > {need:.4} at speed {} (or lower min_stance_time)",
                            4.0 * eps,
                            self.speed
                        ),
                    );
                }
            }
            Stride::Fixed(d) => {
                let t = d / self.speed;
                if eps >= t / 4.0 {
                    // the two single stances need ≥ ε_t each, with room to
                    // spare: T > 4 ε_t; say which one the user most likely
                    // got wrong
                    let why = format!(
                        "the stride is too short for the stance-time bound: the period T = stride_length / speed = {t:.4} must exceed 4 × min_stance_time = {:.4}, i.e. stride_length > {need:.4} at speed {}",
                        4.0 * eps,
                        self.speed
                    );
                    return if eps == DEFAULT_MIN_STANCE_TIME {
                        invalid("stride_length", d, why)
                    } else {
                        invalid(
                            "min_stance_time",
                            eps,
                            format!(
                                "{why} (or lower min_stance_time below T/4 = {:.4})",
                                t / 4.0
                            ),
                        )
                    };
                }
            }
        }
        Ok(())
    }

    /// Resolution, starts and limits of the solve.
    fn validate_solver(&self) -> Result<(), SpecError> {
        let o = &self.solver;
        if !(4..=MAX_INTERVALS).contains(&o.intervals) {
            return invalid(
                "intervals",
                o.intervals,
                format!("must be an integer in [4, {MAX_INTERVALS}]"),
            );
        }
        if let Some(d) = o.double_intervals {
            if !(2..=MAX_INTERVALS).contains(&d) {
                return invalid(
                    "double_intervals",
                    d,
                    format!("must be an integer in [2, {MAX_INTERVALS}]"),
                );
            }
        }
        if !(1..=MAX_STARTS).contains(&o.starts) {
            return invalid(
                "starts",
                o.starts,
                format!("must be an integer in [1, {MAX_STARTS}]"),
            );
        }
        if o.max_iterations == 0 || o.max_iterations > 1_000_000 {
            return invalid(
                "max_iterations",
                o.max_iterations,
                "must be an integer in [1, 1000000]",
            );
        }
        if let Some(tl) = o.time_limit_s {
            check_range("time_limit_s", tl, 0.0, 1e6, true)?;
        }
        Ok(())
    }

    /// β, ρ, g and the muscle of the force–velocity bounds and C_AM.
    fn validate_muscle(&self) -> Result<(), SpecError> {
        let (c, m) = (&self.cost, &self.muscle);
        check_range("beta", c.beta, 1.0, 4.0, false)?;
        check_range(
            "force_regularization",
            c.force_regularization,
            0.0,
            1e-2,
            false,
        )?;
        check_range("g_constant", c.g_constant, -1e3, 1e3, false)?;
        check_range("curvature", m.curvature, 0.0, 20.0, true)?;
        if let GFunction::Polynomial(p) = &c.g {
            if p.is_empty()
                || p.len() > MAX_G_COEFFICIENTS
                || p.iter()
                    .any(|v| !(v.is_finite() && v.abs() <= MAX_COST_WEIGHT))
            {
                return invalid(
                    "g",
                    clip(&c.g.to_string()),
                    format!(
                        "a polynomial of degree ≤ 8: 1 to {MAX_G_COEFFICIENTS} coefficients, each finite with |c| ≤ {MAX_COST_WEIGHT}"
                    ),
                );
            }
        }
        if let Some(f0) = m.f0 {
            check_range("f0", f0, 0.0, 100.0, true)?;
        }
        if let Some(v) = m.vmax {
            check_range("vmax", v, 0.0, 100.0, true)?;
        }
        let needs_muscle = self.constraints.force_velocity.is_some() || c.uses_minetti_alexander();
        if needs_muscle && (m.f0.is_none() || m.vmax.is_none()) {
            return invalid(
                if m.f0.is_none() { "f0" } else { "vmax" },
                "unset",
                "force–velocity bounds and the Minetti–Alexander cost need both f0 and vmax",
            );
        }
        Ok(())
    }

    /// A spring or knee setting only on a leg that has one.
    fn validate_model(&self) -> Result<(), SpecError> {
        let kind = self.model.kind;
        if let Some(k) = self.model.stiffness {
            check_range("model.stiffness", k, 0.0, 1e5, true)?;
            if !kind.is_springy() {
                return invalid(
                    "model.stiffness",
                    k,
                    format!(
                        "only applies to the springy models (springy-telescoping, springy-kneed), not to `{kind}`"
                    ),
                );
            }
        }
        if let Some(e) = self.model.knee_regularization {
            check_range("model.knee_regularization", e, 0.0, 1e-2, true)?;
            if !kind.is_kneed() {
                return invalid(
                    "model.knee_regularization",
                    e,
                    format!(
                        "only applies to the kneed models (kneed, springy-kneed), not to `{kind}`"
                    ),
                );
            }
        }
        if let Some(m) = self.constraints.max_knee_moment {
            check_range("max_knee_moment", m, 0.0, 100.0, true)?;
            if !kind.is_kneed() {
                return invalid("max_knee_moment", m, "only applies to the kneed models");
            }
        }
        Ok(())
    }

    /// l_min and the force-rate and force-acceleration bounds.
    fn validate_leg_bounds(&self) -> Result<(), SpecError> {
        let k = &self.constraints;
        if let Some(l) = k.min_leg_length {
            check_range("min_leg_length", l, 0.1, k.max_leg_length, true)?;
            if l >= k.max_leg_length {
                return invalid(
                    "min_leg_length",
                    l,
                    format!("must be below max_leg_length = {}", k.max_leg_length),
                );
            }
        }
        if let Some(r) = k.force_rate_max {
            check_range("force_rate_max", r, 0.0, 1e4, true)?;
        }
        if let Some(q) = k.force_accel_max {
            check_range("force_accel_max", q, 0.0, 1e6, true)?;
        }
        Ok(())
    }

    /// What `auto` tries, and where imposed symmetry applies.
    fn validate_structures(&self) -> Result<(), SpecError> {
        if self.auto_structures.is_empty() {
            return invalid(
                "auto_structures",
                "[]",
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
        if !self.constraints.symmetric {
            return Ok(());
        }
        const APPLIES: &str = "imposed left–right symmetry (stance 2 = stance 1 shifted by half a stride) applies only to the structures that map onto themselves under a leg swap and a half-stride shift: s1 f s2 f, s1 d s2 d";
        match &self.structure {
            StructureChoice::Fixed(st) if st.half_stride_swap().is_none() => invalid(
                "symmetric",
                format!("true with structure `{st}`"),
                format!("{APPLIES}; drop `symmetric` or choose one of these"),
            ),
            StructureChoice::Auto if self.structures().is_empty() => invalid(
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
            ),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelKind;

    #[test]
    fn a_model_setting_without_its_part_is_named() {
        let mut s = ProblemSpec::new(1.0, 2.0);
        s.model.stiffness = Some(16.0);
        assert!(matches!(
            s.validate(),
            Err(SpecError::Invalid {
                field: "model.stiffness",
                ..
            })
        ));
        s.model.kind = ModelKind::SpringyTelescoping;
        s.validate().unwrap();
    }
}
