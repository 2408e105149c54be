//! Larger sparse problems with known optima.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use gaitopt_nlp::{solve, MuStrategy, Options, Status};

/// Minimum-effort rest-to-rest double integrator, explicit Euler with N steps,
/// h = 1/N: variables (p_0..p_N, v_0..v_N, u_0..u_{N−1}), dynamics as 2N
/// equality rows, boundary values as fixed variables, the (inactive)
/// inequality rows v_k <= 10 and bounds |u| <= 100. The discrete optimum is
/// known in closed form: with p_N = h² Σ (N−1−j) u_j = 1 and v_N = h Σ u_j = 0,
/// min h‖u‖² = h rᵀ (A Aᵀ)⁻¹ r.
fn double_integrator(n_steps: usize) -> (Prob, f64) {
    let nn = n_steps;
    let h = 1.0 / nn as f64;
    let np = nn + 1;
    let (ip, iv, iu) = (0usize, np, 2 * np);
    let n = 3 * nn + 2;
    let m = 2 * nn + np;
    let mut xl = vec![-INF; n];
    let mut xu = vec![INF; n];
    for k in 0..nn {
        xl[iu + k] = -100.0;
        xu[iu + k] = 100.0;
    }
    for (idx, val) in [(ip, 0.0), (iv, 0.0), (ip + nn, 1.0), (iv + nn, 0.0)] {
        xl[idx] = val;
        xu[idx] = val;
    }
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    for k in 0..np {
        gl[2 * nn + k] = -INF;
        gu[2 * nn + k] = 10.0;
    }
    let mut js = Vec::new();
    for k in 0..nn {
        js.extend([(2 * k, ip + k + 1), (2 * k, ip + k), (2 * k, iv + k)]);
        js.extend([
            (2 * k + 1, iv + k + 1),
            (2 * k + 1, iv + k),
            (2 * k + 1, iu + k),
        ]);
    }
    for k in 0..np {
        js.push((2 * nn + k, iv + k));
    }
    let hs: Vec<(usize, usize)> = (0..nn).map(|k| (iu + k, iu + k)).collect();
    // closed-form discrete optimum
    let (mut aa, mut ab, mut bb) = (0.0, 0.0, 0.0);
    for j in 0..nn {
        let a = h * h * (nn - 1 - j) as f64;
        let b = h;
        aa += a * a;
        ab += a * b;
        bb += b * b;
    }
    // (A Aᵀ) w = (1, 0)
    let det = aa * bb - ab * ab;
    let w0 = bb / det;
    let fstar = h * w0; // h rᵀ w with r = (1, 0)
    let x0: Vec<f64> = (0..n).map(|i| if i >= iu { 1.0 } else { 0.5 }).collect();
    let p = Prob {
        n,
        m,
        xl,
        xu,
        gl,
        gu,
        x0,
        f: Box::new(move |x| h * x[iu..].iter().map(|u| u * u).sum::<f64>()),
        grad: Box::new(move |x, g| {
            g.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..nn {
                g[iu + k] = 2.0 * h * x[iu + k];
            }
        }),
        g: Box::new(move |x, g| {
            for k in 0..nn {
                g[2 * k] = x[ip + k + 1] - x[ip + k] - h * x[iv + k];
                g[2 * k + 1] = x[iv + k + 1] - x[iv + k] - h * x[iu + k];
            }
            for k in 0..np {
                g[2 * nn + k] = x[iv + k];
            }
        }),
        js,
        jac: Box::new(move |_, v| {
            for k in 0..nn {
                v[6 * k..6 * k + 6].copy_from_slice(&[1.0, -1.0, -h, 1.0, -1.0, -h]);
            }
            v[6 * nn..].iter_mut().for_each(|x| *x = 1.0);
        }),
        hs,
        hess: Box::new(move |_, s, _, v| v.iter_mut().for_each(|x| *x = 2.0 * h * s)),
    };
    (p, fstar)
}

