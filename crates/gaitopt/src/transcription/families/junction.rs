//! The fixed ends of an open layout ([`crate::transcription::open`]): the
//! first node is the gait left behind at its stride end, and the last
//! phase's end (its last node, or the exact ballistic arc of flight) is the
//! gait joined at its stride start, the distance on in x.
//!
//! A leg on the ground on both sides of a junction keeps its footfall and
//! its force (and force rate) across it, as within any stance: its offset
//! x − x_c and its F (Ḟ) are fixed to the other gait's. A leg that touches
//! down or lifts off at the junction is free. x(0) = 0 is continuity's
//! bound, so the start fixes y, ẋ, ẏ only.
//!
//! Between them, each stride but the last ends at its planned x (its last
//! phase's end state, as above) after its planned duration (Σ τ over its
//! phases); the last stride's follow from the totals.

use super::{ConstraintFamily, RowCounter, Setup};
use crate::transcription::emit::{Emit, Rows};
use crate::transcription::layout::PhaseLayout;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::open::{Boundary, LegBoundary};

/// One leg row block: contact `c` of its phase, and the values it must take.
#[derive(Debug, Clone, Copy)]
struct LegRows {
    c: usize,
    target: LegBoundary,
}

/// The start's and the end's rows; none for a periodic layout.
#[derive(Debug, Default)]
pub struct Junction {
    open: bool,
    start_row: usize,
    start_legs: Vec<LegRows>,
    end_row: usize,
    end_legs: Vec<LegRows>,
    per_contact: usize,
    /// First of the stride-end rows: per stride but the last, x then Σ τ.
    stride_row: usize,
    strides: usize,
}

/// The contacts of `ph` whose legs are on the ground at `other`.
fn shared(ph: &PhaseLayout, other: &Boundary) -> Vec<LegRows> {
    if !ph.is_collocated() {
        return Vec::new();
    }
    ph.contacts
        .iter()
        .enumerate()
        .filter_map(|(c, ct)| other.leg(ct.leg).map(|&target| LegRows { c, target }))
        .collect()
}

impl Junction {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let lay = setup.layout;
        let Some(j) = lay.junctions() else {
            return Junction::default();
        };
        Junction {
            open: true,
            start_legs: shared(&lay.phases[0], &j.start),
            end_legs: shared(&lay.phases[lay.phases.len() - 1], &j.end),
            per_contact: lay.per_contact,
            strides: j.stride_ends.len(),
            ..Junction::default()
        }
    }

    /// Rows per leg: the offset, then F (and Ḟ).
    fn per_leg(&self) -> usize {
        1 + self.per_contact
    }

    /// Leg rows at node `k` of `ph`, the body's x at `bx` (index `bxi`, or
    /// `None` when it is not one variable), from `row` on.
    #[allow(clippy::too_many_arguments)]
    fn leg_rows(
        &self,
        legs: &[LegRows],
        ph: &PhaseLayout,
        k: usize,
        x: &[f64],
        bx: f64,
        bxi: usize,
        row: usize,
        out: &mut Rows,
    ) {
        for (i, l) in legs.iter().enumerate() {
            let r = row + i * self.per_leg();
            let foot = ph.contacts[l.c].foot;
            out.set(r, bx - ph.contacts[l.c].position(x));
            out.jac(r, bxi, 1.0);
            out.jac(r, foot, -1.0);
            let f = ph.force(k, l.c);
            out.set(r + 1, x[f]);
            out.jac(r + 1, f, 1.0);
            if let Some(fr) = ph.force_rate(k, l.c).filter(|_| self.per_contact == 2) {
                out.set(r + 2, x[fr]);
                out.jac(r + 2, fr, 1.0);
            }
        }
    }

    fn leg_bounds(&self, legs: &[LegRows], row: usize, g_l: &mut [f64], g_u: &mut [f64]) {
        for (i, l) in legs.iter().enumerate() {
            let r = row + i * self.per_leg();
            let mut targets = vec![l.target.offset, l.target.force];
            if self.per_contact == 2 {
                targets.push(l.target.force_rate.unwrap_or(0.0));
            }
            for (s, t) in targets.into_iter().enumerate() {
                g_l[r + s] = t;
                g_u[r + s] = t;
            }
        }
    }
}

/// The first `count` of the end-state rows (x, y, ẋ, ẏ) of phase `ph` from
/// `row` on: its last node, or the ballistic arc x + ẋ τ, y + ẏ τ − τ²/2,
/// ẋ, ẏ − τ of flight.
fn end_rows(ph: &PhaseLayout, x: &[f64], row: usize, count: usize, out: &mut Rows) {
    let e = ph.end_state(x);
    for (i, v) in e.iter().take(count).enumerate() {
        out.set(row + i, *v);
    }
    if ph.is_collocated() {
        let n = ph.last_node();
        for i in 0..count {
            out.jac(row + i, n + i, 1.0);
        }
        return;
    }
    let (b, d, tau) = (ph.node(0), ph.duration, x[ph.duration]);
    let jac: [&[(usize, f64)]; 4] = [
        &[(b, 1.0), (b + 2, tau), (d, x[b + 2])],
        &[(b + 1, 1.0), (b + 3, tau), (d, x[b + 3] - tau)],
        &[(b + 2, 1.0)],
        &[(b + 3, 1.0), (d, -1.0)],
    ];
    for (i, entries) in jac.iter().take(count).enumerate() {
        for &(col, v) in *entries {
            out.jac(row + i, col, v);
        }
    }
}

