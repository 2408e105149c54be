//! Line-search safeguards: the proximal damping after pinned line searches
//! and the watchdog, on small problems with known optima.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use gaitopt_nlp::{solve, Options, Report};

/// min −x₁ on the curve x₂ = k·x₁² with x₂ <= h: the optimum is
/// x₁ = √(h/k), x₂ = h, f* = −√(h/k). The reduced Hessian along the curve is
/// 2k·|λ| with λ → 0 away from the bound, so Newton steps run far along the
/// tangent while θ = |x₂ − k x₁²| grows like (k α d₁)²: the line search is
/// pinned by the filter until the direction is damped.
fn parabola(k: f64, h: f64, x0: [f64; 2]) -> Prob {
    Prob {
        n: 2,
        m: 1,
        xl: vec![-INF, -INF],
        xu: vec![INF, h],
        gl: vec![0.0],
        gu: vec![0.0],
        x0: x0.to_vec(),
        f: Box::new(|x| -x[0]),
        grad: Box::new(|_, g| {
            g[0] = -1.0;
            g[1] = 0.0;
        }),
        g: Box::new(move |x, g| g[0] = x[1] - k * x[0] * x[0]),
        js: vec![(0, 0), (0, 1)],
        jac: Box::new(move |x, v| {
            v[0] = -2.0 * k * x[0];
            v[1] = 1.0;
        }),
        hs: vec![(0, 0)],
        hess: Box::new(move |_, _, l, v| v[0] = -2.0 * k * l[0]),
    }
}

fn run(name: &str, p: &Prob, opts: &Options) -> Report {
    let r = solve(p, opts).expect("valid problem");
    eprintln!(
        "{name}: status {} f = {:.10} iters {} (+{} resto) damped {} wd {}/{}",
        r.status,
        r.objective,
        r.stats.iterations,
        r.stats.restoration_iterations,
        r.stats.damped_iterations,
        r.stats.watchdog_activations,
        r.stats.watchdog_reverts,
    );
    r
}

fn opts(damping: bool, watchdog: usize) -> Options {
    Options {
        pinned_step_damping: damping,
        watchdog_shortened_iter_trigger: watchdog,
        ..Options::default()
    }
}

/// The hard instance: k = 100, h = 100 from x = (−1, 1), on the far branch
/// of the parabola: optimum x = (1, 100), f* = −1.
fn far_branch() -> Prob {
    parabola(100.0, 100.0, [-1.0, 1.0])
}

fn assert_optimum(r: &Report, name: &str) {
    assert!(r.status.is_success(), "{name}: {}", r.status);
    // bounds are relaxed by 1e-8·max(1,|b|) (Ipopt's bound_relax_factor):
    // x₂ may exceed h = 100 by 1e-6, so f by 2.5e-9 relative
    assert_rel(r.objective, -1.0, 1e-7, name);
    assert_rel(r.x[0], 1.0, 1e-7, name);
    assert_rel(r.x[1], 100.0, 1e-7, name);
}

#[test]
fn pinned_step_damping_reaches_the_optimum_of_the_far_branch() {
    let r = run("damped", &far_branch(), &opts(true, 0));
    assert_optimum(&r, "damped");
    // the mechanism is exercised: some line searches were cut 2⁸ times
    assert!(r.stats.damped_iterations > 0);
    // and it switches itself off again: the last steps are undamped Newton
    // steps (the damping decays ×0.1 per full step, so the damped count is
    // well below the total)
    assert!(r.stats.damped_iterations < r.stats.iterations);
    let plain = run("undamped", &far_branch(), &opts(false, 0));
    assert_optimum(&plain, "undamped");
    assert_eq!(plain.stats.damped_iterations, 0);
}

#[test]
fn pinned_step_damping_leaves_easy_problems_alone() {
    // From the near branch no line search is pinned: identical iterations.
    let p = parabola(100.0, 100.0, [1.0, 0.0]);
    let a = run("near-damped", &p, &opts(true, 0));
    let b = run("near-undamped", &p, &opts(false, 0));
    assert_optimum(&a, "near-damped");
    assert_eq!(a.stats.damped_iterations, 0);
    assert_eq!(a.stats.iterations, b.stats.iterations);
    assert_eq!(a.x, b.x);
}

#[test]
fn watchdog_reaches_the_optimum_and_reverts_failed_trials() {
    let r = run("watchdog", &far_branch(), &opts(false, 10));
    assert_optimum(&r, "watchdog");
    assert!(r.stats.watchdog_activations > 0);
    assert!(r.stats.watchdog_reverts <= r.stats.watchdog_activations);
    // with both safeguards on, still the same optimum
    let both = run("watchdog+damping", &far_branch(), &opts(true, 10));
    assert_optimum(&both, "watchdog+damping");
}

#[test]
fn watchdog_without_trial_steps_is_an_invalid_option() {
    let o = Options {
        watchdog_shortened_iter_trigger: 10,
        watchdog_trial_iter_max: 0,
        ..Options::default()
    };
    match solve(&far_branch(), &o) {
        Err(gaitopt_nlp::SolveError::InvalidOption { name, .. }) => {
            assert_eq!(name, "watchdog_trial_iter_max")
        }
        other => panic!("expected InvalidOption, got {other:?}"),
    }
    // with the watchdog off the trial count is irrelevant
    let o = Options {
        watchdog_shortened_iter_trigger: 0,
        watchdog_trial_iter_max: 0,
        ..Options::default()
    };
    assert!(solve(&far_branch(), &o).is_ok());
}
