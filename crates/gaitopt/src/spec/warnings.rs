//! Non-fatal notes on a valid spec: fields that have no effect on its
//! problem, and the structures `auto` skips under imposed symmetry.

use super::wire::FlatSpec;
use super::{ProblemSpec, StructureChoice};
use crate::cost::swing::SwingKind;
use crate::cost::TermKind;
use crate::gait::structure::PhaseKind;

impl ProblemSpec {
    /// Fields that have no effect on this problem, with the reason.
    pub fn inert_fields(&self) -> Vec<(&'static str, String)> {
        let mut out: Vec<(&'static str, String)> = Vec::new();
        let c = &self.cost;
        let cost = c.to_string();
        if !c.uses(TermKind::ForcePower) {
            out.push((
                "beta",
                format!("only the force-power cost uses it (cost = `{cost}`)"),
            ));
        }
        if !c.uses(TermKind::Generalized) {
            out.push((
                "g",
                format!("only the generalized cost uses it (cost = `{cost}`)"),
            ));
        }
        if !c.uses(TermKind::Generalized) && !c.uses(TermKind::MinettiAlexander) {
            out.push((
                "g_constant",
                format!(
                    "only the generalized and minetti-alexander costs use it (cost = `{cost}`)"
                ),
            ));
        }
        if !c.uses(TermKind::Work) {
            for f in ["b1", "b2", "smoothing"] {
                out.push((f, format!("only the work cost uses it (cost = `{cost}`)")));
            }
        }
        if self.constraints.force_velocity.is_none() && !c.uses_minetti_alexander() {
            for f in ["f0", "vmax", "curvature"] {
                out.push((
                    f,
                    "only a force–velocity bound or the Minetti–Alexander cost uses it".to_string(),
                ));
            }
        }
        let swing = c.swing.kind;
        if swing != SwingKind::BangCoastBang {
            out.push((
                "swing_foot_mass",
                format!("only swing_cost = \"bang-coast-bang\" uses it (swing_cost = \"{swing}\")"),
            ));
        }
        if swing != SwingKind::PowerLaw {
            for f in ["swing_coefficient", "swing_exponent"] {
                out.push((
                    f,
                    format!("only swing_cost = \"power-law\" uses it (swing_cost = \"{swing}\")"),
                ));
            }
        }
        if swing == SwingKind::PowerLaw && !self.stride.is_free() {
            out.push((
                "swing_cost",
                "a power law of the stride frequency is a constant at a fixed stride length: it is added to the reported cost but cannot change the gait (use stride_length = \"free\", or bang-coast-bang, which depends on the swing time)".to_string(),
            ));
        }
        if let StructureChoice::Fixed(s) = &self.structure {
            out.push(("auto_structures", format!("`structure` is fixed to `{s}`")));
        }
        let structures = self.structures();
        if !structures.is_empty()
            && !structures
                .iter()
                .any(|s| s.phases().contains(&PhaseKind::Double))
        {
            out.push((
                "double_intervals",
                "no structure to solve has a double stance".to_string(),
            ));
        }
        out
    }

    /// Non-fatal notes on a valid spec, each naming a field: fields set to a
    /// non-default value that have no effect, and the structures `auto`
    /// skips under `symmetric`. `explicit` names fields given explicitly
    /// (e.g. as CLI flags), which are reported even at their default value.
    pub fn warnings(&self, explicit: &[&str]) -> Vec<String> {
        let ours = toml::Value::try_from(FlatSpec::from(self)).ok();
        let default = ProblemSpec::new(self.speed, self.stride_length());
        let theirs = toml::Value::try_from(FlatSpec::from(&default)).ok();
        let non_default = |f: &str| {
            let get = |v: &Option<toml::Value>| v.as_ref().and_then(|v| v.get(f).cloned());
            get(&ours) != get(&theirs)
        };
        let mut out: Vec<String> = self
            .inert_fields()
            .into_iter()
            .filter(|(f, _)| explicit.contains(f) || non_default(f))
            .map(|(f, why)| format!("`{f}` has no effect: {why}"))
            .collect();
        if self.constraints.symmetric && matches!(self.structure, StructureChoice::Auto) {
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
}
