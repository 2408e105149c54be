//! Force-rate and second-derivative bounds (§8, figs 9 and 10): |Ḟ| ≤ r on
//! every interval of a piecewise-linear force (rows), or as variable bounds
//! on the control Ḟ of springy legs; |F̈| ≤ q at every node of a stance by
//! finite differences across its phase boundaries; and forces that start and
//! end every stance at zero whenever either bound (or a spring) applies.

use super::{ConstraintFamily, PhaseStarts, RowCounter, Setup};
use crate::transcription::emit::{Emit, Rows};
use crate::transcription::layout::ChainNode;
use crate::transcription::nlp::GaitNlp;
use crate::transcription::node::NodeFirst;
use nalgebra::{Const, U1};
use num_dual::{Dual2SVec64, DualNum, DualSVec64};

/// A second-derivative row: neighbours a (or a virtual zero), b, c (or zero)
/// along a stance chain, with the durations and interval counts of the
/// phases holding the intervals before and after b.
#[derive(Debug, Clone)]
struct AccelRow {
    fa: Option<usize>,
    fb: usize,
    fc: Option<usize>,
    tau1: usize,
    n1: f64,
    tau2: usize,
    n2: f64,
}

impl AccelRow {
    /// Globals of the locals (F_a, F_b, F_c, τ1, τ2); absent neighbours are MAX.
    fn globals(&self) -> [usize; 5] {
        [
            self.fa.unwrap_or(usize::MAX),
            self.fb,
            self.fc.unwrap_or(usize::MAX),
            self.tau1,
            self.tau2,
        ]
    }

    fn locals(&self, x: &[f64]) -> [f64; 5] {
        [
            self.fa.map_or(0.0, |k| x[k]),
            x[self.fb],
            self.fc.map_or(0.0, |k| x[k]),
            x[self.tau1],
            x[self.tau2],
        ]
    }

    /// F̈ ≈ 2[(F_c − F_b)/h2 − (F_b − F_a)/h1]/(h1 + h2); a missing neighbour
    /// is a virtual zero force (the force and its slope start from zero).
    fn eval<T: DualNum<Primitive = f64> + Copy>(&self, z: [T; 5]) -> T {
        let h1 = z[3] / self.n1;
        let h2 = z[4] / self.n2;
        ((z[2] - z[1]) / h2 - (z[1] - z[0]) / h1) * 2.0 / (h1 + h2)
    }

    fn first(&self, x: &[f64]) -> (f64, [f64; 5]) {
        let v = self.locals(x);
        let z: [DualSVec64<5>; 5] =
            std::array::from_fn(|i| DualSVec64::<5>::from_re(v[i]).derivative(i));
        let r = self.eval(z);
        let g = r.eps.unwrap_generic(Const::<5>, U1);
        (r.re, std::array::from_fn(|i| g[i]))
    }

    fn second(&self, x: &[f64], lambda: f64) -> [[f64; 5]; 5] {
        let v = self.locals(x);
        let z: [Dual2SVec64<5>; 5] =
            std::array::from_fn(|i| Dual2SVec64::<5>::from_re(v[i]).derivative(i));
        let r = self.eval(z);
        let h = r.v2.unwrap_generic(Const::<5>, Const::<5>);
        std::array::from_fn(|i| std::array::from_fn(|j| lambda * h[(i, j)]))
    }
}

/// Springless force-rate rows per stance phase (two per interval and
/// contact), and the second-derivative rows along each leg's stance chain.
#[derive(Debug)]
pub struct ForceRate {
    rate_start: PhaseStarts,
    rate_rows: Vec<usize>,
    accel: Vec<AccelRow>,
    accel_start: usize,
}

impl ForceRate {
    /// Size the family for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let lay = setup.layout;
        let o = setup.options;
        let springy = lay.per_contact == 2;
        let rate_rows = lay
            .phases
            .iter()
            .map(|ph| {
                if !springy && o.force_rate_max.is_some() {
                    2 * ph.contacts.len() * ph.intervals
                } else {
                    0
                }
            })
            .collect();
        let mut accel = Vec::new();
        if o.force_accel_max.is_some() {
            // with imposed symmetry leg 2's stance is the image of leg 1's
            let legs = if o.symmetric { 1 } else { 2 };
            for leg in 0..legs {
                let chain = lay.stance_chain(leg);
                let force = |n: &ChainNode| lay.phases[n.0].force(n.1, n.2);
                // the interval before chain node i lies in the phase of node i
                // (for i > 0), the one after in the phase of node i + 1
                let dur = |n: &ChainNode| {
                    let ph = &lay.phases[n.0];
                    (ph.duration, ph.intervals as f64)
                };
                for i in 0..chain.len() {
                    let (t2, n2) = if i + 1 < chain.len() {
                        dur(&chain[i + 1])
                    } else {
                        dur(&chain[i])
                    };
                    let (t1, n1) = if i > 0 { dur(&chain[i]) } else { (t2, n2) };
                    accel.push(AccelRow {
                        fa: (i > 0).then(|| force(&chain[i - 1])),
                        fb: force(&chain[i]),
                        fc: (i + 1 < chain.len()).then(|| force(&chain[i + 1])),
                        tau1: t1,
                        n1,
                        tau2: t2,
                        n2,
                    });
                }
            }
        }
        ForceRate {
            rate_start: vec![None; lay.phases.len()],
            rate_rows,
            accel,
            accel_start: 0,
        }
    }
}

