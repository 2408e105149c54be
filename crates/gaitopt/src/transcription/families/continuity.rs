//! Continuity and periodicity: each phase's end state (its last node, or the
//! exact ballistic arc of flight) is the next phase's start, shifted by −D
//! across the stride end; a leg's force (and force rate) is continuous
//! within its stance; the phase durations sum to the period, Σ τ = T, with
//! single stances at least ε_t; and x(0) = 0 removes the sliding symmetry.
//!
//! With a free stride length D is a variable in [D_min, D_max]: the
//! periodicity shift is x_end − x_start = D, the period row is
//! Σ τ − D/V = 0, and each next footfall is x_c' = x_c + D. All three are
//! linear in D, so they add no Hessian terms.

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::{Emit, Rows};
use crate::transcription::layout::STATE;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::NodeFirst;

/// Per phase: 4 state rows into the next phase, then the force-continuity
/// rows of each contact shared with it; one global duration row.
#[derive(Debug)]
pub struct Continuity {
    start: PhaseStarts,
    /// Per phase, (contact index here, contact index in the next phase).
    shared: Vec<Vec<(usize, usize)>>,
    duration_row: usize,
    /// First row of the next-footfall rows x_c' − x_c − D = 0 (free stride).
    next_foot_row: usize,
}

impl Continuity {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let lay = setup.layout;
        let shared = (0..lay.phases.len())
            .map(|p| {
                let Some((q, _)) = lay.successor(p) else {
                    return Vec::new();
                };
                let next = &lay.phases[q];
                lay.phases[p]
                    .contacts
                    .iter()
                    .enumerate()
                    .filter_map(|(c, contact)| next.contact_index(contact.leg).map(|cq| (c, cq)))
                    .collect()
            })
            .collect();
        Continuity {
            start: vec![None; lay.phases.len()],
            shared,
            duration_row: 0,
            next_foot_row: 0,
        }
    }
}

