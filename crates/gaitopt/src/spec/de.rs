//! Deserialisers of the spec fields whose errors would otherwise be
//! serde's generic "data did not match any variant of untagged enum".

use super::MAX_AUTO_STRUCTURES;
use super::MAX_G_COEFFICIENTS;
use crate::cost::GFunction;
use crate::gait::structure::Structure;
use crate::model::{ModelKind, ModelSpec};
use serde::Serialize;

use serde::de::{Error, MapAccess, SeqAccess, Visitor};
use std::fmt;

const MODEL_NAMES: &str = "telescoping, kneed, springy-telescoping, springy-kneed";
const MODEL_KEYS: &str = "kind, stiffness, knee_regularization";

/// `model = "kneed"` or `model = { kind = "…", stiffness = …, knee_regularization = … }`.
pub fn model<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ModelSpec, D::Error> {
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = ModelSpec;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(
                f,
                "`model`: a model name ({MODEL_NAMES}) or a table with keys {MODEL_KEYS}"
            )
        }
        fn visit_str<E: Error>(self, s: &str) -> Result<ModelSpec, E> {
            kind(s).map(|kind| ModelSpec {
                kind,
                ..ModelSpec::default()
            })
        }
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<ModelSpec, A::Error> {
            let mut out = ModelSpec::default();
            let mut has_kind = false;
            while let Some(key) = m.next_key::<String>()? {
                let dup = || A::Error::custom(format!("`model.{key}` is given twice"));
                match key.as_str() {
                    "kind" => {
                        if has_kind {
                            return Err(dup());
                        }
                        let s: String = m.next_value().map_err(|e| {
                            A::Error::custom(format!(
                                "`model.kind`: {e}; expected one of: {MODEL_NAMES}"
                            ))
                        })?;
                        out.kind = kind(&s)?;
                        has_kind = true;
                    }
                    "stiffness" | "knee_regularization" => {
                        let v: f64 = m
                            .next_value()
                            .map_err(|e| A::Error::custom(format!("`model.{key}`: {e}")))?;
                        let slot = if key == "stiffness" {
                            &mut out.stiffness
                        } else {
                            &mut out.knee_regularization
                        };
                        if slot.replace(v).is_some() {
                            return Err(dup());
                        }
                    }
                    other => {
                        return Err(A::Error::custom(format!(
                        "unknown key `model.{}` in the `model` table; allowed keys: {MODEL_KEYS}",
                        clip(other)
                    )))
                    }
                }
            }
            if !has_kind {
                return Err(A::Error::custom(format!(
                    "the `model` table needs `kind` (one of: {MODEL_NAMES})"
                )));
            }
            Ok(out)
        }
    }
    d.deserialize_any(V)
}

fn kind<E: Error>(s: &str) -> Result<ModelKind, E> {
    ModelKind::parse(s).ok_or_else(|| {
        E::custom(format!(
            "unknown model `{}`, expected one of: {MODEL_NAMES}",
            clip(s)
        ))
    })
}

/// `g = "v^2"` or `g = [0, 0, 1]`.
pub fn g<'de, D: serde::Deserializer<'de>>(d: D) -> Result<GFunction, D::Error> {
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = GFunction;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(
                "`g`: a function of v such as \"v^2\", \"(v-0.5)^2\", \"0.1 + v^2\", \
                 \"minetti-alexander\", or a list of polynomial coefficients",
            )
        }
        fn visit_str<E: Error>(self, s: &str) -> Result<GFunction, E> {
            s.parse()
                .map_err(|e: String| E::custom(format!("`g`: {}", clip(&e))))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut q: A) -> Result<GFunction, A::Error> {
            let mut c = Vec::new();
            while let Some(v) = q
                .next_element::<f64>()
                .map_err(|e| A::Error::custom(format!("`g` coefficient: {e}")))?
            {
                if c.len() == MAX_G_COEFFICIENTS {
                    return Err(A::Error::custom(format!(
                        "`g`: at most {MAX_G_COEFFICIENTS} coefficients (degree ≤ 8)"
                    )));
                }
                c.push(v);
            }
            // trailing zeros are no coefficients (as in the text form)
            while c.len() > 1 && c.last() == Some(&0.0) {
                c.pop();
            }
            Ok(GFunction::Polynomial(c))
        }
    }
    d.deserialize_any(V)
}

