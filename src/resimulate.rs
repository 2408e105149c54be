//! Independent check of an optimum: re-integrate eq. (2.1) under the optimal
//! piecewise-linear forces with an adaptive Dormand–Prince RK45
//! (`ode_solvers`, rtol 1e-10), grid point to grid point as the supplement
//! prescribes (the right-hand side is only piecewise smooth). A coarse grid
//! lets an optimiser exploit its own quadrature; this check exposes that.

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
    /// Positive muscle work per stride from the integrated trajectory.
    pub positive_work: f64,
    /// Negative muscle work per stride from the integrated trajectory.
    pub negative_work: f64,
}

struct Interval {
    model: LegModel,
    t0: f64,
    h: f64,
    /// (foot x, F at t0, F at t0 + h) per contact
    legs: Vec<(f64, f64, f64)>,
}

impl System<f64, Vector6<f64>> for Interval {
    fn system(&self, t: f64, s: &Vector6<f64>, ds: &mut Vector6<f64>) {
        let a = ((t - self.t0) / self.h).clamp(0.0, 1.0);
        let (mut ax, mut ay, mut pp, mut pn) = (0.0, -1.0, 0.0, 0.0);
        for &(foot, f0, f1) in &self.legs {
            let f = f0 + a * (f1 - f0);
            let dx = s[0] - foot;
            let (l, ldot) = leg_length_and_rate(dx, s[1], s[2], s[3]);
            ax += f * dx / l;
            ay += f * s[1] / l;
            let (fm, vm) = self.model.muscle(f, l, ldot);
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
                .map(|(c, ct)| {
                    (
                        x[lay.foot[ct.leg]] + ct.foot_shift,
                        x[ph.force(k, c)],
                        x[ph.force(k + 1, c)],
                    )
                })
                .collect();
            let sys = Interval {
                model: nlp.model,
                t0: 0.0,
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
                out.max_defect = out.max_defect.max((end[i] - x[b + i]).abs());
            }
            out.positive_work += end[4];
            out.negative_work += end[5];
        }
    }
    out
}
