//! Primary gait structures (supplement §1): cyclic sequences of single stance
//! `s1`/`s2`, double stance `d` and flight `f`, with at most one stance per leg.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One phase of a stride.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PhaseKind {
    /// Single stance on leg 1.
    #[serde(rename = "s1")]
    Stance1,
    /// Single stance on leg 2.
    #[serde(rename = "s2")]
    Stance2,
    /// Double stance: both feet on the ground.
    #[serde(rename = "d")]
    Double,
    /// Flight: no foot on the ground; the body follows a parabola.
    #[serde(rename = "f")]
    Flight,
}

impl PhaseKind {
    /// The paper's letter for this phase.
    pub fn symbol(self) -> &'static str {
        match self {
            PhaseKind::Stance1 => "s1",
            PhaseKind::Stance2 => "s2",
            PhaseKind::Double => "d",
            PhaseKind::Flight => "f",
        }
    }

    /// Whether leg `leg` (0 or 1) is on the ground during this phase.
    pub fn has_contact(self, leg: usize) -> bool {
        matches!(
            (self, leg),
            (PhaseKind::Stance1, 0) | (PhaseKind::Stance2, 1) | (PhaseKind::Double, _)
        )
    }

    /// The legs on the ground, in increasing order.
    pub fn contacts(self) -> &'static [usize] {
        match self {
            PhaseKind::Stance1 => &[0],
            PhaseKind::Stance2 => &[1],
            PhaseKind::Double => &[0, 1],
            PhaseKind::Flight => &[],
        }
    }

    /// Whether this is a single-stance phase (which must last at least ε_t).
    pub fn is_single_stance(self) -> bool {
        matches!(self, PhaseKind::Stance1 | PhaseKind::Stance2)
    }
}

impl fmt::Display for PhaseKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// Why a structure string was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StructureError {
    /// A token other than `s1`, `s2`, `d`, `f`.
    #[error("unknown phase `{0}`: expected one of s1, s2, d, f")]
    UnknownPhase(String),
    /// No phases at all.
    #[error("a gait structure needs at least one phase")]
    Empty,
    /// The same phase twice in a row (cyclically), which is just one longer phase.
    #[error("phase `{0}` follows itself; merge the two into one phase")]
    Repeated(PhaseKind),
    /// A leg never touches the ground.
    #[error("leg {0} never touches the ground")]
    LegNeverInContact(usize),
    /// A leg has two separate stance phases in one stride.
    #[error("leg {0} has more than one stance phase per stride; the paper allows at most one")]
    TwoStances(usize),
}

/// A primary gait structure such as `s1 d s2 d` (walking).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Structure {
    phases: Vec<PhaseKind>,
}

impl Structure {
    /// Running: `s1 f s2 f`.
    pub fn running() -> Self {
        "s1 f s2 f".parse().expect("valid")
    }
    /// Walking with double support: `s1 d s2 d`.
    pub fn walking() -> Self {
        "s1 d s2 d".parse().expect("valid")
    }
    /// Skipping / galloping: `f s1 d s2`.
    pub fn skipping() -> Self {
        "f s1 d s2".parse().expect("valid")
    }

    /// The six primary structures with at most one stance per leg (supplement §1).
    pub fn all_primary() -> Vec<Structure> {
        [
            "s1 f s2 f",
            "s1 d s2 d",
            "f s1 d s2",
            "s1 d s1 f",
            "s2 d s1 f",
            "s2 d s2 f",
        ]
        .iter()
        .map(|s| s.parse().expect("valid"))
        .collect()
    }

    /// The default set that `auto` searches: running, walking, skipping.
    pub fn default_search_set() -> Vec<Structure> {
        vec![Self::running(), Self::walking(), Self::skipping()]
    }

    /// The phases in stride order.
    pub fn phases(&self) -> &[PhaseKind] {
        &self.phases
    }

    /// If the structure maps onto itself under a leg swap combined with a
    /// half-stride shift (phase i + n/2 is phase i with the legs swapped),
    /// the shift n/2. This is what imposed left–right symmetry needs.
    pub fn half_stride_swap(&self) -> Option<usize> {
        let n = self.phases.len();
        if !n.is_multiple_of(2) {
            return None;
        }
        let swap = |p: PhaseKind| match p {
            PhaseKind::Stance1 => PhaseKind::Stance2,
            PhaseKind::Stance2 => PhaseKind::Stance1,
            other => other,
        };
        (0..n / 2)
            .all(|i| self.phases[i + n / 2] == swap(self.phases[i]))
            .then_some(n / 2)
    }

