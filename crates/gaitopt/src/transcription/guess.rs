//! Physically meaningful starting points: inverted-pendulum walking (circular
//! arcs over straight legs), bouncing running (a sinusoidal body path that
//! dips in stance), level walking (horizontal body path), and seeded random
//! perturbations of these. Forces come from inverse dynamics of the guessed
//! body path, so every start is close to dynamically consistent. A springy
//! telescoping leg's running start is the spring-mass orbit instead
//! ([`slip`], [`GuessKind::SpringMass`]): dynamically exact and work-free.

pub mod slip;

use super::layout::Layout;
use super::options::TranscriptionOptions;
use crate::gait::structure::{PhaseKind, Structure};
use crate::model::ModelKind;
use crate::spec::ProblemSpec;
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
    /// The spring-mass (SLIP) running orbit at the same V and D
    /// ([`slip::SlipOrbit`]), mapped onto the structure: a springy
    /// telescoping leg's bouncing start ([`start_spec_for`]).
    SpringMass,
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

/// Start `index` of a multi-start of `spec` on `structure` ([`start_spec`]),
/// with a springy telescoping leg's unperturbed bouncing start replaced by
/// the spring-mass orbit ([`GuessKind::SpringMass`]) where the structure
/// has a flight and the orbit exists. The bouncing family's sinusoidal dip
/// with windowed inverse-dynamics forces is far from work-free for a series
/// spring (v_m = l̇ + Ḟ/k ≠ 0 throughout stance): under the search's defaults every
/// default start of the springy k = 16, V = 1, D = 2.4 search took 230–450
/// iterations, most of them wandering at μ ≈ 1e-4 (cost between 1.1 and 4 ×
/// its optimum) before finding the work-free gait, which the spring-mass
/// orbit is a member of. A walk (no flight) keeps the bouncing start: it
/// would hold a foot on the ground under each ballistic arc of the orbit
/// (figs. 15 and 18's `s1 d s2 d` took 188 and 172 iterations from the
/// mapped orbit, 100 and 54 from the bouncing family).
pub fn start_spec_for(index: usize, spec: &ProblemSpec, structure: &Structure) -> StartSpec {
    let s = start_spec(index, spec.solver.seed);
    let flight = structure.phases().contains(&PhaseKind::Flight);
    if s.kind == GuessKind::Bouncing
        && s.perturbation.is_none()
        && flight
        && spring_mass_orbit(spec).is_some_and(|o| o.is_ok())
    {
        StartSpec {
            kind: GuessKind::SpringMass,
            perturbation: None,
        }
    } else {
        s
    }
}

/// Share of F_max taken as the spring-mass start's peak leg force: the
/// cheapest work-free gait has the largest peak force ([`slip`]), and the
/// start stays inside the bound by the guesses' usual margin.
pub const SPRING_MASS_PEAK_FORCE_SHARE: f64 = 0.95;

/// The spring-mass running orbit of `spec` at its V and D
/// ([`slip::SlipTarget`]): peak force [`SPRING_MASS_PEAK_FORCE_SHARE`] ·
/// F_max, rest length at most 0.985 l_max (as the other guesses' legs),
/// lowest leg length 0.01 above `min_leg_length`. `None` for a leg without
/// a series spring or a free stride.
pub fn spring_mass_orbit(spec: &ProblemSpec) -> Option<Result<slip::SlipOrbit, slip::SlipError>> {
    let crate::model::LegModel::SpringyTelescoping { stiffness } = spec.model.leg_model() else {
        return None;
    };
    if spec.stride.is_free() {
        return None;
    }
    Some(
        slip::SlipTarget {
            stiffness,
            speed: spec.speed,
            stride_length: spec.stride_length(),
            peak_force: SPRING_MASS_PEAK_FORCE_SHARE * spec.constraints.max_leg_force,
            max_leg_length: 0.985 * spec.constraints.max_leg_length,
            min_leg_length: spec.constraints.min_leg_length.map(|m| m + 0.01),
        }
        .solve(),
    )
}

