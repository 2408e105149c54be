//! Variable layout of the transcribed NLP.
//!
//! Per phase: its duration τ, then its nodes. A collocated phase (single or
//! double stance) has `intervals + 1` nodes, each `[x, y, vx, vy, (F_c[, Ḟ_c])...]`
//! with the force (and, for springy legs, the force rate) of each leg in
//! contact; a flight phase has one node, its start state `[x, y, vx, vy]`, and
//! is mapped to its end by the exact ballistic arc. Last come the two foot
//! positions x_c1, x_c2; with a free stride length ([`FreeStride`]) then D
//! and, for each leg whose stance wraps past the stride end, its next
//! footfall x_c' (= x_c + D by a linear row), so that D enters only linear
//! rows and the node function never sees it.

use crate::gait::structure::{PhaseKind, Structure};

/// Number of state variables per node: x, y, vx, vy.
pub const STATE: usize = 4;

/// A leg in contact during a phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// 0 or 1.
    pub leg: usize,
    /// The foot sits at x_c[leg] + foot_shift; D for the part of a wrapped
    /// stance that belongs to the next stride's footfall, else 0 (with a
    /// free stride, the initial D: starting points use it).
    pub foot_shift: f64,
    /// Index of the foot-position variable this contact stands on: x_c[leg],
    /// or with a free stride and a nonzero shift, the next footfall x_c'.
    pub foot: usize,
    /// Constant added to `x[foot]`: `foot_shift` with a fixed stride, 0 on
    /// a free stride's next footfall.
    pub foot_offset: f64,
}

impl Contact {
    /// The foot's horizontal position at the point `x`.
    #[inline]
    pub fn position(&self, x: &[f64]) -> f64 {
        x[self.foot] + self.foot_offset
    }
}

/// A free stride length: D is a decision variable, T = D/V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeStride {
    /// Index of the variable D.
    pub index: usize,
    /// Per leg, the index of its next footfall x_c' = x_c + D (legs whose
    /// stance wraps past the stride end).
    pub next_foot: [Option<usize>; 2],
    /// The fixed speed V.
    pub speed: f64,
    /// D_min.
    pub min: f64,
    /// D_max.
    pub max: f64,
}

/// The slack variables of an exact work cost: one s ≥ [P]⁺ per quadrature
/// point of every collocated phase and contact (Simpson's nodes, then its
/// interval midpoints).
#[derive(Debug, Clone, PartialEq)]
pub struct WorkSlacks {
    /// Per phase, the index of its first slack (`None` for flight).
    pub first: Vec<Option<usize>>,
}

impl WorkSlacks {
    /// Quadrature points per contact of a phase of `intervals` intervals:
    /// its nodes and its midpoints.
    pub fn points(intervals: usize) -> usize {
        2 * intervals + 1
    }

    /// Index of the slack of contact `c` at quadrature point `q` of phase
    /// `p` (q ≤ n: node q; q > n: midpoint q − n − 1).
    pub fn index(&self, layout: &Layout, p: usize, c: usize, q: usize) -> usize {
        let first = self.first[p].expect("a collocated phase");
        first + c * Self::points(layout.phases[p].intervals) + q
    }
}

/// One phase's slice of the variable vector.
#[derive(Debug, Clone)]
pub struct PhaseLayout {
    /// The phase kind.
    pub kind: PhaseKind,
    /// Index of the duration variable τ.
    pub duration: usize,
    /// Collocation intervals; 0 for flight.
    pub intervals: usize,
    /// Index of the first variable of node 0.
    pub first_node: usize,
    /// Legs in contact, in increasing leg order.
    pub contacts: Vec<Contact>,
    /// Variables per contact per node: 1 (F) or 2 (F, Ḟ).
    pub per_contact: usize,
}

