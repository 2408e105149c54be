//! Free stride length (`stride_length = "free"`): D is a decision variable
//! at fixed V and the objective is the cost of transport C/D.
//!
//! The physics these tests expect. The point-mass bipeds have massless legs
//! and no swing-leg cost, so nothing rewards a long stride: for the work
//! cost Appendix C gives W⁺ ≈ V²D²/16 per stride for impulsive walking and
//! D²/16V² for running, a cost of transport growing linearly in D (and the
//! ε-smoothing adds ≈ ε × stance time per stride, a constant per distance).
//! So a free stride goes to the shortest stride allowed: the lower bound
//! `stride_length_min`, or, with a force-rate bound |Ḟ| ≤ r (forces start
//! and end each stance at 0), the shortest stride whose stances are still
//! long enough to hand the body weight from leg to leg. With r = 4 at
//! V = 0.5 that edge lies between D = 0.24 (infeasible) and 0.27, which
//! makes a minimum inside the bounds.
//!
//! Every solve runs the CLI on walking (`s1 d s2 d`) at 24 intervals, 3
//! starts, and compares ε-smoothed costs per distance (`cost` / D, what was
//! minimised) between fixed and free strides of the same discretisation.

mod common;

use serde_json::Value;
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gaitopt"))
}

/// Solve walking at V = 0.5 with `extra` flags; `None` when infeasible.
fn solve(dir: &std::path::Path, tag: &str, extra: &[&str]) -> Option<Value> {
    solve_at(dir, tag, "0.5", extra)
}

