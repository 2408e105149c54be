//! Open layouts: several strides of one structure laid end to end, from one
//! periodic gait's state at its stride end to another's at its stride start
//! (a transition, [`crate::transition`]).
//!
//! Unlike a periodic stride, nothing wraps: each run of phases in which a
//! leg stays on the ground is one footfall with a foot variable of its own,
//! and the ends are fixed by the [`Junctions`] rows
//! ([`super::families::junction`]) instead of periodicity.

use super::layout::{ChainNode, Contact, Ends, Layout, PhaseLayout};
use super::warm::Seed;
use crate::gait::structure::{PhaseKind, Structure};
use serde::{Deserialize, Serialize};

/// A leg on the ground at a junction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegBoundary {
    /// 0 or 1.
    pub leg: usize,
    /// The body's horizontal offset from the foot, x − x_c.
    pub offset: f64,
    /// The leg force F.
    pub force: f64,
    /// Its rate Ḟ (springy legs: a state, continuous within a stance).
    pub force_rate: Option<f64>,
}

/// A gait's state at a stride boundary: the body's, and each leg's on the
/// ground there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// y, ẋ, ẏ (x is relative: 0 at the transition's start).
    pub state: [f64; 3],
    /// The legs on the ground at the boundary (on that gait's side).
    pub legs: Vec<LegBoundary>,
}

impl Boundary {
    /// The state at the end of `seed`'s stride: its last phase's end, with
    /// the legs on the ground in that phase.
    pub fn end_of(seed: &Seed) -> Boundary {
        let lay = seed_layout(seed);
        let x = &seed.x;
        let p = lay.phases.len() - 1;
        let ph = &lay.phases[p];
        let e = ph.end_state(x);
        let k = ph.intervals;
        Boundary {
            state: [e[1], e[2], e[3]],
            legs: legs_at(ph, x, e[0], k),
        }
    }

    /// The state at the start of `seed`'s stride: its first node, with the
    /// legs on the ground in its first phase.
    pub fn start_of(seed: &Seed) -> Boundary {
        let lay = seed_layout(seed);
        let x = &seed.x;
        let ph = &lay.phases[0];
        let b = ph.node(0);
        Boundary {
            state: [x[b + 1], x[b + 2], x[b + 3]],
            legs: legs_at(ph, x, x[b], 0),
        }
    }

    /// This boundary's leg `leg`, if it is on the ground.
    pub fn leg(&self, leg: usize) -> Option<&LegBoundary> {
        self.legs.iter().find(|l| l.leg == leg)
    }
}

/// The legs of phase `ph` at node `k`, the body at horizontal position `bx`.
fn legs_at(ph: &PhaseLayout, x: &[f64], bx: f64, k: usize) -> Vec<LegBoundary> {
    if !ph.is_collocated() {
        return Vec::new();
    }
    ph.contacts
        .iter()
        .enumerate()
        .map(|(c, ct)| LegBoundary {
            leg: ct.leg,
            offset: bx - ct.position(x),
            force: x[ph.force(k, c)],
            force_rate: ph.force_rate(k, c).map(|i| x[i]),
        })
        .collect()
}

/// The periodic layout `seed.x` was solved on (its leading variables: a
/// free stride's and the work slacks come after them).
pub fn seed_layout(seed: &Seed) -> Layout {
    Layout::new(
        &seed.structure,
        seed.single_intervals,
        seed.double_intervals,
        seed.stride_length,
        seed.period,
        seed.per_contact,
    )
}

/// The two ends of a transition, the distance it covers, and where each
/// of its strides but the last ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Junctions {
    /// The gait it leaves, at its stride end.
    pub start: Boundary,
    /// The gait it joins, at its stride start.
    pub end: Boundary,
    /// Distance from start to end (the body's x at the end; x(0) = 0).
    pub distance: f64,
    /// The strides' ends before the last: each stride covers its planned
    /// length in its planned period (the last one's follow from the totals).
    pub stride_ends: Vec<StrideEnd>,
}

/// The end of one stride of an open layout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StrideEnd {
    /// Its first and last phase.
    pub phases: (usize, usize),
    /// The body's x at its end (x(0) = 0).
    pub x: f64,
    /// Its duration, Σ τ over its phases.
    pub duration: f64,
}