/// The spring-mass start on `layout`: the orbit laid out on `s1 f s2 f`
/// (leg 1 touches down at t = 0, x = 0), mapped onto any other structure by
/// the cross-structure map ([`super::cross::cross_point`]; missing phases
/// get a short span). `None` when no orbit exists (the caller falls back
/// to the bouncing family) or D is free. Its peak force is clipped to
/// 0.98 F_max (as the other guesses) if `spec` and `options` disagree.
fn spring_mass_point(
    layout: &Layout,
    spec: &ProblemSpec,
    options: &TranscriptionOptions,
) -> Option<Vec<f64>> {
    if layout.free_stride.is_some() {
        return None;
    }
    let orbit = spring_mass_orbit(spec)?.ok()?;
    let intervals = |want: fn(PhaseKind) -> bool| {
        layout
            .phases
            .iter()
            .find(|p| want(p.kind))
            .map(|p| p.intervals)
    };
    let singles = intervals(PhaseKind::is_single_stance)?;
    let doubles = intervals(|k| k == PhaseKind::Double).unwrap_or(singles);
    let running = Structure::running();
    let mut run = Layout::new(
        &running,
        singles,
        doubles,
        layout.stride_length,
        layout.period,
        layout.per_contact,
    );
    if layout.work_slacks.is_some() {
        // the slacks come last, so the running layout is the target's too
        run = run.with_work_slacks();
    }
    let d = layout.stride_length;
    let foot = [-orbit.touchdown[0], -orbit.touchdown[0] + 0.5 * d];
    let samples = orbit.stance_samples(singles);
    let lift_off = *samples.last().expect("n + 1 samples");
    let mut x = vec![0.0; run.n];
    x[run.foot[0]] = foot[0];
    x[run.foot[1]] = foot[1];
    for (p, ph) in run.phases.iter().enumerate() {
        // s1 f s2 f: phase p belongs to step p / 2, whose foot is foot[p / 2]
        let base = foot[p / 2];
        if ph.kind == PhaseKind::Flight {
            x[ph.duration] = orbit.flight_time;
            let b = ph.node(0);
            x[b] = base + lift_off[0];
            x[b + 1..b + 4].copy_from_slice(&lift_off[1..]);
            continue;
        }
        x[ph.duration] = orbit.stance_time;
        for (k, s) in samples.iter().enumerate() {
            let b = ph.node(k);
            x[b] = base + s[0];
            x[b + 1..b + 4].copy_from_slice(&s[1..]);
            x[ph.force(k, 0)] = orbit.leg_force(s).min(0.98 * options.max_leg_force);
            if let Some(j) = ph.force_rate(k, 0) {
                let r = orbit.leg_force_rate(s);
                x[j] = match options.force_rate_max {
                    Some(m) => r.clamp(-0.95 * m, 0.95 * m),
                    None => r,
                };
            }
        }
    }
    if layout.structure == running {
        return Some(x);
    }
    let seed = super::warm::Seed::new(&run, x);
    super::cross::cross_point(
        &seed,
        layout,
        options.max_leg_force,
        options.min_stance_time,
    )
    .ok()
}

