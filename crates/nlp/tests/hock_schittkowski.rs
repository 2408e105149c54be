//! Hock–Schittkowski problems against their published optima.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use gaitopt_nlp::{solve, Options, Report, Status};

fn run(name: &str, p: &Prob, opts: &Options) -> Report {
    let r = solve(p, opts).expect("valid problem");
    eprintln!(
        "{name}: status {} f = {:.10} iters {} (+{} resto) time {:?} E0 {:.2e}",
        r.status,
        r.objective,
        r.stats.iterations,
        r.stats.restoration_iterations,
        r.stats.total_time,
        r.kkt.scaled_error
    );
    r
}

#[test]
fn hs071() {
    let p = common::hs071();
    let r = run("hs071", &p, &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 17.014_017_3, 1e-6, "f");
    for (x, w) in r.x.iter().zip([1.0, 4.742_999_6, 3.821_150_0, 1.379_408_3]) {
        assert_rel(*x, w, 1e-5, "x");
    }
    // bounds are relaxed by 1e-8·max(1,|b|) internally (Ipopt's bound_relax_factor)
    assert!(r.kkt.primal_infeasibility < 1e-6);
    assert!(
        r.kkt.dual_infeasibility < 1e-6,
        "dual inf {}",
        r.kkt.dual_infeasibility
    );
    // Ipopt's published multipliers for HS071 (λ = (−0.55229, 0.16147), z_l[0] = 1.08787)
    assert_rel(r.lambda[0], -0.552_293_6, 1e-5, "lambda0");
    assert_rel(r.lambda[1], 0.161_468_7, 1e-5, "lambda1");
    assert_rel(r.z_l[0], 1.087_871, 1e-5, "z_l0");
    assert!(r.stats.iterations < 30);
}

#[test]
fn hs071_duplicate_entries_give_same_answer() {
    let a = solve(&common::hs071(), &Options::default()).unwrap();
    let b = run(
        "hs071-dup",
        &common::hs071_duplicated(),
        &Options::default(),
    );
    assert_eq!(b.status, Status::Converged);
    assert_rel(b.objective, 17.014_017_3, 1e-6, "f");
    for (x, y) in a.x.iter().zip(&b.x) {
        assert_rel(*x, *y, 1e-7, "x");
    }
}

#[test]
fn hs035() {
    let r = run("hs035", &common::hs035(), &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 1.0 / 9.0, 1e-6, "f");
    for (x, w) in r.x.iter().zip([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]) {
        assert_rel(*x, w, 1e-6, "x");
    }
}

#[test]
fn hs039() {
    let r = run("hs039", &common::hs039(), &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, -1.0, 1e-6, "f");
    assert_rel(r.x[0], 1.0, 1e-6, "x1");
    assert_rel(r.x[1], 1.0, 1e-6, "x2");
}

#[test]
fn hs002_active_bound() {
    // From the standard start (−2, 1) HS002 has a local solution on the bound
    // x2 = 1.5 at x1 ≈ −1.2197 (f ≈ 4.9412); from (2, 2) the published global
    // optimum f* = 0.0504261879 at (1.224370749, 1.5) is found.
    let mut p = common::hs002();
    p.x0 = vec![2.0, 2.0];
    let r = run("hs002", &p, &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 0.050_426_187_9, 1e-6, "f");
    assert_rel(r.x[0], 1.224_370_749, 1e-6, "x1");
    assert_rel(r.x[1], 1.5, 1e-6, "x2");
    assert!(
        r.z_l[1] > 1e-3,
        "bound multiplier of the active bound: {}",
        r.z_l[1]
    );
    let r = run("hs002-std-start", &common::hs002(), &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.x[1], 1.5, 1e-6, "x2");
    assert!(r.kkt.dual_infeasibility < 1e-6);
}

#[test]
fn hs001_with_active_upper_bound() {
    // HS001 plus x1 <= 0.5: optimum x = (0.5, 0.25), f* = 0.25, z_u[0] = 1.
    let mut p = common::hs002();
    p.xl = vec![-INF, -1.5];
    p.xu = vec![0.5, INF];
    let r = run("hs001-bound", &p, &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 0.25, 1e-6, "f");
    assert_rel(r.x[0], 0.5, 1e-7, "x1");
    assert_rel(r.x[1], 0.25, 1e-6, "x2");
    assert_rel(r.z_u[0], 1.0, 1e-5, "z_u");
}

#[test]
fn hs076() {
    let r = run("hs076", &common::hs076(), &Options::default());
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, -4.681_818_181, 1e-6, "f");
    for (x, w) in r.x.iter().zip([0.272_727_3, 2.090_909_1, 0.0, 0.545_454_5]) {
        assert!((x - w).abs() < 1e-6, "x = {:?}", r.x);
    }
}

#[test]
fn hs071_adaptive_mu() {
    let opts = Options {
        mu_strategy: gaitopt_nlp::MuStrategy::Adaptive,
        ..Options::default()
    };
    for (name, p, fstar) in [
        ("hs071-adaptive", common::hs071(), 17.014_017_3),
        ("hs076-adaptive", common::hs076(), -4.681_818_181),
        ("hs035-adaptive", common::hs035(), 1.0 / 9.0),
    ] {
        let r = run(name, &p, &opts);
        assert!(r.status.is_success(), "{name}: {}", r.status);
        assert_rel(r.objective, fstar, 1e-6, name);
    }
}
