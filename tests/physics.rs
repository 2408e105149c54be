//! The paper's claims for the springless telescoping biped under the work
//! cost (§7, figs 4a–f, Appendix C), asserted in numbers.

use gaitopt::gait::structure::{PhaseKind, Structure};
use gaitopt::gait::GaitClass;
use gaitopt::search::{optimize, SearchOptions, Solution};
use gaitopt::solution::Gait;
use gaitopt::spec::{ProblemSpec, StructureChoice};

fn solve(spec: &ProblemSpec) -> Solution {
    optimize(spec, &SearchOptions::default(), &|_| {}).expect("a converged gait")
}

/// Leg-`leg` samples (t, F, l) during its single-stance phase(s).
fn single_stance(g: &Gait, leg: usize) -> Vec<(f64, f64, f64)> {
    let kind = if leg == 0 {
        PhaseKind::Stance1
    } else {
        PhaseKind::Stance2
    };
    let ph = g
        .phases
        .iter()
        .find(|p| p.kind == kind)
        .expect("single stance");
    let s = &g.samples;
    (0..s.t.len())
        .filter(|&i| s.t[i] >= ph.start && s.t[i] <= ph.start + ph.duration)
        .map(|i| {
            let (f, l) = if leg == 0 {
                (s.leg_force_1[i], s.leg_length_1[i])
            } else {
                (s.leg_force_2[i], s.leg_length_2[i])
            };
            ((s.t[i] - ph.start) / ph.duration, f, l)
        })
        .filter(|q| q.2 > 0.0)
        .collect()
}

#[test]
fn fig4a_is_inverted_pendulum_walking_with_push_off_and_heel_strike_at_fmax() {
    let mut spec = ProblemSpec::default_case(); // V = 0.39, D = 1.36, F_max = 3
    spec.solver.intervals = 240;
    let sol = solve(&spec);
    let g = &sol.gait;
    assert_eq!(g.gait_class, GaitClass::Walk, "{:?}", g.phases);
    let (v, d) = (spec.speed, spec.stride_length());
    assert!(g.flight_fraction < 0.01, "flight {}", g.flight_fraction);
    assert!(
        g.double_support_fraction < 0.02,
        "double support {}",
        g.double_support_fraction
    );
    // Circular arcs: the leg keeps one length through mid-stance. With a finite
    // F_max the heel-strike's negative work W⁻/2 is done by compressing the leg
    // at F ≤ F_max, so it shortens by at least W⁻/(2 F_max) (≈ 0.0068 here)
    // before the arc; re-extending it in mid-stance would cost extra positive
    // work. The arc radius therefore sits just below l_max − W⁻/(2 F_max)
    // (it tends to l_max as F_max → ∞, the impulsive limit).
    let compression = g.negative_work / (2.0 * spec.constraints.max_leg_force);
    for leg in 0..2 {
        let st = single_stance(g, leg);
        let mid: Vec<_> = st.iter().filter(|q| q.0 > 0.2 && q.0 < 0.8).collect();
        assert!(mid.len() > 100);
        let lmin = mid.iter().map(|q| q.2).fold(f64::INFINITY, f64::min);
        let lmax = mid.iter().map(|q| q.2).fold(0.0, f64::max);
        assert!(
            lmax - lmin < 5e-4,
            "leg {leg}: mid-stance length varies {lmin}..{lmax}"
        );
        assert!(
            lmin >= spec.constraints.max_leg_length - 1.1 * compression
                && lmax <= spec.constraints.max_leg_length,
            "leg {leg}: mid-stance length {lmin}..{lmax}, compression bound {compression}"
        );
        assert!(lmin > 0.99);
    }
    // push-off (end of a leg's stance) and heel-strike (start) reach F_max
    let s = &g.samples;
    let fmax = spec.constraints.max_leg_force;
    let mut peaks = vec![];
    for (leg, f) in [&s.leg_force_1, &s.leg_force_2].into_iter().enumerate() {
        let kind = if leg == 0 {
            PhaseKind::Stance1
        } else {
            PhaseKind::Stance2
        };
        let ph = g.phases.iter().find(|p| p.kind == kind).unwrap();
        let mid = ph.start + 0.5 * ph.duration;
        let t = &s.t;
        // heel-strike: just before/at the single stance start (incl. preceding double support)
        let early = (0..t.len())
            .filter(|&i| {
                (t[i] - ph.start).abs() < 0.15 * ph.duration || {
                    let wrap = t[i] - ph.start + sol.period;
                    wrap.abs() < 0.15 * ph.duration
                }
            })
            .map(|i| f[i])
            .fold(0.0, f64::max);
        let late = (0..t.len())
            .filter(|&i| t[i] > mid && (t[i] - (ph.start + ph.duration)).abs() < 0.15 * ph.duration)
            .map(|i| f[i])
            .fold(0.0, f64::max);
        peaks.push((early, late));
    }
    for (early, late) in &peaks {
        assert!(*early >= 0.99 * fmax, "heel-strike peak {early}");
        assert!(*late >= 0.99 * fmax, "push-off peak {late}");
    }
    // Appendix C: finite forces cost more than the impulsive limit, not wildly more
    let impulsive = v * v * d * d / 16.0;
    assert!(
        g.positive_work > impulsive && g.positive_work < 3.0 * impulsive,
        "W+ {} vs impulsive {impulsive}",
        g.positive_work
    );
    // positive work equals negative work over a level stride without springs
    assert!((g.positive_work - g.negative_work).abs() < 1e-6 * g.positive_work);
}

