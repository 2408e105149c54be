//! Physically meaningful starting points: inverted-pendulum walking (circular
//! arcs over straight legs), bouncing running (a sinusoidal body path that
//! dips in stance), level walking (horizontal body path), and seeded random
//! perturbations of these. Forces come from inverse dynamics of the guessed
//! body path, so every start is close to dynamically consistent.

use super::layout::{Layout, STATE};
use crate::gait::structure::PhaseKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The family a start belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GuessKind {
    /// Circular arcs over straight legs (inverted-pendulum walking).
    Pendular,
    /// Body dips in stance and rises in flight (impulsive-like running).
    Bouncing,
    /// Horizontal body path (level walking).
    Level,
}

impl GuessKind {
    /// The three physical families, in the order starts use them.
    pub const ALL: [GuessKind; 3] = [GuessKind::Pendular, GuessKind::Bouncing, GuessKind::Level];
}

/// Parameters of one start.
#[derive(Debug, Clone, Copy)]
pub struct StartSpec {
    /// Family.
    pub kind: GuessKind,
    /// 0 for the unperturbed family member, else a perturbation seed.
    pub perturbation: Option<u64>,
}

/// Start `index` of a multi-start: the three families first, then seeded
/// perturbations of them.
pub fn start_spec(index: usize, seed: u64) -> StartSpec {
    let kind = GuessKind::ALL[index % 3];
    let perturbation = if index < 3 {
        None
    } else {
        Some(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ index as u64)
    };
    StartSpec { kind, perturbation }
}

