//! Independent check of an optimum: re-integrate eq. (2.1) under the optimal
//! piecewise-linear forces with an adaptive Dormand–Prince RK45
//! (`ode_solvers`, rtol 1e-10), grid point to grid point as the supplement
//! prescribes (the right-hand side is only piecewise smooth). A coarse grid
//! lets an optimiser exploit its own quadrature; this check exposes that.

use crate::cost::CostTerm;
use crate::model::{leg_length_and_rate, LegModel};
use crate::transcription::GaitNlp;
use ode_solvers::{Dopri5, OutputType, System, Vector6};
use serde::Serialize;

/// What the re-simulation found.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Resimulation {
    /// Largest state mismatch (any of x, y, vx, vy) between the integrated
    /// end of an interval and the collocated node.
    pub max_defect: f64,
    /// Positive muscle work per stride from the integrated trajectory (for
    /// springy legs the actuator's, not the spring's).
    pub positive_work: f64,
    /// Negative muscle work per stride from the integrated trajectory.
    pub negative_work: f64,
    /// |ΔW⁺| + |ΔW⁻| between the integrated and the collocated muscle work
    /// per stride (m g l).
    pub work_error: f64,
    /// Whether the collocation resolves the gait's work, for a cost with a
    /// work term (always, for another cost: its value does not hang on
    /// the work's sign between quadrature points): `work_error` ≤
    /// [`RESOLVED_RELATIVE`] · (W⁺ + W⁻) + [`RESOLVED_LEG_RELATIVE`] · (the
    /// legs' W⁺ + W⁻) + [`RESOLVED_ABSOLUTE`]. An optimum
    /// that fails it may have found its low cost between the quadrature
    /// points (the exact cost's kink lets the power change sign unseen
    /// there), not in the dynamics: the search ranks it by
    /// [`Resimulation::ranked_cost`].
    pub resolved: bool,
    /// What the work's disagreement is worth in the cost: Σ w (b₁ |ΔW⁺| +
    /// b₂ |ΔW⁻|) over the cost's work terms (m g l per stride).
    pub cost_error: f64,
}

impl Resimulation {
    /// The cost the search ranks an optimum of cost `cost` by: `cost` if
    /// it is resolved, else `cost` + [`Resimulation::cost_error`], the
    /// cost priced at its worse of the collocated and the integrated work.
    /// An unresolved optimum thus loses to a resolved one that its
    /// quadrature alone made it beat (a short-stance walk at V = 1.8,
    /// D = 0.4, 30 intervals: 8 % below the run that wins at 60, with 14 %
    /// more work integrated), but not to a resolved one far above it: at
    /// V = 0.15, D = 2.1 and 60 intervals the unresolved `s1 d s2 d` walk
    /// (0.2759 m g l) is within 3.6 % of the walk resolved at 240 intervals
    /// (0.2663), and the resolved optimum at 60 is a walk at 0.3851; at
    /// V = 0.1 resolved gallop-classed optima cost 2–8 times the walks.
    /// A failed integration (a non-finite defect or work) ranks below
    /// every optimum: +∞.
    pub fn ranked_cost(&self, cost: f64) -> f64 {
        cost + self.rank_penalty()
    }

    /// What [`Resimulation::ranked_cost`] adds to the cost per stride: 0
    /// if resolved, `cost_error` if not, +∞ for a failed integration.
    pub fn rank_penalty(&self) -> f64 {
        if !(self.max_defect.is_finite() && self.cost_error.is_finite()) {
            f64::INFINITY
        } else if self.resolved {
            0.0
        } else {
            self.cost_error
        }
    }
}

/// Relative part of the [`Resimulation::resolved`] test, set between the
/// two populations measured. Every `reproduce` case agrees to 0.1 % or
/// 2e-5 absolute; coarse grids that still rank the structures as fine ones
/// do miss up to 6 % of W⁺ (V = 0.31 on the human stride curve at 40
/// intervals, whose `s1 d s2 d` walk also wins, resolved, at 80). The
/// optima seen to win by the quadrature alone miss 14 % or more: a
/// short-stance walk at V = 1.8, D = 0.4, 30 intervals, exact (8 % below
/// the run that wins at 60); 28 % for a long-stride walk at V = 0.3,
/// D = 1.2.
pub const RESOLVED_RELATIVE: f64 = 0.10;

/// Part of the [`Resimulation::resolved`] test relative to the legs' work:
/// with springs the muscle work is the small difference of the legs' and
/// the springs', and the integrator's error scales with the legs' (the
/// work-free run of fig. 14 at 60 intervals: 1.5e-4 against legs' 0.75).
/// Without springs the legs' work is the muscles', and this adds 0.1 %.
pub const RESOLVED_LEG_RELATIVE: f64 = 1e-3;

/// Absolute part of the [`Resimulation::resolved`] test, m g l per stride:
/// a tenth of the smallest costs of a map's non-work-free gaits, above the
/// integrator's and the collocation's agreement on work-free ones.
pub const RESOLVED_ABSOLUTE: f64 = 1e-4;

