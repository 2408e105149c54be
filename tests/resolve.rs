//! Strides solved between library speeds (`reference::resolve`): the
//! solved stride is the direct optimum at its speed, periodic, and its
//! sampled forces produce its sampled motion (as every library gait's); a stream
//! with a resolver plays a blend only until the solve is done, then the
//! solved gait, with dv = a dt and dx = v dt between its samples; the LRU
//! cache keeps what was asked last.

use gaitopt::search::{optimize, SearchOptions};
use gaitopt::spec::{ProblemSpec, Stride};
use gaitopt_sweep::reference::{
    solve_at, Library, Reference, ResolveError, ResolveOptions, ResolveSpec, Resolver, Robot,
    Source, Stream, StrideLaw,
};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// D = 2.5 V^0.6, the human-like stride law of the paper's figs 5–6.
const LAW: StrideLaw = StrideLaw::Power {
    coefficient: 2.5,
    exponent: 0.6,
};
const SPEEDS: [f64; 4] = [0.16, 0.22, 0.28, 0.34];

/// Springless telescoping, work cost (exact), 40 intervals.
fn problem() -> ResolveSpec {
    let mut base = ProblemSpec::new(0.3, 1.0);
    base.solver.intervals = 40;
    ResolveSpec { base, stride: LAW }
}

fn library() -> Arc<Library> {
    static LIB: OnceLock<Arc<Library>> = OnceLock::new();
    LIB.get_or_init(|| {
        let p = problem();
        Arc::new(
            Library::build(&p.base, &SPEEDS, LAW, &SearchOptions::default(), &|_, _| {}).unwrap(),
        )
    })
    .clone()
}

fn robot() -> Robot {
    Robot::new(0.9, 30.0, 9.81).unwrap()
}

/// The largest gap, in g, between a stride's sampled velocity change over
/// each step of T/500 (a 500 Hz controller's step for a stride of 1 s) and
/// what its sampled accelerations (each Σ F/m − g from the leg forces,
/// eq. 2.1) integrate to over the step (trapezoid rule on 16 sub-steps),
/// divided by the step: 0 for a stride whose forces produce its motion.
fn dynamics_gap(r: &Reference) -> f64 {
    let (n, sub) = (500, 16);
    let dt = r.period / n as f64;
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let at = |j: usize| r.sample((k * sub + j) as f64 / (n * sub) as f64);
        let (a, b) = (at(0), at(sub));
        for c in 0..2 {
            let integral: f64 = (0..sub)
                .map(|j| {
                    0.5 * (at(j).acceleration[c] + at(j + 1).acceleration[c]) * dt / sub as f64
                })
                .sum();
            let dv = b.velocity[c] - a.velocity[c];
            worst = worst.max((dv - integral).abs() / dt);
        }
    }
    worst
}

