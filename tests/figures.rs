//! One test per figure preset of `config/cases/`, asserting the paper's claim
//! (Srinivasan 2011, §7–§10) in numbers, plus two cross-checks:
//! the stiff-spring limit and time reversal of g(v); and that the verdicts
//! `reproduce` prints (`crates/cli/src/reproduce/claims.rs`, whose stance
//! helpers these tests share) hold, fig. 8 excepted (its hop).
//!
//! Presets are solved at 120 intervals per stance (the presets use 240) to
//! keep the suite quick; the claims are qualitative and hold at both.

use gaitopt::gait::structure::PhaseKind;
use gaitopt::gait::GaitClass;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::solution::Gait;
use gaitopt::spec::{ProblemSpec, StructureChoice};
use gaitopt_cli::reproduce::claims::{
    active, force_compression_correlation, humps, stance, verdict,
};
use std::path::Path;

fn preset(name: &str) -> ProblemSpec {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("config/cases/{name}.toml"));
    let mut spec = ProblemSpec::from_toml_file(&p).unwrap();
    spec.solver.intervals = 120;
    spec
}

fn solve(spec: &ProblemSpec) -> Solution {
    optimize(spec, &SearchOptions::default(), &|_| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_walking(g: &Gait, label: &str) {
    assert_eq!(g.gait_class, GaitClass::Walk, "{label}");
    assert!(
        g.flight_fraction < 0.01,
        "{label}: flight {}",
        g.flight_fraction
    );
    // inverted-pendulum-like: a leg of constant length vaults the body in mid-stance
    for leg in 0..2 {
        let st = stance(g, leg);
        let (t0, t1) = (st[0].0, st.last().unwrap().0);
        let mid: Vec<f64> = st
            .iter()
            .filter(|q| q.0 > t0 + 0.3 * (t1 - t0) && q.0 < t0 + 0.7 * (t1 - t0))
            .map(|q| q.2)
            .collect();
        let (lo, hi) = mid
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), l| (a.min(*l), b.max(*l)));
        assert!(
            hi - lo < 2e-3 && lo > 0.97,
            "{label}: mid-stance leg length {lo}..{hi}"
        );
    }
}

#[test]
fn fig06a_walking_hugs_the_force_velocity_bound() {
    let spec = preset("fig06a_fv_walk");
    let g = solve(&spec).gait;
    assert_walking(&g, "fig6a");
    assert!(
        active(&g, "force_velocity_linear") > 0.05,
        "{:?}",
        g.active_constraints
    );
    let (v, d) = (spec.speed, spec.stride_length());
    assert!(g.positive_work > v * v * d * d / 16.0 && g.positive_work < 3.0 * v * v * d * d / 16.0);
}

#[test]
fn fig06d_running_rides_a_force_bound_through_stance() {
    let g = solve(&preset("fig06d_fv_run")).gait;
    assert!(g.flight_fraction > 0.3, "flight {}", g.flight_fraction);
    assert!(
        active(&g, "any_force_bound") > 0.9,
        "{:?}",
        g.active_constraints
    );
    assert!(
        active(&g, "force_velocity_linear") > 0.2,
        "{:?}",
        g.active_constraints
    );
    // the F–V bound is lower while the leg pushes: force asymmetric about mid-stance
    assert!(
        g.time_reversal_asymmetry > 0.05,
        "{}",
        g.time_reversal_asymmetry
    );
}

#[test]
fn fig07_generalized_and_minetti_alexander_costs_walk_like_fig4a() {
    for name in [
        "fig07a_minetti_alexander",
        "fig07c_g_v2",
        "fig07e_g_v_minus_half",
    ] {
        let g = solve(&preset(name)).gait;
        assert_walking(&g, name);
        assert!(
            g.double_support_fraction < 0.03,
            "{name}: {}",
            g.double_support_fraction
        );
    }
}