#[test]
fn double_integrator_n1000() {
    let (p, fstar) = double_integrator(1000);
    for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
        let opts = Options {
            mu_strategy: strategy,
            ..Options::default()
        };
        let r = solve(&p, &opts).unwrap();
        eprint!("[{strategy:?}] ");
        eprintln!(
        "double integrator n={} m={}: {} f = {:.10} (f* = {:.10}) iters {} factorizations {} time {:?} (linear {:?}, eval {:?})",
        p.n, p.m, r.status, r.objective, fstar, r.stats.iterations, r.stats.factorizations,
        r.stats.total_time, r.stats.linear_solver_time, r.stats.eval_time
    );
        assert_eq!(r.status, Status::Converged);
        assert_rel(r.objective, fstar, 1e-6, "f");
        // continuous optimum is 12; the Euler discretisation is within O(h)
        assert!((fstar - 12.0).abs() < 0.1);
    }
}

/// Chained Rosenbrock with the chain constraints x_i² − x_{i+1} ... as a
/// nonconvex equality-constrained problem: min Σ (x_i − 1)² + 100 Σ (x_{i+1} − x_i²)²
/// with x_i >= −0.5 and the linear coupling Σ x_i = n. Optimum x = 1, f* = 0.
fn chained_rosenbrock(n: usize) -> Prob {
    let mut hs = Vec::new();
    for i in 0..n {
        hs.push((i, i));
        if i + 1 < n {
            hs.push((i + 1, i));
        }
    }
    Prob {
        n,
        m: 1,
        xl: vec![-0.5; n],
        xu: vec![INF; n],
        gl: vec![n as f64],
        gu: vec![n as f64],
        x0: (0..n).map(|i| if i % 2 == 0 { 0.2 } else { 1.6 }).collect(),
        f: Box::new(move |x| {
            let mut f = 0.0;
            for i in 0..n {
                f += (x[i] - 1.0).powi(2);
                if i + 1 < n {
                    f += 100.0 * (x[i + 1] - x[i] * x[i]).powi(2);
                }
            }
            f
        }),
        grad: Box::new(move |x, g| {
            for i in 0..n {
                g[i] = 2.0 * (x[i] - 1.0);
            }
            for i in 0..n - 1 {
                let t = x[i + 1] - x[i] * x[i];
                g[i] -= 400.0 * x[i] * t;
                g[i + 1] += 200.0 * t;
            }
        }),
        g: Box::new(|x, g| g[0] = x.iter().sum()),
        js: (0..n).map(|i| (0, i)).collect(),
        jac: Box::new(|_, v| v.iter_mut().for_each(|x| *x = 1.0)),
        hs,
        hess: Box::new(move |x, s, _, v| {
            let mut k = 0;
            for i in 0..n {
                let mut d = 2.0;
                if i + 1 < n {
                    d += 1200.0 * x[i] * x[i] - 400.0 * x[i + 1];
                }
                if i > 0 {
                    d += 200.0;
                }
                v[k] = s * d;
                k += 1;
                if i + 1 < n {
                    v[k] = s * (-400.0 * x[i]);
                    k += 1;
                }
            }
        }),
    }
}

#[test]
fn chained_rosenbrock_n2000() {
    let p = chained_rosenbrock(2000);
    for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
        let opts = Options {
            mu_strategy: strategy,
            ..Options::default()
        };
        let r = solve(&p, &opts).unwrap();
        eprint!("[{strategy:?}] ");
        eprintln!(
        "chained rosenbrock n=2000: {} f = {:.3e} iters {} resto {} inertia corr {} time {:?} (linear {:?})",
        r.status, r.objective, r.stats.iterations, r.stats.restoration_iterations,
        r.stats.inertia_corrections, r.stats.total_time, r.stats.linear_solver_time
    );
        assert_eq!(r.status, Status::Converged);
        assert!(r.objective.abs() < 1e-10, "f = {}", r.objective);
        assert!(r.x.iter().all(|x| (x - 1.0).abs() < 1e-6));
    }
}

