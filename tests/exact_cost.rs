//! The exact work cost (ε = 0, the default): its optimum is the limit of
//! the paper's smoothed optima as ε → 0, it reports what it minimised, and
//! the formulation is named on every output.

mod common;

use gaitopt::cost::CostFormulation;
use gaitopt::search::{is_tie, optimize, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use std::path::Path;

/// Fig. 4a (V = 0.39, D = 1.36, F_max = 3) at the preset's 240 intervals,
/// its walking structure fixed, with work-cost smoothing `eps`.
fn fig4a(eps: f64) -> Solution {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases/fig04a_walk.toml");
    let mut spec = ProblemSpec::from_toml_file(&p).expect("preset");
    spec.cost.smoothing = eps;
    spec.structure = StructureChoice::Fixed("s1 d s2 d".parse().unwrap());
    optimize(&spec, &SearchOptions::default(), &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fig4a_exact_optimum_is_the_zero_smoothing_limit_and_below_every_smoothed_one() {
    let exact = fig4a(0.0);
    let g = &exact.gait;
    assert_eq!(g.cost_formulation, CostFormulation::Exact);
    assert_eq!(g.cost_smoothing, 0.0);
    // what was minimised is the metabolic cost itself, and the objective
    // adds only the documented control regularisation
    assert_eq!(g.cost, g.metabolic_cost);
    assert!((g.objective - (g.cost + g.regularization)).abs() <= 1e-15 * g.objective);
    assert!((g.metabolic_cost - (g.positive_work + g.negative_work)).abs() < 1e-12);
    // the smoothed optima's exact costs fall linearly in ε (measured: the
    // step 0.002 → 0.001 is 0.52 of the step 0.004 → 0.002), so the linear
    // extrapolation 2 c(ε/2) − c(ε) leaves the ε² term, about 1e-5 of the
    // cost. The exact solve must land on it: 2e-4 relative is twice that
    // and 1/60 of the smoothing error the issue measured (1.2 %)
    let c1 = fig4a(0.002).gait.metabolic_cost;
    let c2 = fig4a(0.001).gait.metabolic_cost;
    let limit = 2.0 * c2 - c1;
    let rel = (g.metabolic_cost - limit).abs() / limit;
    assert!(
        rel < 2e-4,
        "exact {} vs ε → 0 limit {limit} ({:.4} %)",
        g.metabolic_cost,
        100.0 * rel
    );
    // a smoothed optimum is feasible for the exact problem, so the exact
    // optimum can only be cheaper
    assert!(
        g.metabolic_cost < c2 && c2 < c1,
        "{} {c2} {c1}",
        g.metabolic_cost
    );
    // and the paper's ε = 0.01 overstates it by about 1 %
    let paper = fig4a(0.01).gait;
    assert_eq!(paper.cost_formulation, CostFormulation::Smoothed);
    assert!(paper.cost > paper.metabolic_cost);
    let over = paper.metabolic_cost / g.metabolic_cost - 1.0;
    assert!((0.005..0.02).contains(&over), "{:.3} %", 100.0 * over);
}

#[test]
fn exact_work_free_springy_gaits_tie_and_the_tie_rule_is_the_documented_one() {
    // §9: at k = 16 (fig. 14's V = 1, D = 2.4) spring-mass gaits are
    // work-free. Exact, their cost is zero up to the interior point's
    // complementarity gap, far below any gait that does work; every
    // structure that reaches one ties with every other.
    let spec = common::springy_k16_exact();
    let solved: Vec<(String, f64, bool)> = spec
        .structures()
        .into_iter()
        .filter_map(|s| {
            let mut one = spec.clone();
            one.structure = StructureChoice::Fixed(s.clone());
            let sol = optimize(&one, &SearchOptions::default(), &|_| {}).ok()?;
            let g = sol.gait;
            Some((g.gait_class.to_string(), g.cost, g.work_free))
        })
        .collect();
    // the spring-mass gaits (muscle work below 1e-4 of m g l, against the
    // legs' ~0.7): several, and all tied
    let free: Vec<&(String, f64, bool)> = solved.iter().filter(|w| w.1 < 1e-4).collect();
    assert!(free.len() >= 2, "{solved:?}");
    assert!(free.iter().all(|w| w.2), "{solved:?}");
    let best = free.iter().map(|w| w.1).fold(f64::INFINITY, f64::min);
    assert!(free.iter().all(|w| is_tie(w.1, best)), "{solved:?}");
    // a gait that keeps doing muscle work (a grounded run's double stance
    // needs some) is no tie with them
    for w in solved.iter().filter(|w| w.1 >= 1e-4) {
        assert!(!is_tie(w.1, best), "{solved:?}");
    }
    // the window: max(2e-5, 0.05 % of the best)
    assert!(is_tie(0.1 + 4.9e-5, 0.1) && !is_tie(0.1 + 5.1e-5, 0.1));
}

#[test]
fn bad_smoothing_exits_2_naming_it_and_an_inert_one_warns() {
    let run = |args: &[&str]| {
        let dir = std::env::temp_dir().join(format!("gaitopt-exact-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gaitopt"))
            .args([
                "solve",
                "--quiet",
                "--intervals",
                "20",
                "--starts",
                "1",
                "--json",
            ])
            .arg(dir.join("g.json"))
            .args(args)
            .output()
            .expect("gaitopt runs");
        let _ = std::fs::remove_dir_all(&dir);
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    for bad in ["-0.1", "NaN", "1.5", "inf"] {
        let (code, err) = run(&["--smoothing", bad]);
        assert_eq!(code, Some(2), "{bad}: {err}");
        assert!(err.contains("`smoothing`"), "{bad}: {err}");
    }
    // a cost without a kink has nothing to smooth
    let (code, err) = run(&["--cost", "force-power", "--smoothing", "0.01"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("warning: `smoothing` has no effect"), "{err}");
}