#[test]
fn fig08_force_squared_cost_runs_with_flight() {
    // every start to its end: the best run is compared below
    let sol = optimize(
        &preset("fig08_force_squared_run"),
        &SearchOptions {
            keep_dominated_starts: true,
            ..SearchOptions::default()
        },
        &|_| {},
    )
    .expect("converges");
    let g = &sol.gait;
    assert!(g.flight_fraction > 0.1, "flight {}", g.flight_fraction);
    // Beyond the paper, which shows the alternating run: under ∫F² two legs
    // that share the load pay half of one leg's F², so the cheapest gait is a
    // two-legged hop (found through `f s1 d s2` with both single stances at
    // ε_t), measured 5 % below the best run at 240 intervals (test at 120).
    assert_eq!(g.gait_class, GaitClass::Hop, "phases {:?}", g.phases);
    let run = sol
        .structures_tried
        .iter()
        .find(|s| s.structure == "s1 f s2 f")
        .and_then(|s| s.best_cost)
        .expect("the run converged");
    assert!(run > 1.02 * g.cost, "run {run} vs hop {}", g.cost);
    let eps_t = active(g, "min_stance_time");
    assert_eq!(eps_t, 1.0, "both single stances at ε_t");
}

#[test]
fn fig09a_force_rate_bound_makes_double_support_optimal() {
    let spec = preset("fig09a_force_rate");
    let g = solve(&spec).gait;
    assert!(
        g.double_support_fraction > 0.05,
        "ds {}",
        g.double_support_fraction
    );
    assert!(
        g.peak_leg_force < 0.99 * spec.constraints.max_leg_force,
        "peak {}",
        g.peak_leg_force
    );
    assert!(active(&g, "force_rate_max") > 0.2);
    // and the bound holds on the samples: |ΔF/Δt| ≤ r
    for leg in 0..2 {
        let st = stance(&g, leg);
        for w in st.windows(2) {
            if w[1].0 > w[0].0 + 1e-9 {
                let r = (w[1].1 - w[0].1).abs() / (w[1].0 - w[0].0);
                assert!(r <= 4.0 * (1.0 + 1e-4), "rate {r}");
            }
        }
        assert!(st[0].1.abs() < 1e-9 && st.last().unwrap().1.abs() < 1e-9);
    }
}

#[test]
fn fig09e_second_derivative_bound_gives_smooth_double_humped_force() {
    let spec = preset("fig09e_force_second_derivative");
    let g = solve(&spec).gait;
    assert!(
        g.double_support_fraction > 0.05,
        "ds {}",
        g.double_support_fraction
    );
    assert!(g.peak_leg_force < 0.99 * spec.constraints.max_leg_force);
    for leg in 0..2 {
        assert!(
            humps(&stance(&g, leg), 0.05) >= 2,
            "leg {leg} not double-humped"
        );
    }
}

#[test]
fn fig10_rate_limited_running_has_a_unimodal_spring_like_force() {
    for name in [
        "fig10a_force_rate_run",
        "fig10d_force_second_derivative_run",
    ] {
        let g = solve(&preset(name)).gait;
        assert!(
            g.flight_fraction > 0.01,
            "{name}: flight {}",
            g.flight_fraction
        );
        for leg in 0..2 {
            let st = stance(&g, leg);
            assert_eq!(humps(&st, 0.05), 1, "{name}: leg {leg} force not unimodal");
            let r = force_compression_correlation(&st);
            assert!(r > 0.9, "{name}: force vs compression correlation {r}");
        }
        if name.starts_with("fig10a") {
            assert!(
                active(&g, "force_rate_max") > 0.8,
                "{:?}",
                g.active_constraints
            );
        }
    }
}

#[test]
fn fig11_kneed_force_squared_walks_on_straight_legs() {
    let g = solve(&preset("fig11_kneed_walk")).gait;
    // found through the running template: a flight of zero length is no phase
    assert_eq!(
        g.gait_class,
        GaitClass::Walk,
        "{} {:?}",
        g.structure,
        g.phases
    );
    assert!(g.flight_fraction < 0.01 && g.double_support_fraction < 0.02);
    for leg in 0..2 {
        let st = stance(&g, leg);
        let straight = st.iter().filter(|q| q.2 > 0.99).count() as f64 / st.len() as f64;
        assert!(
            straight > 0.6,
            "leg {leg}: straight for {straight} of stance"
        );
    }
    assert!(!g.samples.knee_moment_1.is_empty());
}

