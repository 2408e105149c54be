//! Infeasible starts, infeasible problems, degenerate constraints, limits,
//! cancellation and input validation.
#![allow(clippy::needless_range_loop)]

mod common;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use common::*;
use gaitopt_nlp::{solve, solve_with_hooks, Hooks, Options, SolveError, Status};

#[test]
fn hs071_from_infeasible_start_outside_bounds() {
    let mut p = common::hs071();
    // outside 1 <= x <= 5 in every component, and g(x0) = (0, 72) is infeasible
    p.x0 = vec![0.0, 6.0, 6.0, 0.0];
    let r = solve(&p, &Options::default()).unwrap();
    eprintln!(
        "hs071-outside: {} f {} iters {} resto {}",
        r.status, r.objective, r.stats.iterations, r.stats.restoration_iterations
    );
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 17.014_017_3, 1e-6, "f");
}

#[test]
fn hs039_from_far_start() {
    let mut p = common::hs039();
    p.x0 = vec![-5.0, 10.0, 3.0, -4.0];
    let r = solve(&p, &Options::default()).unwrap();
    eprintln!(
        "hs039-far: {} f {} iters {} resto {}",
        r.status, r.objective, r.stats.iterations, r.stats.restoration_iterations
    );
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, -1.0, 1e-6, "f");
}

fn circle_infeasible() -> Prob {
    // x1² + x2² = −1
    Prob {
        n: 2,
        m: 1,
        xl: vec![-INF; 2],
        xu: vec![INF; 2],
        gl: vec![-1.0],
        gu: vec![-1.0],
        x0: vec![1.0, 0.5],
        f: Box::new(|x| x[0] + x[1]),
        grad: Box::new(|_, g| g.copy_from_slice(&[1.0, 1.0])),
        g: Box::new(|x, g| g[0] = x[0] * x[0] + x[1] * x[1]),
        js: vec![(0, 0), (0, 1)],
        jac: Box::new(|x, v| v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1]])),
        hs: vec![(0, 0), (1, 1)],
        hess: Box::new(|_, _, l, v| v.copy_from_slice(&[2.0 * l[0], 2.0 * l[0]])),
    }
}

#[test]
fn infeasible_circle_is_locally_infeasible() {
    let r = solve(&circle_infeasible(), &Options::default()).unwrap();
    eprintln!(
        "circle: {} x {:?} iters {} resto {}",
        r.status, r.x, r.stats.iterations, r.stats.restoration_iterations
    );
    assert_eq!(r.status, Status::LocallyInfeasible);
    assert!(r.stats.restoration_phases >= 1);
    // the infeasibility minimiser is x = 0 (up to the restoration proximity term)
    assert!(r.x.iter().all(|v| v.abs() < 1e-2), "x = {:?}", r.x);
    assert!(r.kkt.primal_infeasibility > 0.99);
}

#[test]
fn contradicting_constraints_are_locally_infeasible() {
    // x1 + x2 >= 2 and x1 + x2 <= 1, with bounds 0 <= x <= 10
    let p = Prob {
        n: 2,
        m: 2,
        xl: vec![0.0; 2],
        xu: vec![10.0; 2],
        gl: vec![2.0, -INF],
        gu: vec![INF, 1.0],
        x0: vec![0.3, 0.3],
        f: Box::new(|x| (x[0] - 1.0).powi(2) + x[1] * x[1]),
        grad: Box::new(|x, g| g.copy_from_slice(&[2.0 * (x[0] - 1.0), 2.0 * x[1]])),
        g: Box::new(|x, g| {
            g[0] = x[0] + x[1];
            g[1] = x[0] + x[1];
        }),
        js: vec![(0, 0), (0, 1), (1, 0), (1, 1)],
        jac: Box::new(|_, v| v.copy_from_slice(&[1.0; 4])),
        hs: vec![(0, 0), (1, 1)],
        hess: Box::new(|_, s, _, v| v.copy_from_slice(&[2.0 * s, 2.0 * s])),
    };
    let r = solve(&p, &Options::default()).unwrap();
    eprintln!(
        "contradict: {} x {:?} iters {} resto {}",
        r.status, r.x, r.stats.iterations, r.stats.restoration_iterations
    );
    assert_eq!(r.status, Status::LocallyInfeasible);
}