/// Wait (polling) until the resolver is idle; fail after `limit`.
fn idle(r: &Resolver, limit: Duration) {
    let t0 = Instant::now();
    while r.busy() {
        assert!(
            t0.elapsed() < limit,
            "resolver still busy after {limit:?}: {:?}",
            r.stats()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_stride_solved_between_library_speeds_is_the_direct_optimum_there() {
    let lib = library();
    let v = 0.25;
    let t0 = Instant::now();
    let solved = solve_at(&lib, &problem(), v, 1, Duration::from_secs(20)).unwrap();
    let warm_s = t0.elapsed().as_secs_f64();
    // the direct multi-start solve at that speed, cold
    let mut spec = problem().base;
    spec.speed = v;
    spec.stride = Stride::Fixed(LAW.stride_length(v));
    let direct = optimize(&spec, &SearchOptions::default(), &|_| {}).unwrap();
    assert_eq!(solved.gait_class, direct.gait.gait_class);
    assert!(
        solved.metabolic_cost <= direct.gait.metabolic_cost * 1.001,
        "warm {} vs direct {} (exact work cost, m g l per stride)",
        solved.metabolic_cost,
        direct.gait.metabolic_cost
    );
    assert_eq!(
        (solved.speed, solved.stride_length),
        (v, LAW.stride_length(v))
    );
    // a periodic gait: it ends where it starts (height and velocity)
    let (a, b) = (solved.sample(0.0), solved.sample(1.0));
    assert!((a.position[1] - b.position[1]).abs() < 1e-6, "{a:?} {b:?}");
    for c in 0..2 {
        assert!((a.velocity[c] - b.velocity[c]).abs() < 1e-6, "{a:?} {b:?}");
    }
    // its forces produce its motion, sample by sample, as every library
    // gait's do; a blend's do not
    let gap = dynamics_gap(&solved);
    assert!(gap < 0.05, "solved stride: dv − a dt off by {gap} g");
    for g in lib.gaits() {
        let gl = dynamics_gap(g);
        assert!(gl < 0.05, "library gait at V = {}: {gl} g", g.speed);
    }
    // what a blend would have played there: interpolated, not solved
    let blend = lib.lookup(v).unwrap();
    eprintln!(
        "V = {v}: warm solve {warm_s:.3} s; exact work cost solved {:.6}, direct {:.6}, \
         blend {:.6} (log-log interpolated) m g l per stride; dv − ∫a dt: solved {gap:.2e} g, \
         blend {:.2e} g",
        solved.metabolic_cost,
        direct.gait.metabolic_cost,
        blend.metabolic_cost,
        dynamics_gap(&blend)
    );
}

#[test]
fn a_stream_plays_a_blend_until_the_solve_is_done_then_the_solved_gait() {
    // up from a library speed, then down: each target is solved once
    // commanded, while the rate-limited ramp (0.3 m/s² per stride) plays;
    // without transitions (tests/stream_transition.rs has them)
    let lib = library();
    let r = robot();
    let scale = r.velocity_mps();
    let periodic = ResolveOptions {
        transition_strides: 0,
        ..ResolveOptions::default()
    };
    let resolver = Resolver::spawn(lib.clone(), problem(), periodic).unwrap();
    let mut st = Stream::new(lib.clone(), r, 0.3, SPEEDS[1] * scale).unwrap();
    assert_eq!(st.setpoint().source, Source::Library);
    st.set_resolver(Some(Arc::new(resolver)));
    let dt = 0.002;
    let mut last = st.setpoint();
    let (mut worst_dv, mut worst_dx): (f64, f64) = (0.0, 0.0);
    for nd in [0.31, 0.19] {
        let target = nd * scale;
        st.command(target);
        let t0 = Instant::now();
        let mut sources = Vec::new();
        let mut solved_strides = 0;
        while solved_strides < 3 {
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "no solved stride: {sources:?}"
            );
            if st.resolver().is_some_and(Resolver::busy) {
                // real time for the background solve: the stream is simulated
                std::thread::sleep(Duration::from_micros(200));
            }
            let s = st.advance(dt);
            if s.stride_index != last.stride_index {
                let at_target = (s.actual_speed_mps - target).abs() < 1e-9;
                sources.push((s.source, at_target));
                if s.source == Source::Solved {
                    assert!(at_target, "a solved stride off the target: {s:?}");
                    solved_strides += 1;
                }
            } else if s.source != Source::Blend {
                // within a solved or library stride: dv = a dt (trapezoid)
                // and dx = v dt between consecutive samples
                for c in [0, 2] {
                    let dv = s.com_velocity_mps[c] - last.com_velocity_mps[c];
                    let a = 0.5 * (s.com_acceleration_mps2[c] + last.com_acceleration_mps2[c]);
                    let dx = s.com_position_m[c] - last.com_position_m[c];
                    let v = 0.5 * (s.com_velocity_mps[c] + last.com_velocity_mps[c]);
                    worst_dv = worst_dv.max((dv - a * dt).abs() / 9.81);
                    worst_dx = worst_dx.max((dx - v * dt).abs());
                }
            }
            last = s;
        }
        // ramp strides are blends (each its own speed); at the target a
        // blend only until the solve is done, then solved for good
        let first = sources
            .iter()
            .position(|&(s, _)| s == Source::Solved)
            .unwrap();
        assert!(
            sources[first..].iter().all(|&(s, _)| s == Source::Solved),
            "{sources:?}"
        );
        assert!(
            sources[..first].iter().all(|&(s, _)| s == Source::Blend),
            "{sources:?}"
        );
    }
    assert!(worst_dv < 0.05, "dv vs a dt: {worst_dv} g");
    assert!(worst_dx < 0.002, "dx vs v dt: {worst_dx} m");
    eprintln!("stream: dv − a dt within {worst_dv:.2e} g, dx − v dt within {worst_dx:.2e} m");
}

#[test]
fn the_cache_keeps_what_was_asked_last_and_bad_settings_are_errors() {
    let lib = library();
    let opts = ResolveOptions {
        cache_capacity: 2,
        ..ResolveOptions::default()
    };
    let r = Resolver::spawn(lib.clone(), problem(), opts).unwrap();
    let limit = Duration::from_secs(60);
    for v in [0.19, 0.25] {
        r.request(v);
        idle(&r, limit);
    }
    assert!(r.get(0.19).is_some()); // used: 0.25 is now the least recent
    r.request(0.31);
    idle(&r, limit);
    assert!(r.get(0.25).is_none(), "{:?}", r.stats());
    assert!(r.get(0.19).is_some() && r.get(0.31).is_some());
    let s = r.stats();
    assert_eq!((s.solved, s.failed, s.cached), (3, 0, 2), "{s:?}");
    // a speed in the cache is not solved again; NaN is ignored
    r.request(0.31);
    r.request(f64::NAN);
    assert!(!r.busy());
    // a speed the stride law cannot take is an error, not a panic
    assert!(matches!(
        solve_at(&lib, &problem(), -0.2, 1, limit),
        Err(ResolveError::Library(_))
    ));
    let zero = ResolveOptions {
        cache_capacity: 0,
        ..ResolveOptions::default()
    };
    assert!(matches!(
        Resolver::spawn(lib, problem(), zero),
        Err(ResolveError::Setting(_))
    ));
}

#[test]
fn a_failed_speed_waits_out_its_back_off_then_is_tried_again() {
    // −0.2 fails at once (the stride law takes no negative speed), so its
    // back-off (the deadline) starts after `t0` and ends after t0 + deadline.
    let deadline = Duration::from_secs(2);
    let opts = ResolveOptions {
        deadline,
        ..ResolveOptions::default()
    };
    let r = Resolver::spawn(library(), problem(), opts).unwrap();
    let limit = Duration::from_secs(60);
    let t0 = Instant::now();
    r.request(-0.2);
    idle(&r, limit);
    let failed_by = Instant::now();
    assert_eq!(r.stats().failed, 1, "{:?}", r.stats());
    r.request(-0.2);
    idle(&r, limit);
    // asked within the back-off for sure only if this much is known
    if t0.elapsed() >= deadline {
        eprintln!("the machine stalled past the back-off: its check is skipped");
        return;
    }
    assert_eq!(r.stats().failed, 1, "asked again within its back-off");
    std::thread::sleep((failed_by + deadline + Duration::from_millis(100)) - Instant::now());
    r.request(-0.2);
    idle(&r, limit);
    let s = r.stats();
    assert_eq!(s.failed, 2, "tried again after its back-off: {s:?}");
    assert!(
        s.last_error.as_ref().is_some_and(|e| e.contains("-0.2")),
        "{s:?}"
    );
}