impl ConstraintFamily for ForceRate {
    fn name(&self) -> &'static str {
        "force_rate"
    }

    fn allocate(&mut self, setup: &Setup, phase: Option<usize>, rows: &mut RowCounter) {
        match phase {
            Some(p) if setup.active[p] => self.rate_start[p] = Some(rows.take(self.rate_rows[p])),
            Some(_) => {}
            None => self.accel_start = rows.take(self.accel.len()),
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
        let o = &nlp.options;
        // springy legs: the control Ḟ itself is bounded
        let r = o.force_rate_max.unwrap_or(f64::INFINITY);
        for ph in &lay.phases {
            for k in 0..ph.nodes() {
                for c in 0..ph.contacts.len() {
                    if let Some(i) = ph.force_rate(k, c) {
                        x_l[i] = -r;
                        x_u[i] = r;
                    }
                }
            }
        }
        // forces rise from and return to zero in every stance (but for a
        // stance an open layout's junction continues: its force is the
        // other gait's)
        if nlp.force_ends_zero() {
            for chain in lay.stance_chains() {
                let ends = [chain.first(), chain.last()];
                for n in ends
                    .into_iter()
                    .flatten()
                    .filter(|n| !lay.junction_holds(**n))
                {
                    let i = lay.phases[n.0].force(n.1, n.2);
                    x_l[i] = 0.0;
                    x_u[i] = 0.0;
                }
            }
        }
        for (p, start) in self.rate_start.iter().enumerate() {
            if let Some(s) = start {
                g_l[*s..*s + self.rate_rows[p]].fill(f64::NEG_INFINITY);
            }
        }
        if let Some(q) = o.force_accel_max {
            let s = self.accel_start;
            g_l[s..s + self.accel.len()].fill(-q);
            g_u[s..s + self.accel.len()].fill(q);
        }
    }

    /// ±(F_{k+1} − F_k) − r τ/N ≤ 0 for piecewise-linear forces.
    fn phase_rows(&self, nlp: &GaitNlp, x: &[f64], p: usize, _nodes: &[NodeFirst], out: &mut Rows) {
        let Some(start) = self.rate_start[p].filter(|_| self.rate_rows[p] > 0) else {
            return;
        };
        let Some(rmax) = nlp.options.force_rate_max else {
            return;
        };
        let ph = &nlp.layout.phases[p];
        let (n, nc) = (ph.intervals, ph.contacts.len());
        let tau = x[ph.duration];
        for k in 0..n {
            for c in 0..nc {
                let (fa, fb) = (ph.force(k, c), ph.force(k + 1, c));
                for (s, sign) in [1.0f64, -1.0].into_iter().enumerate() {
                    let row = start + 2 * (k * nc + c) + s;
                    out.set(row, sign * (x[fb] - x[fa]) - rmax * tau / n as f64);
                    out.jac(row, fb, sign);
                    out.jac(row, fa, -sign);
                    out.jac(row, ph.duration, -rmax / n as f64);
                }
            }
        }
    }

    /// F̈ ≈ 2[(F_c − F_b)/h2 − (F_b − F_a)/h1]/(h1 + h2) ∈ [−q, q].
    fn global_rows(&self, _nlp: &GaitNlp, x: &[f64], out: &mut Rows) {
        for (i, a) in self.accel.iter().enumerate() {
            let row = self.accel_start + i;
            let (v, g) = a.first(x);
            out.set(row, v);
            for (k, gi) in a.globals().iter().enumerate() {
                if *gi != usize::MAX {
                    out.jac(row, *gi, g[k]);
                }
            }
        }
    }

    fn hessian(
        &self,
        _nlp: &GaitNlp,
        x: &[f64],
        phase: Option<usize>,
        _sigma: f64,
        lambda: &[f64],
        e: &mut Emit,
    ) {
        if phase.is_some() {
            return;
        }
        for (i, a) in self.accel.iter().enumerate() {
            let h = a.second(x, lambda[self.accel_start + i]);
            e.push_block(&a.globals(), &h);
        }
    }
}