#[test]
fn fig12_kneed_force_squared_runs_with_flight() {
    let g = solve(&preset("fig12_kneed_run")).gait;
    assert_eq!(g.gait_class, GaitClass::Run);
    assert!(g.flight_fraction > 0.1, "flight {}", g.flight_fraction);
}

#[test]
fn fig13_knee_force_velocity_bound() {
    let g = solve(&preset("fig13a_kneed_fv_walk")).gait;
    assert!(g.flight_fraction < 0.01);
    assert!(
        active(&g, "force_velocity_linear") < 0.05,
        "{:?}",
        g.active_constraints
    );
    let g = solve(&preset("fig13g_kneed_fv_run")).gait;
    assert!(g.flight_fraction > 0.1);
    assert!(
        active(&g, "force_velocity_linear") > 0.2,
        "{:?}",
        g.active_constraints
    );
    assert!(
        g.time_reversal_asymmetry > 0.1,
        "{}",
        g.time_reversal_asymmetry
    );
}

#[test]
fn fig14_springy_running_is_work_free_and_fig16_fig17_respond_to_the_force_cost() {
    let spec = preset("fig14_springy_work_free");
    let s14 = solve(&spec);
    // the springless telescoping biped at the same V and D (fig. 4d-like running)
    let mut springless = ProblemSpec::new(spec.speed, spec.stride_length());
    springless.solver.intervals = 120;
    springless.structure = StructureChoice::Fixed("s1 f s2 f".parse().unwrap());
    let w_springless = solve(&springless).gait.positive_work;
    assert!(
        s14.gait.positive_work < 0.01 * w_springless,
        "muscle W+ {} vs springless {w_springless}",
        s14.gait.positive_work
    );
    assert!(s14.gait.work_free && s14.gait.flight_fraction > 0.1);
    let s16 = solve(&preset("fig16_springy_mixed_09"));
    assert!(s16.gait.positive_work < 0.01 * w_springless);
    assert!(s16.gait.symmetric, "{}", s16.gait.symmetry_error);
    let s17 = solve(&preset("fig17_springy_mixed_075"));
    let (m16, m17) = (
        s16.gait.positive_work + s16.gait.negative_work,
        s17.gait.positive_work + s17.gait.negative_work,
    );
    assert!(m17 > 10.0 * m16, "muscle work {m17} vs {m16}");
    assert!(!s17.gait.work_free);
}

#[test]
fn fig15_springy_walking_is_work_free_with_a_double_humped_linear_spring_force() {
    let g = solve(&preset("fig15_springy_walk")).gait;
    assert!(
        g.work_free,
        "muscle {} vs leg {}",
        g.positive_work, g.leg_positive_work
    );
    assert!(g.flight_fraction < 0.01 && g.symmetric);
    for leg in 0..2 {
        let st = stance(&g, leg);
        assert!(humps(&st, 0.05) >= 2, "leg {leg} not double-humped");
        let r = force_compression_correlation(&st);
        assert!(r > 0.95, "force vs compression correlation {r}");
    }
}

#[test]
fn fig18_stiff_spring_approaches_the_springless_biped() {
    let spec = preset("fig18_springy_stiff");
    let stiff = solve(&spec).gait;
    let mut springless = spec.clone();
    springless.model = Default::default();
    let rigid = solve(&springless).gait;
    let rel = (stiff.positive_work - rigid.positive_work).abs() / rigid.positive_work;
    assert!(
        rel < 0.15,
        "k = 500: W+ {} vs springless {}",
        stiff.positive_work,
        rigid.positive_work
    );
    assert!(stiff.flight_fraction < 0.01);
}

#[test]
fn fig19_springy_kneed_is_nearly_muscle_work_free() {
    let g = solve(&preset("fig19_springy_kneed_ma")).gait;
    assert!(
        g.positive_work < 0.05 * g.leg_positive_work,
        "muscle {} vs leg {}",
        g.positive_work,
        g.leg_positive_work
    );
    for leg in 0..2 {
        let r = force_compression_correlation(&stance(&g, leg));
        assert!(r > 0.8, "force vs compression correlation {r}");
    }
}

