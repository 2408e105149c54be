//! Imposed left–right symmetry (§11): phase i + n/2 is phase i with the
//! legs swapped and shifted by D/2. The second half's own rows are dropped
//! (see [`super::Setup::active`]), so these linear equalities tie its
//! variables to the first half's.

use super::{ConstraintFamily, RowCounter, Setup};
use crate::transcription::emit::Rows;
use crate::transcription::layout::{Layout, WorkSlacks, STATE};
use crate::transcription::nlp::GaitNlp;
use crate::transcription::TranscriptionError;

/// The equalities x[b] − x[a] = rhs (x[b] = rhs when `a` is `None`).
#[derive(Debug)]
pub struct Symmetry {
    pairs: Vec<(Option<usize>, usize, f64)>,
    start: usize,
}

impl Symmetry {
    /// The symmetry equalities of `setup`, none unless symmetry is imposed.
    /// Fails if a phase's swapped image has a different contact set (the
    /// structure is not of the form `A B A' B'`).
    pub fn new(setup: &Setup) -> Result<Self, TranscriptionError> {
        let pairs = if setup.options.symmetric {
            pairs(setup.layout)?
        } else {
            Vec::new()
        };
        Ok(Symmetry { pairs, start: 0 })
    }
}

fn pairs(lay: &Layout) -> Result<Vec<(Option<usize>, usize, f64)>, TranscriptionError> {
    let not_symmetric = || TranscriptionError::NotSymmetric {
        structure: lay.structure.to_string(),
    };
    let n = lay.phases.len();
    if !n.is_multiple_of(2) {
        return Err(not_symmetric());
    }
    let half = n / 2;
    let d2 = 0.5 * lay.stride_length;
    let mut out = Vec::new();
    let mut foot_done = false;
    for i in 0..half {
        let (pa, pb) = (&lay.phases[i], &lay.phases[i + half]);
        if pa.is_collocated() != pb.is_collocated()
            || pa.contacts.len() != pb.contacts.len()
            || pa.intervals != pb.intervals
        {
            return Err(not_symmetric());
        }
        out.push((Some(pa.duration), pb.duration, 0.0));
        if let (Some(ws), true) = (&lay.work_slacks, pa.is_collocated()) {
            // the second half's exact-work slacks are the first half's
            for (c, ct) in pa.contacts.iter().enumerate() {
                let cb = pb.contact_index(1 - ct.leg).ok_or_else(not_symmetric)?;
                for q in 0..WorkSlacks::points(pa.intervals) {
                    out.push((
                        Some(ws.index(lay, i, c, q)),
                        ws.index(lay, i + half, cb, q),
                        0.0,
                    ));
                }
            }
        }
        for k in 0..pa.nodes() {
            let (a, b) = (pa.node(k), pb.node(k));
            for s in 0..STATE {
                out.push((Some(a + s), b + s, if s == 0 { d2 } else { 0.0 }));
            }
            for (c, ct) in pa.contacts.iter().enumerate() {
                let cb = pb.contact_index(1 - ct.leg).ok_or_else(not_symmetric)?;
                out.push((Some(pa.force(k, c)), pb.force(k, cb), 0.0));
                if let (Some(ra), Some(rb)) = (pa.force_rate(k, c), pb.force_rate(k, cb)) {
                    out.push((Some(ra), rb, 0.0));
                }
                if !foot_done && k == 0 {
                    // foot of the swapped leg in b = foot of this leg in a + D/2
                    let sb = pb.contacts[cb].foot_shift;
                    let (fa, fb) = (lay.foot[ct.leg], lay.foot[1 - ct.leg]);
                    out.push((Some(fa), fb, ct.foot_shift + d2 - sb));
                    foot_done = true;
                }
            }
        }
    }
    if !foot_done {
        // no stance in the first half: nothing ties the feet
        return Err(not_symmetric());
    }
    Ok(out)
}

impl ConstraintFamily for Symmetry {
    fn name(&self) -> &'static str {
        "symmetry"
    }

    fn allocate(&mut self, _setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        if phase.is_none() {
            self.start = rows.take(self.pairs.len());
        }
    }

    fn global_rows(&self, _nlp: &GaitNlp, x: &[f64], out: &mut Rows) {
        for (i, &(a, b, rhs)) in self.pairs.iter().enumerate() {
            let row = self.start + i;
            out.set(row, x[b] - a.map_or(0.0, |a| x[a]) - rhs);
            out.jac(row, b, 1.0);
            if let Some(a) = a {
                out.jac(row, a, -1.0);
            }
        }
    }
}
