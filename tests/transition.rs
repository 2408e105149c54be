//! Optimal transitions between two periodic gaits (`gaitopt::transition`):
//! they start and end on the two gaits' boundary states, their forces
//! produce their motion (re-integrated), their muscle work balances the
//! body's energy change, and a transition from a gait to itself is that
//! gait, stride for stride.

mod common;

use gaitopt::gait::structure::Structure;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::solution::Samples;
use gaitopt::spec::{ProblemSpec, Stride, StructureChoice};
use gaitopt::transition::{solve_transition, Transition, TransitionError, TransitionProblem};

/// The springless telescoping biped under the exact work cost C_w.
fn spec(structure: StructureChoice, intervals: usize) -> ProblemSpec {
    let mut s = ProblemSpec::new(0.3, 1.0);
    s.solver.intervals = intervals;
    s.solver.starts = 2;
    s.structure = structure;
    s
}

fn walking(intervals: usize) -> ProblemSpec {
    spec(StructureChoice::Fixed(Structure::walking()), intervals)
}

fn gait(base: &ProblemSpec, v: f64, d: f64) -> Solution {
    let mut s = base.clone();
    s.speed = v;
    s.stride = Stride::Fixed(d);
    optimize(&s, &SearchOptions::default(), &|_| {}).unwrap()
}

fn problem<'a>(
    base: &'a ProblemSpec,
    a: &'a Solution,
    b: &'a Solution,
    strides: usize,
) -> TransitionProblem<'a> {
    TransitionProblem {
        spec: base,
        from: &a.seed,
        to: &b.seed,
        strides,
        deadline: None,
        cancel: None,
    }
}

fn transition(base: &ProblemSpec, a: &Solution, b: &Solution, strides: usize) -> Transition {
    solve_transition(&problem(base, a, b, strides)).unwrap()
}

/// Body energy ½|v|² + y at sample i (m = g = l = 1).
fn energy(s: &Samples, i: usize) -> f64 {
    0.5 * (s.vx[i].powi(2) + s.vy[i].powi(2)) + s.y[i]
}

/// The transition's first sample is `a`'s last, its last `b`'s first (x
/// aside), to 1e-6; and the feet on the ground across each end stay put.
fn assert_joins(t: &Transition, a: &Solution, b: &Solution) {
    let (s, sa, sb) = (&t.samples, &a.gait.samples, &b.gait.samples);
    let (n, na) = (s.t.len() - 1, sa.t.len() - 1);
    for (what, u, v) in [
        ("start y", s.y[0], sa.y[na]),
        ("start vx", s.vx[0], sa.vx[na]),
        ("start vy", s.vy[0], sa.vy[na]),
        ("end y", s.y[n], sb.y[0]),
        ("end vx", s.vx[n], sb.vx[0]),
        ("end vy", s.vy[n], sb.vy[0]),
        ("end x", s.x[n], t.distance),
    ] {
        assert!((u - v).abs() < 1e-6, "{what}: {u} vs {v}");
    }
    assert!(t.boundary_error < 1e-6, "{}", t.boundary_error);
    // each stance sample's leg length is its distance to its foot
    for leg in 0..2 {
        let (feet, lens) = (
            &t.stance_foot_x[leg],
            [&s.leg_length_1, &s.leg_length_2][leg],
        );
        assert_eq!(feet.len(), s.t.len());
        for (i, f) in feet.iter().enumerate() {
            match f {
                Some(f) => assert!(((s.x[i] - f).hypot(s.y[i]) - lens[i]).abs() < 1e-12),
                None => assert_eq!(lens[i], 0.0),
            }
        }
    }
    // leg 1 opens both strides (s1 first): where it stands on at the end
    // of a walk's stride, and where it stands at the start of the next
    if a.gait.gait_class == gaitopt::gait::GaitClass::Walk {
        let f = t.footfalls[0];
        assert_eq!(f.leg, 0);
        assert!((f.x - a.gait.foot_positions[0]).abs() < 1e-6, "{f:?}");
        assert!((s.leg_force_1[0] - sa.leg_force_1[na]).abs() < 1e-6);
    }
    let last = t.footfalls.iter().rev().find(|f| f.leg == 0).unwrap();
    if b.gait.gait_class == gaitopt::gait::GaitClass::Walk {
        let want = t.distance + b.gait.foot_positions[0];
        assert!((last.x - want).abs() < 1e-6, "{last:?} vs {want}");
    }
}

