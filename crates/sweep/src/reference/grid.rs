//! One stride on the common normalised-phase grid: a solved [`Gait`]'s
//! samples (non-uniform in time, with repeated boundary times where forces
//! jump) resampled at φ = k/N, k = 0..=N, so that every library gait has the
//! same grid and a blend of two gaits is a weighted sum of arrays.
//! The body's velocity and position are then the integrals of the
//! acceleration the leg forces give (eq. 2.1), not the solver's samples,
//! so that a stream's sampled motion is what its sampled forces produce
//! ([`PhaseGrid::at`]).

use gaitopt::model::{knee_sin, knee_velocity};
use gaitopt::solution::{Gait, Samples};
use serde::{Deserialize, Serialize};

/// Intervals N of the common phase grid (N + 1 points, φ = 0 and φ = 1 both
/// stored). 1024 keeps the error of a sampled mean at a force jump (jump ×
/// 1/N per jump, about 0.1 % of body weight for a 1-body-weight step) well
/// under the 0.5 % the robot checks allow.
pub const PHASE_INTERVALS: usize = 1024;

/// A stride's trajectories on the common phase grid, non-dimensional
/// (l = m = g = 1), x forward and y up, x(0) = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseGrid {
    /// Body horizontal position at φ = k/N (x(0) = 0, x(1) = D): the
    /// integral of `vx`.
    pub x: Vec<f64>,
    /// Body height.
    pub y: Vec<f64>,
    /// Body horizontal velocity (d x / d t, not per phase): the integral
    /// of `ax` from the solved velocity at φ = 0 (when resampled, [`PhaseGrid::from_gait`]).
    pub vx: Vec<f64>,
    /// Body vertical velocity, the integral of `ay`.
    pub vy: Vec<f64>,
    /// Body acceleration Σ F_i / m − g at each grid point (eq. 2.1), from
    /// the leg forces and the geometry. Between grid points it is linear in
    /// time and the velocity its exact integral (quadratic), so a sampled
    /// velocity change is what the sampled forces produce.
    pub ax: Vec<f64>,
    /// Vertical acceleration.
    pub ay: Vec<f64>,
    /// Compressive leg force of each leg (0 off the ground).
    pub leg_force: [Vec<f64>; 2],
    /// Horizontal foot position of each leg: the contact point in stance; in
    /// swing a straight line in phase from lift-off to the next touchdown
    /// point (the model's legs are massless, no swing path is optimised).
    pub foot_x: [Vec<f64>; 2],
    /// 1 where the leg is on the ground, 0 in swing (a blend may be between).
    pub contact: [Vec<f64>; 2],
    /// Leg length in stance, interpolated from the solved samples (0 in
    /// swing). Kept rather than recomputed from the interpolated body and
    /// foot: between nodes a straight chord of the body's arc would shorten
    /// a straight leg, and the knee angle 2 acos(l) and moment are steep in
    /// l near l = 1. The knee's values are computed from it and the force
    /// at each sample ([`sample_point`]), never interpolated.
    pub leg_length: [Vec<f64>; 2],
}

