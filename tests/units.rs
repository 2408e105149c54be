//! Robot units through the setpoint stream (pure Rust): a
//! 0.9 m, 30 kg robot carries its weight on average, its stride period is
//! D/V in seconds, and a kneed robot's knee moment is the model's
//! non-dimensional moment × m g l.

mod common;

use gaitopt::gait::structure::{PhaseKind, Structure};
use gaitopt::model::{ModelKind, ModelSpec};
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use gaitopt_sweep::reference::{Library, Robot, Stream, StrideLaw};
use std::sync::Arc;

fn robot() -> Robot {
    Robot::new(0.9, 30.0, 9.81).unwrap()
}

/// A small springless telescoping walk (40 intervals, walking structure).
fn walk_spec() -> ProblemSpec {
    let mut s = ProblemSpec::new(0.3, 1.0);
    s.solver.intervals = 40;
    s.solver.starts = 2;
    s.structure = StructureChoice::Fixed(Structure::walking());
    s
}

/// The kneed biped under the robot cost ∫ M² dt (force-power, β = 2),
/// walking, 50 intervals.
fn kneed_m2_spec() -> ProblemSpec {
    let mut base = walk_spec();
    base.model = ModelSpec {
        kind: ModelKind::Kneed,
        ..ModelSpec::default()
    };
    base.cost.expr = "force-power".parse().unwrap();
    base.cost.beta = 2.0;
    base.solver.intervals = 50;
    base
}