/// Build the starting vector for `layout` at speed `speed`.
pub fn initial_point(
    layout: &Layout,
    speed: f64,
    max_leg_force: f64,
    max_leg_length: f64,
    min_stance_time: f64,
    start: StartSpec,
) -> Vec<f64> {
    let t_total = layout.period;
    let d = layout.stride_length;
    let kinds: Vec<PhaseKind> = layout.phases.iter().map(|p| p.kind).collect();
    let mut rng = start.perturbation.map(ChaCha8Rng::seed_from_u64);

    // durations by family
    let (f_share, d_share) = match start.kind {
        GuessKind::Pendular => (0.005, 0.02),
        GuessKind::Bouncing => (0.2, 0.2),
        GuessKind::Level => (0.005, 0.08),
    };
    let mut dur: Vec<f64> = kinds
        .iter()
        .map(|k| match k {
            PhaseKind::Flight => f_share * t_total,
            PhaseKind::Double => d_share * t_total,
            _ => 0.0,
        })
        .collect();
    let singles = kinds.iter().filter(|k| k.is_single_stance()).count().max(1);
    let mut rest = t_total - dur.iter().sum::<f64>();
    if rest < singles as f64 * 4.0 * min_stance_time {
        for v in dur.iter_mut() {
            *v *= 0.5;
        }
        rest = t_total - dur.iter().sum::<f64>();
    }
    for (k, v) in kinds.iter().zip(dur.iter_mut()) {
        if k.is_single_stance() {
            *v = rest / singles as f64;
        }
    }
    if let Some(r) = rng.as_mut() {
        for (k, v) in kinds.iter().zip(dur.iter_mut()) {
            *v *= r.random_range(0.7..1.3);
            if k.is_single_stance() {
                *v = v.max(2.0 * min_stance_time);
            }
        }
        let s: f64 = dur.iter().sum();
        for v in dur.iter_mut() {
            *v *= t_total / s;
        }
    }
    let mut t_start = vec![0.0; dur.len()];
    for p in 1..dur.len() {
        t_start[p] = t_start[p - 1] + dur[p - 1];
    }

    // feet: under the body at the time-midpoint of each leg's contact block
    let mut foot = [0.0f64; 2];
    for (leg, f) in foot.iter_mut().enumerate() {
        let (block, wraps) = layout.structure.contact_block(leg);
        let td = t_start[block[0]];
        let last = *block.last().expect("non-empty");
        let lo = t_start[last] + dur[last];
        let (a, b) = if wraps { (td - t_total, lo) } else { (td, lo) };
        *f = speed * 0.5 * (a + b);
    }
    let r = 0.985 * max_leg_length;
    // nearest footfall of each leg to horizontal position x
    let nearest = |x: f64, leg: usize| -> f64 {
        [-d, 0.0, d]
            .iter()
            .map(|s| foot[leg] + s)
            .min_by(|a, b| (x - a).abs().total_cmp(&(x - b).abs()))
            .expect("three candidates")
    };
    let arc = |dx: f64| (r * r - dx * dx).max(0.09).sqrt();
    let stance1: f64 = layout
        .structure
        .contact_block(0)
        .0
        .iter()
        .map(|&p| dur[p])
        .sum();
    let t_mid1 = {
        let x = foot[0];
        x / speed
    };
    let amp = ((t_total / (4.0 * std::f64::consts::PI)).powi(2)).min(0.08);
    let y_low = arc(0.5 * speed * stance1) * 0.99;
    let y_level = arc(d / 4.0);
    let y_of = |t: f64| -> f64 {
        let x = speed * t;
        match start.kind {
            GuessKind::Pendular => arc(x - nearest(x, 0)).min(arc(x - nearest(x, 1))),
            GuessKind::Bouncing => {
                let ph = 2.0 * std::f64::consts::PI * (t - t_mid1) / (0.5 * t_total);
                y_low + amp * (1.0 - ph.cos())
            }
            GuessKind::Level => y_level,
        }
    };
    let dt = 1e-4;
    let vy_of = |t: f64| (y_of(t + dt) - y_of(t - dt)) / (2.0 * dt);
    let ay_of = |t: f64| (y_of(t + dt) - 2.0 * y_of(t) + y_of(t - dt)) / (dt * dt);

    let mut x = vec![0.0; layout.n];
    x[layout.foot[0]] = foot[0];
    x[layout.foot[1]] = foot[1];
    for (p, ph) in layout.phases.iter().enumerate() {
        x[ph.duration] = dur[p];
        let h = if ph.intervals > 0 {
            dur[p] / ph.intervals as f64
        } else {
            0.0
        };
        for k in 0..ph.nodes() {
            let t = t_start[p] + k as f64 * h;
            let b = ph.node(k);
            let (px, py, pvx, pvy) = (speed * t, y_of(t), speed, vy_of(t));
            x[b] = px;
            x[b + 1] = py;
            x[b + 2] = pvx;
            x[b + 3] = pvy;
            // inverse dynamics: leg forces that produce (0, ÿ + 1) along the legs
            let need = [0.0, ay_of(t) + 1.0];
            let units: Vec<[f64; 2]> = ph
                .contacts
                .iter()
                .map(|c| {
                    let dx = px - (foot[c.leg] + c.foot_shift);
                    let l = (dx * dx + py * py).sqrt();
                    [dx / l, py / l]
                })
                .collect();
            let forces: Vec<f64> = match units.len() {
                1 => vec![need[0] * units[0][0] + need[1] * units[0][1]],
                2 => {
                    let det = units[0][0] * units[1][1] - units[1][0] * units[0][1];
                    if det.abs() > 1e-3 {
                        vec![
                            (need[0] * units[1][1] - need[1] * units[1][0]) / det,
                            (units[0][0] * need[1] - units[0][1] * need[0]) / det,
                        ]
                    } else {
                        vec![0.5 * need[1]; 2]
                    }
                }
                _ => vec![],
            };
            for (c, f) in forces.into_iter().enumerate() {
                let mut f = f;
                if let Some(r) = rng.as_mut() {
                    f *= r.random_range(0.8..1.2);
                }
                x[b + STATE + c] = f.clamp(0.02 * max_leg_force, 0.98 * max_leg_force);
            }
            if let Some(r) = rng.as_mut() {
                x[b + 1] += r.random_range(-0.01..0.01);
                x[b + 3] += r.random_range(-0.03..0.03);
            }
        }
    }
    x
}