struct Interval {
    model: LegModel,
    h: f64,
    /// Per contact: foot x, F and Ḟ at both ends. Springless legs have
    /// piecewise-linear F; springy legs piecewise-linear Ḟ (so quadratic F).
    legs: Vec<LegInterval>,
}

struct LegInterval {
    foot: f64,
    f0: f64,
    f1: f64,
    r0: f64,
    r1: f64,
    springy: bool,
}

impl LegInterval {
    /// Force and force rate at time t into the interval of length h.
    fn at(&self, t: f64, h: f64) -> (f64, f64) {
        if self.springy {
            let a = (self.r1 - self.r0) / h;
            (self.f0 + self.r0 * t + 0.5 * a * t * t, self.r0 + a * t)
        } else {
            let s = (t / h).clamp(0.0, 1.0);
            (self.f0 + s * (self.f1 - self.f0), (self.f1 - self.f0) / h)
        }
    }
}

impl System<f64, Vector6<f64>> for Interval {
    fn system(&self, t: f64, s: &Vector6<f64>, ds: &mut Vector6<f64>) {
        let (mut ax, mut ay, mut pp, mut pn) = (0.0, -1.0, 0.0, 0.0);
        for leg in &self.legs {
            let (f, fdot) = leg.at(t, self.h);
            let dx = s[0] - leg.foot;
            let (l, ldot) = leg_length_and_rate(dx, s[1], s[2], s[3]);
            ax += f * dx / l;
            ay += f * s[1] / l;
            let (fm, vm) = self.model.muscle(f, fdot, l, ldot);
            let p = fm * vm;
            pp += p.max(0.0);
            pn += (-p).max(0.0);
        }
        ds[0] = s[2];
        ds[1] = s[3];
        ds[2] = ax;
        ds[3] = ay;
        ds[4] = pp;
        ds[5] = pn;
    }
}

/// Re-simulate every collocation interval of the solution `x` of `nlp`.
pub fn resimulate(nlp: &GaitNlp, x: &[f64]) -> Resimulation {
    let lay = &nlp.layout;
    let mut out = Resimulation {
        max_defect: 0.0,
        positive_work: 0.0,
        negative_work: 0.0,
        work_error: 0.0,
        resolved: true,
        cost_error: 0.0,
    };
    for ph in lay.phases.iter().filter(|p| p.is_collocated()) {
        let h = x[ph.duration] / ph.intervals as f64;
        if h <= 0.0 {
            continue;
        }
        for k in 0..ph.intervals {
            let (a, b) = (ph.node(k), ph.node(k + 1));
            let legs = ph
                .contacts
                .iter()
                .enumerate()
                .map(|(c, ct)| LegInterval {
                    foot: ct.position(x),
                    f0: x[ph.force(k, c)],
                    f1: x[ph.force(k + 1, c)],
                    r0: ph.force_rate(k, c).map_or(0.0, |i| x[i]),
                    r1: ph.force_rate(k + 1, c).map_or(0.0, |i| x[i]),
                    springy: ph.force_rate(k, c).is_some(),
                })
                .collect();
            let sys = Interval {
                model: nlp.model,
                h,
                legs,
            };
            let y0 = Vector6::new(x[a], x[a + 1], x[a + 2], x[a + 3], 0.0, 0.0);
            // default Hairer parameters; sparse output = one entry per accepted step
            let mut stepper = Dopri5::from_param(
                sys,
                0.0,
                h,
                h,
                y0,
                1e-10,
                1e-12,
                0.9,
                0.04,
                0.2,
                10.0,
                h,
                0.0,
                100_000,
                1000,
                OutputType::Sparse,
            );
            let end = match stepper.integrate() {
                Ok(_) => *stepper
                    .results()
                    .get()
                    .1
                    .last()
                    .expect("at least one output"),
                Err(_) => {
                    out.max_defect = f64::INFINITY;
                    continue;
                }
            };
            for i in 0..4 {
                // NaN-propagating: f64::max would drop a NaN defect
                let d = (end[i] - x[b + i]).abs();
                if d.is_nan() || d > out.max_defect {
                    out.max_defect = d;
                }
            }
            out.positive_work += end[4];
            out.negative_work += end[5];
        }
    }
    let (wp, wn) = nlp.work(x);
    let (lp, ln) = nlp.leg_work(x);
    out.work_error = (out.positive_work - wp).abs() + (out.negative_work - wn).abs();
    let tolerance =
        RESOLVED_RELATIVE * (wp + wn) + RESOLVED_LEG_RELATIVE * (lp + ln) + RESOLVED_ABSOLUTE;
    let work_cost = nlp
        .cost
        .terms
        .iter()
        .any(|(w, t)| *w != 0.0 && matches!(t, CostTerm::Work { .. }));
    out.cost_error = nlp
        .cost
        .terms
        .iter()
        .map(|(w, t)| match t {
            CostTerm::Work { b1, b2, .. } => {
                w.abs()
                    * (b1.abs() * (out.positive_work - wp).abs()
                        + b2.abs() * (out.negative_work - wn).abs())
            }
            _ => 0.0,
        })
        .sum();
    // NaN (a failed integration) is not resolved
    out.resolved = out.max_defect.is_finite() && (!work_cost || out.work_error <= tolerance);
    out
}