#[test]
fn redundant_equality_constraints() {
    // min Σ x² s.t. x1+x2+x3 = 3, 2x1+2x2+2x3 = 6 (redundant), x1 − x2 = 0,
    // and the duplicate row x1 − x2 = 0 again: optimum x = (1,1,1), f* = 3.
    let p = Prob {
        n: 3,
        m: 4,
        xl: vec![-INF; 3],
        xu: vec![INF; 3],
        gl: vec![3.0, 6.0, 0.0, 0.0],
        gu: vec![3.0, 6.0, 0.0, 0.0],
        x0: vec![5.0, -2.0, 0.3],
        f: Box::new(|x| x.iter().map(|v| v * v).sum()),
        grad: Box::new(|x, g| {
            for i in 0..3 {
                g[i] = 2.0 * x[i];
            }
        }),
        g: Box::new(|x, g| {
            g[0] = x[0] + x[1] + x[2];
            g[1] = 2.0 * (x[0] + x[1] + x[2]);
            g[2] = x[0] - x[1];
            g[3] = x[0] - x[1];
        }),
        js: vec![
            (0, 0),
            (0, 1),
            (0, 2),
            (1, 0),
            (1, 1),
            (1, 2),
            (2, 0),
            (2, 1),
            (3, 0),
            (3, 1),
        ],
        jac: Box::new(|_, v| {
            v.copy_from_slice(&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 1.0, -1.0, 1.0, -1.0])
        }),
        hs: vec![(0, 0), (1, 1), (2, 2)],
        hess: Box::new(|_, s, _, v| v.copy_from_slice(&[2.0 * s; 3])),
    };
    let r = solve(&p, &Options::default()).unwrap();
    eprintln!(
        "redundant: {} f {} iters {}",
        r.status, r.objective, r.stats.iterations
    );
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 3.0, 1e-6, "f");
    for x in &r.x {
        assert_rel(*x, 1.0, 1e-6, "x");
    }
    assert!(r.kkt.dual_infeasibility < 1e-6);
}

#[test]
fn fixed_variables_are_handled() {
    // HS071 with x1 fixed at its optimal value 1 (x_l == x_u).
    let mut p = common::hs071();
    p.xu[0] = 1.0;
    let r = solve(&p, &Options::default()).unwrap();
    assert_eq!(r.status, Status::Converged);
    assert_rel(r.objective, 17.014_017_3, 1e-6, "f");
    assert_eq!(r.x[0], 1.0);
    assert_rel(
        r.z_l[0] - r.z_u[0],
        1.087_871,
        1e-4,
        "fixed-variable multiplier",
    );
}

#[test]
fn iteration_limit() {
    let opts = Options {
        max_iter: 3,
        ..Options::default()
    };
    let r = solve(&common::hs071(), &opts).unwrap();
    assert_eq!(r.status, Status::IterationLimit);
    assert_eq!(r.stats.iterations, 3);
    assert!(!r.status.is_success());
}

#[test]
fn cancel_flag_interrupts() {
    let flag = Arc::new(AtomicBool::new(true));
    let hooks = Hooks {
        cancel: Some(flag),
        ..Hooks::default()
    };
    let r = solve_with_hooks(&common::hs071(), &Options::default(), &hooks).unwrap();
    assert_eq!(r.status, Status::Interrupted);
    assert_eq!(r.status.to_string(), "interrupted");
}

#[test]
fn time_limit() {
    let opts = Options {
        max_wall_time: Some(std::time::Duration::ZERO),
        ..Options::default()
    };
    let r = solve(&common::hs071(), &opts).unwrap();
    assert_eq!(r.status, Status::TimeLimit);
}

#[test]
fn nan_in_trial_points_is_cut_back() {
    // min −ln(x) ... with f = NaN for x > 2: optimum of (x−3)² − ln… use
    // f = (x − 3)² for x <= 2, NaN beyond: optimum on the domain edge is not
    // a KKT point, so use a bound x <= 2.5 and f = (x−1)² + NaN for x > 2.2.
    let p = Prob {
        n: 1,
        m: 0,
        xl: vec![-INF],
        xu: vec![INF],
        gl: vec![],
        gu: vec![],
        x0: vec![0.0],
        f: Box::new(|x| {
            if x[0] > 1.5 {
                f64::NAN
            } else {
                (x[0] - 1.0).powi(4) + x[0] * x[0]
            }
        }),
        grad: Box::new(|x, g| g[0] = 4.0 * (x[0] - 1.0).powi(3) + 2.0 * x[0]),
        g: Box::new(|_, _| {}),
        js: vec![],
        jac: Box::new(|_, _| {}),
        hs: vec![(0, 0)],
        hess: Box::new(|x, s, _, v| v[0] = s * (12.0 * (x[0] - 1.0).powi(2) + 2.0)),
    };
    let r = solve(&p, &Options::default()).unwrap();
    assert_eq!(r.status, Status::Converged);
    // 4(x−1)³ + 2x = 0 → x ≈ 0.4102
    assert!((4.0 * (r.x[0] - 1.0).powi(3) + 2.0 * r.x[0]).abs() < 1e-8);
    assert!(r.objective.is_finite());
}