impl ConstraintFamily for Junction {
    fn name(&self) -> &'static str {
        "junction"
    }

    fn allocate(&mut self, _setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if phase.is_some() || !self.open {
            return;
        }
        self.start_row = rows.take(3 + self.start_legs.len() * self.per_leg());
        self.end_row = rows.take(4 + self.end_legs.len() * self.per_leg());
        self.stride_row = rows.take(2 * self.strides);
    }

    fn bounds(
        &self,
        nlp: &GaitNlp,
        _x_l: &mut [f64],
        _x_u: &mut [f64],
        g_l: &mut [f64],
        g_u: &mut [f64],
    ) {
        let Some(j) = nlp.layout.junctions() else {
            return;
        };
        for (i, v) in j.start.state.iter().enumerate() {
            g_l[self.start_row + i] = *v;
            g_u[self.start_row + i] = *v;
        }
        self.leg_bounds(&self.start_legs, self.start_row + 3, g_l, g_u);
        let end = [j.distance, j.end.state[0], j.end.state[1], j.end.state[2]];
        for (i, v) in end.iter().enumerate() {
            g_l[self.end_row + i] = *v;
            g_u[self.end_row + i] = *v;
        }
        self.leg_bounds(&self.end_legs, self.end_row + 4, g_l, g_u);
        for (i, e) in j.stride_ends.iter().enumerate() {
            let r = self.stride_row + 2 * i;
            (g_l[r], g_u[r]) = (e.x, e.x);
            (g_l[r + 1], g_u[r + 1]) = (e.duration, e.duration);
        }
    }

    fn global_rows(&self, nlp: &GaitNlp, x: &[f64], out: &mut Rows) {
        if !self.open {
            return;
        }
        let lay = &nlp.layout;
        // the start: node 0's y, ẋ, ẏ
        let first = &lay.phases[0];
        let b = first.node(0);
        for i in 0..3 {
            out.set(self.start_row + i, x[b + 1 + i]);
            out.jac(self.start_row + i, b + 1 + i, 1.0);
        }
        self.leg_rows(
            &self.start_legs,
            first,
            0,
            x,
            x[b],
            b,
            self.start_row + 3,
            out,
        );
        // the end: the last phase's end state
        let last = &lay.phases[lay.phases.len() - 1];
        let e = last.end_state(x);
        end_rows(last, x, self.end_row, 4, out);
        if last.is_collocated() {
            let n = last.last_node();
            let r = self.end_row + 4;
            self.leg_rows(&self.end_legs, last, last.intervals, x, e[0], n, r, out);
        }
        // each stride but the last: its end's x, and its duration
        let Some(j) = lay.junctions() else { return };
        for (i, se) in j.stride_ends.iter().enumerate() {
            let r = self.stride_row + 2 * i;
            end_rows(&lay.phases[se.phases.1], x, r, 1, out);
            let mut sum = 0.0;
            for ph in &lay.phases[se.phases.0..=se.phases.1] {
                sum += x[ph.duration];
                out.jac(r + 1, ph.duration, 1.0);
            }
            out.set(r + 1, sum);
        }
    }

    /// A flight end's ballistic rows: ∂²(x + ẋτ)/∂τ∂ẋ = 1,
    /// ∂²(y + ẏτ − τ²/2)/∂τ∂ẏ = 1 and /∂τ² = −1.
    fn hessian(
        &self,
        nlp: &GaitNlp,
        _x: &[f64],
        phase: Option<usize>,
        _sigma: f64,
        lambda: &[f64],
        e: &mut Emit,
    ) {
        let lay = &nlp.layout;
        let Some(j) = lay.junctions().filter(|_| phase.is_none() && self.open) else {
            return;
        };
        let last = &lay.phases[lay.phases.len() - 1];
        if !last.is_collocated() {
            let (b, d) = (last.node(0), last.duration);
            let (lx, ly) = (lambda[self.end_row], lambda[self.end_row + 1]);
            e.push_sym(d, b + 2, lx);
            e.push_sym(d, b + 3, ly);
            e.push_sym(d, d, -ly);
        }
        for (i, se) in j.stride_ends.iter().enumerate() {
            let ph = &lay.phases[se.phases.1];
            if !ph.is_collocated() {
                let lx = lambda[self.stride_row + 2 * i];
                e.push_sym(ph.duration, ph.node(0) + 2, lx);
            }
        }
    }
}