#[test]
fn a_speed_change_joins_both_gaits_and_balances_the_bodys_energy() {
    // 0.30 → 0.36 in two strides, 80 intervals (at 40 the exact cost's
    // optimum is unresolved, and its work misses the energy by 3 %)
    let base = walking(80);
    let (a, b) = (gait(&base, 0.30, 1.0), gait(&base, 0.36, 1.08));
    let t = transition(&base, &a, &b, 2);
    assert_joins(&t, &a, &b);
    assert_eq!(t.cost_formulation.to_string(), "exact");
    assert!(t.metabolic_cost.is_finite() && t.metabolic_cost > 0.0);
    // strides at 1/3 and 2/3 of the way: V 0.32 and 0.34, T from 10/3 to
    // 3 in steps of 1/9, D = V T
    let want = 0.32 * (10.0 / 3.0 - 1.0 / 9.0) + 0.34 * (10.0 / 3.0 - 2.0 / 9.0);
    assert!(
        (t.distance - want).abs() < 1e-12,
        "{} vs {want}",
        t.distance
    );
    // each stride as planned: its speed, D_i / T_i, by its samples
    for (r, plan) in t.stride_samples.iter().zip(&t.stride_plan) {
        let s = &t.samples;
        let (dx, dt) = (s.x[r[1]] - s.x[r[0]], s.t[r[1]] - s.t[r[0]]);
        assert!(
            (dx - plan[0]).abs() < 1e-6 && (dt - plan[1]).abs() < 1e-6,
            "{dx} {dt} vs {plan:?}"
        );
    }
    // dynamically consistent as a periodic gait is: re-integrated under its
    // own forces, no interval ends farther from its node than theirs do
    let periodic = a.resimulation.max_defect.max(b.resimulation.max_defect);
    assert!(
        t.resimulation.max_defect <= 2.0 * periodic + 1e-9,
        "{} vs {periodic}",
        t.resimulation.max_defect
    );
    // massless legs: the muscles' net work is the body's energy change
    let s = &t.samples;
    let de = energy(s, s.t.len() - 1) - energy(s, 0);
    let net = t.positive_work - t.negative_work;
    let scale = t.positive_work + t.negative_work;
    assert!(
        (net - de).abs() < 1e-3 * scale,
        "W+ − W− = {net} vs ΔE = {de}"
    );
    assert!(de > 0.01, "a speed-up gains energy: {de}");
}

#[test]
fn a_transition_from_a_gait_to_itself_is_that_gait() {
    // every stride of the gait is feasible, and any transition with the
    // gait's ends is a periodic gait: the optimum costs N strides of it
    let base = walking(40);
    let a = gait(&base, 0.3, 1.0);
    for n in [1, 2] {
        let t = transition(&base, &a, &a, n);
        let want = n as f64 * a.gait.metabolic_cost;
        assert!(
            (t.metabolic_cost - want).abs() < 1e-4 * want,
            "{n} strides: {} vs {want}",
            t.metabolic_cost
        );
        assert_joins(&t, &a, &a);
    }
}

