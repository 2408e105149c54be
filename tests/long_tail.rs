//! Issue 11, item 1: no long-tail starts. The springy telescoping biped at
//! k = 16, V = 1, D = 2.4 (work cost) is the case whose `f s1 d s2` pendular
//! start used to end at the iteration limit (3,000 iterations pinned by the
//! filter at α = 2⁻¹⁷); its default search must now finish every start and
//! find the spring-mass run `s1 f s2 f` that no wider search beats.

use gaitopt::gait::structure::Structure;
use gaitopt::nlp::Status;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;

fn springy_k16() -> ProblemSpec {
    ProblemSpec::from_toml_str(
        "model = { kind = \"springy-telescoping\", stiffness = 16.0 }\n\
         speed = 1.0\nstride_length = 2.4\n",
        "springy-k16",
    )
    .expect("valid spec")
}

fn search(spec: &ProblemSpec) -> Solution {
    optimize(spec, &SearchOptions::default(), &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn springy_k16_search_has_no_start_at_the_iteration_limit() {
    let spec = springy_k16();
    let best = search(&spec);
    for s in &best.starts {
        assert_ne!(
            s.status,
            Status::IterationLimit,
            "{} start {} ({:?}) hit the iteration limit",
            s.structure,
            s.start,
            s.guess
        );
    }
    assert_eq!(best.gait.structure, "s1 f s2 f");
    // The winner is the best objective any start reached (pruned starts are
    // stopped above it by construction).
    let lowest = best
        .starts
        .iter()
        .filter(|s| s.status.is_success())
        .map(|s| s.objective)
        .fold(f64::INFINITY, f64::min);
    assert!(best.gait.objective <= lowest * (1.0 + 1e-9));
    // Session-start optimum of this case: 0.013394 (s1 f s2 f); no worse
    // than that within the 0.1 % of `compare_reproduce.py`.
    assert!(
        best.gait.objective <= 0.013394 * 1.001,
        "objective {}",
        best.gait.objective
    );

    // Cross-check: all six primary structures with four starts each (the
    // three families and a seeded perturbation) must not find a gait more
    // than 0.1 % cheaper than the default search.
    let mut wide = spec.clone();
    wide.auto_structures = Structure::all_primary();
    wide.starts = 4;
    let wide = search(&wide);
    assert!(
        wide.gait.objective >= best.gait.objective * (1.0 - 1e-3),
        "wider search {} ({}) beats the default {} by more than 0.1 %",
        wide.gait.objective,
        wide.gait.structure,
        best.gait.objective
    );
}
