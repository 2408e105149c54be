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
        let r = self.end_row;
        for (i, v) in e.iter().enumerate() {
            out.set(r + i, *v);
        }
        if last.is_collocated() {
            let n = last.last_node();
            for i in 0..4 {
                out.jac(r + i, n + i, 1.0);
            }
            self.leg_rows(&self.end_legs, last, last.intervals, x, e[0], n, r + 4, out);
        } else {
            // x + ẋ τ, y + ẏ τ − τ²/2, ẋ, ẏ − τ
            let (b, d, tau) = (last.node(0), last.duration, x[last.duration]);
            out.jac(r, b, 1.0);
            out.jac(r, b + 2, tau);
            out.jac(r, d, x[b + 2]);
            out.jac(r + 1, b + 1, 1.0);
            out.jac(r + 1, b + 3, tau);
            out.jac(r + 1, d, x[b + 3] - tau);
            out.jac(r + 2, b + 2, 1.0);
            out.jac(r + 3, b + 3, 1.0);
            out.jac(r + 3, d, -1.0);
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
        let last = &lay.phases[lay.phases.len() - 1];
        if phase.is_some() || !self.open || last.is_collocated() {
            return;
        }
        let (b, d) = (last.node(0), last.duration);
        let (lx, ly) = (lambda[self.end_row], lambda[self.end_row + 1]);
        e.push_sym(d, b + 2, lx);
        e.push_sym(d, b + 3, ly);
        e.push_sym(d, d, -ly);
    }
}
