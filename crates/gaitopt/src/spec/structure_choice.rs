//! Which primary structures a search solves.

use crate::gait::structure::Structure;
use serde::{Deserialize, Serialize};

/// Which gait structures to search.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum StructureChoice {
    /// Try every structure of [`super::ProblemSpec::auto_structures`] and
    /// keep the cheapest.
    #[default]
    Auto,
    /// Only this primary structure.
    Fixed(Structure),
}

impl Serialize for StructureChoice {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            StructureChoice::Auto => s.serialize_str("auto"),
            StructureChoice::Fixed(st) => st.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for StructureChoice {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

impl std::str::FromStr for StructureChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.trim().eq_ignore_ascii_case("auto") {
            Ok(StructureChoice::Auto)
        } else {
            s.parse::<Structure>()
                .map(StructureChoice::Fixed)
                .map_err(|e| format!("structure `{s}`: {e} (or use `auto`)"))
        }
    }
}