#[test]
fn fig4d_is_symmetric_running_at_fmax_within_20_percent_of_impulsive() {
    let mut spec = ProblemSpec::new(1.2, 2.8);
    spec.solver.intervals = 240;
    let sol = solve(&spec);
    let g = &sol.gait;
    assert_eq!(g.gait_class, GaitClass::Run, "{:?}", g.phases);
    assert_eq!(g.structure, "s1 f s2 f");
    assert!(g.flight_fraction > 0.3, "flight {}", g.flight_fraction);
    assert!(g.symmetric, "asymmetry {}", g.symmetry_error);
    let s = &g.samples;
    let fmax = spec.constraints.max_leg_force;
    for (i, ph) in g.phases.iter().enumerate() {
        let f = match ph.kind {
            PhaseKind::Stance1 => &s.leg_force_1,
            PhaseKind::Stance2 => &s.leg_force_2,
            _ => continue,
        };
        // every stance node of this phase
        let nodes: Vec<f64> = (0..s.t.len())
            .filter(|&k| {
                s.t[k] >= ph.start - 1e-12 && s.t[k] <= ph.start + ph.duration + 1e-12 && f[k] > 0.0
            })
            .map(|k| f[k])
            .collect();
        assert!(nodes.len() > 200, "phase {i} nodes {}", nodes.len());
        for fk in nodes {
            assert!(
                fk >= 0.99 * fmax && fk <= fmax + 1e-9,
                "phase {i} force {fk}"
            );
        }
    }
    let (v, d) = (spec.speed, spec.stride_length());
    let impulsive = d * d / (16.0 * v * v);
    assert!(
        g.positive_work > impulsive && g.positive_work < 1.2 * impulsive,
        "W+ {} vs impulsive running {impulsive}",
        g.positive_work
    );
}

#[test]
fn auto_walks_at_low_speed_and_runs_at_high_speed_on_the_human_stride_curve() {
    for (v, runs) in [(0.4, false), (1.1, true)] {
        let mut spec = ProblemSpec::new(v, 2.5 * f64::powf(v, 0.6));
        spec.structure = StructureChoice::Auto;
        let sol = solve(&spec);
        let g = &sol.gait;
        assert_eq!(sol.structures_tried.len(), 3);
        if runs {
            assert_eq!(g.structure, "s1 f s2 f", "V = {v}");
            assert!(
                g.flight_fraction > 0.1,
                "V = {v}: flight {}",
                g.flight_fraction
            );
        } else {
            assert!(
                g.flight_fraction < 0.01,
                "V = {v}: flight {}",
                g.flight_fraction
            );
            assert_ne!(g.structure, "s1 f s2 f", "V = {v}");
        }
        // the winner is the cheapest of the structures tried whose
        // resimulation reproduces its work (an unresolved optimum can be
        // cheaper only by the quadrature's artefact)
        assert!(sol.resimulation.resolved, "V = {v}");
        let best = sol
            .structures_tried
            .iter()
            .filter(|s| s.resolved == Some(true))
            .filter_map(|s| s.best_cost)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(best, g.cost);
    }
}