/// Solve walking at speed `v` with `extra` flags; `None` when infeasible.
fn solve_at(dir: &std::path::Path, tag: &str, v: &str, extra: &[&str]) -> Option<Value> {
    let json = dir.join(format!("{tag}.json"));
    let out = exe()
        .args([
            "solve",
            "--speed",
            v,
            "--structure",
            "s1 d s2 d",
            "--intervals",
            "24",
            "--quiet",
            "--json",
        ])
        .arg(&json)
        .args(extra)
        .output()
        .unwrap();
    match out.status.code() {
        Some(0) => Some(serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap()),
        Some(1) => {
            let e = String::from_utf8_lossy(&out.stderr);
            assert!(e.contains("infeasible"), "{tag}: {e}");
            None
        }
        c => panic!(
            "{tag}: exit {c:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

/// The minimised quantity: ε-smoothed cost per distance.
fn cot(s: &Value) -> f64 {
    s["cost"].as_f64().unwrap() / s["stride_length"].as_f64().unwrap()
}

fn d_of(s: &Value) -> f64 {
    s["stride_length"].as_f64().unwrap()
}

fn active(s: &Value, name: &str) -> f64 {
    s["active_constraints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == name)
        .unwrap_or_else(|| panic!("no active-constraint entry {name}"))["active_fraction"]
        .as_f64()
        .unwrap()
}

/// Relative slack of "free ≤ best fixed": the free optimum is a converged
/// local optimum over a superset of the fixed problems; 1e-3 covers the
/// solver's acceptable-level stops on either side.
const TOL: f64 = 1e-3;

#[test]
fn work_cost_free_stride_goes_to_the_lower_bound() {
    let dir = common::scratch("free-stride-work");
    // fixed scan: cost of transport rises with D (Appendix C: ∝ V²D)
    let scan: Vec<(f64, f64)> = [0.3, 0.45, 0.6, 0.9]
        .iter()
        .map(|&d| {
            let s = solve(&dir, &format!("fixed_{d}"), &["--stride", &d.to_string()])
                .expect("feasible");
            (d, cot(&s))
        })
        .collect();
    for w in scan.windows(2) {
        assert!(w[1].1 > w[0].1, "COT not increasing in D: {scan:?}");
    }
    let free = solve(
        &dir,
        "free",
        &[
            "--stride",
            "free",
            "--stride-min",
            "0.3",
            "--stride-max",
            "2",
        ],
    )
    .expect("feasible");
    assert!(
        (d_of(&free) - 0.3).abs() <= 1e-3 * 0.3,
        "D = {}",
        d_of(&free)
    );
    assert!(
        cot(&free) <= scan[0].1 * (1.0 + TOL),
        "{} vs {scan:?}",
        cot(&free)
    );
    let fs = &free["free_stride"];
    assert_eq!(fs["free"], true);
    assert_eq!(fs["active_bound"], "stride_length_min");
    assert_eq!(fs["stride_length_min"].as_f64(), Some(0.3));
    assert_eq!(fs["stride_length_max"].as_f64(), Some(2.0));
    assert!((fs["period"].as_f64().unwrap() - d_of(&free) / 0.5).abs() < 1e-9);
    assert_eq!(active(&free, "stride_length_min"), 1.0);
    assert_eq!(active(&free, "stride_length_max"), 0.0);
    assert_eq!(free["spec"]["stride_length"], "free");
    // the reported cost of transport is the exact metabolic cost per distance
    let c = free["metabolic_cost"].as_f64().unwrap() / d_of(&free);
    assert!((free["cost_of_transport"].as_f64().unwrap() - c).abs() <= 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn force_rate_bound_makes_an_interior_optimal_stride() {
    let dir = common::scratch("free-stride-rate");
    let rate = ["--force-rate-max", "4"];
    let scan: Vec<(f64, Option<f64>)> = [0.24, 0.27, 0.30, 0.35, 0.45]
        .iter()
        .map(|&d| {
            let mut a = vec!["--stride".to_string(), d.to_string()];
            a.extend(rate.iter().map(|s| s.to_string()));
            let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
            (d, solve(&dir, &format!("fixed_{d}"), &a).map(|s| cot(&s)))
        })
        .collect();
    // the scan's minimum and its neighbours (an infeasible point is a
    // neighbour too: the optimum cannot lie beyond it)
    let (i_min, best) = scan
        .iter()
        .enumerate()
        .filter_map(|(i, (_, c))| c.map(|c| (i, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("some fixed stride is feasible");
    assert!(
        i_min > 0 && i_min + 1 < scan.len(),
        "the scan does not bracket the optimum: {scan:?}"
    );
    let (lo, hi) = (scan[i_min - 1].0, scan[i_min + 1].0);
    let mut a = vec![
        "--stride",
        "free",
        "--stride-min",
        "0.2",
        "--stride-max",
        "2",
    ];
    a.extend(rate);
    let free = solve(&dir, "free", &a).expect("feasible");
    let d = d_of(&free);
    assert!(
        cot(&free) <= best * (1.0 + TOL),
        "free COT {} worse than the best fixed {best} ({scan:?})",
        cot(&free)
    );
    assert!(
        lo <= d && d <= hi,
        "D = {d} outside [{lo}, {hi}] ({scan:?})"
    );
    assert!(
        free["free_stride"]["active_bound"].is_null(),
        "{}",
        free["free_stride"]
    );

    // bounds that exclude that optimum: D sits at the bound, reported active,
    // at the cost of the fixed stride there
    let mut a = vec![
        "--stride",
        "free",
        "--stride-min",
        "0.35",
        "--stride-max",
        "2",
    ];
    a.extend(rate);
    let bound = solve(&dir, "bound", &a).expect("feasible");
    assert!(
        (d_of(&bound) - 0.35).abs() <= 1e-3 * 0.35,
        "D = {}",
        d_of(&bound)
    );
    assert_eq!(bound["free_stride"]["active_bound"], "stride_length_min");
    assert_eq!(active(&bound, "stride_length_min"), 1.0);
    let fixed = scan[3].1.expect("0.35 is feasible");
    assert!(
        (cot(&bound) - fixed).abs() <= TOL * fixed,
        "{} vs fixed {fixed}",
        cot(&bound)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The kneed robot cost ∫M² (fig. 11's walk at V = 0.39): the knee moment
/// M = −(F/2) sin(α/2) vanishes as the leg straightens, and short strides
/// need straighter legs and softer leg-to-leg transitions, so ∫M²/D falls
/// with D too (measured: 0.0008 at D = 0.3, 0.0057 at 0.8, 0.031 at 1.38):
/// the free stride goes to the lower bound.
#[test]
fn kneed_moment_squared_cost_also_prefers_the_shortest_stride() {
    let dir = common::scratch("free-stride-kneed");
    let model = ["--model", "kneed", "--cost", "force-power", "--beta", "2"];
    let run = |tag: &str, stride: &[&str]| {
        let mut a: Vec<&str> = model.to_vec();
        a.extend(stride);
        solve_at(&dir, tag, "0.39", &a).expect("feasible")
    };
    let scan: Vec<f64> = ["0.3", "0.5", "0.8"]
        .iter()
        .map(|d| cot(&run(&format!("fixed_{d}"), &["--stride", d])))
        .collect();
    assert!(scan.windows(2).all(|w| w[1] > w[0]), "{scan:?}");
    let free = run("free", &["--stride", "free", "--stride-min", "0.3"]);
    assert!(
        (d_of(&free) - 0.3).abs() <= 1e-3 * 0.3,
        "D = {}",
        d_of(&free)
    );
    assert_eq!(free["free_stride"]["active_bound"], "stride_length_min");
    assert!(
        cot(&free) <= scan[0] * (1.0 + TOL),
        "{} vs {scan:?}",
        cot(&free)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_free_stride_input_names_the_field() {
    let dir = common::scratch("free-stride-bad");
    let cfg = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let swapped = cfg(
        "swapped.toml",
        "speed = 1\nstride_length = \"free\"\nstride_length_min = 2\nstride_length_max = 1\n",
    );
    let unfree = cfg(
        "unfree.toml",
        "speed = 1\nstride_length = 1.5\nstride_length_max = 3\n",
    );
    let typo = cfg("typo.toml", "speed = 1\nstride_length = \"fre\"\n");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["solve", "--config", &swapped], "stride_length_min"),
        (
            vec!["solve", "--stride", "free", "--stride-min", "-1"],
            "stride_length_min",
        ),
        (
            vec!["solve", "--stride", "free", "--stride-max", "-0.5"],
            "stride_length_max",
        ),
        (vec!["solve", "--config", &unfree], "stride_length_max"),
        (
            vec!["solve", "--stride", "1.2", "--stride-min", "0.5"],
            "stride_length_min",
        ),
        (vec!["solve", "--config", &typo], "stride_length"),
        (vec!["solve", "--stride", "fast"], "stride_length"),
        (
            vec![
                "solve",
                "--stride",
                "free",
                "--symmetric",
                "--structure",
                "s1 d s2 d",
            ],
            "symmetric",
        ),
    ];
    for (args, field) in cases {
        let out = exe().args(&args).output().unwrap();
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(field), "{args:?}: `{field}` not named in: {e}");
    }
    // a sweep axis over a free stride is a contradiction
    let out_dir = dir.join("sweep");
    let out = exe()
        .args([
            "sweep",
            "--stride",
            "free",
            "--grid",
            "stride_length=0.5:1:3",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("stride_length") && e.contains("free"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep over speed with a free stride: every row reports its optimal D
/// (`optimal_stride_length`), here the lower bound at both speeds (work
/// cost, see the module doc), and its cost of transport.
#[test]
fn sweep_over_speed_reports_the_optimal_stride() {
    let dir = common::scratch("free-stride-sweep");
    let out_dir = dir.join("out");
    let out = exe()
        .args([
            "sweep",
            "--stride",
            "free",
            "--stride-min",
            "0.3",
            "--grid",
            "speed=[0.4,0.8]",
            "--intervals",
            "16",
            "--starts",
            "1",
            "--structure",
            "s1 d s2 d",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(out_dir.join("points.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let (d, cot, status) = (
        col("optimal_stride_length"),
        col("cost_of_transport"),
        col("status"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r[status], "converged");
        let dv: f64 = r[d].parse().unwrap();
        assert!((dv - 0.3).abs() <= 1e-3 * 0.3, "D = {dv}");
        assert!(r[cot].parse::<f64>().unwrap() > 0.0);
    }
    // the optimal-stride plot: one data point per speed, at D = 0.3
    let svg = std::fs::read_to_string(out_dir.join("plots").join("stride.svg"))
        .expect("a free-stride sweep writes plots/stride.svg");
    assert!(svg.contains("stride_length"), "axis label");
    std::fs::remove_dir_all(&dir).ok();
}