impl PhaseGrid {
    /// Grid points (N + 1).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the grid is empty (never for a valid library gait).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    fn arrays(&self) -> Vec<&Vec<f64>> {
        vec![
            &self.x,
            &self.y,
            &self.vx,
            &self.vy,
            &self.ax,
            &self.ay,
            &self.leg_force[0],
            &self.leg_force[1],
            &self.foot_x[0],
            &self.foot_x[1],
            &self.contact[0],
            &self.contact[1],
            &self.leg_length[0],
            &self.leg_length[1],
        ]
    }

    fn arrays_mut(&mut self) -> Vec<&mut Vec<f64>> {
        let PhaseGrid {
            x,
            y,
            vx,
            vy,
            ax,
            ay,
            leg_force,
            foot_x,
            contact,
            leg_length,
        } = self;
        let [f0, f1] = leg_force;
        let [p0, p1] = foot_x;
        let [c0, c1] = contact;
        let [l0, l1] = leg_length;
        vec![x, y, vx, vy, ax, ay, f0, f1, p0, p1, c0, c1, l0, l1]
    }

    /// Why this grid is unusable (wrong length, non-finite values), if it is.
    pub fn defect(&self) -> Option<String> {
        let n = self.len();
        if n < 2 {
            return Some(format!("phase grid of {n} points"));
        }
        for a in self.arrays() {
            if a.len() != n {
                return Some(format!("phase grid arrays of {} and {n} points", a.len()));
            }
            if a.iter().any(|v| !v.is_finite()) {
                return Some("non-finite value on the phase grid".into());
            }
        }
        None
    }

    /// w0 · a + w1 · b, point by point (same length).
    pub fn blend(a: &PhaseGrid, b: &PhaseGrid, w1: f64) -> PhaseGrid {
        let w0 = 1.0 - w1;
        let mut out = a.clone();
        for (o, q) in out.arrays_mut().into_iter().zip(b.arrays()) {
            for (oi, qi) in o.iter_mut().zip(q) {
                *oi = w0 * *oi + w1 * qi;
            }
        }
        out
    }

    /// Resample `gait` (stride length `d`, period `t`) onto the grid.
    pub fn from_gait(gait: &Gait, d: f64, t: f64) -> PhaseGrid {
        let s = &gait.samples;
        let lens = [&s.leg_length_1, &s.leg_length_2];
        // the contact point of each sample in stance (x_c, x_c ± D: a stance
        // wrapping the stride end stands on the shifted foot)
        let foot_at = |leg: usize, i: usize| -> Option<f64> {
            let l = lens[leg][i];
            if l <= 0.0 {
                return None;
            }
            let xc = gait.foot_positions[leg];
            [xc, xc + d, xc - d].into_iter().min_by(|a, b| {
                let la = ((s.x[i] - a).powi(2) + s.y[i].powi(2)).sqrt();
                let lb = ((s.x[i] - b).powi(2) + s.y[i].powi(2)).sqrt();
                (la - l).abs().total_cmp(&(lb - l).abs())
            })
        };
        let mut g = Self::resample(s, t, foot_at, |_, _, _, _| f64::NAN);
        // the last grid point is the stride end x(T) = D exactly as the
        // periodicity constraint makes it, up to the solver's tolerance
        for leg in 0..2 {
            fill_swing(&mut g.foot_x[leg], d);
        }
        let end = [d, 0.0, g.vx[0], g.vy[0]];
        g.integrate(end, t);
        g
    }

    /// One stride of a non-periodic sequence (a transition's): samples `s`
    /// (t from the stride's start) over `period`, each leg's foot at every
    /// sample in `feet` (the stance foot, or in swing a line to the next
    /// touchdown), and `end` = (Δx, Δy, ẋ, ẏ): the body's advance over the
    /// stride and its end velocity, where the integrated motion is made to
    /// arrive (the next stride's start).
    pub fn from_stride(s: &Samples, feet: [&[f64]; 2], period: f64, end: [f64; 4]) -> PhaseGrid {
        let lens = [&s.leg_length_1, &s.leg_length_2];
        let foot_at = |leg: usize, i: usize| (lens[leg][i] > 0.0).then(|| feet[leg][i]);
        let swing_at = |leg: usize, i0: usize, i1: usize, w: f64| {
            feet[leg][i0] + w * (feet[leg][i1] - feet[leg][i0])
        };
        let mut g = Self::resample(s, period, foot_at, swing_at);
        g.integrate(end, period);
        g
    }

    /// Samples `s` resampled at φ = k/N of `t`: linear between samples,
    /// the right limit at a repeated time; each leg's contact by
    /// `foot_at(leg, sample)` (its stance foot, or None in swing), its swing
    /// foot `swing_at(leg, i0, i1, w)` between samples i0 and i1.
    fn resample(
        s: &Samples,
        t: f64,
        foot_at: impl Fn(usize, usize) -> Option<f64>,
        swing_at: impl Fn(usize, usize, usize, f64) -> f64,
    ) -> PhaseGrid {
        let n = PHASE_INTERVALS;
        let legs = [&s.leg_force_1, &s.leg_force_2];
        let lens = [&s.leg_length_1, &s.leg_length_2];
        let mut g = PhaseGrid {
            x: Vec::with_capacity(n + 1),
            y: Vec::with_capacity(n + 1),
            vx: Vec::with_capacity(n + 1),
            vy: Vec::with_capacity(n + 1),
            ax: vec![0.0; n + 1],
            ay: vec![0.0; n + 1],
            leg_force: Default::default(),
            foot_x: Default::default(),
            contact: Default::default(),
            leg_length: Default::default(),
        };
        let m = s.t.len();
        for k in 0..=n {
            let tq = t * k as f64 / n as f64;
            // right limit at a repeated boundary time: the last sample at or
            // before tq, interpolated towards the next later one
            let j = s.t.partition_point(|&ti| ti <= tq);
            let (i0, i1, w) = if j == 0 {
                (0, 0, 0.0)
            } else if j >= m {
                (m - 1, m - 1, 0.0)
            } else {
                let i = j - 1;
                let span = s.t[j] - s.t[i];
                (
                    i,
                    j,
                    if span > 0.0 {
                        (tq - s.t[i]) / span
                    } else {
                        0.0
                    },
                )
            };
            let lerp = |v: &Vec<f64>| v[i0] + w * (v[i1] - v[i0]);
            g.x.push(lerp(&s.x));
            g.y.push(lerp(&s.y));
            g.vx.push(lerp(&s.vx));
            g.vy.push(lerp(&s.vy));
            for leg in 0..2 {
                // the interval [i0, i1] lies inside one phase, so both ends
                // have the same contact (or i1 is the phase's last node)
                match (foot_at(leg, i0), foot_at(leg, i1)) {
                    (Some(a), Some(b)) => {
                        g.leg_force[leg].push(lerp(legs[leg]).max(0.0));
                        g.foot_x[leg].push(a + w * (b - a));
                        g.contact[leg].push(1.0);
                        g.leg_length[leg].push(lerp(lens[leg]));
                    }
                    (Some(a), None) if w == 0.0 => {
                        g.leg_force[leg].push(legs[leg][i0].max(0.0));
                        g.foot_x[leg].push(a);
                        g.contact[leg].push(1.0);
                        g.leg_length[leg].push(lens[leg][i0]);
                    }
                    _ => {
                        g.leg_force[leg].push(0.0);
                        g.foot_x[leg].push(swing_at(leg, i0, i1, w));
                        g.contact[leg].push(0.0);
                        g.leg_length[leg].push(0.0);
                    }
                }
            }
        }
        g
    }

    /// Make the stride's motion the one its forces produce: `ax`, `ay`
    /// from the forces and geometry at each grid point (eq. 2.1), the
    /// velocity their integral from the solved velocity at φ = 0 and the
    /// position the integral of the velocity from the solved position there
    /// (exact for an acceleration linear in each cell). The solver's own
    /// samples differ from these integrals by the collocation's error; what
    /// is left over the stride is taken off as a constant: from the
    /// acceleration (so the velocity ends at `end`'s ẋ, ẏ: for a periodic
    /// stride where it starts) and from the velocity (so the body advances
    /// by `end`'s Δx, Δy: for a periodic stride D and 0). Both constants
    /// are of the order of the solver's tolerance.
    fn integrate(&mut self, end: [f64; 4], period: f64) {
        let n = self.len() - 1;
        for k in 0..=n {
            let a = sample_point(&self.node(k), 0.0, None).acceleration;
            self.ax[k] = a[0];
            self.ay[k] = a[1];
        }
        let h = period / n as f64;
        let axes = [
            (&mut self.x, &mut self.vx, &mut self.ax, end[0], end[2]),
            (&mut self.y, &mut self.vy, &mut self.ay, end[1], end[3]),
        ];
        for (x, v, a, advance, v_end) in axes {
            let mut vi = vec![v[0]; n + 1];
            for k in 1..=n {
                vi[k] = vi[k - 1] + 0.5 * (a[k - 1] + a[k]) * h;
            }
            let ca = (vi[n] - v_end) / period;
            for (k, (vk, ak)) in vi.iter_mut().zip(a.iter_mut()).enumerate() {
                *vk -= ca * h * k as f64;
                *ak -= ca;
            }
            // ∫ v over a cell, v quadratic: h (v_i + v_{i+1}) / 2 − h² (a_{i+1} − a_i) / 12
            let mut xi = vec![x[0]; n + 1];
            for k in 1..=n {
                xi[k] =
                    xi[k - 1] + 0.5 * h * (vi[k - 1] + vi[k]) - h * h * (a[k] - a[k - 1]) / 12.0;
            }
            let cv = (xi[n] - x[0] - advance) / period;
            for (k, (xk, vk)) in xi.iter_mut().zip(vi.iter_mut()).enumerate() {
                *xk -= cv * h * k as f64;
                *vk -= cv;
            }
            *x = xi;
            *v = vi;
        }
    }

    /// The grid point `k` as a [`GridPoint`] (no interpolation).
    fn node(&self, k: usize) -> GridPoint {
        GridPoint {
            x: self.x[k],
            y: self.y[k],
            vx: self.vx[k],
            vy: self.vy[k],
            leg_force: [self.leg_force[0][k], self.leg_force[1][k]],
            foot_x: [self.foot_x[0][k], self.foot_x[1][k]],
            contact: [self.contact[0][k], self.contact[1][k]],
            leg_length: [self.leg_length[0][k], self.leg_length[1][k]],
        }
    }

    /// The state at phase `phase` ∈ [0, 1] of a stride of `period`
    /// (clamped outside): linear interpolation between grid points, but
    /// for the body's velocity and position, the exact integrals of its
    /// acceleration, linear in the cell.
    pub fn at(&self, phase: f64, period: f64) -> GridPoint {
        let n = self.len() - 1;
        let p = if phase.is_finite() {
            phase.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let u = p * n as f64;
        let i = (u.floor() as usize).min(n - 1);
        let w = u - i as f64;
        let l = |v: &Vec<f64>| v[i] + w * (v[i + 1] - v[i]);
        // a linear in the cell, v its integral, x the integral of v:
        // v(τ) = v_i + a_i τ + (a_{i+1} − a_i) τ² / (2h), τ = w h
        let (h, tau) = (period / n as f64, w * period / n as f64);
        let q = |v: &Vec<f64>, a: &Vec<f64>| {
            v[i] + a[i] * tau + (a[i + 1] - a[i]) * tau * tau / (2.0 * h)
        };
        let c = |x: &Vec<f64>, v: &Vec<f64>, a: &Vec<f64>| {
            x[i] + v[i] * tau
                + a[i] * tau * tau / 2.0
                + (a[i + 1] - a[i]) * tau * tau * tau / (6.0 * h)
        };
        GridPoint {
            x: c(&self.x, &self.vx, &self.ax),
            y: c(&self.y, &self.vy, &self.ay),
            vx: q(&self.vx, &self.ax),
            vy: q(&self.vy, &self.ay),
            leg_force: [l(&self.leg_force[0]), l(&self.leg_force[1])],
            foot_x: [l(&self.foot_x[0]), l(&self.foot_x[1])],
            contact: [l(&self.contact[0]), l(&self.contact[1])],
            leg_length: [l(&self.leg_length[0]), l(&self.leg_length[1])],
        }
    }
}

