//! The setpoint stream through a gait-class change, both ways, with
//! transitions (`reference::transition`): every stride it plays is a
//! library, solved or transition stride, never a blend, so between every
//! two samples (1 kHz) the velocity changes by what the leg forces give,
//! the integral of Σ F/m − g (eq. 2.1) over the step, and the position by
//! what the velocity gives; the speed steps within the rate limit at every
//! stride boundary.

use gaitopt::search::SearchOptions;
use gaitopt::spec::{ProblemSpec, StructureChoice};
use gaitopt_sweep::reference::{
    Library, ResolveOptions, Resolver, Robot, Setpoint, Stream, StrideLaw,
};
use std::sync::Arc;
use std::time::{Duration, Instant};

const LAW: StrideLaw = StrideLaw::Power {
    coefficient: 2.5,
    exponent: 0.6,
};
/// A walk at the slowest, a run at the fastest (C_w, D = 2.5 V^0.6).
const SPEEDS: [f64; 3] = [0.45, 0.675, 0.9];
const G: f64 = 9.81;
const MASS: f64 = 30.0;

fn library() -> Arc<Library> {
    let mut base = ProblemSpec::new(0.5, 1.5);
    base.solver.intervals = 30;
    base.solver.starts = 2;
    base.structure = StructureChoice::Auto;
    Arc::new(Library::build(&base, &SPEEDS, LAW, &SearchOptions::default(), &|_, _| {}).unwrap())
}

/// Σ F / m − g (x, z) from a setpoint's own leg forces, m/s².
fn acceleration(s: &Setpoint) -> [f64; 2] {
    let f = |c: usize| s.legs.iter().map(|l| l.force_n[c]).sum::<f64>() / MASS;
    [f(0), f(2) - G]
}