/// n/2 unit disks `x_{2k}² + x_{2k+1}² <= 1` coupled by the (inactive) chain
/// rows `x_i − x_{i+1} <= 0.5`, maximising Σ x: optimum x_i = 1/√2,
/// f* = −n/√2. Started infeasible at x = 2.
fn disks(n: usize) -> Prob {
    let nd = n / 2;
    let m = nd + (n - 1);
    let mut gl = vec![-INF; m];
    let mut gu = vec![1.0; m];
    for k in nd..m {
        gl[k] = -INF;
        gu[k] = 0.5;
    }
    let mut js = Vec::new();
    for k in 0..nd {
        js.extend([(k, 2 * k), (k, 2 * k + 1)]);
    }
    for i in 0..n - 1 {
        js.extend([(nd + i, i), (nd + i, i + 1)]);
    }
    Prob {
        n,
        m,
        xl: vec![-INF; n],
        xu: vec![INF; n],
        gl,
        gu,
        x0: vec![2.0; n],
        f: Box::new(|x| -x.iter().sum::<f64>()),
        grad: Box::new(|_, g| g.iter_mut().for_each(|v| *v = -1.0)),
        g: Box::new(move |x, g| {
            for k in 0..nd {
                g[k] = x[2 * k].powi(2) + x[2 * k + 1].powi(2);
            }
            for i in 0..n - 1 {
                g[nd + i] = x[i] - x[i + 1];
            }
        }),
        js,
        jac: Box::new(move |x, v| {
            for k in 0..nd {
                v[2 * k] = 2.0 * x[2 * k];
                v[2 * k + 1] = 2.0 * x[2 * k + 1];
            }
            for i in 0..n - 1 {
                v[2 * nd + 2 * i] = 1.0;
                v[2 * nd + 2 * i + 1] = -1.0;
            }
        }),
        hs: (0..n).map(|i| (i, i)).collect(),
        hess: Box::new(move |_, _, l, v| {
            for k in 0..nd {
                v[2 * k] = 2.0 * l[k];
                v[2 * k + 1] = 2.0 * l[k];
            }
        }),
    }
}

#[test]
fn coupled_disks_n2000_infeasible_start() {
    let p = disks(2000);
    for strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
        let opts = Options {
            mu_strategy: strategy,
            ..Options::default()
        };
        let r = solve(&p, &opts).unwrap();
        eprint!("[{strategy:?}] ");
        eprintln!(
            "disks n=2000 m={}: {} f = {:.10} iters {} resto {} time {:?} (linear {:?})",
            p.m,
            r.status,
            r.objective,
            r.stats.iterations,
            r.stats.restoration_iterations,
            r.stats.total_time,
            r.stats.linear_solver_time
        );
        assert_eq!(r.status, Status::Converged);
        assert_rel(r.objective, -2000.0 / 2f64.sqrt(), 1e-6, "f");
        assert!(r.x.iter().all(|x| (x - 0.5f64.sqrt()).abs() < 1e-6));
        // multipliers of the disk rows: λ = 1/(2·(1/√2)) = 1/√2
        assert!(r.lambda[..1000]
            .iter()
            .all(|l| (l - 0.5f64.sqrt()).abs() < 1e-5));
    }
}