impl PhaseLayout {
    /// Number of nodes: intervals + 1, or 1 for flight.
    pub fn nodes(&self) -> usize {
        self.intervals + 1
    }
    /// Variables per node.
    pub fn node_stride(&self) -> usize {
        STATE + self.per_contact * self.contacts.len()
    }
    /// Index of the first variable (x) of node `k`.
    pub fn node(&self, k: usize) -> usize {
        self.first_node + k * self.node_stride()
    }
    /// Index of the force of contact `c` at node `k`.
    pub fn force(&self, k: usize, c: usize) -> usize {
        self.node(k) + STATE + self.per_contact * c
    }
    /// Index of the force rate Ḟ of contact `c` at node `k` (springy legs).
    pub fn force_rate(&self, k: usize, c: usize) -> Option<usize> {
        (self.per_contact == 2).then(|| self.force(k, c) + 1)
    }
    /// Index of the last node's x.
    pub fn last_node(&self) -> usize {
        self.node(self.intervals)
    }
    /// The state (x, y, vx, vy) at the phase's end: its last node, or the
    /// exact ballistic arc of flight from its start.
    pub fn end_state(&self, x: &[f64]) -> [f64; 4] {
        if self.is_collocated() {
            let b = self.last_node();
            [x[b], x[b + 1], x[b + 2], x[b + 3]]
        } else {
            let b = self.node(0);
            let t = x[self.duration];
            [
                x[b] + x[b + 2] * t,
                x[b + 1] + x[b + 3] * t - 0.5 * t * t,
                x[b + 2],
                x[b + 3] - t,
            ]
        }
    }
    /// Whether the phase is collocated (has stance dynamics).
    pub fn is_collocated(&self) -> bool {
        self.kind != PhaseKind::Flight
    }
    /// Position of `leg` among the contacts, if in contact.
    pub fn contact_index(&self, leg: usize) -> Option<usize> {
        self.contacts.iter().position(|c| c.leg == leg)
    }
}

/// The whole variable layout.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The structure transcribed.
    pub structure: Structure,
    /// Phases in stride order.
    pub phases: Vec<PhaseLayout>,
    /// Indices of x_c1 and x_c2.
    pub foot: [usize; 2],
    /// Total number of variables.
    pub n: usize,
    /// Stride length D (with a free stride, the initial D).
    pub stride_length: f64,
    /// Period T (with a free stride, of the initial D).
    pub period: f64,
    /// The free stride length's variables, if D is free.
    pub free_stride: Option<FreeStride>,
    /// Variables per contact per node (1, or 2 for springy legs).
    pub per_contact: usize,
    /// The slacks of an exact work cost, if the cost is exact.
    pub work_slacks: Option<WorkSlacks>,
    /// Periodic (one stride, its end is its start shifted by D), or open
    /// (a transition: fixed states at both ends, [`super::open`]).
    pub ends: Ends,
}

/// How a layout's two ends are joined.
#[derive(Debug, Clone, PartialEq)]
pub enum Ends {
    /// One periodic stride: the last phase leads into the first.
    Periodic,
    /// A transition of several strides between two gaits' boundary states.
    Open(Box<super::open::Junctions>),
}

/// One node of a leg's stance, in time order: (phase, node index, contact index).
pub type ChainNode = (usize, usize, usize);