fn one_gait_library(base: &ProblemSpec, v: f64, d: f64) -> (Library, Solution) {
    let lib = Library::build(
        base,
        &[v],
        StrideLaw::Fixed(d),
        &SearchOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let mut spec = base.clone();
    spec.speed = v;
    spec.stride = gaitopt::spec::Stride::Fixed(d);
    let sol = optimize(&spec, &SearchOptions::default(), &|_| {}).unwrap();
    (lib, sol)
}

#[test]
fn mean_vertical_ground_force_over_a_stride_is_the_robots_weight() {
    let r = robot();
    // 1.0 m/s for this robot: V = 1/√(9.81·0.9) ≈ 0.337
    let v = r.speed_to_nondim(1.0);
    let d = 2.5 * v.powf(0.6);
    let (lib, _) = one_gait_library(&walk_spec(), v, d);
    let mut st = Stream::new(Arc::new(lib), r, 1.0, 1.0).unwrap();
    let first = st.setpoint();
    let period = first.stride_period_s;
    // Periodicity: ∫ Σ F_z dt over a stride = m g T (ÿ averages to 0). Sampled
    // at n = 4000 points per stride (midpoint rule on the phase), the error
    // is the interpolation error at the ≤ 4 force jumps per stride, each
    // about (jump ≲ 3 m g) × (1/1024 of the grid + 1/4000 of the sampling),
    // i.e. ≲ 0.4 % of m g in the worst case; the 0.5 % check holds it.
    let n = 4000;
    let dt = period / n as f64;
    st.advance(0.5 * dt);
    let mut fz = 0.0;
    for _ in 0..n {
        let sp = st.setpoint();
        assert_eq!(sp.stride_index, 0);
        fz += sp.legs.iter().map(|l| l.force_n[2]).sum::<f64>();
        st.advance(dt);
    }
    let mean = fz / n as f64;
    let mg = 30.0 * 9.81;
    let err = (mean - mg).abs() / mg;
    println!(
        "mean vertical force {mean:.3} N vs m g = {mg:.3} N ({:.3} %)",
        100.0 * err
    );
    assert!(err < 0.005, "mean F_z {mean} N vs m g {mg} N");
    // and the dynamics' acceleration averages to zero vertically
    assert_eq!(st.setpoint().stride_index, 1);
}

#[test]
fn stride_period_in_seconds_is_stride_length_over_speed() {
    let r = robot();
    let v = r.speed_to_nondim(0.8);
    let d = 2.5 * v.powf(0.6);
    let (lib, _) = one_gait_library(&walk_spec(), v, d);
    let mut st = Stream::new(Arc::new(lib), r, 1.0, 0.8).unwrap();
    let sp = st.setpoint();
    let d_m = d * 0.9;
    let t_expected = d_m / 0.8; // D/V in SI
    assert!((sp.stride_length_m - d_m).abs() < 1e-12);
    assert!((sp.actual_speed_mps - 0.8).abs() < 1e-12);
    assert!((sp.stride_period_s - t_expected).abs() < 1e-9 * t_expected);
    // count boundaries with a 0.1 ms clock over three strides: each stride
    // lasts T within one tick, and x advances by D (m) per stride
    let dt = 1e-4;
    let mut t = 0.0;
    let mut last_index = 0;
    let mut boundaries = Vec::new();
    let x0 = sp.com_position_m[0];
    let mut xs = Vec::new();
    while boundaries.len() < 3 {
        let s = st.advance(dt);
        t += dt;
        if s.stride_index != last_index {
            assert_eq!(s.stride_index, last_index + 1);
            last_index = s.stride_index;
            // the boundary lies within the last tick
            boundaries.push(t - s.phase * s.stride_period_s);
            xs.push(s.com_position_m[0] - s.com_velocity_mps[0] * s.phase * s.stride_period_s);
        }
        assert!(t < 10.0 * t_expected, "no stride boundary");
    }
    for (k, b) in boundaries.iter().enumerate() {
        let want = (k + 1) as f64 * t_expected;
        assert!(
            (b - want).abs() < 2.0 * dt,
            "boundary {k} at {b} s, D/V·{} = {want} s",
            k + 1
        );
        let xw = x0 + (k + 1) as f64 * d_m;
        assert!(
            (xs[k] - xw).abs() < 1e-3,
            "x at boundary {k}: {} vs {xw} m",
            xs[k]
        );
    }
}

#[test]
fn knee_moment_in_newton_metres_is_the_models_moment_times_m_g_l() {
    // fig. 11: the kneed biped under the robot cost ∫ M² dt, walking
    let base = kneed_m2_spec();
    let (v, d) = (0.39, 1.38);
    let (lib, sol) = one_gait_library(&base, v, d);
    assert!(lib.kneed());
    let model = base.model.leg_model();
    let r = robot();
    let mgl = 30.0 * 9.81 * 0.9;
    let mut st = Stream::new(Arc::new(lib), r, 1.0, v * r.velocity_mps()).unwrap();
    let s = &sol.gait.samples;
    let peak = s
        .knee_moment_1
        .iter()
        .chain(&s.knee_moment_2)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak > 1e-3, "no knee moment in this gait: {peak}");
    let n = 400;
    let dt = st.setpoint().stride_period_s / n as f64;
    let mut compared = 0;
    for k in 0..n {
        let sp = if k == 0 {
            st.setpoint()
        } else {
            st.advance(dt)
        };
        let t = sp.phase * sol.period;
        // the model's moment M(F, l) (§8) of the decoder's force and leg
        // length at this time, interpolated between its samples
        let direct = [
            (&s.leg_force_1, &s.leg_length_1),
            (&s.leg_force_2, &s.leg_length_2),
        ]
        .map(|(f, l)| {
            let (f, l) = (common::interp(&s.t, f, t), common::interp(&s.t, l, t));
            model.knee(f, l).map_or(0.0, |(_, m)| m)
        });
        for (leg, d) in sp.legs.iter().zip(direct) {
            // that moment × m g l; away from the force jumps, where
            // interpolating either side is ill-defined, the two agree to
            // interpolation error (< 2 % of the peak at 50 intervals)
            let m_nm = leg.knee_moment_nm;
            let near_jump =
                s.t.windows(2)
                    .any(|w| w[0] == w[1] && (w[0] - t).abs() < 0.02 * sol.period);
            if !near_jump && leg.contact {
                assert!(
                    (m_nm - d * mgl).abs() <= 0.02 * peak * mgl,
                    "at phase {}: {m_nm} N·m vs {d} × {mgl}",
                    sp.phase
                );
                compared += 1;
            }
            if !leg.contact {
                assert_eq!(m_nm, 0.0);
            }
        }
    }
    assert!(compared > n / 2, "only {compared} stance samples compared");
}