    /// For leg `leg`, the indices of the phases in which it is on the ground,
    /// in cyclic order starting at touchdown. Also returns whether the contact
    /// block wraps past the end of the stride (then the phases before the
    /// wrap belong to the *next* stride's footfall, shifted by D).
    pub fn contact_block(&self, leg: usize) -> (Vec<usize>, bool) {
        let n = self.phases.len();
        let on: Vec<bool> = self.phases.iter().map(|p| p.has_contact(leg)).collect();
        if on.iter().all(|&c| c) {
            return ((0..n).collect(), false);
        }
        // touchdown: a phase in contact whose predecessor (cyclically) is not
        let start = (0..n)
            .find(|&i| on[i] && !on[(i + n - 1) % n])
            .expect("validated: leg has contact");
        let mut block = Vec::new();
        let mut i = start;
        while on[i] {
            block.push(i);
            i = (i + 1) % n;
            if i == start {
                break;
            }
        }
        let wraps = block.windows(2).any(|w| w[1] < w[0]);
        (block, wraps)
    }
}

impl FromStr for Structure {
    type Err = StructureError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let phases = s
            .split(|c: char| c.is_whitespace() || c == ',' || c == '-')
            .filter(|t| !t.is_empty())
            .map(|t| match t.to_ascii_lowercase().as_str() {
                "s1" => Ok(PhaseKind::Stance1),
                "s2" => Ok(PhaseKind::Stance2),
                "d" => Ok(PhaseKind::Double),
                "f" => Ok(PhaseKind::Flight),
                _ => Err(StructureError::UnknownPhase(t.to_string())),
            })
            .collect::<Result<Vec<_>, _>>()?;
        if phases.is_empty() {
            return Err(StructureError::Empty);
        }
        let n = phases.len();
        if n > 1 {
            for i in 0..n {
                if phases[i] == phases[(i + 1) % n] {
                    return Err(StructureError::Repeated(phases[i]));
                }
            }
        }
        for leg in 0..2 {
            let on: Vec<bool> = phases.iter().map(|p| p.has_contact(leg)).collect();
            if !on.iter().any(|&c| c) {
                return Err(StructureError::LegNeverInContact(leg + 1));
            }
            let touchdowns = (0..n).filter(|&i| on[i] && !on[(i + n - 1) % n]).count();
            if touchdowns > 1 {
                return Err(StructureError::TwoStances(leg + 1));
            }
        }
        Ok(Structure { phases })
    }
}

impl fmt::Display for Structure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s: Vec<&str> = self.phases.iter().map(|p| p.symbol()).collect();
        f.write_str(&s.join(" "))
    }
}

impl Serialize for Structure {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for Structure {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_the_six_primary_structures() {
        let all = Structure::all_primary();
        assert_eq!(all.len(), 6);
        for s in &all {
            let again: Structure = s.to_string().parse().unwrap();
            assert_eq!(&again, s);
        }
    }

    #[test]
    fn rejects_two_stances_per_leg_and_unknown_tokens() {
        assert_eq!(
            "s1 f s1 f".parse::<Structure>(),
            Err(StructureError::TwoStances(1))
        );
        assert!(matches!(
            "s1 x".parse::<Structure>(),
            Err(StructureError::UnknownPhase(_))
        ));
        assert_eq!(
            "s1 f".parse::<Structure>(),
            Err(StructureError::LegNeverInContact(2))
        );
        assert_eq!(
            "s1 s1 d".parse::<Structure>(),
            Err(StructureError::Repeated(PhaseKind::Stance1))
        );
    }

    #[test]
    fn only_running_and_walking_are_half_stride_symmetric() {
        let sym: Vec<String> = Structure::all_primary()
            .into_iter()
            .filter(|s| s.half_stride_swap().is_some())
            .map(|s| s.to_string())
            .collect();
        assert_eq!(sym, ["s1 f s2 f", "s1 d s2 d"]);
    }

    #[test]
    fn walking_leg_one_contact_wraps_the_stride_end() {
        let w = Structure::walking();
        assert_eq!(w.contact_block(0), (vec![3, 0, 1], true));
        assert_eq!(w.contact_block(1), (vec![1, 2, 3], false));
        let r = Structure::running();
        assert_eq!(r.contact_block(0), (vec![0], false));
        assert_eq!(r.contact_block(1), (vec![2], false));
    }
}
