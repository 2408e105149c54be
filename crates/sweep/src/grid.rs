//! Grid axes over numeric [`ProblemSpec`] fields, and setting a field at a
//! grid point.

use super::SweepError;
use gaitopt::spec::wire::canonical;
use gaitopt::spec::{ProblemSpec, SpecPatch};
use serde::{Deserialize, Serialize};

/// Longest accepted axis.
pub const MAX_AXIS_POINTS: usize = 100_000;

/// One axis: a spec field and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The field as given (`speed`, `stride_length`, `stiffness`, …).
    pub field: String,
    /// The values, in order.
    pub values: Vec<f64>,
}

/// The full grid: the cartesian product of its axes (first axis slowest in
/// row-major point numbering).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The axes.
    pub axes: Vec<Axis>,
}

fn err(field: &str, msg: impl Into<String>) -> SweepError {
    SweepError::Grid {
        field: field.to_string(),
        message: msg.into(),
    }
}

fn number(field: &str, s: &str) -> Result<f64, SweepError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| err(field, format!("`{}` is not a number", s.trim())))?;
    if !v.is_finite() {
        return Err(err(field, format!("`{}` is not finite", s.trim())));
    }
    Ok(v)
}

fn count(field: &str, s: &str) -> Result<usize, SweepError> {
    let n: usize = s.trim().parse().map_err(|_| {
        err(
            field,
            format!("point count `{}` is not an integer", s.trim()),
        )
    })?;
    if n == 0 {
        return Err(err(field, "empty axis (0 points)"));
    }
    if n > MAX_AXIS_POINTS {
        return Err(err(field, format!("{n} points, at most {MAX_AXIS_POINTS}")));
    }
    Ok(n)
}

/// `x` rounded to 15 significant digits, so `0.2:2.0:6` gives 0.92 rather
/// than 0.9200000000000002 (a change below 1e-15 relative).
fn tidy(x: f64) -> f64 {
    format!("{x:.14e}").parse().unwrap_or(x)
}