#[test]
fn knee_values_are_computed_from_each_samples_leg_in_a_gait_and_a_blend() {
    // the kneed ∫M² walk at two speeds, and a blend between them: at every
    // stance sample α = 2 acos(l), M = −(F/2) sin(α/2) and M α̇ = F l̇ from
    // that sample's own force, length and rate (§8), never interpolated
    // knee arrays; in a library gait α̇ is also dα/dt along the stride
    let base = kneed_m2_spec();
    let lib = Library::build(
        &base,
        &[0.36, 0.42],
        StrideLaw::Fixed(1.38),
        &SearchOptions::default(),
        &|_, _| {},
    )
    .unwrap();
    let eps = base.model.leg_model();
    let eps = match eps {
        gaitopt::model::LegModel::Kneed { regularization } => regularization,
        m => panic!("not kneed: {m}"),
    };
    let n = 2000;
    for speed in [0.36, 0.39] {
        let r = lib.lookup(speed).unwrap();
        let samples: Vec<_> = (0..=n).map(|k| r.sample(k as f64 / n as f64)).collect();
        let mut rates = 0;
        for (k, s) in samples.iter().enumerate() {
            for (leg, g) in s.legs.iter().enumerate() {
                if !g.contact {
                    assert_eq!(
                        (g.knee_angle, g.knee_velocity, g.knee_moment),
                        (0.0, 0.0, 0.0)
                    );
                    continue;
                }
                let l = g.leg_length;
                assert!((g.knee_angle - 2.0 * l.min(1.0).acos()).abs() < 1e-12);
                let m = -0.5 * g.leg_force * gaitopt::model::knee_sin(l, eps);
                assert!((g.knee_moment - m).abs() < 1e-12, "V {speed} leg {leg}");
                let (p_knee, p_leg) = (
                    g.knee_moment * g.knee_velocity,
                    g.leg_force * g.leg_length_rate,
                );
                assert!(
                    (p_knee - p_leg).abs() < 1e-9 * (1.0 + p_leg.abs()),
                    "{p_knee} vs {p_leg}"
                );
                // dα/dt by central differences where the knee is clearly bent,
                // inside a single stance: its 50 intervals resolve l (a long
                // double stance's few nodes leave l a chord between them,
                // while l̇ is the body's own rate) and the solved samples'
                // kinks are at phase boundaries
                let (Some(a), Some(b)) = (samples.get(k.wrapping_sub(1)), samples.get(k + 1))
                else {
                    continue;
                };
                let inside = r.phases.iter().any(|p| {
                    matches!(p.kind, PhaseKind::Stance1 | PhaseKind::Stance2)
                        && s.phase > p.start + 0.005
                        && s.phase < p.start + p.duration - 0.005
                });
                if speed == 0.36 && l < 0.98 && inside {
                    let dt = 2.0 * r.period / n as f64;
                    let fd = (b.legs[leg].knee_angle - a.legs[leg].knee_angle) / dt;
                    let scale = 1.0 + fd.abs().max(g.knee_velocity.abs());
                    assert!(
                        (g.knee_velocity - fd).abs() < 0.05 * scale,
                        "phase {}: α̇ {} vs dα/dt {fd}",
                        s.phase,
                        g.knee_velocity
                    );
                    rates += 1;
                }
            }
        }
        if speed == 0.36 {
            assert!(rates > n / 20, "only {rates} bent-knee samples compared");
        }
    }
}

#[test]
fn cli_si_flags_need_a_robot_and_json_carries_si_copies() {
    use std::process::Command;
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_gaitopt"))
            .args(args)
            .output()
            .unwrap()
    };
    // SI without a robot, both speeds, half a robot: exit 2 with the reason
    for (args, why) in [
        (&["solve", "--speed-mps", "1.0"][..], "needs a robot"),
        (&["solve", "--stride-m", "1.0"][..], "needs a robot"),
        (
            &[
                "solve",
                "--leg-length-m",
                "0.9",
                "--body-mass-kg",
                "30",
                "--speed",
                "0.3",
                "--speed-mps",
                "1",
            ][..],
            "both given",
        ),
        (&["solve", "--leg-length-m", "0.9"][..], "body-mass-kg"),
        (
            &["solve", "--leg-length-m", "0.9", "--body-mass-kg", "-3"][..],
            "body_mass_kg",
        ),
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(why), "{args:?}: {err}");
    }
    let dir = common::scratch("units-cli");
    let json = dir.join("g.json");
    let out = run(&[
        "solve",
        "--leg-length-m",
        "0.9",
        "--body-mass-kg",
        "30",
        "--speed-mps",
        "1.0",
        "--stride-m",
        "1.17",
        "--intervals",
        "16",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // the model problem is the non-dimensional one: V = v/√(g l), D = stride/l
    let vel = (9.81f64 * 0.9).sqrt();
    assert!((v["speed"].as_f64().unwrap() - 1.0 / vel).abs() < 1e-12);
    assert!((v["stride_length"].as_f64().unwrap() - 1.3).abs() < 1e-12);
    let u = &v["units"];
    assert!((u["values"]["speed_mps"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert!((u["values"]["period_s"].as_f64().unwrap() - 1.17).abs() < 1e-9);
    let w = v["positive_work"].as_f64().unwrap();
    assert!(
        (u["values"]["positive_work_j"].as_f64().unwrap() - w * 30.0 * 9.81 * 0.9).abs() < 1e-9
    );
    // the SI sample columns are the non-dimensional ones × scale
    let t = v["samples"]["t"].as_array().unwrap();
    let ts = u["samples"]["t_s"].as_array().unwrap();
    let f = v["samples"]["leg_force_1"].as_array().unwrap();
    let fs = u["samples"]["leg_force_1_n"].as_array().unwrap();
    assert_eq!(t.len(), ts.len());
    let k = t.len() / 3;
    assert!(
        (ts[k].as_f64().unwrap() - t[k].as_f64().unwrap() * (0.9f64 / 9.81).sqrt()).abs() < 1e-12
    );
    assert!((fs[k].as_f64().unwrap() - f[k].as_f64().unwrap() * 294.3).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).ok();
}
