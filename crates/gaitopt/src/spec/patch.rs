//! Setting fields of a spec by name: the one way the CLI's flags, a ROS
//! request's fields and `options` table, and a sweep's axes change a spec.
//!
//! A patch goes through the written form ([`FlatSpec`]): the base spec as a
//! TOML table, the patch's values set in it, the result parsed and
//! converted back. So every field, present or future, can be set, with the
//! same parsers, defaults and messages as a config file.

use super::wire::{canonical, FlatSpec, MODEL_FIELDS};
use super::{ProblemSpec, SpecError, FIELD_NAMES};
use serde::Deserialize;

/// Changes to some fields of a spec, each by its name as in TOML (or an
/// alias, see [`super::wire::ALIASES`]; `model.kind`, `model.stiffness` and
/// `model.knee_regularization` set one key of the `model` table), with its
/// value as TOML. Later entries win.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpecPatch {
    entries: Vec<(&'static str, toml::Value)>,
}

impl SpecPatch {
    /// An empty patch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Set `field` to `value`. An unknown field name is an error naming it.
    pub fn set(
        &mut self,
        field: &str,
        value: impl Into<toml::Value>,
    ) -> Result<&mut Self, SpecError> {
        let name = FIELD_NAMES
            .iter()
            .find(|f| **f == canonical(field))
            .filter(|f| FlatSpec::FIELDS.contains(f) || MODEL_FIELDS.contains(f))
            .ok_or_else(|| SpecError::Unknown {
                field: super::de::clip(field),
            })?;
        self.entries.push((name, value.into()));
        Ok(self)
    }

    /// Every entry of `table` (e.g. a request's `options`), in order.
    pub fn set_all(&mut self, table: toml::Table) -> Result<&mut Self, SpecError> {
        for (k, v) in table {
            self.set(&k, v)?;
        }
        Ok(self)
    }

    /// The fields this patch sets, canonical names, in order.
    pub fn fields(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.entries.iter().map(|(f, _)| *f)
    }

    /// Whether the patch sets nothing.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// `base` with this patch applied (not validated: call
    /// [`ProblemSpec::validate`]).
    pub fn apply(&self, base: &ProblemSpec) -> Result<ProblemSpec, SpecError> {
        self.apply_to_table(base.to_table(), "patch")
    }

    /// The spec that the written form `base` with this patch applied
    /// describes (not validated). `origin` names the source in a message
    /// that no single entry explains (e.g. `base` lacks `speed`).
    pub fn apply_to_table(
        &self,
        base: toml::Table,
        origin: &str,
    ) -> Result<ProblemSpec, SpecError> {
        let with = |skip: Option<usize>| {
            let mut table = base.clone();
            for (i, (field, value)) in self.entries.iter().enumerate() {
                if Some(i) != skip {
                    insert(&mut table, field, value.clone());
                }
            }
            parse(table, origin)
        };
        let whole = match with(None) {
            Ok(spec) => return Ok(spec),
            Err(e) => e,
        };
        if let SpecError::Invalid { .. } = whole {
            return Err(whole);
        }
        // name the entry without which the rest parses
        for (i, (field, value)) in self.entries.iter().enumerate() {
            if with(Some(i)).is_ok() {
                return Err(SpecError::Invalid {
                    field,
                    value: shown(value),
                    allowed: message(&whole),
                });
            }
        }
        Err(whole)
    }
}

/// Set `field` in the written form, `model.*` keys inside the `model` table
/// (a model given by name becomes a table with that `kind`).
fn insert(table: &mut toml::Table, field: &str, value: toml::Value) {
    let Some(key) = field.strip_prefix("model.") else {
        table.insert(field.to_string(), value);
        return;
    };
    let model = table
        .entry("model")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let toml::Value::String(kind) = model {
        let mut t = toml::Table::new();
        t.insert("kind".into(), toml::Value::String(kind.clone()));
        *model = toml::Value::Table(t);
    }
    if let toml::Value::Table(t) = model {
        if !t.contains_key("kind") {
            t.insert("kind".into(), toml::Value::String("telescoping".into()));
        }
        t.insert(key.to_string(), value);
    }
}

fn parse(table: toml::Table, origin: &str) -> Result<ProblemSpec, SpecError> {
    let flat = FlatSpec::deserialize(toml::Value::Table(table)).map_err(|e| SpecError::Parse {
        path: origin.to_string(),
        message: super::load::short_message(&e.to_string()),
    })?;
    ProblemSpec::try_from(flat)
}

/// A value as a user wrote it: strings without quotes.
fn shown(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => super::de::clip(s),
        other => super::de::clip(&other.to_string()),
    }
}

fn message(e: &SpecError) -> String {
    match e {
        SpecError::Parse { message, .. } => {
            message.split_whitespace().collect::<Vec<_>>().join(" ")
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelKind;
    use crate::spec::Stride;

    #[test]
    fn fields_are_set_by_name_alias_and_model_key() {
        let base = ProblemSpec::default_case();
        let mut p = SpecPatch::new();
        p.set("fmax", 2.5).unwrap();
        p.set("model.kind", "springy-telescoping").unwrap();
        p.set("k", 20.0).unwrap();
        p.set("stride_length", "free").unwrap();
        p.set("intervals", 40).unwrap();
        let s = p.apply(&base).unwrap();
        assert_eq!(s.constraints.max_leg_force, 2.5);
        assert_eq!(s.model.kind, ModelKind::SpringyTelescoping);
        assert_eq!(s.model.stiffness, Some(20.0));
        assert!(matches!(s.stride, Stride::Free { .. }));
        assert_eq!(s.solver.intervals, 40);
        assert_eq!(
            p.fields().collect::<Vec<_>>(),
            [
                "max_leg_force",
                "model.kind",
                "model.stiffness",
                "stride_length",
                "intervals"
            ]
        );
    }

    #[test]
    fn a_bad_value_or_name_is_named() {
        let base = ProblemSpec::default_case();
        let mut p = SpecPatch::new();
        p.set("model", "wheel").unwrap();
        let e = p.apply(&base).unwrap_err();
        assert!(
            matches!(&e, SpecError::Invalid { field: "model", value, .. } if value == "wheel"),
            "{e}"
        );
        assert!(e.to_string().contains("springy-kneed"), "{e}");
        let e = SpecPatch::new().set("speeed", 1.0).unwrap_err();
        assert!(e.to_string().contains("speeed"), "{e}");
        let mut p = SpecPatch::new();
        p.set("intervals", "many").unwrap();
        assert!(matches!(
            p.apply(&base),
            Err(SpecError::Invalid {
                field: "intervals",
                ..
            })
        ));
    }

    #[test]
    fn bounds_of_a_fixed_stride_are_refused_whatever_the_order() {
        let base = ProblemSpec::default_case();
        let mut p = SpecPatch::new();
        p.set("stride_length_min", 0.5).unwrap();
        p.set("stride_length", "free").unwrap();
        let s = p.apply(&base).unwrap();
        assert_eq!(s.stride.bounds(), Some((0.5, 4.0)));
        let mut q = SpecPatch::new();
        q.set("stride_length_min", 0.5).unwrap();
        assert!(matches!(
            q.apply(&base),
            Err(SpecError::Invalid {
                field: "stride_length_min",
                ..
            })
        ));
    }
}