/// Values of a [`PhaseGrid`] at one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// Body x.
    pub x: f64,
    /// Body y.
    pub y: f64,
    /// Body ẋ.
    pub vx: f64,
    /// Body ẏ.
    pub vy: f64,
    /// Leg forces.
    pub leg_force: [f64; 2],
    /// Foot x.
    pub foot_x: [f64; 2],
    /// Contact weight.
    pub contact: [f64; 2],
    /// Stance leg length × contact weight.
    pub leg_length: [f64; 2],
}

/// Fill the swing (NaN) stretches of a periodic foot track by straight
/// lines in phase from lift-off to the next touchdown; the track continues
/// across the stride end shifted by the stride length `d`.
fn fill_swing(foot: &mut [f64], d: f64) {
    let n = foot.len() - 1; // foot[n] is the same instant as foot[0] + d
    let stance: Vec<usize> = (0..n).filter(|&k| foot[k].is_finite()).collect();
    if stance.is_empty() {
        foot.iter_mut().for_each(|v| *v = 0.0);
        return;
    }
    // periodic extension: index k + n has value foot[k] + d
    let value = |k: isize| -> f64 {
        let nn = n as isize;
        let wraps = k.div_euclid(nn);
        foot[k.rem_euclid(nn) as usize] + wraps as f64 * d
    };
    let mut out = foot.to_vec();
    for k in 0..=n {
        if k < n && foot[k].is_finite() {
            continue;
        }
        if k == n && foot[0].is_finite() {
            out[n] = foot[0] + d;
            continue;
        }
        let ki = k as isize;
        let prev = (1..=n as isize)
            .map(|s| ki - s)
            .find(|&q| foot[q.rem_euclid(n as isize) as usize].is_finite())
            .unwrap_or(ki);
        let next = (1..=n as isize)
            .map(|s| ki + s)
            .find(|&q| foot[q.rem_euclid(n as isize) as usize].is_finite())
            .unwrap_or(ki);
        let (a, b) = (value(prev), value(next));
        let w = (ki - prev) as f64 / (next - prev).max(1) as f64;
        out[k] = a + w * (b - a);
    }
    foot.copy_from_slice(&out);
}