/// `g` as its text form when that reads back exactly, else as the list
/// of coefficients (the text form of e.g. `[1, -1e-300]` does not re-parse).
pub fn ser_g<S: serde::Serializer>(g: &GFunction, s: S) -> Result<S::Ok, S::Error> {
    match g {
        GFunction::Polynomial(c) if text_form_differs(g, c) => c.serialize(s),
        _ => g.serialize(s),
    }
}

fn text_form_differs(g: &GFunction, c: &[f64]) -> bool {
    let mut c = c.to_vec();
    while c.len() > 1 && c.last() == Some(&0.0) {
        c.pop();
    }
    match g.to_string().parse::<GFunction>() {
        Ok(GFunction::Polynomial(mut back)) => {
            while back.len() > 1 && back.last() == Some(&0.0) {
                back.pop();
            }
            back != c
        }
        _ => true,
    }
}

/// `auto_structures = ["s1 f s2 f", …]`, de-duplicated (first occurrence
/// kept) and capped at [`MAX_AUTO_STRUCTURES`] distinct entries.
pub fn structures<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Structure>, D::Error> {
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = Vec<Structure>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(
                "`auto_structures`: a list of structures such as [\"s1 f s2 f\", \"s1 d s2 d\"]",
            )
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut q: A) -> Result<Vec<Structure>, A::Error> {
            let mut out: Vec<Structure> = Vec::new();
            while let Some(s) = q
                .next_element::<String>()
                .map_err(|e| A::Error::custom(format!("`auto_structures`: {e}")))?
            {
                let st: Structure = s.parse().map_err(|e| {
                    A::Error::custom(format!("`auto_structures`: `{}`: {e}", clip(&s)))
                })?;
                if !out.contains(&st) {
                    if out.len() == MAX_AUTO_STRUCTURES {
                        return Err(A::Error::custom(format!(
                            "`auto_structures`: at most {MAX_AUTO_STRUCTURES} distinct structures (the primary ones: {})",
                            primary_list()
                        )));
                    }
                    out.push(st);
                }
            }
            Ok(out)
        }
    }
    d.deserialize_seq(V)
}

/// At most 80 characters of `s`, for error messages that echo input.
pub fn clip(s: &str) -> String {
    if s.chars().count() <= 80 {
        s.to_string()
    } else {
        let head: String = s.chars().take(80).collect();
        format!("{head}…")
    }
}

/// The primary structures, as a comma-separated list for messages.
pub fn primary_list() -> String {
    Structure::all_primary()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// `stride_length` as written: a number of leg lengths, or `"free"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StrideLength {
    /// A fixed D.
    Value(f64),
    /// D is optimised.
    Free,
}

impl Serialize for StrideLength {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            StrideLength::Value(v) => s.serialize_f64(*v),
            StrideLength::Free => s.serialize_str("free"),
        }
    }
}

impl<'de> serde::Deserialize<'de> for StrideLength {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = StrideLength;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("`stride_length`: a number (leg lengths) or \"free\"")
            }
            fn visit_f64<E: Error>(self, v: f64) -> Result<StrideLength, E> {
                Ok(StrideLength::Value(v))
            }
            fn visit_i64<E: Error>(self, v: i64) -> Result<StrideLength, E> {
                Ok(StrideLength::Value(v as f64))
            }
            fn visit_u64<E: Error>(self, v: u64) -> Result<StrideLength, E> {
                Ok(StrideLength::Value(v as f64))
            }
            fn visit_str<E: Error>(self, s: &str) -> Result<StrideLength, E> {
                if s.trim() == "free" {
                    Ok(StrideLength::Free)
                } else {
                    Err(E::custom(format!(
                        "`stride_length`: `{}` is neither a number (leg lengths) nor \"free\"",
                        clip(s)
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}
