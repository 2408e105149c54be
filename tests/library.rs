//! The gait library and the setpoint stream (pure Rust):
//! lookups against direct solves, a blend at a midpoint against a direct
//! solve there, a continuous stream through speed changes, and a cache that
//! never trusts a stale or corrupt file.

mod common;

use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::reference::cache::{CacheStatus, CACHE_FORMAT_VERSION};
use gaitopt_sweep::reference::{CommandOutcome, Library, Robot, Setpoint, Stream, StrideLaw};
use std::sync::{Arc, OnceLock};

/// D = 2.5 V^0.6, the human-like stride law of the paper's figs 5–6.
const LAW: StrideLaw = StrideLaw::Power {
    coefficient: 2.5,
    exponent: 0.6,
};

/// Springless telescoping, work cost, 40 intervals, auto structures, the
/// default 3 starts (fewer reach worse local optima at some speeds).
fn base() -> ProblemSpec {
    let mut s = ProblemSpec::new(0.3, 1.0);
    s.solver.intervals = 40;
    s
}

fn robot() -> Robot {
    Robot::new(0.9, 30.0, 9.81).unwrap()
}

/// Library speeds: 0.16–0.34 (0.47–1.01 m/s for the 0.9 m robot).
const SPEEDS: [f64; 4] = [0.16, 0.22, 0.28, 0.34];

fn library() -> Arc<Library> {
    static LIB: OnceLock<Arc<Library>> = OnceLock::new();
    LIB.get_or_init(|| {
        Arc::new(
            Library::build(&base(), &SPEEDS, LAW, &SearchOptions::default(), &|_, _| {}).unwrap(),
        )
    })
    .clone()
}

fn direct(v: f64) -> Solution {
    let mut s = base();
    s.speed = v;
    s.stride = gaitopt::spec::Stride::Fixed(LAW.stride_length(v));
    optimize(&s, &SearchOptions::default(), &|_| {}).unwrap()
}

#[test]
fn lookup_at_a_library_speed_matches_a_direct_solve_there() {
    let lib = library();
    let v = SPEEDS[2];
    let r = lib.lookup(v).unwrap();
    let sol = direct(v);
    assert_eq!(r.gait_class, sol.gait.gait_class);
    let rel = (r.metabolic_cost - sol.gait.metabolic_cost).abs() / sol.gait.metabolic_cost;
    assert!(
        rel < 0.005,
        "cost {} vs {}",
        r.metabolic_cost,
        sol.gait.metabolic_cost
    );
    assert!((r.period - sol.period).abs() < 1e-12);
    // the resampled trajectory is the solved one (height to 1e-3 leg lengths:
    // linear interpolation of 40-interval samples on a 1024-point grid)
    for k in 0..50 {
        let phase = (k as f64 + 0.5) / 50.0;
        let y = r.sample(phase).position[1];
        let yd = common::interp(&sol.gait.samples.t, &sol.gait.samples.y, phase * sol.period);
        assert!((y - yd).abs() < 1e-3, "y({phase}) = {y} vs {yd}");
    }
    // and a lookup is no solve: time it (under load; not asserted)
    let t0 = std::time::Instant::now();
    let m = 200;
    for i in 0..m {
        let _ = lib.lookup(0.17 + 0.16 * i as f64 / m as f64).unwrap();
    }
    println!(
        "lookup: {:.1} µs each (under load)",
        t0.elapsed().as_secs_f64() / m as f64 * 1e6
    );
}