/// Pendulum swing-up `q'' = u − sin q` from (0, 0) to (π, 0) in T = 4 with
/// trapezoidal collocation on N intervals, min ∫ u² (trapezoidal), boundary
/// states as fixed variables: a small nonlinear trajectory optimisation of the
/// kind the gait transcriptions produce. There is no closed-form optimum, so
/// the test checks convergence, the KKT residuals, and mesh convergence of the
/// objective between N = 400 and N = 800 (trapezoidal error is O(h²)).
fn pendulum(nn: usize, t: f64) -> Prob {
    let h = t / nn as f64;
    let np = nn + 1;
    let n = 3 * np;
    let m = 2 * nn;
    let q = |k: usize| 3 * k;
    let w = |k: usize| 3 * k + 1;
    let u = |k: usize| 3 * k + 2;
    let mut xl = vec![-INF; n];
    let mut xu = vec![INF; n];
    let pi = std::f64::consts::PI;
    for (i, v) in [(q(0), 0.0), (w(0), 0.0), (q(nn), pi), (w(nn), 0.0)] {
        xl[i] = v;
        xu[i] = v;
    }
    let mut js = vec![];
    for k in 0..nn {
        js.extend([
            (2 * k, q(k + 1)),
            (2 * k, q(k)),
            (2 * k, w(k + 1)),
            (2 * k, w(k)),
        ]);
        js.extend([
            (2 * k + 1, w(k + 1)),
            (2 * k + 1, w(k)),
            (2 * k + 1, u(k + 1)),
            (2 * k + 1, u(k)),
            (2 * k + 1, q(k + 1)),
            (2 * k + 1, q(k)),
        ]);
    }
    let mut hs = vec![];
    for k in 0..np {
        hs.push((u(k), u(k)));
        hs.push((q(k), q(k)));
    }
    let x0: Vec<f64> = (0..n)
        .map(|i| {
            if i % 3 == 0 {
                pi * (i / 3) as f64 / nn as f64
            } else {
                0.0
            }
        })
        .collect();
    Prob {
        n,
        m,
        xl,
        xu,
        gl: vec![0.0; m],
        gu: vec![0.0; m],
        x0,
        f: Box::new(move |x| {
            (0..nn)
                .map(|k| 0.5 * h * (x[u(k)].powi(2) + x[u(k + 1)].powi(2)))
                .sum()
        }),
        grad: Box::new(move |x, g| {
            g.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..nn {
                g[u(k)] += h * x[u(k)];
                g[u(k + 1)] += h * x[u(k + 1)];
            }
        }),
        g: Box::new(move |x, g| {
            for k in 0..nn {
                g[2 * k] = x[q(k + 1)] - x[q(k)] - 0.5 * h * (x[w(k + 1)] + x[w(k)]);
                g[2 * k + 1] = x[w(k + 1)]
                    - x[w(k)]
                    - 0.5 * h * (x[u(k + 1)] - x[q(k + 1)].sin() + x[u(k)] - x[q(k)].sin());
            }
        }),
        js,
        jac: Box::new(move |x, v| {
            for k in 0..nn {
                let o = 10 * k;
                v[o..o + 4].copy_from_slice(&[1.0, -1.0, -0.5 * h, -0.5 * h]);
                v[o + 4..o + 10].copy_from_slice(&[
                    1.0,
                    -1.0,
                    -0.5 * h,
                    -0.5 * h,
                    0.5 * h * x[q(k + 1)].cos(),
                    0.5 * h * x[q(k)].cos(),
                ]);
            }
        }),
        hs,
        hess: Box::new(move |x, s, l, v| {
            for k in 0..np {
                let cnt = (k > 0) as usize + (k < nn) as usize;
                v[2 * k] = s * h * cnt as f64;
                let mut hq = 0.0;
                if k > 0 {
                    hq -= 0.5 * h * x[q(k)].sin() * l[2 * (k - 1) + 1];
                }
                if k < nn {
                    hq -= 0.5 * h * x[q(k)].sin() * l[2 * k + 1];
                }
                v[2 * k + 1] = hq;
            }
        }),
    }
}

#[test]
fn pendulum_swing_up_trajectory() {
    let small = pendulum(50, 4.0);
    let xt: Vec<f64> = small.x0.iter().map(|v| v + 0.3).collect();
    assert!(gaitopt_nlp::check_derivatives(&small, &xt, 1e-6).passes(1e-6));
    let mut f = Vec::new();
    for nn in [400, 800] {
        let p = pendulum(nn, 4.0);
        let r = solve(&p, &Options::default()).unwrap();
        eprintln!(
            "pendulum N={nn} n={} m={}: {} f = {:.10} iters {} factorizations {} inertia corr {} time {:?} (linear {:?})",
            p.n, p.m, r.status, r.objective, r.stats.iterations, r.stats.factorizations,
            r.stats.inertia_corrections, r.stats.total_time, r.stats.linear_solver_time
        );
        assert_eq!(r.status, Status::Converged);
        assert!(r.kkt.primal_infeasibility < 1e-9);
        assert!(r.kkt.dual_infeasibility < 1e-7);
        assert_eq!(r.x[3 * nn], std::f64::consts::PI);
        f.push(r.objective);
    }
    // O(h²) mesh convergence: the N=400 → N=800 change is small
    assert!((f[0] - f[1]).abs() < 1e-3 * f[1], "{f:?}");
}