#[test]
fn invalid_problems_are_errors() {
    let mut p = common::hs071();
    p.hs.push((0, 3));
    let h = p.hess;
    p.hess = Box::new(move |x, s, l, v| h(x, s, l, &mut v[..10]));
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::HessianUpperTriangle { .. })
    ));

    let mut p = common::hs071();
    p.js.push((2, 0));
    let j = p.jac;
    p.jac = Box::new(move |x, v| j(x, &mut v[..8]));
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::JacobianIndexOutOfRange { .. })
    ));

    let mut p = common::hs071();
    p.xl[2] = 6.0;
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::InvalidVariableBounds { index: 2, .. })
    ));

    let mut p = common::hs071();
    p.gl[1] = 41.0;
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::InvalidConstraintBounds { index: 1, .. })
    ));

    let mut p = common::hs071();
    p.f = Box::new(|_| f64::NAN);
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::NonFiniteAtStart { what: "objective" })
    ));

    let mut p = common::hs071();
    p.x0[1] = f64::INFINITY;
    assert!(matches!(
        solve(&p, &Options::default()),
        Err(SolveError::NonFiniteInitialPoint { index: 1 })
    ));

    let opts = Options {
        tol: -1.0,
        ..Options::default()
    };
    assert!(matches!(
        solve(&common::hs071(), &opts),
        Err(SolveError::InvalidOption { name: "tol", .. })
    ));
}

#[test]
fn restoration_phase_recovers() {
    // Wächter & Biegler (2000) example with the extra bound x1 >= −0.45:
    // min x1 s.t. x1² − x2 − 1 = 0, x1 − x3 − 1/2 = 0, x2, x3 >= 0, from
    // (−0.3, 0.5, 2). The Newton steps are blocked by the bounds on x2, x3
    // (the classic stall of infeasible IPMs); the filter line search falls back
    // to the restoration phase, which returns, and the regular iteration then
    // converges to x = (1, 0, 1/2), f* = 1.
    let p = wachter_biegler_bounded();
    let opts = Options {
        verbose: true,
        ..Options::default()
    };
    let r = solve(&p, &opts).unwrap();
    eprintln!(
        "wb-bounded: {} x {:?} iters {} resto phases {} resto iters {}",
        r.status,
        r.x,
        r.stats.iterations,
        r.stats.restoration_phases,
        r.stats.restoration_iterations
    );
    assert_eq!(r.status, Status::Converged);
    assert!(r.stats.restoration_phases >= 1);
    assert!(r.stats.restoration_iterations >= 1);
    assert_rel(r.objective, 1.0, 1e-6, "f");
    assert!(r.x[1].abs() < 1e-7);
    assert_rel(r.x[2], 0.5, 1e-6, "x3");
}

#[test]
fn all_variables_fixed() {
    let mut p = common::hs071();
    p.x0 = vec![1.0, 4.743, 3.82115, 1.37941];
    p.xl = p.x0.clone();
    p.xu = p.x0.clone();
    p.gl[0] = 20.0; // keep row 0 an inequality that holds
    let r = solve(&p, &Options::default()).unwrap();
    // row 1 (Σx² = 40) holds only to ~1e-4 at the rounded point
    assert!(r.kkt.primal_infeasibility < 1e-3);
    assert_eq!(r.x, p.x0);
    let mut p = common::hs071();
    p.xl = vec![1.0; 4];
    p.xu = vec![1.0; 4];
    p.gl = vec![25.0, 40.0];
    p.gu = vec![25.0, 40.0];
    let r = solve(&p, &Options::default()).unwrap();
    assert_eq!(r.status, Status::LocallyInfeasible);
}