impl Layout {
    /// `strides` strides of `structure` laid end to end, covering
    /// `distance` in `duration`, with fixed ends `junctions`. Each run of
    /// phases in which a leg stays on the ground stands on one foot
    /// variable (appended after the phases, in the order the runs start).
    #[allow(clippy::too_many_arguments)]
    pub fn open(
        structure: &Structure,
        strides: usize,
        single_intervals: usize,
        double_intervals: usize,
        distance: f64,
        duration: f64,
        per_contact: usize,
        junctions: Junctions,
    ) -> Layout {
        let kinds: Vec<PhaseKind> = (0..strides.max(1))
            .flat_map(|_| structure.phases().iter().copied())
            .collect();
        let mut phases = Vec::with_capacity(kinds.len());
        let mut next = 0usize;
        for &kind in &kinds {
            let intervals = match kind {
                PhaseKind::Flight => 0,
                PhaseKind::Double => double_intervals,
                _ => single_intervals,
            };
            let contacts = kind
                .contacts()
                .iter()
                .map(|&leg| Contact {
                    leg,
                    foot_shift: 0.0,
                    foot: usize::MAX,
                    foot_offset: 0.0,
                })
                .collect();
            let ph = PhaseLayout {
                kind,
                duration: next,
                intervals,
                first_node: next + 1,
                contacts,
                per_contact,
            };
            next = ph.first_node + ph.nodes() * ph.node_stride();
            phases.push(ph);
        }
        // one foot per run of contact: a new variable at each touchdown
        let mut foot: [usize; 2] = [usize::MAX; 2];
        let mut current: [Option<usize>; 2] = [None; 2];
        for ph in &mut phases {
            for (leg, cur) in current.iter_mut().enumerate() {
                if ph.contact_index(leg).is_none() {
                    *cur = None;
                }
            }
            for c in &mut ph.contacts {
                let i = *current[c.leg].get_or_insert_with(|| {
                    next += 1;
                    next - 1
                });
                if foot[c.leg] == usize::MAX {
                    foot[c.leg] = i;
                }
                c.foot = i;
            }
        }
        Layout {
            structure: structure.clone(),
            phases,
            foot,
            n: next,
            stride_length: distance,
            period: duration,
            free_stride: None,
            per_contact,
            work_slacks: None,
            ends: Ends::Open(Box::new(junctions)),
        }
    }

    /// The junctions of an open layout.
    pub fn junctions(&self) -> Option<&Junctions> {
        match &self.ends {
            Ends::Open(j) => Some(j),
            Ends::Periodic => None,
        }
    }

    /// Whether a junction fixes the force at stance node `n` (phase, node,
    /// contact): the first node with its leg on the ground in the gait
    /// left, or the last with it on the ground in the gait joined.
    pub fn junction_holds(&self, n: ChainNode) -> bool {
        let Some(j) = self.junctions() else {
            return false;
        };
        let (p, k, c) = n;
        let leg = self.phases[p].contacts[c].leg;
        let last = self.phases.len() - 1;
        (p == 0 && k == 0 && j.start.leg(leg).is_some())
            || (p == last && k == self.phases[p].intervals && j.end.leg(leg).is_some())
    }

    /// The foot variables of an open layout, in the order the runs start:
    /// (leg, index, first phase of the run).
    pub fn footfalls(&self) -> Vec<(usize, usize, usize)> {
        let mut out: Vec<(usize, usize, usize)> = Vec::new();
        for (p, ph) in self.phases.iter().enumerate() {
            for c in &ph.contacts {
                if !out.iter().any(|&(_, i, _)| i == c.foot) {
                    out.push((c.leg, c.foot, p));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ends() -> Junctions {
        let b = Boundary {
            state: [1.0, 0.3, 0.0],
            legs: Vec::new(),
        };
        Junctions {
            start: b.clone(),
            end: b,
            distance: 2.0,
            stride_ends: Vec::new(),
        }
    }

    #[test]
    fn two_walking_strides_stand_on_one_foot_per_footfall() {
        // s1 d s2 d s1 d s2 d: leg 1 on the ground in phases 0-1, 3-5, 7;
        // leg 2 in 1-3, 5-7: five footfalls, each its own variable
        let l = Layout::open(&Structure::walking(), 2, 10, 4, 2.0, 5.0, 1, ends());
        assert_eq!(l.phases.len(), 8);
        let f = l.footfalls();
        assert_eq!(f.len(), 5, "{f:?}");
        let legs: Vec<usize> = f.iter().map(|x| x.0).collect();
        assert_eq!(legs, vec![0, 1, 0, 1, 0]);
        // the last node's x sits right before the feet
        assert_eq!(f[0].1, l.phases[7].last_node() + 6);
        assert_eq!(l.n, f[0].1 + 5);
        // leg 1 in the last d shares no foot with the first s1
        assert_ne!(l.phases[0].contacts[0].foot, l.phases[7].contacts[0].foot);
        assert_eq!(l.phases[3].contacts[0].foot, l.phases[5].contacts[0].foot);
        // the open end has no successor, and chains follow the footfalls
        assert_eq!(l.successor(7), None);
        assert_eq!(l.successor(3), Some((4, 0.0)));
        let chains = l.stance_chains();
        assert_eq!(chains.len(), 5);
        // leg 1's second footfall: d (5 nodes), s1 (10 more), d (4 more)
        assert_eq!(chains[1].len(), 5 + 10 + 4);
    }
}