#[test]
fn blend_at_a_midpoint_is_within_2_percent_of_a_direct_solve_there() {
    let lib = library();
    // 0.28 and 0.34: both walks with ≈ 0.5 % double support. (Between 0.22
    // and 0.24 the double support collapses from 2.8 % to 0.3 % of T, a kink
    // in the cost over speed; a blend across it is 6.4 % off a direct solve
    // at 0.25 — a library needs its speeds dense there.)
    let (a, b) = (SPEEDS[2], SPEEDS[3]);
    let (ra, rb) = (lib.lookup(a).unwrap(), lib.lookup(b).unwrap());
    assert_eq!(
        ra.gait_class, rb.gait_class,
        "the test needs two gaits of one class"
    );
    for g in lib.gaits() {
        println!(
            "library V = {}: {} {} COT {:.6}",
            g.speed, g.gait_class, g.structure, g.cost_of_transport
        );
    }
    let mid = 0.5 * (a + b);
    let r = lib.lookup(mid).unwrap();
    let sol = direct(mid);
    assert_eq!(r.gait_class, sol.gait.gait_class);
    let rel = (r.cost_of_transport - sol.gait.cost_of_transport).abs() / sol.gait.cost_of_transport;
    println!(
        "midpoint V = {mid}: blended COT {:.6} vs direct {:.6} ({} {}) ({:.2} %); D {:.4} vs {:.4}",
        r.cost_of_transport,
        sol.gait.cost_of_transport,
        sol.gait.gait_class,
        sol.gait.structure,
        100.0 * rel,
        r.stride_length,
        sol.stride_length
    );
    assert!(rel < 0.02, "blended COT off by {:.2} %", 100.0 * rel);
    // the blended trajectory itself: height within 2 % of the leg length and
    // mean vertical leg force = body weight (a weighted sum of two periodic
    // gaits is periodic in phase)
    let n = 2000;
    let mut fz = 0.0;
    let mut dy: f64 = 0.0;
    for k in 0..n {
        let phase = (k as f64 + 0.5) / n as f64;
        let s = r.sample(phase);
        fz += s.legs.iter().map(|l| l.force[1]).sum::<f64>() / n as f64;
        let yd = common::interp(&sol.gait.samples.t, &sol.gait.samples.y, phase * sol.period);
        dy = dy.max((s.position[1] - yd).abs());
    }
    println!("blend: max |y − y_direct| = {dy:.5} leg lengths, mean F_y = {fz:.5} m g");
    assert!(dy < 0.02, "height off by {dy}");
    assert!((fz - 1.0).abs() < 0.005, "mean vertical force {fz}");
}

/// Asserts that one sample step of a stream is continuous: the centre of
/// mass moves no more than one sample's travel (|v| dt, with the curvature
/// a dt²/2 and 5 % slack) and its velocity changes no more than the model's
/// dynamics allow in one sample (two legs at F_max = 3 m g each, plus
/// gravity). Returns the travel as a share of |v| dt.
fn assert_continuous(prev: &Setpoint, s: &Setpoint, dt: f64, t: f64) -> f64 {
    let vmax = prev.com_velocity_mps[0]
        .abs()
        .max(s.com_velocity_mps[0].abs())
        .hypot(
            prev.com_velocity_mps[2]
                .abs()
                .max(s.com_velocity_mps[2].abs()),
        );
    let dx = ((s.com_position_m[0] - prev.com_position_m[0]).powi(2)
        + (s.com_position_m[2] - prev.com_position_m[2]).powi(2))
    .sqrt();
    let amax = (2.0 * 3.0 + 1.0) * 9.81;
    assert!(
        dx <= 1.05 * vmax * dt + 0.5 * amax * dt * dt,
        "COM jumps {dx} m in one sample at t = {t}"
    );
    for c in [0, 2] {
        let dv = (s.com_velocity_mps[c] - prev.com_velocity_mps[c]).abs();
        assert!(dv <= amax * dt, "velocity {c} jumps {dv} m/s at t = {t}");
    }
    dx / (vmax * dt)
}

