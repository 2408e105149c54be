//! The command line: bad input exits 2 with a message naming the field, an
//! infeasible request exits 1 with an explicit status and no gait, and a
//! solve writes JSON/CSV/SVG that agree with each other.

use std::process::Command;

fn gaitopt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args(args)
        .output()
        .expect("run gaitopt")
}

#[test]
fn bad_input_exits_2_with_a_message_naming_the_field() {
    for (args, word) in [
        (vec!["solve", "--speed", "-1"], "speed"),
        (vec!["solve", "--stride", "NaN"], "stride_length"),
        (vec!["solve", "--fmax", "0"], "max_leg_force"),
        (vec!["solve", "--fmax", "-2"], "max_leg_force"),
        (vec!["solve", "--model", "wheel"], "model"),
        (vec!["solve", "--cost", "joy"], "cost"),
        (vec!["solve", "--structure", "s1 q s2"], "structure"),
        (vec!["solve", "--intervals", "100000"], "intervals"),
        (
            vec!["solve", "--config", "/nonexistent/case.toml"],
            "nonexistent",
        ),
        (vec!["solve", "--speed", "fast"], "speed"),
        (vec!["solve", "--threads", "100000"], "threads"),
        (
            vec!["solve", "--model", "kneed", "--max-knee-moment", "-1"],
            "max_knee_moment",
        ),
        (vec!["solve", "--cost", "0*work"], "cost"),
        (vec!["solve", "--g", "v^x", "--cost", "generalized"], "g"),
        (vec!["solve", "--force-velocity", "linear"], "f0"),
    ] {
        let out = gaitopt(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(word), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn malformed_config_names_the_key() {
    let dir = std::env::temp_dir().join(format!("gaitopt-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.toml");
    std::fs::write(&p, "speed = 0.4\nstride_length = 1.3\nmax_leg_forse = 3\n").unwrap();
    let out = gaitopt(&["solve", "--config", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("max_leg_forse"), "{err}");
}

#[test]
fn infeasible_request_reports_infeasible_and_writes_no_gait() {
    let dir = std::env::temp_dir().join(format!("gaitopt-inf-{}", std::process::id()));
    let json = dir.join("r.json");
    let out = gaitopt(&[
        "solve",
        "--fmax",
        "0.4",
        "--intervals",
        "30",
        "--quiet",
        "--json",
        json.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("status: infeasible"), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v.get("samples").is_none() && v.get("positive_work").is_none());
}

#[test]
fn solve_writes_consistent_json_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("gaitopt-out-{}", std::process::id()));
    let out = gaitopt(&[
        "solve",
        "--speed",
        "1.2",
        "--stride",
        "2.8",
        "--structure",
        "s1 f s2 f",
        "--intervals",
        "60",
        "--starts",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("W+") && stdout.contains("s1 f s2 f"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("gait.json")).unwrap()).unwrap();
    for key in [
        "cost",
        "positive_work",
        "negative_work",
        "cost_of_transport",
        "structure",
        "phases",
        "foot_positions",
        "peak_leg_force",
        "symmetric",
        "starts_at_best",
        "solver",
        "total_wall_time_s",
        "resimulation",
        "structures_tried",
        "samples",
    ] {
        assert!(v.get(key).is_some(), "JSON lacks {key}");
    }
    for key in [
        "status",
        "iterations",
        "factorizations",
        "kkt_residual",
        "wall_time_s",
    ] {
        assert!(v["solver"].get(key).is_some(), "solver lacks {key}");
    }
    assert_eq!(v["structure"], "s1 f s2 f");
    let phases = v["phases"].as_array().unwrap();
    let kinds: Vec<&str> = phases.iter().map(|p| p["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["s1", "f", "s2", "f"]);
    let total: f64 = phases.iter().map(|p| p["duration"].as_f64().unwrap()).sum();
    assert!((total - 2.8 / 1.2).abs() < 1e-8, "durations sum to {total}");
    // the metabolic cost is the exact b1 W⁺ + b2 W⁻ (b1 = b2 = 1), the
    // reported cost its ε-smoothed value, which is larger by about ε per unit
    // stance time; the cost of transport uses the exact cost per distance
    let f = |k: &str| v[k].as_f64().unwrap();
    let exact = f("positive_work") + f("negative_work");
    assert!(
        (f("metabolic_cost") - exact).abs() < 1e-9 * exact,
        "metabolic cost {} vs W± {exact}",
        f("metabolic_cost")
    );
    assert!(f("cost") > f("metabolic_cost"));
    assert!((f("objective") - f("cost") - f("regularization")).abs() < 1e-12);
    assert!((f("cost_of_transport") - f("metabolic_cost") / 2.8).abs() < 1e-12);
    // the CSV carries the same samples as the JSON
    let csv = std::fs::read_to_string(dir.join("gait.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    let t = v["samples"]["t"].as_array().unwrap();
    assert_eq!(rows.len(), t.len() + 1);
    let last: Vec<f64> = rows
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let y = v["samples"]["y"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    assert!((last[2] - y).abs() <= 1e-9 * y.abs());
    let svg = std::fs::read_to_string(dir.join("gait.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("polyline"));
}

#[test]
fn reproduce_writes_json_svg_and_a_summary_row_per_selected_case() {
    let dir = std::env::temp_dir().join(format!("gaitopt-repro-{}", std::process::id()));
    let out = gaitopt(&[
        "reproduce",
        "fig04d",
        "10a",
        "--out",
        dir.to_str().unwrap(),
        "--intervals",
        "40",
        "--starts",
        "1",
        "-q",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let rows: Vec<&str> = summary.lines().filter(|l| l.starts_with("| fig")).collect();
    assert_eq!(rows.len(), 2, "{summary}");
    assert!(
        rows[0].contains("fig04d_run") && rows[0].contains("s1 f s2 f"),
        "{}",
        rows[0]
    );
    assert!(
        rows[1].contains("fig10a_force_rate_run") && rows[1].contains("force_rate_max"),
        "{}",
        rows[1]
    );
    for case in ["fig04d_run", "fig10a_force_rate_run"] {
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{case}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(v["status"], "converged");
        assert!(std::fs::read_to_string(dir.join(format!("{case}.svg")))
            .unwrap()
            .contains("<svg"));
    }
    // an unknown figure is a clear error, not an empty run
    let bad = gaitopt(&["reproduce", "fig99", "--out", dir.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no preset matches"));
}
