//! No long-tail starts. The springy telescoping biped at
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
    // stopped above it by construction), up to 1e-6 relative: the search
    // ranks starts by metabolic cost, and starts at one optimum differ by
    // the solver's tolerance (here 2.3e-7 in objective, in the opposite
    // order to their costs, with the per-iteration kernels).
    let lowest = best
        .starts
        .iter()
        .filter(|s| s.status.is_success())
        .map(|s| s.objective)
        .fold(f64::INFINITY, f64::min);
    assert!(
        best.gait.objective <= lowest * (1.0 + 1e-6),
        "{} vs {lowest}",
        best.gait.objective
    );
    // Cross-check: the three primary structures the default search leaves
    // out (the asymmetric `s1 d s1 f`, `s2 d s1 f`, `s2 d s2 f`), with the
    // default starts, must not find a gait more than 0.1 % cheaper (the
    // tolerance of `tools/compare_reproduce.py`). The default three were
    // searched above from every start already; searching them again would
    // only repeat those solves.
    let mut rest = spec.clone();
    rest.auto_structures = Structure::all_primary()
        .into_iter()
        .filter(|s| !spec.auto_structures.contains(s))
        .collect();
    assert_eq!(rest.auto_structures.len(), 3);
    // (no converged start there at all also means nothing cheaper)
    if let Ok(rest) = optimize(&rest, &SearchOptions::default(), &|_| {}) {
        assert!(
            rest.gait.objective >= best.gait.objective * (1.0 - 1e-3),
            "{} ({}) beats the default search's {} by more than 0.1 %",
            rest.gait.objective,
            rest.gait.structure,
            best.gait.objective
        );
    }
}