impl Layout {
    /// Lay out the variables for `structure`.
    pub fn new(
        structure: &Structure,
        single_intervals: usize,
        double_intervals: usize,
        stride_length: f64,
        period: f64,
        per_contact: usize,
    ) -> Self {
        let kinds = structure.phases();
        // Foot shifts: phases of a wrapped contact block that precede the wrap
        // (in block order from touchdown) lie at the end of the stride and use
        // the next footfall, x_c + D.
        let mut shift = vec![[0.0f64; 2]; kinds.len()];
        for (leg, _) in [0usize, 1].iter().enumerate() {
            let (block, wraps) = structure.contact_block(leg);
            if wraps {
                for w in block.windows(2) {
                    shift[w[0]][leg] = stride_length;
                    if w[1] < w[0] {
                        break;
                    }
                }
            }
        }
        let mut phases = Vec::with_capacity(kinds.len());
        let mut next = 0usize;
        for (p, &kind) in kinds.iter().enumerate() {
            let intervals = match kind {
                PhaseKind::Flight => 0,
                PhaseKind::Double => double_intervals,
                _ => single_intervals,
            };
            let contacts: Vec<Contact> = kind
                .contacts()
                .iter()
                .map(|&leg| Contact {
                    leg,
                    foot_shift: shift[p][leg],
                    foot: usize::MAX,
                    foot_offset: shift[p][leg],
                })
                .collect();
            let duration = next;
            let first_node = next + 1;
            let layout = PhaseLayout {
                kind,
                duration,
                intervals,
                first_node,
                contacts,
                per_contact,
            };
            next = first_node + layout.nodes() * layout.node_stride();
            phases.push(layout);
        }
        let foot = [next, next + 1];
        for c in phases.iter_mut().flat_map(|p| p.contacts.iter_mut()) {
            c.foot = foot[c.leg];
        }
        Layout {
            structure: structure.clone(),
            phases,
            foot,
            n: next + 2,
            stride_length,
            period,
            free_stride: None,
            per_contact,
            work_slacks: None,
            ends: Ends::Periodic,
        }
    }

    /// Mark every work slack of `x` unset (NaN), for
    /// [`super::GaitNlp::with_work_slacks`] to lay out from the point.
    pub fn unset_work_slacks(&self, x: &mut [f64]) {
        let Some(ws) = &self.work_slacks else {
            return;
        };
        for (p, ph) in self.phases.iter().enumerate() {
            if let Some(first) = ws.first[p] {
                let count = ph.contacts.len() * WorkSlacks::points(ph.intervals);
                x[first..first + count].fill(f64::NAN);
            }
        }
    }

    /// Append the slacks of an exact work cost ([`WorkSlacks`]).
    pub fn with_work_slacks(mut self) -> Self {
        let mut first = Vec::with_capacity(self.phases.len());
        for ph in &self.phases {
            if ph.is_collocated() {
                first.push(Some(self.n));
                self.n += ph.contacts.len() * WorkSlacks::points(ph.intervals);
            } else {
                first.push(None);
            }
        }
        self.work_slacks = Some(WorkSlacks { first });
        self
    }

    /// Free the stride length at speed `speed` within [min, max]: append D
    /// and the next footfalls, and put the shifted contacts on them.
    pub fn with_free_stride(mut self, speed: f64, min: f64, max: f64) -> Self {
        let index = self.n;
        self.n += 1;
        let mut next_foot = [None, None];
        for ph in &mut self.phases {
            for c in &mut ph.contacts {
                if c.foot_shift != 0.0 {
                    let i = *next_foot[c.leg].get_or_insert_with(|| {
                        self.n += 1;
                        self.n - 1
                    });
                    c.foot = i;
                    c.foot_offset = 0.0;
                }
            }
        }
        self.free_stride = Some(FreeStride {
            index,
            next_foot,
            speed,
            min,
            max,
        });
        self
    }

    /// The stride length at the point `x`: D's variable, or the fixed D.
    pub fn stride_length_at(&self, x: &[f64]) -> f64 {
        self.free_stride.map_or(self.stride_length, |f| x[f.index])
    }

    /// The period at the point `x`: D/V with a free stride, else fixed.
    pub fn period_at(&self, x: &[f64]) -> f64 {
        self.free_stride
            .map_or(self.period, |f| x[f.index] / f.speed)
    }

    /// Fill a starting point's free-stride variables: D = the layout's
    /// initial D, and each next footfall x_c + D.
    pub fn fill_free_stride(&self, x: &mut [f64]) {
        if let Some(f) = self.free_stride {
            x[f.index] = self.stride_length;
            for (leg, nf) in f.next_foot.iter().enumerate() {
                if let Some(i) = nf {
                    x[*i] = x[self.foot[leg]] + self.stride_length;
                }
            }
        }
    }

