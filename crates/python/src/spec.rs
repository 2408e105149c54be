//! Keyword arguments → a [`SpecPatch`] → the spec, as the command line
//! makes it ([`gaitopt_cli::problem::spec_from_patch`]).

use gaitopt::model::ModelKind;
use gaitopt::spec::wire::{FlatSpec, ALIASES, MODEL_FIELDS};
use gaitopt::spec::{ProblemSpec, SpecError, SpecPatch};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::Path;

/// A `ValueError` with a spec error's message (the one the CLI prints after
/// `error: `).
pub(crate) fn value_error(e: &SpecError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` naming `field`.
fn bad(field: &str, value: &Bound<'_, PyAny>, why: &str) -> PyErr {
    let shown = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    PyValueError::new_err(format!("invalid `{field}` = {shown}: {why}"))
}

/// A Python value as TOML: bool, int, float, str, and lists (or tuples)
/// and dicts of them. Anything else (None among them) is an error naming
/// `field`.
pub(crate) fn to_toml(field: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract::<bool>()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| bad(field, v, "an integer beyond 64 bits"));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract::<f64>()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract::<String>()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .map(|x| to_toml(field, x))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad(field, v, "a table's keys must be strings"))?;
            let sub = format!("{field}.{k}");
            t.insert(k, to_toml(&sub, &x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_none() {
        return Err(bad(
            field,
            v,
            "None is not a value (leave the field out for its default)",
        ));
    }
    Err(bad(
        field,
        v,
        "must be a bool, an int, a float, a str, or a list or dict of them",
    ))
}

/// The leg-kind names, for the message of an unknown one.
const MODEL_KINDS: &str = "must be one of: telescoping, kneed, springy-telescoping, springy-kneed";

/// `fields` as a patch, with the leg kind it sets. `model` given as a name
/// sets `model.kind`, as `--model` does; as a dict, each of its keys sets
/// that key of the `model` table (`model.kind`, `model.stiffness`,
/// `model.knee_regularization`), as `--model` with `--stiffness` does.
fn patch_of(fields: &Bound<'_, PyDict>) -> PyResult<(SpecPatch, Option<ModelKind>)> {
    let mut p = SpecPatch::new();
    let mut leg = None;
    let mut kind_of = |v: &Bound<'_, PyAny>, field: &'static str| -> PyResult<toml::Value> {
        let name: String = v.extract().map_err(|_| bad(field, v, MODEL_KINDS))?;
        let kind = ModelKind::parse(&name).ok_or_else(|| {
            value_error(&SpecError::Invalid {
                field,
                value: name.clone(),
                allowed: MODEL_KINDS.into(),
            })
        })?;
        leg = Some(kind);
        Ok(toml::Value::String(name.trim().to_string()))
    };
    for (k, v) in fields.iter() {
        let field: String = k.extract()?;
        if field == "model" {
            if let Ok(table) = v.cast::<PyDict>() {
                for (mk, mv) in table.iter() {
                    let key: String = mk.extract()?;
                    let full = format!("model.{key}");
                    let value = if key == "kind" {
                        kind_of(&mv, "model.kind")?
                    } else {
                        to_toml(&full, &mv)?
                    };
                    p.set(&full, value).map_err(|e| value_error(&e))?;
                }
            } else {
                let value = kind_of(&v, "model")?;
                p.set("model.kind", value).map_err(|e| value_error(&e))?;
            }
            continue;
        }
        let value = if field == "model.kind" {
            kind_of(&v, "model.kind")?
        } else {
            to_toml(&field, &v)?
        };
        p.set(&field, value).map_err(|e| value_error(&e))?;
    }
    Ok((p, leg))
}

/// The spec of `config` (or the built-in default case) with `fields` set
/// and validated, with its warnings: what `gaitopt solve --config CONFIG
/// --FIELD VALUE …` solves.
pub(crate) fn spec_of(
    config: Option<&Path>,
    fields: &Bound<'_, PyDict>,
) -> PyResult<(ProblemSpec, Vec<String>)> {
    let base = gaitopt_cli::problem::base_spec(config).map_err(|e| value_error(&e))?;
    let (patch, leg) = patch_of(fields)?;
    gaitopt_cli::problem::spec_from_patch(&base, leg, &patch).map_err(|e| value_error(&e))
}

/// Every name a spec keyword argument may have: the written fields, the
/// keys of the `model` table and the aliases.
pub(crate) fn field_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = FlatSpec::FIELDS
        .iter()
        .copied()
        .filter(|f| *f != "meta")
        .collect();
    names.extend(MODEL_FIELDS);
    names.extend(ALIASES.iter().map(|(a, _)| *a));
    names.dedup();
    names
}