#[test]
fn grid_refinement_converges_and_resimulation_agrees() {
    let mut w = vec![];
    for n in [120, 240, 480] {
        let mut spec = ProblemSpec::default_case();
        spec.structure = StructureChoice::Fixed(Structure::walking());
        spec.solver.intervals = n;
        spec.solver.starts = 1;
        let sol = solve(&spec);
        if n == 240 {
            let r = sol.resimulation;
            let rel = (r.positive_work - sol.gait.positive_work).abs() / sol.gait.positive_work;
            assert!(
                rel < 0.01,
                "resimulated W+ {} vs {}",
                r.positive_work,
                sol.gait.positive_work
            );
            assert!(r.max_defect < 1e-3, "defect {}", r.max_defect);
        }
        w.push(sol.gait.positive_work);
    }
    let change = (w[2] - w[1]).abs() / w[2];
    assert!(change < 0.005, "W+ over 120/240/480 intervals: {w:?}");
}

#[test]
fn carrying_body_weight_needs_fmax_above_one_half_so_fmax_04_is_infeasible() {
    let mut spec = ProblemSpec::default_case();
    spec.constraints.max_leg_force = 0.4;
    spec.solver.intervals = 40;
    let r = optimize(&spec, &SearchOptions::default(), &|_| {});
    match r {
        Err(e) => assert_eq!(e.status(), "infeasible", "{e}"),
        Ok(s) => panic!("a 'gait' with F_max = 0.4: cost {}", s.gait.cost),
    }
}

#[test]
fn presets_parse_validate_and_carry_the_papers_claim() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cases");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let spec = ProblemSpec::from_toml_file(&p).unwrap();
            spec.validate().unwrap();
            let meta = spec.meta.expect("preset has [meta]");
            assert!(
                !meta.claim.is_empty() && !meta.figure.is_empty(),
                "{}",
                p.display()
            );
            n += 1;
        }
    }
    assert!(n >= 3);
}

#[test]
fn fig5_pendular_running_has_flight_and_long_stance() {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/cases/fig05_pendular_run.toml");
    let mut spec = ProblemSpec::from_toml_file(&p).unwrap();
    spec.solver.intervals = 120;
    spec.solver.starts = 3;
    // every start to its end: the walking starts are compared below
    let sol = optimize(
        &spec,
        &SearchOptions {
            keep_dominated_starts: true,
            ..SearchOptions::default()
        },
        &|_| {},
    )
    .expect("converges");
    let g = &sol.gait;
    // pendular running: a flight phase, but stance longer than impulsive
    // running's (most of the step is spent vaulting over the leg)
    assert!(g.flight_fraction > 0.05, "flight {}", g.flight_fraction);
    let stance = g
        .phases
        .iter()
        .filter(|p| p.kind == PhaseKind::Stance1)
        .map(|p| p.duration)
        .sum::<f64>();
    assert!(
        stance > 0.25 * sol.period,
        "stance {stance} of T {}",
        sol.period
    );
    // the caption's "non-impulsive analogue of pendular running": a vault
    // on a straight leg between flights, classed so (Srinivasan & Ruina 2006)
    assert_eq!(g.gait_class, gaitopt::gait::GaitClass::PendularRun);
    // cheaper than the walking structure at this speed
    let walk = sol
        .structures_tried
        .iter()
        .find(|s| s.structure == "s1 d s2 d")
        .unwrap();
    assert!(walk.best_cost.unwrap() > g.cost);
}

#[test]
fn pruning_dominated_starts_changes_no_winner() {
    // fig. 4a and fig. 8 (whose run and walk starts are dominated by the hop)
    for (v, d, cost) in [(0.39, 1.36, "work"), (2.0, 3.78, "force-power")] {
        let mut spec = ProblemSpec::new(v, d);
        spec.cost.expr = cost.parse().unwrap();
        spec.solver.intervals = 60;
        let pruned = solve(&spec);
        let full = optimize(
            &spec,
            &SearchOptions {
                keep_dominated_starts: true,
                ..SearchOptions::default()
            },
            &|_| {},
        )
        .expect("converges");
        assert_eq!(pruned.gait.structure, full.gait.structure, "V = {v}");
        let rel = (pruned.gait.objective - full.gait.objective).abs() / full.gait.objective;
        assert!(rel < 1e-6, "V = {v}: objective differs by {rel}");
        assert!(full
            .starts
            .iter()
            .all(|s| s.status != gaitopt::nlp::Status::Pruned));
        // every pruned start was worse than the winner when it stopped
        for s in pruned
            .starts
            .iter()
            .filter(|s| s.status == gaitopt::nlp::Status::Pruned)
        {
            assert!(s.objective > pruned.gait.objective, "{s:?}");
        }
    }
}
