//! The command line: bad input exits 2 with a message naming the field, an
//! infeasible request exits 1 with an explicit status and no gait, and a
//! solve writes JSON/CSV/SVG that agree with each other.

mod common;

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
    let dir = common::scratch("cli-bad-key");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "speed = 0.4\nstride_length = 1.3\nmax_leg_forse = 3\n").unwrap();
    let out = gaitopt(&["solve", "--config", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("max_leg_forse"), "{err}");
}

#[test]
fn infeasible_request_reports_infeasible_and_writes_no_gait() {
    let dir = common::scratch("cli-inf");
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
    let dir = common::scratch("cli-out");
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
    // the default formulation is exact: the minimised cost is the metabolic
    // cost itself
    assert_eq!(v["cost_formulation"], "exact");
    assert_eq!(f("cost"), f("metabolic_cost"));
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
    let dir = common::scratch("cli-repro");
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
    // a later selection updates its own row and keeps the others
    let out = gaitopt(&[
        "reproduce",
        "4d",
        "--out",
        dir.to_str().unwrap(),
        "--intervals",
        "30",
        "--starts",
        "1",
        "-q",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let merged = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    let rows: Vec<&str> = merged.lines().filter(|l| l.starts_with("| fig")).collect();
    assert_eq!(rows.len(), 2, "{merged}");
    assert!(
        rows[0].starts_with("| fig04d_run |") && rows[1].starts_with("| fig10a_force_rate_run |")
    );
    assert!(merged.contains("kept from earlier runs"), "{merged}");
    // an unknown figure is a clear error, not an empty run
    let bad = gaitopt(&["reproduce", "fig99", "--out", dir.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no preset matches"));
}

fn gaitopt_env(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gaitopt"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run gaitopt")
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `--symmetric` on a structure it does not apply to panicked (exit 101).
#[test]
fn symmetric_on_a_structure_it_does_not_apply_to_is_bad_input() {
    for st in ["s2 d s2 f", "f s1 d s2", "s1 d s1 f", "s2 d s1 f"] {
        let out = gaitopt(&[
            "solve",
            "--structure",
            st,
            "--symmetric",
            "--intervals",
            "20",
            "--starts",
            "1",
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{st}: {err}");
        assert!(
            err.contains("`symmetric`") && err.contains("s1 f s2 f"),
            "{st}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // with `auto`, symmetry restricts the search to running and walking, and says so
    let out = gaitopt(&["solve", "--symmetric", "--intervals", "12", "--starts", "1"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: `symmetric`") && err.contains("skips f s1 d s2"),
        "{err}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("tried        f s1 d s2"), "{stdout}");
}

/// Ignored or contradictory input is an error or a warning, never silent.
#[test]
fn ignored_and_contradictory_options_are_errors_or_warnings() {
    // a spring on a rigid leg: error
    for args in [
        vec!["solve", "--stiffness", "5"],
        vec!["solve", "--model", "kneed", "--stiffness", "5"],
    ] {
        let out = gaitopt(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("model.stiffness") && err.contains("springy"),
            "{err}"
        );
    }
    let out = gaitopt(&["solve", "--knee-regularization", "1e-5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("model.knee_regularization"));
    // a flag without effect: a warning naming it, and the solve goes on
    let fast = [
        "--intervals",
        "10",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
    ];
    let out = gaitopt(&[&["solve", "--beta", "3", "--f0", "2"][..], &fast].concat());
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("warning: `beta` has no effect"), "{err}");
    assert!(err.contains("warning: `f0` has no effect"), "{err}");
    // a config's spring that `--model` takes away: dropped with a warning
    let dir = common::scratch("cli-drop");
    let p = dir.join("springy.toml");
    std::fs::write(
        &p,
        "speed = 1\nstride_length = 2.4\nmodel = { kind = \"springy-telescoping\", stiffness = 16 }\n",
    )
    .unwrap();
    let out = gaitopt(
        &[
            &[
                "solve",
                "--config",
                p.to_str().unwrap(),
                "--model",
                "telescoping",
            ][..],
            &fast,
        ]
        .concat(),
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: `--model telescoping` drops the config's `model.stiffness`"),
        "{err}"
    );
}

/// Config errors name the real cause.
#[test]
fn config_errors_name_the_field_and_the_real_cause() {
    let dir = common::scratch("cli-cfg");
    for (name, text, words) in [
        (
            "empty_auto.toml",
            "speed = 1\nstride_length = 2\nauto_structures = []\n",
            vec!["invalid `auto_structures`", "at least one"],
        ),
        (
            "empty_auto_fixed.toml",
            "speed = 1\nstride_length = 2\nstructure = \"s1 d s2 d\"\nauto_structures = []\n",
            vec!["invalid `auto_structures`"],
        ),
        (
            "model_typo.toml",
            "speed = 1\nstride_length = 2\nmodel = { kind = \"springy-telescoping\", stifness = 16 }\n",
            vec!["model.stifness", "kind, stiffness, knee_regularization"],
        ),
        (
            "model_kind.toml",
            "speed = 1\nstride_length = 2\nmodel = { kind = \"wheel\" }\n",
            vec!["wheel", "springy-kneed"],
        ),
        (
            "model_no_kind.toml",
            "speed = 1\nstride_length = 2\nmodel = { stiffness = 16 }\n",
            vec!["needs `kind`"],
        ),
        (
            "g_type.toml",
            "speed = 1\nstride_length = 2\ncost = \"generalized\"\ng = true\n",
            vec!["`g`"],
        ),
        (
            "tiny_stride.toml",
            "speed = 1\nstride_length = 0.001\n",
            vec!["invalid `stride_length` = 0.001", "min_stance_time", "too short"],
        ),
        (
            "huge_weight.toml",
            "speed = 1\nstride_length = 2\ncost = \"1e308*work + 1e308*force-power\"\n",
            vec!["invalid `cost`", "[0, 1000]"],
        ),
        (
            "too_many_structures.toml",
            "speed = 1\nstride_length = 2\nauto_structures = [\"s1 f s2 f\", \"s1 d s2 d\", \"f s1 d s2\", \"s1 d s1 f\", \"s2 d s1 f\", \"s2 d s2 f\", \"s1 d s2 f\"]\n",
            vec!["auto_structures", "at most 6"],
        ),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let out = gaitopt(&["solve", "--config", p.to_str().unwrap()]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        for w in words {
            assert!(err.contains(w), "{name}: `{w}` not in {err}");
        }
        assert!(!err.contains("untagged"), "{name}: {err}");
        assert!(!err.contains("min_stance_time` ="), "{name}: {err}");
    }
    // the stride flag too
    let out = gaitopt(&["solve", "--stride", "0.001"]);
    assert!(
        stderr(&out).starts_with("error: invalid `stride_length`"),
        "{}",
        stderr(&out)
    );
    // an endless or huge config is refused, not read without limit
    let out = gaitopt(&["solve", "--config", "/dev/zero"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("/dev/zero") && err.contains("1 MiB"), "{err}");
}

/// Negative and non-finite numbers are values, then validated.
#[test]
fn negative_and_infinite_numbers_are_values_and_are_rejected_by_name() {
    for (args, word) in [
        (
            vec!["solve", "--stride", "-inf"],
            "invalid `stride_length` = -inf",
        ),
        (vec!["solve", "--speed", "-inf"], "invalid `speed` = -inf"),
        (vec!["solve", "--speed", "inf"], "invalid `speed` = inf"),
        (vec!["solve", "--fmax", "-1e-3"], "invalid `max_leg_force`"),
        (vec!["solve", "--beta", "-NaN"], "invalid `beta`"),
    ] {
        let out = gaitopt(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

/// A write to a full stdout or stderr never panics (exit 101).
#[test]
fn a_full_stdout_or_stderr_is_no_panic() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let out = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args(["solve", "--speed", "-1"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args([
            "solve",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--structure",
            "s1 d s2 d",
            "--beta",
            "3",
        ])
        .stdout(full())
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let out = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
        .args(["solve", "--help"])
        .stdout(full())
        .output()
        .unwrap();
    assert_ne!(out.status.code(), Some(101));
}

/// A preset's provenance is reported only when the preset is what was solved.
#[test]
fn preset_provenance_only_for_the_preset_problem() {
    let dir = common::scratch("cli-meta");
    let fast = ["--intervals", "12", "--starts", "1"];
    // solver settings keep the preset
    let json = dir.join("same.json");
    let out = gaitopt(&[&["solve", "--json", json.to_str().unwrap()][..], &fast].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("case         fig04a_walk"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["spec"]["meta"]["name"], "fig04a_walk");
    // a changed model and cost are another problem: no fig. 4a claim
    let json = dir.join("kneed.json");
    let out = gaitopt(
        &[
            &[
                "solve",
                "--model",
                "kneed",
                "--cost",
                "force-power",
                "--json",
                json.to_str().unwrap(),
            ][..],
            &fast,
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        !stdout.contains("fig04a") && !stdout.contains("Inverted-pendulum"),
        "{stdout}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["spec"].get("meta").is_none(), "{}", v["spec"]);
    // so is a preset file with a changed field
    let preset = concat!(env!("CARGO_MANIFEST_DIR"), "/config/cases/fig04d_run.toml");
    let out = gaitopt(&[&["solve", "--config", preset, "--fmax", "2.5"][..], &fast].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!String::from_utf8_lossy(&out.stdout).contains("fig04d"));
}

/// No ANSI colour codes in logs that do not go to a terminal.
#[test]
fn logs_off_a_terminal_have_no_colour_codes() {
    let out = gaitopt_env(
        &[
            "solve",
            "--intervals",
            "10",
            "--starts",
            "1",
            "--structure",
            "s1 d s2 d",
        ],
        &[("RUST_LOG", "info")],
    );
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("solving 1 structure(s)"), "{err}");
    assert!(!err.contains('\u{1b}'), "{err:?}");
    assert!(!String::from_utf8_lossy(&out.stdout).contains('\u{1b}'));
}

/// The value after `label` on the summary line labelled `label`.
fn summary_line<'a>(summary: &'a str, label: &str) -> Vec<&'a str> {
    summary
        .lines()
        .filter_map(|l| l.strip_prefix("  ")?.strip_prefix(label))
        .filter(|rest| rest.starts_with(' '))
        .map(str::trim)
        .collect()
}

/// The summary counts starts as asked (cold starts per structure, then the
/// polish and probe starts the search added), names pruned starts as such,
/// and says where the winner came from, all agreeing with the JSON.
#[test]
fn the_solve_summary_counts_starts_as_asked_and_names_the_winner() {
    let dir = common::scratch("cli-summary");
    let json = dir.join("g.json");
    let out = gaitopt(&[
        "solve",
        "--intervals",
        "16",
        "--starts",
        "2",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = String::from_utf8_lossy(&out.stdout).into_owned();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let starts = v["starts"].as_array().unwrap();
    let count = |f: &dyn Fn(&serde_json::Value) -> bool| starts.iter().filter(|s| f(s)).count();
    let polish = count(&|s| !s["polished_from"].is_null());
    let probe = count(&|s| s["polished_from"].is_null() && s["start"].as_u64().unwrap() >= 2);
    let cold = count(&|s| s["polished_from"].is_null() && s["start"].as_u64().unwrap() < 2);
    let pruned = count(&|s| s["status"] == "pruned");
    assert_eq!(cold, 6, "2 cold starts × 3 structures");
    let search = summary_line(&s, "search");
    assert_eq!(search.len(), 1, "{s}");
    let mut want = format!("2 cold starts asked per structure × 3 structures; {cold} cold");
    if polish > 0 {
        want += &format!(" + {polish} polish");
    }
    if probe > 0 {
        want += &format!(" + {probe} probe");
    }
    want += &format!(" = {} starts run: ", starts.len());
    assert!(search[0].starts_with(&want), "{want}\n{}", search[0]);
    assert_eq!(search[0].contains("pruned"), pruned > 0, "{}", search[0]);
    assert!(
        !s.contains("succeeded") && !s.contains("multi-start start"),
        "{s}"
    );
    // one `tried` line per structure, its starts adding up to the JSON's
    let tried = summary_line(&s, "tried");
    assert_eq!(tried.len(), 3, "{s}");
    for (line, st) in tried.iter().zip(v["structures_tried"].as_array().unwrap()) {
        let name = st["structure"].as_str().unwrap();
        assert!(line.starts_with(name), "{line}");
        let counts = line.rsplit(';').next().unwrap();
        let (origins, outcomes) = counts.split_once(':').unwrap();
        let total: u64 = origins
            .split('+')
            .map(|p| p.split_whitespace().next().unwrap().parse::<u64>().unwrap())
            .sum();
        assert_eq!(total, st["starts"].as_u64().unwrap(), "{line}");
        let pruned = st["pruned_starts"].as_u64().unwrap();
        assert_eq!(
            outcomes.contains(&format!("{pruned} pruned")),
            pruned > 0,
            "{line}"
        );
    }
    // how the cost was solved: exact by default
    assert_eq!(v["cost_formulation"], "exact");
    let objective = summary_line(&s, "objective");
    assert_eq!(objective.len(), 1, "{s}");
    assert!(objective[0].starts_with("solved exact, objective "), "{s}");
    for line in &tried {
        assert!(line.contains("best exact cost "), "{line}");
    }
    // where the winner came from, as the JSON says
    let winner = summary_line(&s, "winner");
    assert_eq!(winner.len(), 1, "{s}");
    let structure = v["structure"].as_str().unwrap();
    match v["polished_from"].as_str() {
        Some(from) => assert_eq!(
            winner[0],
            format!("polish start of {structure}, mapped from the optimum of {from}")
        ),
        None => assert!(
            (winner[0].starts_with("cold start #") || winner[0].starts_with("probe start #"))
                && winner[0].contains(&format!(" of {structure} (")),
            "{}",
            winner[0]
        ),
    }
}

/// With a robot every physical value of the summary is in SI, rounded for
/// reading; the non-dimensional ones left are labelled as such.
#[test]
fn with_a_robot_the_summary_is_in_si() {
    let out = gaitopt(&[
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
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = String::from_utf8_lossy(&out.stdout).into_owned();
    let header = s.lines().next().unwrap();
    assert!(
        header.contains("speed 1.00 m/s, stride 1.17 m, period 1.17 s"),
        "{header}"
    );
    for (label, unit) in [
        ("cost", " J per stride"),
        ("objective", " J per stride"),
        ("muscle work", " W"),
        ("phases", " s "),
        ("feet", " m"),
        ("forces", " N"),
        ("tried", " J per stride"),
        ("resimulation", " J"),
    ] {
        let l = summary_line(&s, label);
        assert!(
            !l.is_empty() && l.iter().all(|l| l.contains(unit)),
            "{label}: {l:?}"
        );
    }
    for line in s.lines() {
        // the resimulation's state defect has no single unit and says so
        if !line.trim_start().starts_with("resimulation") {
            for nondim in ["m g l", "√(l/g)", "√(g l)", "m g √"] {
                assert!(!line.contains(nondim), "{line}");
            }
        }
        // no 17-digit floats: rounded for reading
        let digits = line
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(digits < 8, "{line}");
    }
    // the non-dimensional problem solved is still named
    assert!(
        summary_line(&s, "units")[0].contains("V = 0.3365, D = 1.3"),
        "{s}"
    );
}

/// A smoothed solve says so on its objective line, with its ε; `--thorough`
/// runs at least 12 starts per structure, prunes none and says what it
/// cost.
#[test]
fn the_summary_names_a_smoothed_formulation_and_thorough_counts_its_starts() {
    let dir = common::scratch("cli-thorough");
    let json = dir.join("g.json");
    let out = gaitopt(&[
        "solve",
        "--intervals",
        "12",
        "--starts",
        "1",
        "--structure",
        "s1 d s2 d",
        "--smoothing",
        "0.01",
        "--thorough",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = String::from_utf8_lossy(&out.stdout).into_owned();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["cost_formulation"], "smoothed");
    let objective = summary_line(&s, "objective");
    assert!(
        objective.len() == 1 && objective[0].starts_with("solved smoothed (ε = 0.01), objective "),
        "{s}"
    );
    let starts = v["starts"].as_array().unwrap();
    assert_eq!(starts.len(), 12, "max(4 × 1, 12) starts of one structure");
    assert!(starts.iter().all(|s| s["status"] != "pruned"));
    let err = stderr(&out);
    assert!(
        err.contains("thorough: 12 starts per structure (the default search runs 1), 12 starts run, none pruned"),
        "{err}"
    );
    let search = summary_line(&s, "search");
    assert!(
        search[0].starts_with(
            "12 cold starts asked per structure × 1 structure; 12 cold = 12 starts run: "
        ),
        "{}",
        search[0]
    );
    // --thorough polishes: it cannot be combined with --no-polish
    let out = gaitopt(&["solve", "--thorough", "--no-polish"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}
