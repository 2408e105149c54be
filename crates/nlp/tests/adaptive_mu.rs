//! The adaptive barrier parameter (`MuStrategy::Adaptive`, Nocedal, Wächter
//! & Waltz 2009): every oracle reaches the known optima, and the fixed
//! (monotone) mode takes over where the free mode stalls.

mod common;

use common::*;
use gaitopt_nlp::{solve, MuOracle, MuStrategy, Options, SolveError, Status};

fn adaptive(oracle: MuOracle) -> Options {
    Options {
        mu_strategy: MuStrategy::Adaptive,
        mu_oracle: oracle,
        ..Options::default()
    }
}

const ORACLES: [MuOracle; 3] = [MuOracle::Probing, MuOracle::Loqo, MuOracle::QualityFunction];

#[test]
fn every_oracle_reaches_the_hock_schittkowski_optima() {
    // published optima (Hock & Schittkowski 1981); 1e-6 relative is far
    // above the solver's tol = 1e-8 on the scaled KKT error and far below
    // the gap to any other KKT point of these problems
    let mut hs071_far = hs071();
    // outside 1 <= x <= 5 in every component, g(x0) = (0, 72) infeasible
    hs071_far.x0 = vec![0.0, 6.0, 6.0, 0.0];
    let cases: [(&str, Prob, f64); 5] = [
        ("hs071", hs071(), 17.014_017_3),
        ("hs071-far", hs071_far, 17.014_017_3),
        ("hs076", hs076(), -4.681_818_181),
        ("hs035", hs035(), 1.0 / 9.0),
        ("hs039", hs039(), -1.0),
    ];
    let mut centred = adaptive(MuOracle::QualityFunction);
    centred.quality_function_centrality = true;
    let variants = ORACLES.map(adaptive).into_iter().chain([centred]);
    for opts in variants {
        let oracle = (opts.mu_oracle, opts.quality_function_centrality);
        for (name, p, fstar) in &cases {
            let r = solve(p, &opts).unwrap();
            eprintln!(
                "{name} [{oracle:?}]: {} f {:.10} iters {} fixed-mode iters {} switches {}",
                r.status,
                r.objective,
                r.stats.iterations,
                r.stats.fixed_mu_iterations,
                r.stats.fixed_mu_switches
            );
            assert_eq!(r.status, Status::Converged, "{name} [{oracle:?}]");
            assert_rel(r.objective, *fstar, 1e-6, name);
        }
    }
}

#[test]
fn hs071_adaptive_and_monotone_reach_the_same_point() {
    // both strategies solve the same KKT system: the same local optimum to
    // within the tolerances (x* of HS071 is isolated)
    let m = solve(&hs071(), &Options::default()).unwrap();
    assert_eq!(m.stats.fixed_mu_iterations, 0, "monotone has no fixed mode");
    for oracle in ORACLES {
        let a = solve(&hs071(), &adaptive(oracle)).unwrap();
        for (xa, xm) in a.x.iter().zip(&m.x) {
            assert!((xa - xm).abs() < 1e-6, "{oracle:?}: {:?} vs {:?}", a.x, m.x);
        }
    }
}

#[test]
fn the_fixed_mode_takes_over_where_the_free_mode_stalls() {
    // Wächter & Biegler's example: from (−0.3, 0.5, 2) every Newton step is
    // cut to nothing by the bounds on x2, x3, whatever μ the oracle picks;
    // the filter line search fails, the restoration phase is entered, and
    // the adaptive strategy must go on in its fixed (monotone) mode (NWW
    // 2009 §4) and still converge to x = (1, 0, 1/2), f* = 1.
    for oracle in ORACLES {
        let r = solve(&wachter_biegler_bounded(), &adaptive(oracle)).unwrap();
        eprintln!(
            "wb-bounded [{oracle:?}]: {} x {:?} iters {} resto phases {} fixed-mode iters {} switches {}",
            r.status,
            r.x,
            r.stats.iterations,
            r.stats.restoration_phases,
            r.stats.fixed_mu_iterations,
            r.stats.fixed_mu_switches
        );
        assert_eq!(r.status, Status::Converged, "{oracle:?}");
        assert!(r.stats.fixed_mu_switches >= 1, "{oracle:?}: no fallback");
        assert!(r.stats.fixed_mu_iterations >= 1, "{oracle:?}");
        assert_rel(r.objective, 1.0, 1e-6, "f");
        assert!(r.x[1].abs() < 1e-7, "{oracle:?}: x2 = {}", r.x[1]);
        assert_rel(r.x[2], 0.5, 1e-6, "x3");
    }
}

#[test]
fn bad_adaptive_options_are_errors_naming_the_option() {
    for (o, name) in [
        (
            Options {
                mu_min: 0.0,
                ..Options::default()
            },
            "mu_min",
        ),
        (
            Options {
                mu_max_fact: f64::NAN,
                ..Options::default()
            },
            "mu_max_fact",
        ),
        (
            Options {
                adaptive_mu_safeguard_factor: -1.0,
                ..Options::default()
            },
            "adaptive_mu_safeguard_factor",
        ),
    ] {
        match solve(&hs071(), &o) {
            Err(SolveError::InvalidOption { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {:?}", other.map(|r| r.status)),
        }
    }
}