#[test]
fn walk_to_pendular_run_and_back() {
    // the C_w optimum at D = 1.4, V = 0.7 is a walk, at D = 1.5, V = 0.8 a
    // pendular run: two strides of the joined gait's structure either way
    let base = spec(StructureChoice::Auto, 40);
    let (w, r) = (gait(&base, 0.7, 1.4), gait(&base, 0.8, 1.5));
    assert_eq!(w.gait.gait_class.to_string(), "walk");
    assert_eq!(r.gait.gait_class.to_string(), "pendular_run");
    for (a, b) in [(&w, &r), (&r, &w)] {
        let t = transition(&base, a, b, 2);
        assert_joins(&t, a, b);
        assert_eq!(t.structure, b.gait.structure);
        let periodic = a.resimulation.max_defect.max(b.resimulation.max_defect);
        assert!(t.resimulation.max_defect <= 2.0 * periodic + 1e-9);
        // two strides cost about as much as one of each (within 15 %)
        let pair = a.gait.metabolic_cost + b.gait.metabolic_cost;
        assert!(
            (t.metabolic_cost - pair).abs() < 0.15 * pair,
            "{} → {}: {} vs {pair}",
            a.gait.gait_class,
            b.gait.gait_class,
            t.metabolic_cost
        );
    }
}

#[test]
fn bad_transitions_are_refused_with_the_reason() {
    let base = walking(30);
    let a = gait(&base, 0.3, 1.0);
    for n in [0, 4] {
        let e = solve_transition(&problem(&base, &a, &a, n)).unwrap_err();
        assert!(
            matches!(e, TransitionError::Strides(_)) && e.is_bad_input(),
            "{e}"
        );
        assert!(e.to_string().contains("1 to 3 strides"), "{e}");
    }
    let mut swing = base.clone();
    swing.cost.swing.kind = gaitopt::cost::swing::SwingKind::BangCoastBang;
    let e = solve_transition(&problem(&swing, &a, &a, 1)).unwrap_err();
    assert!(e.to_string().contains("swing cost"), "{e}");
    // a springless gait is no gait of the springy model
    let mut springy = base.clone();
    springy.model = gaitopt::model::ModelSpec {
        kind: gaitopt::model::ModelKind::SpringyTelescoping,
        stiffness: Some(16.0),
        knee_regularization: None,
    };
    let e = solve_transition(&problem(&springy, &a, &a, 1)).unwrap_err();
    assert!(matches!(e, TransitionError::Gaits(_)), "{e}");
}

#[test]
fn the_cli_writes_json_csv_and_html_and_refuses_bad_input() {
    use std::process::Command;
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_gaitopt"))
            .arg("transition")
            .args(args)
            .output()
            .unwrap()
    };
    let dir = common::scratch("transition-cli");
    let out = dir.join("t");
    let o = run(&[
        "--from-speed",
        "0.3",
        "--to-speed",
        "0.36",
        "--strides",
        "1",
        "--intervals",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("m g l") && text.contains("(exact)"), "{text}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("transition.json")).unwrap())
            .unwrap();
    assert_eq!(doc["format"], "gaitopt-transition");
    assert_eq!(doc["transition"]["cost_formulation"], "exact");
    assert!(doc["units"].as_str().unwrap().contains("non-dimensional"));
    let cost = doc["transition"]["metabolic_cost"].as_f64().unwrap();
    assert!(cost.is_finite() && cost > 0.0);
    // the CSV: one row per sample, the stride column all 1 for one stride
    let csv = std::fs::read_to_string(out.join("transition.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,x,y,vx,vy,") && header.ends_with(",stride"),
        "{header}"
    );
    let n = doc["transition"]["samples"]["t"].as_array().unwrap().len();
    assert_eq!(csv.lines().count(), n + 1);
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",1.0000000000e0")));
    let html = std::fs::read_to_string(out.join("transition.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("Transition walk → walk"));
    // bad input: exit 2 naming the flag
    for (args, needle) in [
        (
            vec!["--from-speed", "0.3", "--to-speed", "0.4", "--strides", "4"],
            "strides",
        ),
        (
            vec!["--from-speed", "-1", "--to-speed", "0.4"],
            "from-speed",
        ),
        (vec!["--from-speed", "0.3", "--to-speed", "nan"], "to-speed"),
        (
            vec![
                "--from-speed",
                "0.3",
                "--to-speed",
                "0.4",
                "--to-stride",
                "-2",
            ],
            "stride",
        ),
        (
            vec![
                "--from-speed",
                "0.3",
                "--to-speed",
                "0.4",
                "--swing-cost",
                "bang-coast-bang",
            ],
            "swing cost",
        ),
    ] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