/// Tick at `dt` until `done` or `limit` strides, recording each setpoint
/// with the integral of its forces' acceleration over the step to it, waiting for the resolver
/// whenever it is busy (so the result does not hang on how fast this
/// machine solves: the stream sees every solve done within the stride).
fn run(
    st: &mut Stream,
    resolver: &Resolver,
    dt: f64,
    limit: u64,
    out: &mut Vec<(Setpoint, [f64; 2])>,
    done: impl Fn(&Setpoint) -> bool,
) {
    let first = st.setpoint().stride_index;
    loop {
        let t0 = Instant::now();
        while resolver.busy() {
            assert!(
                t0.elapsed() < Duration::from_secs(120),
                "a solve that never ends"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        // the integral of Σ F/m − g over the step, on 16 sub-steps of a copy
        // (trapezoids, but a sub-step over a stride boundary, where the
        // forces may jump, is split there: the old stride's forces before,
        // the new one's after)
        let mut probe = st.clone();
        let sub = 16;
        let h = dt / sub as f64;
        let mut integral = [0.0; 2];
        let mut prev = probe.setpoint();
        for _ in 0..sub {
            let next = probe.advance(h);
            let (pa, na) = (acceleration(&prev), acceleration(&next));
            let left = (1.0 - prev.phase) * prev.stride_period_s;
            for c in 0..2 {
                integral[c] += if next.stride_index != prev.stride_index && left < h {
                    pa[c] * left + na[c] * (h - left)
                } else {
                    0.5 * (pa[c] + na[c]) * h
                };
            }
            prev = next;
        }
        let sp = st.advance(dt);
        out.push((sp, integral));
        if done(&sp) || sp.stride_index - first > limit {
            return;
        }
    }
}

#[test]
fn walk_to_run_and_back_through_transitions_whose_forces_make_the_motion() {
    let lib = library();
    let classes: Vec<_> = lib
        .gaits()
        .iter()
        .map(|g| g.gait_class.to_string())
        .collect();
    assert_eq!(classes[0], "walk", "{classes:?}");
    assert_ne!(classes[2], "walk", "{classes:?}");
    let robot = Robot::new(0.9, MASS, G).unwrap();
    let vs = robot.velocity_mps();
    let (lo, hi) = (SPEEDS[0] * vs, SPEEDS[2] * vs);
    let resolver = Arc::new(
        Resolver::for_library(
            Arc::clone(&lib),
            ResolveOptions {
                deadline: Duration::from_secs(30),
                ..ResolveOptions::default()
            },
        )
        .unwrap(),
    );
    let a_max = 0.5;
    let mut st = Stream::new(Arc::clone(&lib), robot, a_max, lo).unwrap();
    st.set_resolver(Some(Arc::clone(&resolver)));
    let dt = 0.001;
    let mut sps = vec![(st.setpoint(), [0.0; 2])];
    // a few strides of the walk, then up to the run and back down
    run(&mut st, &resolver, dt, 2, &mut sps, |_| false);
    st.command(hi);
    run(&mut st, &resolver, dt, 30, &mut sps, |s| {
        (s.actual_speed_mps - hi).abs() < 1e-9 && s.phase > 0.5
    });
    st.command(lo);
    run(&mut st, &resolver, dt, 30, &mut sps, |s| {
        (s.actual_speed_mps - lo).abs() < 1e-9 && s.phase > 0.5
    });
    assert!(
        (sps.last().unwrap().0.actual_speed_mps - lo).abs() < 1e-9,
        "did not get back down"
    );
    let t = st.transitions();
    assert!(t.played >= 2 && t.fallbacks == 0, "{t:?}");
    let sources: std::collections::BTreeSet<&str> = sps.iter().map(|s| s.0.source.name()).collect();
    assert!(
        sources.contains("transition") && !sources.contains("blend"),
        "{sources:?}"
    );
    let seen: std::collections::BTreeSet<String> =
        sps.iter().map(|s| s.0.gait_class.to_string()).collect();
    assert!(seen.contains("walk") && seen.len() >= 2, "{seen:?}");
    let (mut worst_dv, mut worst_dx) = (0.0f64, 0.0f64);
    for w in sps.windows(2) {
        let [(a, _), (b, integral)] = [w[0], w[1]];
        if b.stride_index != a.stride_index {
            // the rate limit, boundary by boundary
            assert!(
                (b.actual_speed_mps - a.actual_speed_mps).abs() <= a_max * a.stride_period_s + 1e-9,
                "{} → {} m/s after a stride of {} s",
                a.actual_speed_mps,
                b.actual_speed_mps,
                a.stride_period_s
            );
        }
        for (i, c) in [0, 2].into_iter().enumerate() {
            let dv = b.com_velocity_mps[c] - a.com_velocity_mps[c];
            let gap = (dv - integral[i]).abs() / (G * dt);
            worst_dv = worst_dv.max(gap);
            let dx = b.com_position_m[c] - a.com_position_m[c];
            let vbar = 0.5 * (a.com_velocity_mps[c] + b.com_velocity_mps[c]);
            worst_dx = worst_dx.max((dx - vbar * dt).abs());
        }
    }
    eprintln!(
        "{} setpoints: |Δv − ∫(ΣF/m − g) dt| / dt ≤ {worst_dv:.2e} g, |Δx − v dt| ≤ {worst_dx:.2e} m; {t:?}",
        sps.len()
    );
    assert!(worst_dv < 0.05, "{worst_dv} g");
    assert!(worst_dx < 2e-3, "{worst_dx} m");
}

#[test]
fn a_transition_not_solved_in_time_falls_back_and_the_stream_goes_on() {
    // a deadline no solve meets: every transition fails, and each speed
    // change falls back to the rate-limited periodic one, counted, with
    // its reason; the stream still reaches the commanded speed
    let lib = library();
    let robot = Robot::new(0.9, MASS, G).unwrap();
    let vs = robot.velocity_mps();
    let resolver = Arc::new(
        Resolver::for_library(
            Arc::clone(&lib),
            ResolveOptions {
                deadline: Duration::from_micros(1),
                ..ResolveOptions::default()
            },
        )
        .unwrap(),
    );
    let mut st = Stream::new(Arc::clone(&lib), robot, 0.5, SPEEDS[0] * vs).unwrap();
    st.set_resolver(Some(Arc::clone(&resolver)));
    let hi = SPEEDS[2] * vs;
    st.command(hi);
    let mut sps = Vec::new();
    run(&mut st, &resolver, 0.002, 40, &mut sps, |s| {
        (s.actual_speed_mps - hi).abs() < 1e-9
    });
    assert!(
        (sps.last().unwrap().0.actual_speed_mps - hi).abs() < 1e-9,
        "never reached {hi}"
    );
    let t = st.transitions();
    assert_eq!(t.played, 0, "{t:?}");
    assert!(t.fallbacks >= 1, "{t:?}");
    let why = t.last_fallback.as_deref().unwrap_or("");
    assert!(
        why.contains("no gait") || why.contains("transition"),
        "{why}"
    );
    // the fallback's strides are the rate-limited blends and solved gaits
    assert!(sps.iter().all(|(s, _)| s.source.name() != "transition"));
}
