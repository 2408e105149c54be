//! The polish round's probe start (`search::probe_start`): fig. 6a
//! (telescoping legs, work cost, linear force–velocity bound, V = 0.39,
//! D = 1.34) has two walking optima one structure boundary apart: the
//! symmetric walk with both transitions instantaneous (also the `s1 f s2 f`
//! optimum with zero flight) and, 0.59 % cheaper, an asymmetric walk with
//! one short double support (≈ 0.29 % of T) and one instantaneous
//! transition. Polish starts keep the winner's left–right symmetry and end
//! at the symmetric walk; the default search must still find the cheaper
//! one.

use gaitopt::gait::structure::{PhaseKind, Structure};
use gaitopt::gait::GaitClass;
use gaitopt::search::{optimize, probe_start, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use std::path::Path;

fn fig06a() -> ProblemSpec {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases/fig06a_fv_walk.toml");
    ProblemSpec::from_toml_file(&p).unwrap()
}

fn search(spec: &ProblemSpec) -> Solution {
    optimize(spec, &SearchOptions::default(), &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fig06a_search_reaches_the_asymmetric_walk_below_the_symmetric_one() {
    let spec = fig06a();
    // the symmetric walk: `s1 f s2 f`'s optimum, whose flights go to zero
    let mut sym = spec.clone();
    sym.structure = StructureChoice::Fixed("s1 f s2 f".parse::<Structure>().unwrap());
    let symmetric = search(&sym).gait;
    assert!(
        symmetric.flight_fraction < 1e-4,
        "{}",
        symmetric.flight_fraction
    );

    let best = search(&spec);
    let g = &best.gait;
    assert_eq!(g.gait_class, GaitClass::Walk);
    // 0.59 % cheaper on main; 0.4 % leaves room for the interval count and
    // solver tolerance (1e-8) while far above SAME_OPTIMUM_TOLERANCE (0.1 %)
    assert!(
        g.metabolic_cost < symmetric.metabolic_cost * (1.0 - 4e-3),
        "search {} vs symmetric walk {} ({})",
        g.metabolic_cost,
        symmetric.metabolic_cost,
        g.structure
    );
    // asymmetric: exactly one transition has a double support longer than
    // 0.1 % of T (the other one, and every flight, below 0.01 % of T)
    let period: f64 = g.phases.iter().map(|p| p.duration).sum();
    let transitions: Vec<(PhaseKind, f64)> = g
        .phases
        .iter()
        .filter(|p| !p.kind.is_single_stance())
        .map(|p| (p.kind, p.duration / period))
        .collect();
    let long: Vec<_> = transitions.iter().filter(|t| t.1 > 1e-3).collect();
    assert_eq!(long.len(), 1, "{transitions:?}");
    assert_eq!(long[0].0, PhaseKind::Double, "{transitions:?}");
    assert!(long[0].1 < 0.01, "{transitions:?}");
    assert!(
        transitions.iter().filter(|t| t.1 <= 1e-4).count() == transitions.len() - 1,
        "{transitions:?}"
    );
}

#[test]
fn the_probe_is_the_next_perturbed_bouncing_start_of_the_sequence() {
    // start_spec: index % 3 is the family (1 = bouncing), index >= 3 perturbed
    assert_eq!(probe_start(0), 4);
    assert_eq!(probe_start(1), 4);
    assert_eq!(probe_start(3), 4);
    assert_eq!(probe_start(4), 4);
    assert_eq!(probe_start(5), 7);
    assert_eq!(probe_start(6), 7);
    assert_eq!(probe_start(8), 10);
    for n in 0..20 {
        let p = probe_start(n);
        let s = gaitopt::transcription::start_spec(p, 7);
        assert_eq!(s.kind, gaitopt::transcription::GuessKind::Bouncing);
        assert!(s.perturbation.is_some() && p >= n);
    }
}