impl ConstraintFamily for Continuity {
    fn name(&self) -> &'static str {
        "continuity"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        match phase {
            Some(p) if setup.active[p] && setup.layout.successor(p).is_some() => {
                let per = setup.layout.per_contact;
                self.start[p] = Some(rows.take(STATE + self.shared[p].len() * per));
            }
            Some(_) => {}
            None => {
                self.duration_row = rows.take(1);
                let next = setup
                    .layout
                    .free_stride
                    .map_or(0, |f| f.next_foot.iter().filter(|n| n.is_some()).count());
                self.next_foot_row = rows.take(next);
            }
        }
    }

    fn bounds(
        &self,
        nlp: &GaitNlp,
        x_l: &mut [f64],
        x_u: &mut [f64],
        g_l: &mut [f64],
        g_u: &mut [f64],
    ) {
        let lay = &nlp.layout;
        let free = lay.free_stride;
        // with a free stride no phase can outlast the longest period
        let t = free.map_or(lay.period, |f| f.max / f.speed);
        for ph in &lay.phases {
            x_l[ph.duration] = if ph.kind.is_single_stance() {
                nlp.options.min_stance_time
            } else {
                0.0
            };
            x_u[ph.duration] = t;
        }
        let x0 = lay.phases[0].node(0);
        x_l[x0] = 0.0;
        x_u[x0] = 0.0;
        for (p, start) in self.start.iter().enumerate() {
            if let Some(s) = start {
                // start_q.x − end_p.x = −D across the stride end (periodicity)
                // (a free stride moves D into the row: start_q.x − end_p.x + D = 0)
                let shift = lay.successor(p).map_or(0.0, |(_, d)| d);
                let rhs = if free.is_some() { 0.0 } else { -shift };
                g_l[*s] = rhs;
                g_u[*s] = rhs;
            }
        }
        // Σ τ = T, or Σ τ − D/V = 0; next footfalls: equalities at 0 (preset)
        let rhs = if free.is_some() { 0.0 } else { t };
        g_l[self.duration_row] = rhs;
        g_u[self.duration_row] = rhs;
        if let Some(f) = free {
            x_l[f.index] = f.min;
            x_u[f.index] = f.max;
        }
    }

    fn phase_rows(&self, nlp: &GaitNlp, x: &[f64], p: usize, _nodes: &[NodeFirst], out: &mut Rows) {
        let Some(start) = self.start[p] else { return };
        let lay = &nlp.layout;
        let ph = &lay.phases[p];
        let tau = x[ph.duration];
        // state: start_q − end_p = (−shift, 0, 0, 0)
        let Some((q, _)) = lay.successor(p) else {
            return;
        };
        let sq = lay.phases[q].node(0);
        let end = nlp.end_state(x, ph);
        for i in 0..STATE {
            out.set(start + i, x[sq + i] - end[i]);
            out.jac(start + i, sq + i, 1.0);
        }
        if let Some(f) = lay.free_stride.filter(|_| q == 0) {
            // across the stride end: start_0.x − end.x + D = 0
            out.set(start, x[sq] - end[0] + x[f.index]);
            out.jac(start, f.index, 1.0);
        }
        if ph.is_collocated() {
            let e = ph.last_node();
            for i in 0..STATE {
                out.jac(start + i, e + i, -1.0);
            }
        } else {
            let b = ph.node(0);
            let r = start;
            // x + vx τ
            out.jac(r, b, -1.0);
            out.jac(r, b + 2, -tau);
            out.jac(r, ph.duration, -x[b + 2]);
            // y + vy τ − τ²/2
            out.jac(r + 1, b + 1, -1.0);
            out.jac(r + 1, b + 3, -tau);
            out.jac(r + 1, ph.duration, -(x[b + 3] - tau));
            // vx
            out.jac(r + 2, b + 2, -1.0);
            // vy − τ
            out.jac(r + 3, b + 3, -1.0);
            out.jac(r + 3, ph.duration, 1.0);
        }
        // force (and force-rate) continuity within a leg's stance
        let nq = &lay.phases[q];
        for (i, &(c, cq)) in self.shared[p].iter().enumerate() {
            let pairs = [
                (Some(nq.force(0, cq)), Some(ph.force(ph.intervals, c))),
                (nq.force_rate(0, cq), ph.force_rate(ph.intervals, c)),
            ];
            for (s, pair) in pairs.iter().take(lay.per_contact).enumerate() {
                let row = start + STATE + i * lay.per_contact + s;
                if let (Some(fq), Some(fp)) = *pair {
                    out.set(row, x[fq] - x[fp]);
                    out.jac(row, fq, 1.0);
                    out.jac(row, fp, -1.0);
                }
            }
        }
    }

    /// Σ τ = T (or Σ τ − D/V = 0), and x_c' − x_c − D = 0.
    fn global_rows(&self, nlp: &GaitNlp, x: &[f64], out: &mut Rows) {
        let lay = &nlp.layout;
        let mut sum = 0.0;
        for ph in &lay.phases {
            sum += x[ph.duration];
            out.jac(self.duration_row, ph.duration, 1.0);
        }
        let Some(f) = lay.free_stride else {
            out.set(self.duration_row, sum);
            return;
        };
        let d = x[f.index];
        out.set(self.duration_row, sum - d / f.speed);
        out.jac(self.duration_row, f.index, -1.0 / f.speed);
        let mut row = self.next_foot_row;
        for (leg, nf) in f.next_foot.iter().enumerate() {
            if let Some(i) = *nf {
                out.set(row, x[i] - x[lay.foot[leg]] - d);
                out.jac(row, i, 1.0);
                out.jac(row, lay.foot[leg], -1.0);
                out.jac(row, f.index, -1.0);
                row += 1;
            }
        }
    }

    /// Ballistic rows −(x + vx τ) and −(y + vy τ − τ²/2).
    fn hessian(
        &self,
        nlp: &GaitNlp,
        _x: &[f64],
        phase: Option<usize>,
        _sigma: f64,
        lambda: &[f64],
        e: &mut Emit,
    ) {
        for (p, ph) in nlp.layout.phases.iter().enumerate() {
            if phase != Some(p) {
                continue;
            }
            let Some(start) = self.start[p].filter(|_| !ph.is_collocated()) else {
                continue;
            };
            let b = ph.node(0);
            let (lx, ly) = (lambda[start], lambda[start + 1]);
            e.push_sym(ph.duration, b + 2, -lx);
            e.push_sym(ph.duration, b + 3, -ly);
            e.push_sym(ph.duration, ph.duration, ly);
        }
    }
}
