//! Cross-structure polish: after the multi-start, every other
//! structure starts once from the winner's gait mapped onto its phases, so
//! that the optimum no longer hangs on one start's path into its basin.
//!
//! The case is fig. 11 (kneed legs, ∫F² cost, V = 0.39, D = 1.38) with one
//! start per structure, at the figure tests' 120 intervals per stance: the
//! default (pendular) start of `f s1 d s2` and of `s1 d s2 d` lands in a
//! basin about four times costlier than the straight-legged walk that
//! `s1 f s2 f` finds, so without the polish the search ends at that
//! running-template walk; the polish starts the walking structures from it.

use gaitopt::gait::structure::Structure;
use gaitopt::gait::GaitClass;
use gaitopt::search::{optimize, SearchOptions, Solution, SAME_OPTIMUM_TOLERANCE};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use std::path::Path;
use std::process::Command;

mod common;

fn fig11_one_start() -> ProblemSpec {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases/fig11_kneed_walk.toml");
    let mut spec = ProblemSpec::from_toml_file(&p).unwrap();
    spec.solver.intervals = 120;
    spec.solver.starts = 1;
    spec
}

fn search(spec: &ProblemSpec, polish: bool) -> Solution {
    // every start runs to its end, so that each start's cost is its optimum
    let opts = SearchOptions {
        keep_dominated_starts: true,
        cross_structure_polish: polish,
        ..SearchOptions::default()
    };
    optimize(spec, &opts, &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn cost_of(sol: &Solution, structure: &str, polished: bool) -> f64 {
    sol.starts
        .iter()
        .filter(|s| s.structure == structure && s.polished_from.is_some() == polished)
        .filter(|s| s.status.is_success())
        .map(|s| s.cost)
        .reduce(f64::min)
        .unwrap_or_else(|| panic!("no converged {structure} start (polished: {polished})"))
}

#[test]
fn polish_reaches_the_walk_that_the_default_starts_of_the_walking_structures_miss() {
    let spec = fig11_one_start();
    let plain = search(&spec, false);
    let polished = search(&spec, true);

    // the switch is honoured: no polish start without it, and every other
    // structure (one round at least) with it
    assert!(plain.starts.iter().all(|s| s.polished_from.is_none()));
    assert_eq!(plain.starts.len(), 3);
    assert!(polished.starts.len() >= 3 + 2, "{:?}", polished.starts);
    assert!(plain.polished_from.is_none());

    // the winner is the best of every start, polish starts included: the
    // same relative comparison as the search (1e-6 for rounding of the sums)
    let c = polished.gait.metabolic_cost;
    for s in polished.starts.iter().filter(|s| s.status.is_success()) {
        assert!(
            c <= s.cost * (1.0 + 1e-6),
            "winner {c} above {} #{} ({:?}): {}",
            s.structure,
            s.start,
            s.polished_from,
            s.cost
        );
    }

    // the default start of `f s1 d s2` lands in the costly basin; started
    // from the multi-start's winner, the same structure reaches the walk
    // (below half: the basins differ by about four times)
    let cold = cost_of(&plain, "f s1 d s2", false);
    let warm = cost_of(&polished, "f s1 d s2", true);
    assert!(warm < 0.5 * cold, "polish {warm} vs default start {cold}");

    // so the polished search ends strictly lower, beyond the window within
    // which two starts count as the same optimum, and says where its
    // winner came from
    let (a, b) = (plain.gait.metabolic_cost, polished.gait.metabolic_cost);
    assert!(b < a * (1.0 - SAME_OPTIMUM_TOLERANCE), "{b} vs {a}");
    assert!(
        polished.polished_from.is_some(),
        "winner {} should come from a polish",
        polished.gait.structure
    );
    // fig. 11's claim: with kneed legs and ∫F² the optimum is a walk
    assert_eq!(polished.gait.gait_class, GaitClass::Walk);
}

#[test]
fn a_one_structure_search_has_no_polish() {
    // a sweep's searches fix the structure: the polish must stay a no-op
    let mut spec = fig11_one_start();
    spec.structure = StructureChoice::Fixed("s1 f s2 f".parse::<Structure>().unwrap());
    let sol = search(&spec, true);
    assert_eq!(sol.starts.len(), 1);
    assert!(sol.polished_from.is_none());
}

#[test]
fn solve_no_polish_runs_no_polish_start_and_warns_when_it_has_no_effect() {
    let dir = common::scratch("polish-cli");
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases/fig11_kneed_walk.toml");
    let solve = |extra: &[&str], json: &Path| {
        let out = Command::new(env!("CARGO_BIN_EXE_gaitopt"))
            .args(["solve", "--config"])
            .arg(&cfg)
            .args(["--starts", "1", "--intervals", "40", "--quiet", "--json"])
            .arg(json)
            .args(extra)
            .output()
            .expect("gaitopt runs");
        assert!(out.status.success(), "{out:?}");
        let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(json).unwrap()).unwrap();
        (doc, String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let polished = |doc: &serde_json::Value| {
        doc["starts"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| !s["polished_from"].is_null())
            .count()
    };
    let (on, _) = solve(&[], &dir.join("on.json"));
    assert!(polished(&on) >= 2, "{}", on["starts"]);
    let (off, err) = solve(&["--no-polish"], &dir.join("off.json"));
    assert_eq!(polished(&off), 0);
    assert_eq!(off["starts"].as_array().unwrap().len(), 3);
    assert!(!err.contains("no effect"), "{err}");
    // one structure: nothing to polish, and the flag says so
    let (one, err) = solve(
        &["--no-polish", "--structure", "s1 f s2 f"],
        &dir.join("one.json"),
    );
    assert_eq!(polished(&one), 0);
    assert!(err.contains("--no-polish has no effect"), "{err}");
}
