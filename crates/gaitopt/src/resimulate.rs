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
    /// Positive muscle work per stride from the integrated trajectory (for
    /// springy legs the actuator's, not the spring's).
    pub positive_work: f64,
    /// Negative muscle work per stride from the integrated trajectory.
    pub negative_work: f64,
}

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
                out.max_defect = out.max_defect.max((end[i] - x[b + i]).abs());
            }
            out.positive_work += end[4];
            out.negative_work += end[5];
        }
    }
    out
}