#[test]
fn stream_through_0_5_1_0_0_7_mps_is_continuous_and_rate_limited() {
    let lib = library();
    let max_accel = 0.15;
    let mut st = Stream::new(lib, robot(), max_accel, 0.5).unwrap();
    let dt = 0.002; // 500 Hz
    let mut prev = st.setpoint();
    let mut stride_speeds = vec![(prev.actual_speed_mps, prev.stride_period_s)];
    let mut max_speed_seen: f64 = 0.0;
    let steps = (16.0 / dt) as usize;
    let mut worst_dx: f64 = 0.0;
    for i in 1..=steps {
        let t = i as f64 * dt;
        if (t - 3.0).abs() < dt / 2.0 {
            assert_eq!(st.command(1.0), CommandOutcome::Accepted);
        }
        if (t - 9.0).abs() < dt / 2.0 {
            assert_eq!(st.command(0.7), CommandOutcome::Accepted);
        }
        let s = st.advance(dt);
        let travel = assert_continuous(&prev, &s, dt, t);
        worst_dx = worst_dx.max(travel);
        // stride index +1 at a boundary, gait class changes only there
        if s.stride_index != prev.stride_index {
            assert_eq!(s.stride_index, prev.stride_index + 1);
            assert!(s.phase < prev.phase, "index changed without a phase wrap");
            // speed changes stride by stride, by at most max_accel × T
            let (v0, t0) = *stride_speeds.last().unwrap();
            assert!(
                (s.actual_speed_mps - v0).abs() <= max_accel * t0 + 1e-9,
                "speed {v0} → {} m/s after a {t0} s stride",
                s.actual_speed_mps
            );
            stride_speeds.push((s.actual_speed_mps, s.stride_period_s));
        } else {
            assert_eq!(
                s.gait_class, prev.gait_class,
                "class changed mid-stride at t = {t}"
            );
            assert_eq!(s.actual_speed_mps, prev.actual_speed_mps);
            assert!(s.phase >= prev.phase);
        }
        assert!((0.0..1.0).contains(&s.phase));
        max_speed_seen = max_speed_seen.max(s.actual_speed_mps);
        prev = s;
    }
    println!(
        "{} strides; worst sample travel / (|v| dt) = {worst_dx:.3}; speeds {:?}",
        stride_speeds.len(),
        stride_speeds
            .iter()
            .map(|s| (s.0 * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    // the stream reached 1.0 m/s (library max is 1.011 m/s) and came back to 0.7
    assert!(
        (max_speed_seen - 1.0).abs() < 1e-9,
        "peak speed {max_speed_seen}"
    );
    assert!(
        (prev.actual_speed_mps - 0.7).abs() < 1e-9,
        "final speed {}",
        prev.actual_speed_mps
    );
}

#[test]
fn out_of_range_negative_and_nan_commands_are_clamped_or_ignored() {
    let lib = library();
    let r = robot();
    let (lo, hi) = (SPEEDS[0] * r.velocity_mps(), SPEEDS[3] * r.velocity_mps());
    let mut st = Stream::new(lib.clone(), r, 0.5, 0.8).unwrap();
    assert_eq!(st.command(f64::NAN), CommandOutcome::IgnoredNotFinite);
    assert_eq!(st.command(f64::INFINITY), CommandOutcome::IgnoredNotFinite);
    assert_eq!(st.setpoint().commanded_speed_mps, 0.8);
    assert_eq!(
        st.command(5.0),
        CommandOutcome::Clamped { from: 5.0, to: hi }
    );
    assert_eq!(
        st.command(-1.0),
        CommandOutcome::Clamped { from: -1.0, to: lo }
    );
    assert_eq!(st.setpoint().commanded_speed_mps, lo);
    // a bad dt advances nothing and panics nowhere
    let before = st.setpoint();
    assert_eq!(st.advance(f64::NAN), before);
    assert_eq!(st.advance(-1.0), before);
    assert!(Stream::new(lib.clone(), r, 0.0, 0.8).is_err());
    assert!(Stream::new(lib.clone(), r, 1.0, f64::NAN).is_err());
    assert!(lib.lookup(f64::NAN).is_err());
    assert!(lib.lookup(SPEEDS[3] * 1.01).is_err());
}

#[test]
fn corrupt_truncated_and_stale_caches_are_rebuilt_with_a_warning() {
    let dir = common::scratch("library-cache");
    let path = dir.join("lib.json");
    let mut spec = base();
    spec.solver.intervals = 30;
    let speeds = [0.2, 0.25];
    let opts = SearchOptions::default();
    let load = |speeds: &[f64]| {
        Library::load_or_build_cached(&path, &spec, speeds, LAW, &opts, &|_, _| {}).unwrap()
    };
    let first = load(&speeds);
    assert_eq!(first.status, CacheStatus::Built);
    assert!(first.warnings.is_empty(), "{:?}", first.warnings);
    let again = load(&speeds);
    assert_eq!(again.status, CacheStatus::Loaded);
    assert_eq!(
        again.library, first.library,
        "the cache round trip is exact"
    );
    let good = std::fs::read_to_string(&path).unwrap();
    let corruptions: Vec<(&str, String)> = vec![
        ("truncated", good[..good.len() / 2].to_string()),
        ("not json", "garbage".to_string()),
        (
            "wrong version",
            good.replacen(
                &format!("\"format_version\":{CACHE_FORMAT_VERSION}"),
                &format!("\"format_version\":{}", CACHE_FORMAT_VERSION + 1),
                1,
            ),
        ),
        (
            "altered payload",
            // one digit of the first gait's speed
            good.replacen("\"speed\":0.2", "\"speed\":0.3", 1),
        ),
    ];
    for (what, text) in corruptions {
        assert_ne!(text, good, "{what}: the corruption changed nothing");
        std::fs::write(&path, text).unwrap();
        let c = load(&speeds);
        assert!(
            matches!(c.status, CacheStatus::Rebuilt { .. }),
            "{what}: {:?}",
            c.status
        );
        assert_eq!(c.warnings.len(), 1, "{what}: {:?}", c.warnings);
        println!("{what}: {}", c.warnings[0]);
        assert_eq!(c.library, first.library, "{what}: rebuilt library differs");
        // and the rebuilt cache is good again
        assert_eq!(load(&speeds).status, CacheStatus::Loaded);
    }
    // stale: another speed list under the same path
    let other = load(&[0.2, 0.26]);
    assert!(
        matches!(other.status, CacheStatus::Rebuilt { ref reason } if reason.contains("stale"))
    );
    assert_eq!(other.library.speed_range(), (0.2, 0.26));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_speed_sweep_directory_is_a_library_and_other_sweeps_are_refused() {
    use gaitopt::gait::structure::Structure;
    use gaitopt_sweep::grid::{Axis, Grid};
    use gaitopt_sweep::order::Shard;
    use gaitopt_sweep::{run, Plan};
    let dir = common::scratch("library-sweep");
    let mut spec = base();
    spec.solver.intervals = 30;
    spec.stride = gaitopt::spec::Stride::Fixed(1.2);
    let plan = |field: &str, values: Vec<f64>| Plan {
        base: spec.clone(),
        grid: Grid {
            axes: vec![Axis {
                field: field.into(),
                values,
            }],
        },
        structures: vec![Structure::walking()],
        shard: Shard::WHOLE,
        // cold, so each point is exactly a direct `optimize` (a warm start
        // may end on the same optimum to the solver's tolerance only)
        continuation: gaitopt_sweep::point::Continuation::COLD,
    };
    let opts = SearchOptions::default();
    let out = dir.join("speed");
    run(
        &plan("speed", vec![0.3, 0.25]),
        &out,
        false,
        &opts,
        &|_, _| {},
        &|_| {},
    )
    .unwrap();
    let lib = Library::from_sweep_dir(&out).unwrap();
    assert_eq!(lib.len(), 2);
    assert_eq!(lib.speed_range(), (0.25, 0.3));
    // each gait is the sweep's winning solution, resampled: same cost and
    // period as the gait file, stride length the base spec's
    for g in lib.gaits() {
        let mut s = spec.clone();
        s.speed = g.speed;
        s.structure = gaitopt::spec::StructureChoice::Fixed(Structure::walking());
        let sol = optimize(&s, &opts, &|_| {}).unwrap();
        assert_eq!(g.gait_class, sol.gait.gait_class);
        assert!(
            (g.metabolic_cost - sol.gait.metabolic_cost).abs() <= 1e-9 * sol.gait.metabolic_cost
        );
        assert!((g.stride_length - 1.2).abs() < 1e-12);
    }
    // a stride law for a 1-D sweep, a sweep over another field, no sweep: errors
    let e = Library::from_sweep_dir_with_law(&out, Some(StrideLaw::Fixed(1.2))).unwrap_err();
    assert!(e.to_string().contains("speed only"), "{e}");
    let other = dir.join("lmax");
    run(
        &plan("max_leg_length", vec![1.0]),
        &other,
        false,
        &opts,
        &|_, _| {},
        &|_| {},
    )
    .unwrap();
    let e = Library::from_sweep_dir(&other).unwrap_err();
    assert!(e.to_string().contains("needs a sweep over `speed`"), "{e}");
    let e = Library::from_sweep_dir(&dir.join("nothing")).unwrap_err();
    assert!(e.to_string().contains("sweep.json"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Across the walk–run transition: along D = 2.5 V^0.6 the springless C_w
/// boundary lies at V ≈ 0.63 (tests/sweep_boundary.rs: between 0.55 and
/// 0.65 on the map, 0.632 by bisection), so a library at V = 0.45, 0.55
/// (walks) and 0.75, 0.85 (runs) straddles it with a margin of one library
/// step on each side. Those runs are pendular runs (each stance a vault on
/// a straight leg, Srinivasan & Ruina 2006's regime between walking and
/// impulsive running at long strides).
#[test]
fn a_stream_across_the_walk_run_transition_switches_class_once_at_a_stride_boundary() {
    use gaitopt::gait::classify::GaitClass;
    let speeds = [0.45, 0.55, 0.75, 0.85];
    let lib = Arc::new(
        Library::build(&base(), &speeds, LAW, &SearchOptions::default(), &|_, _| {}).unwrap(),
    );
    let classes: Vec<GaitClass> = lib.gaits().iter().map(|g| g.gait_class).collect();
    assert_eq!(
        classes,
        [
            GaitClass::Walk,
            GaitClass::Walk,
            GaitClass::PendularRun,
            GaitClass::PendularRun
        ],
        "library classes at V = {speeds:?}"
    );
    // between neighbours of different classes the nearer one's class is used
    assert_eq!(lib.lookup(0.60).unwrap().gait_class, GaitClass::Walk);
    assert_eq!(lib.lookup(0.70).unwrap().gait_class, GaitClass::PendularRun);

    let r = robot();
    let (lo, hi) = (speeds[0] * r.velocity_mps(), speeds[3] * r.velocity_mps());
    let max_accel = 0.5;
    let mut st = Stream::new(lib, r, max_accel, lo).unwrap();
    assert_eq!(st.command(hi), CommandOutcome::Accepted);
    let dt = 0.001; // 1 kHz
    let mut prev = st.setpoint();
    let mut switches = Vec::new();
    for i in 1..=(12.0 / dt) as usize {
        let s = st.advance(dt);
        let t = i as f64 * dt;
        assert_continuous(&prev, &s, dt, t);
        if s.gait_class != prev.gait_class {
            assert_eq!(
                s.stride_index,
                prev.stride_index + 1,
                "class changed mid-stride at t = {t}"
            );
            switches.push((t, prev.gait_class, s.gait_class, s.actual_speed_mps));
        }
        prev = s;
    }
    assert_eq!(
        switches.len(),
        1,
        "one walk → run switch on the way up: {switches:?}"
    );
    let (_, from, to, v) = switches[0];
    assert_eq!((from, to), (GaitClass::Walk, GaitClass::PendularRun));
    // the switch happens on the run side of the library's midpoint 0.65
    assert!(
        v / r.velocity_mps() > 0.65,
        "switched to running at V = {}",
        v / r.velocity_mps()
    );
    assert!(
        (prev.actual_speed_mps - hi).abs() < 1e-9,
        "final speed {}",
        prev.actual_speed_mps
    );
}

/// The library of `lib`'s gaits `from..to`.
fn part(lib: &Library, from: usize, to: usize) -> Arc<Library> {
    Arc::new(
        Library::from_references(
            lib.model.clone(),
            lib.cost_model.clone(),
            lib.stride_law,
            lib.gaits()[from..to].to_vec(),
        )
        .unwrap(),
    )
}

#[test]
fn a_library_switch_moves_the_speed_by_at_most_max_accel_per_stride() {
    // from the slow half (0.47–0.64 m/s) at its slowest to a library of
    // 0.64–1.01 m/s: clamping to the new range alone would jump at once
    let lib = library();
    let max_accel = 0.05;
    let mut st = Stream::new(part(&lib, 0, 2), robot(), max_accel, 0.0).unwrap();
    let new = part(&lib, 1, 4);
    let (new_lo, _) = st.speed_range_mps();
    st.set_library(Arc::clone(&new));
    let dt = 0.002;
    let mut prev = st.setpoint();
    let mut switched = false;
    for _ in 0..(60.0 / dt) as usize {
        let s = st.advance(dt);
        if s.stride_index != prev.stride_index {
            let dv = (s.actual_speed_mps - prev.actual_speed_mps).abs();
            assert!(
                dv <= max_accel * prev.stride_period_s + 1e-9,
                "speed {} → {} m/s in one {} s stride",
                prev.actual_speed_mps,
                s.actual_speed_mps,
                prev.stride_period_s
            );
            switched |= !st.switch_pending();
        }
        prev = s;
    }
    assert!(switched, "the new library was never used");
    assert!(new_lo < SPEEDS[1] * robot().velocity_mps());
    let lo = SPEEDS[1] * robot().velocity_mps();
    assert!(
        prev.actual_speed_mps >= lo - 1e-9,
        "the stream did not reach the new range: {} m/s",
        prev.actual_speed_mps
    );
    assert_eq!(st.lookup_failures().0, 0, "{:?}", st.lookup_failures());
}

#[test]
fn one_advance_crosses_at_most_one_stride_and_resyncs_past_it() {
    let mut st = Stream::new(library(), robot(), 0.5, 0.8).unwrap();
    let t = st.setpoint().stride_period_s;
    // a stall of a million strides costs one call of bounded work
    let s = st.advance(1e6 * t);
    assert_eq!(s.stride_index, 1);
    assert!((0.0..1.0).contains(&s.phase));
    assert_eq!(st.resyncs(), 1);
    // an ordinary tick does not count (it may still cross the boundary:
    // the resynchronised phase keeps the wall clock's fraction of a stride)
    let s = st.advance(0.002);
    assert!(s.stride_index <= 2, "{}", s.stride_index);
    assert_eq!(st.resyncs(), 1);
    let before = s.stride_index;
    let s = st.advance(f64::MAX);
    assert_eq!(s.stride_index, before + 1);
    assert!((0.0..1.0).contains(&s.phase));
}

#[test]
fn a_command_at_the_range_end_never_fails_its_lookup() {
    // the m/s of the range's ends, round-tripped through the robot's
    // scaling, may land an ulp outside the non-dimensional range
    let lib = library();
    for (l, m) in [(0.9, 30.0), (0.7, 11.0), (1.3, 77.0), (0.31, 2.9)] {
        let r = Robot::new(l, m, 9.81).unwrap();
        let (lo, hi) = (SPEEDS[0] * r.velocity_mps(), SPEEDS[3] * r.velocity_mps());
        for v in [lo, hi] {
            let mut st = Stream::new(Arc::clone(&lib), r, 100.0, v).unwrap();
            st.command(v);
            let t = st.setpoint().stride_period_s;
            st.advance(t * 1.01);
            assert_eq!(st.lookup_failures().0, 0, "{:?}", st.lookup_failures());
        }
    }
}

/// Springy telescoping, k = 16, fig. 14's bounds (|Ḟ| ≤ 20, l ≥ 0.7), D =
/// 2.4, exact work cost: the run, gallop and skip optima there are all
/// nearly work-free (cost ~1e-5 m g l), a tie under [`is_tie`]'s absolute
/// floor, and which one a search ends on is decided by rounding. The
/// library changes class only where one class is cheaper beyond the tie
/// window, so here it keeps one class over every speed.
#[test]
fn a_library_keeps_its_class_through_work_free_ties() {
    use gaitopt::search::is_tie;
    let base = common::springy_k16_exact();
    let speeds = [0.8, 0.9, 1.0, 1.1, 1.2];
    let lib = Library::build(
        &base,
        &speeds,
        StrideLaw::Fixed(2.4),
        &SearchOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let g = lib.gaits();
    for r in g {
        assert!(
            is_tie(r.cost, 0.0),
            "V = {}: {} costs {}, not work-free: the premise of this test fails",
            r.speed,
            r.gait_class.name(),
            r.cost
        );
    }
    for w in g.windows(2) {
        assert_eq!(
            w[0].gait_class, w[1].gait_class,
            "the library switched class on a tie between V = {} and {} (notes: {:?})",
            w[0].speed, w[1].speed, lib.notes
        );
    }
}

/// The optimal stride law: each library gait is the free-stride optimum of
/// its speed (with a swing cost, an interior one), the stride a direct
/// free-stride solve finds; without a swing cost the law is refused, and a
/// sweep cannot be read with it.
#[test]
fn an_optimal_stride_library_holds_each_speeds_free_optimum() {
    use gaitopt::cost::swing::SwingKind;
    let law = StrideLaw::Optimal { min: 0.2, max: 4.0 };
    let mut spec = base();
    let e = Library::build(
        &spec,
        &[0.3, 0.4],
        law,
        &SearchOptions::default(),
        &|_, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("swing cost"), "{e}");
    spec.cost.swing.kind = SwingKind::BangCoastBang;
    let lib = Library::build(
        &spec,
        &[0.3, 0.4],
        law,
        &SearchOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    for r in lib.gaits() {
        let mut s = spec.clone();
        s.speed = r.speed;
        s.stride = gaitopt::spec::Stride::free(Some(0.2), Some(4.0));
        let sol = optimize(&s, &SearchOptions::default(), &|_| {}).unwrap();
        let d = sol.gait.free_stride.as_ref().unwrap().stride_length;
        // interior, and the same optimum (same solves, same starts)
        assert!(0.3 < d && d < 3.0, "V = {}: D* = {d}", r.speed);
        assert!(
            (r.stride_length - d).abs() < 1e-3 * d,
            "V = {}: library D {} vs direct {d}",
            r.speed,
            r.stride_length
        );
        assert!((r.period - d / r.speed).abs() < 1e-9 * r.period);
    }
    // faster, longer: D* rises with V (docs/atlas/free_stride_swing)
    assert!(lib.gaits()[1].stride_length > lib.gaits()[0].stride_length);
    let e = Library::from_sweep_dir_with_law(
        std::path::Path::new("docs/atlas/free_stride_swing"),
        Some(law),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("selects nothing"), "{e}");
}