    /// The nodes of `leg`'s stance from touchdown to lift-off, each shared
    /// phase boundary once (the force is continuous across it).
    pub fn stance_chain(&self, leg: usize) -> Vec<ChainNode> {
        let (block, _) = self.structure.contact_block(leg);
        let mut chain = Vec::new();
        for (i, &p) in block.iter().enumerate() {
            let ph = &self.phases[p];
            if !ph.is_collocated() {
                continue;
            }
            let c = ph.contact_index(leg).expect("leg in contact");
            let first = if i == 0 { 0 } else { 1 };
            for k in first..ph.nodes() {
                chain.push((p, k, c));
            }
        }
        chain
    }

    /// The phase after `p` (cyclically) and the x-shift across the boundary:
    /// D when `p` is the last phase (periodicity), else 0. `None` after the
    /// last phase of an open layout.
    pub fn successor(&self, p: usize) -> Option<(usize, f64)> {
        match (p + 1 == self.phases.len(), &self.ends) {
            (false, _) => Some((p + 1, 0.0)),
            (true, Ends::Periodic) => Some((0, self.stride_length)),
            (true, Ends::Open(_)) => None,
        }
    }

    /// Every leg's stance chains, each in time order: one per leg for a
    /// periodic stride ([`Layout::stance_chain`]), one per footfall for an
    /// open layout (a leg's phases in contact, run by run).
    pub fn stance_chains(&self) -> Vec<Vec<ChainNode>> {
        if matches!(self.ends, Ends::Periodic) {
            return (0..2).map(|leg| self.stance_chain(leg)).collect();
        }
        let mut chains = Vec::new();
        for leg in 0..2 {
            let mut run: Vec<ChainNode> = Vec::new();
            for (p, ph) in self.phases.iter().enumerate() {
                match ph.contact_index(leg) {
                    Some(c) => {
                        let first = if run.is_empty() { 0 } else { 1 };
                        run.extend((first..ph.nodes()).map(|k| (p, k, c)));
                    }
                    None if !run.is_empty() => chains.push(std::mem::take(&mut run)),
                    None => {}
                }
            }
            if !run.is_empty() {
                chains.push(run);
            }
        }
        chains
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walking_layout_shifts_the_wrapped_foot_and_counts_variables() {
        let s = Structure::walking();
        let l = Layout::new(&s, 10, 4, 1.4, 3.5, 1);
        // s1: 1 + 11*5, d: 1 + 5*6, s2: 1 + 11*5, d: 1 + 5*6, feet 2
        assert_eq!(l.n, 56 + 31 + 56 + 31 + 2);
        let last = &l.phases[3];
        assert_eq!(last.contacts[0].leg, 0);
        assert_eq!(last.contacts[0].foot_shift, 1.4);
        assert_eq!(last.contacts[1].foot_shift, 0.0);
        assert_eq!(l.phases[1].contacts[0].foot_shift, 0.0);
        assert_eq!(l.phases[0].contacts[0].foot_shift, 0.0);
        // leg 1's stance: final d, s1, first d; boundaries once
        let chain = l.stance_chain(0);
        assert_eq!(chain.len(), 5 + 10 + 4);
        assert_eq!(chain[0], (3, 0, 0));
        assert_eq!(chain[5], (0, 1, 0));
        assert_eq!(*chain.last().unwrap(), (1, 4, 0));
        // springy legs carry F and Ḟ
        let l2 = Layout::new(&s, 10, 4, 1.4, 3.5, 2);
        assert_eq!(l2.phases[1].node_stride(), 8);
        assert_eq!(
            l2.phases[1].force_rate(0, 1),
            Some(l2.phases[1].first_node + 7)
        );
    }
}