/// Values of an axis spec: `a:b:n` (linear, both ends included), `log:a:b:n`
/// (geometric, a, b > 0), `[x1, x2, …]` (a list) or a single number.
pub fn parse_values(field: &str, spec: &str) -> Result<Vec<f64>, SweepError> {
    let s = spec.trim();
    if s.is_empty() {
        return Err(err(field, "empty axis"));
    }
    if let Some(inner) = s.strip_prefix('[') {
        let inner = inner
            .strip_suffix(']')
            .ok_or_else(|| err(field, format!("list `{s}` lacks its closing `]`")))?;
        let vals = inner
            .split(',')
            .filter(|t| !t.trim().is_empty())
            .map(|t| number(field, t))
            .collect::<Result<Vec<_>, _>>()?;
        if vals.is_empty() {
            return Err(err(field, "empty list"));
        }
        return Ok(vals);
    }
    let (log, rest) = match s.strip_prefix("log:") {
        Some(r) => (true, r),
        None => (false, s),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    match parts.as_slice() {
        [one] if !log => Ok(vec![number(field, one)?]),
        [a, b, n] => {
            let (a, b, n) = (number(field, a)?, number(field, b)?, count(field, n)?);
            if log && (a <= 0.0 || b <= 0.0) {
                return Err(err(field, "log axis needs a, b > 0"));
            }
            Ok((0..n)
                .map(|i| {
                    if n == 1 {
                        return a;
                    }
                    let t = i as f64 / (n - 1) as f64;
                    if i == n - 1 {
                        b
                    } else if log {
                        tidy((a.ln() + t * (b.ln() - a.ln())).exp())
                    } else {
                        tidy(a + t * (b - a))
                    }
                })
                .collect())
        }
        _ => Err(err(
            field,
            format!("axis `{s}`: expected a:b:n, log:a:b:n, [x1,x2,...] or a number"),
        )),
    }
}

/// Parse a `--grid FIELD=SPEC` flag.
pub fn parse_flag(flag: &str) -> Result<Axis, SweepError> {
    let (field, spec) = flag
        .split_once('=')
        .ok_or_else(|| err(flag, "expected FIELD=SPEC, e.g. speed=0.2:2.0:10"))?;
    let field = field.trim();
    if field.is_empty() {
        return Err(err(flag, "no field name before `=`"));
    }
    Ok(Axis {
        field: field.to_string(),
        values: parse_values(field, spec)?,
    })
}

/// An axis from a `[sweep.grid]` entry: a spec string or an array of numbers.
pub fn from_toml(field: &str, v: &toml::Value) -> Result<Axis, SweepError> {
    let values = match v {
        toml::Value::String(s) => parse_values(field, s)?,
        toml::Value::Array(a) => {
            let vals = a
                .iter()
                .map(|x| match x {
                    toml::Value::Float(f) if f.is_finite() => Ok(*f),
                    toml::Value::Integer(i) => Ok(*i as f64),
                    other => Err(err(field, format!("list entry {other} is not a number"))),
                })
                .collect::<Result<Vec<_>, _>>()?;
            if vals.is_empty() {
                return Err(err(field, "empty list"));
            }
            vals
        }
        toml::Value::Float(f) if f.is_finite() => vec![*f],
        toml::Value::Integer(i) => vec![*i as f64],
        other => {
            return Err(err(
                field,
                format!("{other} is not an axis (a string such as \"0.2:2:10\" or a list)"),
            ))
        }
    };
    Ok(Axis {
        field: field.to_string(),
        values,
    })
}

/// `base` with `field` set to `value` through a [`SpecPatch`] (so every
/// numeric field works, with its aliases, and an unknown or non-numeric one
/// is an error naming it). Integral values are written as integers so
/// integer fields (`intervals`, `starts`, …) work.
pub fn set_field(base: &ProblemSpec, field: &str, value: f64) -> Result<ProblemSpec, SweepError> {
    let key = canonical(field);
    let table = base.to_table();
    let current = match key.strip_prefix("model.") {
        Some(k) => table
            .get("model")
            .and_then(|m| m.as_table())
            .and_then(|m| m.get(k)),
        None => table.get(key),
    };
    match current {
        Some(toml::Value::Integer(_)) | Some(toml::Value::Float(_)) | None => {}
        Some(toml::Value::String(s)) if key == "stride_length" && s == "free" => {
            return Err(err(
                field,
                "is free (stride_length = \"free\": the solver chooses D at each point); an axis over it contradicts that: fix stride_length, or sweep stride_length_min/stride_length_max",
            ));
        }
        Some(other) => {
            let kind = match other {
                toml::Value::Boolean(_) => "a boolean",
                toml::Value::String(_) => "a string",
                toml::Value::Array(_) => "a list",
                _ => "a table",
            };
            return Err(err(
                field,
                format!("not a numeric field (it is {kind}: {other})"),
            ));
        }
    }
    if !value.is_finite() {
        return Err(err(field, format!("{value} is not finite")));
    }
    let num = if value.fract() == 0.0 && value.abs() < 9e15 {
        toml::Value::Integer(value as i64)
    } else {
        toml::Value::Float(value)
    };
    let mut patch = SpecPatch::new();
    patch
        .set(key, num)
        .map_err(|_| err(field, "unknown spec field"))?;
    let spec = patch
        .apply(base)
        .map_err(|e| err(field, format!("cannot take {value}: {e}")))?;
    let used = match key {
        "model.stiffness" => spec.model.kind.is_springy(),
        "model.knee_regularization" => spec.model.kind.is_kneed(),
        _ => true,
    };
    if !used {
        return Err(err(
            field,
            format!(
                "has no effect on the {} model (an axis over it would repeat one problem)",
                spec.model.kind.name()
            ),
        ));
    }
    Ok(spec)
}

impl Grid {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid has no axis.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// Sizes of the axes.
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.values.len()).collect()
    }

    /// Row-major linear index of a multi-index.
    pub fn linear(&self, idx: &[usize]) -> usize {
        idx.iter()
            .zip(self.shape())
            .fold(0, |acc, (&i, n)| acc * n + i)
    }

    /// The values of a point.
    pub fn values(&self, idx: &[usize]) -> Vec<f64> {
        idx.iter()
            .zip(&self.axes)
            .map(|(&i, a)| a.values[i])
            .collect()
    }

    /// The spec of a point: `base` with every axis field set, validated.
    pub fn spec_at(&self, base: &ProblemSpec, idx: &[usize]) -> Result<ProblemSpec, SweepError> {
        let mut s = base.clone();
        for (a, &i) in self.axes.iter().zip(idx) {
            s = set_field(&s, &a.field, a.values[i])?;
        }
        s.validate().map_err(|e| {
            let desc: Vec<String> = self
                .axes
                .iter()
                .zip(idx)
                .map(|(a, &i)| format!("{} = {}", a.field, a.values[i]))
                .collect();
            SweepError::Point {
                point: desc.join(", "),
                message: e.to_string(),
            }
        })?;
        Ok(s)
    }

    /// Check the axes: at least one, distinct fields, none empty.
    pub fn check(&self) -> Result<(), SweepError> {
        if self.axes.is_empty() {
            return Err(err(
                "grid",
                "empty grid: give --grid FIELD=SPEC or a [sweep.grid] table",
            ));
        }
        for (i, a) in self.axes.iter().enumerate() {
            if a.values.is_empty() {
                return Err(err(&a.field, "empty axis"));
            }
            if self.axes[..i]
                .iter()
                .any(|b| canonical(&b.field) == canonical(&a.field))
            {
                return Err(err(&a.field, "field given on two axes"));
            }
        }
        if self.len() > 10_000_000 {
            return Err(err("grid", format!("{} points is too many", self.len())));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse() {
        assert_eq!(parse_values("v", "0:1:3").unwrap(), vec![0.0, 0.5, 1.0]);
        assert_eq!(
            parse_values("v", "0.2:2.0:6").unwrap(),
            vec![0.2, 0.56, 0.92, 1.28, 1.64, 2.0]
        );
        let l = parse_values("v", "log:1:100:3").unwrap();
        assert!((l[1] - 10.0).abs() < 1e-12 && l[2] == 100.0);
        assert_eq!(parse_values("v", "[1, 2.5]").unwrap(), vec![1.0, 2.5]);
        assert!(parse_values("v", "[]").is_err());
        assert!(parse_values("v", "0:1:0").is_err());
        assert!(parse_values("v", "a:1:2").is_err());
    }

    #[test]
    fn fields_set_through_serde() {
        let b = ProblemSpec::default_case();
        assert_eq!(set_field(&b, "speed", 0.7).unwrap().speed, 0.7);
        assert_eq!(
            set_field(&b, "intervals", 30.0).unwrap().solver.intervals,
            30
        );
        assert_eq!(set_field(&b, "f0", 2.0).unwrap().muscle.f0, Some(2.0));
        let mut springy = b.clone();
        springy.model.kind = gaitopt::model::ModelKind::SpringyTelescoping;
        assert_eq!(
            set_field(&springy, "stiffness", 50.0)
                .unwrap()
                .model
                .stiffness,
            Some(50.0)
        );
        let e = set_field(&b, "stiffness", 50.0).unwrap_err().to_string();
        assert!(e.contains("stiffness") && e.contains("no effect"), "{e}");
        let e = set_field(&b, "sped", 1.0).unwrap_err().to_string();
        assert!(e.contains("sped") && e.contains("unknown"), "{e}");
        let e = set_field(&b, "cost", 1.0).unwrap_err().to_string();
        assert!(e.contains("cost") && e.contains("numeric"), "{e}");
        assert!(set_field(&b, "intervals", 20.5).is_err());
    }
}