/// Build the starting vector for `layout` at speed `speed`.
pub fn initial_point(
    layout: &Layout,
    spec: &ProblemSpec,
    options: &TranscriptionOptions,
    start: StartSpec,
) -> Vec<f64> {
    let speed = spec.speed;
    let max_leg_force = options.max_leg_force;
    let max_leg_length = options.max_leg_length;
    let min_stance_time = options.min_stance_time;
    let t_total = layout.period;
    let d = layout.stride_length;
    let mut rng = start.perturbation.map(ChaCha8Rng::seed_from_u64);
    if start.kind == GuessKind::SpringMass {
        if let Some(x) = spring_mass_point(layout, spec, options) {
            return x;
        }
    }

    let dur = durations(layout, start.kind, min_stance_time, &mut rng);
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
    // Bouncing: the body is lowest at mid-stance and rises by amp·(1 − cos)
    // on a half-period cosine, so at touchdown and lift-off (±stance1/2) it
    // is `rise_td·amp` above that low point. With the low point at 0.99·arc
    // the touchdown leg is up to 10 % longer than `max_leg_length`: harmless
    // for a telescoping leg (an infeasible start the solver repairs, and its
    // presets' winners depend on it), but for a kneed leg past full
    // extension l = 1, the knee singularity: fig. 13a's bouncing starts took
    // 260–420 iterations of inertia correction and restoration against 24–28
    // of the others. A kneed leg's touchdown height is anchored at the full
    // leg length instead.
    let rise_td = 1.0 - (2.0 * std::f64::consts::PI * stance1 / t_total).cos();
    let y_td = arc(0.5 * speed * stance1);
    let mut amp = ((t_total / (4.0 * std::f64::consts::PI)).powi(2)).min(0.08);
    let y_low = if matches!(spec.model.kind, ModelKind::Kneed | ModelKind::SpringyKneed) {
        amp = amp.min((y_td - 0.5 * r).max(0.0) / rise_td.max(1e-9));
        y_td - amp * rise_td
    } else {
        0.99 * y_td
    };
    let y_level = arc(d / 4.0);
    let y_of = |t: f64| -> f64 {
        let x = speed * t;
        match start.kind {
            GuessKind::Pendular => arc(x - nearest(x, 0)).min(arc(x - nearest(x, 1))),
            GuessKind::Bouncing | GuessKind::SpringMass => {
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
            let feet: Vec<f64> = ph
                .contacts
                .iter()
                .map(|c| foot[c.leg] + c.foot_shift)
                .collect();
            let forces = inverse_dynamics(px, py, ay_of(t), &feet);
            for (c, f) in forces.into_iter().enumerate() {
                let mut f = f;
                if let Some(r) = rng.as_mut() {
                    f *= r.random_range(0.8..1.2);
                }
                x[ph.force(k, c)] = f.clamp(0.02 * max_leg_force, 0.98 * max_leg_force);
            }
            if let Some(r) = rng.as_mut() {
                x[b + 1] += r.random_range(-0.01..0.01);
                x[b + 3] += r.random_range(-0.03..0.03);
            }
        }
    }
    let ends_zero = layout.per_contact == 2
        || options.force_rate_max.is_some()
        || options.force_accel_max.is_some();
    if ends_zero {
        shape_stance_forces(layout, &mut x, &t_start, options);
    }
    x
}

/// Phase durations of a start of family `kind`: flight and double-stance
/// shares of the period, the rest split among the single stances, then
/// perturbed (in phase order) when `rng` is set.
fn durations(
    layout: &Layout,
    kind: GuessKind,
    min_stance_time: f64,
    rng: &mut Option<ChaCha8Rng>,
) -> Vec<f64> {
    let t_total = layout.period;
    let kinds: Vec<PhaseKind> = layout.phases.iter().map(|p| p.kind).collect();
    let (f_share, d_share) = match kind {
        GuessKind::Pendular => (0.005, 0.02),
        GuessKind::Bouncing | GuessKind::SpringMass => (0.2, 0.2),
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
    dur
}

/// The leg forces, along the unit vectors from the feet at `feet` to the
/// body at (px, py), that give the body the acceleration (0, ÿ): the
/// inverse dynamics of eq. 2.1 for one or two legs.
fn inverse_dynamics(px: f64, py: f64, ay: f64, feet: &[f64]) -> Vec<f64> {
    let need = [0.0, ay + 1.0];
    let units: Vec<[f64; 2]> = feet
        .iter()
        .map(|foot| {
            let dx = px - foot;
            let l = (dx * dx + py * py).sqrt();
            [dx / l, py / l]
        })
        .collect();
    match units.len() {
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
    }
}

/// When forces must rise from and return to zero (springy legs, force-rate
/// or second-derivative bounds), window each stance's inverse-dynamics force
/// with (π/2) sin(π s), which keeps its impulse, and give springy legs the
/// matching force rate.
fn shape_stance_forces(layout: &Layout, x: &mut [f64], t_start: &[f64], o: &TranscriptionOptions) {
    for leg in 0..2 {
        let chain = layout.stance_chain(leg);
        if chain.len() < 2 {
            continue;
        }
        let time = |n: &(usize, usize, usize)| {
            let ph = &layout.phases[n.0];
            t_start[n.0] + n.1 as f64 * x[ph.duration] / ph.intervals as f64
        };
        let t: Vec<f64> = chain.iter().map(time).collect();
        let (t0, t1) = (t[0], *t.last().expect("non-empty"));
        let span = (t1 - t0).max(1e-9);
        let mut f: Vec<f64> = chain
            .iter()
            .zip(&t)
            .map(|(n, ti)| {
                let s = ((ti - t0) / span).clamp(0.0, 1.0);
                let v = x[layout.phases[n.0].force(n.1, n.2)];
                (v * std::f64::consts::FRAC_PI_2 * (std::f64::consts::PI * s).sin())
                    .clamp(0.0, 0.98 * o.max_leg_force)
            })
            .collect();
        f[0] = 0.0;
        *f.last_mut().expect("non-empty") = 0.0;
        let rate: Vec<f64> = (0..f.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(f.len() - 1));
                let dt = (t[b] - t[a]).max(1e-9);
                let r = (f[b] - f[a]) / dt;
                match o.force_rate_max {
                    Some(m) => r.clamp(-0.95 * m, 0.95 * m),
                    None => r,
                }
            })
            .collect();
        for (i, n) in chain.iter().enumerate() {
            let ph = &layout.phases[n.0];
            x[ph.force(n.1, n.2)] = f[i];
            if let Some(j) = ph.force_rate(n.1, n.2) {
                x[j] = rate[i];
            }
            // the next phase's first node duplicates a phase's last node
            if let (true, Some((q, _))) = (n.1 == ph.intervals, layout.successor(n.0)) {
                let nq = &layout.phases[q];
                if let Some(cq) = nq.contact_index(leg) {
                    x[nq.force(0, cq)] = f[i];
                    if let Some(j) = nq.force_rate(0, cq) {
                        x[j] = rate[i];
                    }
                }
            }
        }
    }
}