/// Everything at one phase of a stride, non-dimensional, derived from the
/// grid state through the model's geometry and dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrideSample {
    /// Phase φ ∈ [0, 1].
    pub phase: f64,
    /// Body (x, y): x from the stride start, y the height.
    pub position: [f64; 2],
    /// Body (ẋ, ẏ).
    pub velocity: [f64; 2],
    /// Body (ẍ, ÿ) from the dynamics, eq. 2.1: Σ F_i (x − x_ci, y)/l_i − (0, 1).
    pub acceleration: [f64; 2],
    /// Each leg.
    pub legs: [LegSample; 2],
}

/// One leg at one phase, non-dimensional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegSample {
    /// Compressive leg force F ≥ 0 (0 in swing).
    pub leg_force: f64,
    /// The force the leg exerts on the body, F (x − x_c, y)/l: along the leg,
    /// from the foot to the centre of mass.
    pub force: [f64; 2],
    /// Foot (x, 0); see [`PhaseGrid::foot_x`] for swing.
    pub foot_x: f64,
    /// Leg length l: in stance the solved one, in swing |body − foot|.
    pub leg_length: f64,
    /// Leg lengthening rate l̇ = ((x − x_c) ẋ + y ẏ)/l.
    pub leg_length_rate: f64,
    /// On the ground.
    pub contact: bool,
    /// Knee angle α = 2 acos(l) (kneed legs in stance; else 0), from this
    /// sample's leg length (§8: l = cos(α/2)).
    pub knee_angle: f64,
    /// Knee angular velocity α̇ = −2 l̇ / sin(α/2), from this sample's
    /// lengthening rate ([`gaitopt::model::knee_velocity`]), with sin(α/2)
    /// regularised as the model's knee moment is, so that M α̇ = F l̇
    /// (kneed legs in stance; else 0).
    pub knee_velocity: f64,
    /// Knee moment M = −(F/2) sin(α/2) (§8 with the erratum's ½), from this
    /// sample's force and leg length (kneed legs in stance; else 0).
    pub knee_moment: f64,
}