#[test]
fn time_reversal_maps_the_optimum_for_g_of_v_onto_g_of_minus_v() {
    let mut costs = vec![];
    for g in ["(v-0.5)^2", "(v+0.5)^2"] {
        let mut spec = ProblemSpec::new(0.39, 1.38);
        spec.solver.intervals = 120;
        spec.cost.expr = "generalized".parse().unwrap();
        spec.cost.g = g.parse().unwrap();
        let sol = solve(&spec);
        costs.push((sol.gait.cost, sol.gait));
    }
    let (a, b) = (&costs[0], &costs[1]);
    assert!((a.0 - b.0).abs() < 0.01 * a.0, "C_g: {} vs {}", a.0, b.0);
    // time reversal swaps push-off and heel-strike: peak force of the first
    // tenth of stance under g(v) matches the last tenth under g(−v)
    let edge = |g: &Gait, late: bool| {
        let st = stance(g, 0);
        let (t0, t1) = (st[0].0, st.last().unwrap().0);
        st.iter()
            .filter(|q| {
                let s = (q.0 - t0) / (t1 - t0);
                if late {
                    s > 0.9
                } else {
                    s < 0.1
                }
            })
            .map(|q| q.1)
            .fold(0.0, f64::max)
    };
    assert!((edge(&a.1, false) - edge(&b.1, true)).abs() < 0.05 * edge(&a.1, false));
    assert_ne!(a.1.phases[0].kind, PhaseKind::Flight);
}

/// The verdict `reproduce` gives each preset (summary.md, the gallery's
/// line) at these tests' resolution: every claim holds, except fig. 8's
/// class, where the optimum is the two-legged hop that
/// `fig08_force_squared_cost_runs_with_flight` asserts (beyond the paper),
/// so its verdict must say the claim differs, and only there.
#[test]
fn every_preset_verdict_holds_but_fig8s_run() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            (p.extension()? == "toml").then_some(stem)
        })
        .collect();
    names.sort();
    assert_eq!(names.len(), 24, "23 figure presets and §11's swing case");
    for name in &names {
        let spec = preset(name);
        let sol = solve(&spec);
        let v =
            verdict(name, &spec, &sol.gait).unwrap_or_else(|| panic!("{name}: no claim checks"));
        if name == "fig08_force_squared_run" {
            let failed: Vec<&str> = v
                .checks
                .iter()
                .filter(|c| !c.holds)
                .map(|c| c.claim.as_str())
                .collect();
            assert_eq!(
                failed,
                ["gait class run or pendular_run"],
                "{name}: {}",
                v.line()
            );
            assert!(
                v.line()
                    .starts_with("claim differs: gait class run or pendular_run (measured: hop"),
                "{}",
                v.line()
            );
        } else {
            assert!(v.holds, "{name}: {}", v.line());
        }
    }
}

/// §11: at fig. 4a's V and D a swing cost of realistic size (bang-coast-bang,
/// m_f = 0.05) leaves the gait a walk and its stance nearly the massless
/// optimum: the stance's cost within 3 % of fig. 4a's (the swing lengthens
/// the swing time a little, shortening double support), the swing cost
/// about m_f (u² + V²) (b1 + b2) per stride with u ≈ V at duty factor ½.
#[test]
fn sec11_a_swing_cost_keeps_fig4as_walk_and_its_stance() {
    let with = solve(&preset("sec11_swing_walk"));
    let without = solve(&preset("fig04a_walk"));
    assert_walking(&with.gait, "sec11");
    let sw = with.gait.swing.as_ref().expect("a swing cost");
    let massless = without.gait.metabolic_cost;
    assert!(
        (sw.stance_cost - massless).abs() < 0.03 * massless,
        "stance {} vs massless {massless}",
        sw.stance_cost
    );
    let v = 0.39;
    let rough = 2.0 * 0.05 * (v * v + v * v);
    assert!(
        (sw.swing_cost - rough).abs() < 0.05 * rough,
        "swing {} vs {rough}",
        sw.swing_cost
    );
    assert!(with.gait.double_support_fraction <= without.gait.double_support_fraction + 1e-3);
}