/// The sample at grid point `g`, phase `phase`; `knee` is the knee regularisation ε of a kneed model (None for
/// telescoping legs).
pub fn sample_point(g: &GridPoint, phase: f64, knee: Option<f64>) -> StrideSample {
    let mut acc = [0.0, -1.0];
    let mut legs = [LegSample::default(); 2];
    for (leg, out) in legs.iter_mut().enumerate() {
        let dx = g.x - g.foot_x[leg];
        let f = g.leg_force[leg].max(0.0);
        // a blend of a stance and a swing sample is on the ground: its force
        // is positive wherever either neighbour's is
        let contact = g.contact[leg] > 1e-9;
        // in stance the solved leg length (the mean over the neighbours in
        // stance, for a blend), in swing the distance to the swing foot
        let l = if contact {
            g.leg_length[leg] / g.contact[leg]
        } else {
            (dx * dx + g.y * g.y).sqrt()
        };
        // direction and rate from the geometry (insensitive to the chord)
        let r = dx.hypot(g.y);
        let (ux, uy) = if r > 0.0 {
            (dx / r, g.y / r)
        } else {
            (0.0, 1.0)
        };
        let ldot = if r > 0.0 {
            (dx * g.vx + g.y * g.vy) / r
        } else {
            0.0
        };
        out.leg_force = f;
        out.force = [f * ux, f * uy];
        out.foot_x = g.foot_x[leg];
        out.leg_length = l;
        out.leg_length_rate = ldot;
        out.contact = contact;
        acc[0] += f * ux;
        acc[1] += f * uy;
        if let (Some(eps), true) = (knee, contact) {
            // computed from this sample's force, length and rate (a blend's
            // too), so the knee is consistent with the leg it drives
            let sin_half = knee_sin(l, eps);
            out.knee_angle = 2.0 * l.clamp(-1.0, 1.0).acos();
            out.knee_moment = -0.5 * f * sin_half;
            out.knee_velocity = knee_velocity(ldot, sin_half);
        }
    }
    StrideSample {
        phase,
        position: [g.x, g.y],
        velocity: [g.vx, g.vy],
        acceleration: acc,
        legs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swing_is_a_straight_line_to_the_next_touchdown_across_the_stride_end() {
        // stance at 0.3 for k in 0..4, swing 4..8, n = 8, d = 1
        let mut f = vec![
            0.3,
            0.3,
            0.3,
            0.3,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            0.0,
        ];
        f[8] = f64::NAN;
        fill_swing(&mut f, 1.0);
        // lift-off at k = 3 (0.3), touchdown at k = 8 ≡ 0 of the next stride (1.3)
        assert!((f[4] - (0.3 + 1.0 / 5.0)).abs() < 1e-12);
        assert!((f[8] - 1.3).abs() < 1e-12);
    }
}
