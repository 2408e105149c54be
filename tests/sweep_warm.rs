//! Continuation against cold starts: on a small map both
//! reach the same winners and costs; a warm start that fails falls back to
//! the structure's cold starts, and the row says so; the secant predictor
//! reaches the plain warm start's optima; a structure far above the
//! point's best skips a triggered net and keeps its warm row; a branch the
//! path left behind is reached again from across the serpentine.

mod common;

use gaitopt::gait::structure::Structure;
use gaitopt::search::SearchOptions;
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::grid::{parse_flag, Grid};
use gaitopt_sweep::journal::{self, Record};
use gaitopt_sweep::order::Shard;
use gaitopt_sweep::point::{
    solve_point, solve_point_across, solve_point_at, solve_point_warm, Continuation, Neighbour,
};
use gaitopt_sweep::{self as sweep, Plan};

/// The paper's smoothed work cost (ε = 0.01): the continuation machinery
/// is compared on the problem whose optima are resolved at these coarse
/// interval counts (see `tests/sweep_boundary.rs`'s `base`).
fn base(intervals: usize, starts: usize) -> ProblemSpec {
    let mut s = ProblemSpec::new(1.0, 1.0);
    s.solver.intervals = intervals;
    s.solver.starts = starts;
    s.cost.smoothing = 0.01;
    s
}

fn run(plan: &Plan, dir: &std::path::Path) -> Vec<Record> {
    sweep::run(
        plan,
        dir,
        false,
        &SearchOptions::default(),
        &|_, _| {},
        &|_| {},
    )
    .unwrap();
    let mut r = journal::read(&dir.join(journal::JOURNAL)).unwrap();
    r.sort_by_key(|r| r.linear);
    let _ = std::fs::remove_dir_all(dir);
    r
}

/// Whether a point's winner is resolved.
fn resolved(r: &Record) -> bool {
    let w = r.rows.iter().find(|w| w.winner).expect("a winner");
    w.resolved.unwrap_or(true)
}

/// A point's winner: its class, the cost it won by (its ranked cost: the
/// cost, plus the work's resimulation error where it is unresolved, as at
/// V = 0.3 here) and whether it came from a warm start.
fn winner(r: &Record) -> (String, f64, bool) {
    let w = r.rows.iter().find(|w| w.winner).expect("a winner");
    let ranked = w.ranked_cost.or(w.cost).unwrap();
    (w.gait_class.clone().unwrap(), ranked, w.warm)
}

/// The regression map of the long-way net
/// ([`gaitopt_sweep::point::WARM_NET_ITERATIONS`]):
/// without it, `s1 d s2 d` at V = 0.5, D = 0.8 followed its neighbour's
/// branch (33 iterations) to a walk 0.28 % above the cold starts' optimum,
/// and that walk won the point.
#[test]
fn continuation_and_cold_agree_on_a_small_map() {
    // 5 × 3 springless telescoping C_w map, walking up to V = 0.9 and
    // running at 1.1 (tests/sweep_boundary.rs has a coarser 4 × 3 map);
    // one block, so 14 of the 15 points can start warm and one (step 10)
    // gets the periodic net.
    let grid = Grid {
        axes: vec![
            parse_flag("speed=0.3:1.1:5").unwrap(),
            parse_flag("stride_length=0.8:1.2:3").unwrap(),
        ],
    };
    let mut plan = Plan {
        base: base(30, 3),
        grid,
        structures: Vec::new(),
        shard: Shard::WHOLE,
        continuation: Continuation {
            enabled: true,
            block: 15,
            net_every: 10,
            ..Continuation::default()
        },
    };
    plan.structures = plan.base.structures();
    let cont = run(&plan, &common::scratch("sweep-warm-cont"));
    plan.continuation = Continuation::COLD;
    let cold = run(&plan, &common::scratch("sweep-warm-cold"));
    assert_eq!(cont.len(), 15);
    let mut warm_winners = 0;
    for (w, c) in cont.iter().zip(&cold) {
        let ((kw, cw, is_warm), (kc, cc, _)) = (winner(w), winner(c));
        warm_winners += is_warm as usize;
        assert_eq!(kw, kc, "{:?}: class", w.values);
        // V = 0.3 is unresolved at 30 intervals (every structure's work
        // hides between quadrature points): there the ranked cost mixes
        // the cost with its resimulation error, no one NLP's optimum, and
        // the class is what both runs must agree on
        if !(resolved(w) && resolved(c)) {
            assert_eq!(w.values[0], 0.3, "{:?}: unresolved off V = 0.3", w.values);
            continue;
        }
        // both runs solve the same NLPs to tol 1e-8, and continuation must
        // reach at least the cold starts' optimum: 0.1 % is the search's
        // own same-optimum window (SAME_OPTIMUM_TOLERANCE), far above
        // solver round-off (~1e-6). It may find a lower one where near-tied
        // walks cross (at V = 0.5, D = 1.0).
        let rel = (cw - cc) / cc;
        assert!(
            rel <= 1e-3,
            "{:?}: {cw} (continuation) vs {cc} (cold)",
            w.values
        );
    }
    // the continuation is real: most winners come from warm starts
    assert!(warm_winners >= 10, "{warm_winners} of 15 winners warm");
}

#[test]
fn a_failed_warm_start_falls_back_to_the_structures_cold_starts() {
    let mut spec = base(20, 2);
    spec.speed = 0.4;
    spec.stride = gaitopt::spec::Stride::Fixed(1.0);
    let structures = spec.structures();
    let opts = SearchOptions::default();
    let cold = solve_point(&spec, &structures, &opts);
    assert!(
        cold.rows.iter().all(|r| r.cost.is_some()),
        "{:?}",
        cold.rows
    );
    let cont = Continuation::default();
    // (a) a seed the solver cannot start from (non-finite point) and
    // (b) one that cannot be resampled (its vector does not fit its layout);
    // at a plain step (1) and at a net step (net_every)
    let mut nan = cold.neighbour.clone();
    let mut short = cold.neighbour.clone();
    for s in nan.structures.iter_mut().flatten() {
        s.seed.x.iter_mut().for_each(|v| *v = f64::NAN);
        s.seed.multipliers = None;
    }
    for s in short.structures.iter_mut().flatten() {
        s.seed.x.pop();
    }
    for (what, nb) in [("non-finite", &nan), ("wrong length", &short)] {
        for step in [1, cont.net_every] {
            let r = solve_point_warm(&spec, &structures, Some(nb), step, &cont, &opts);
            for (row, want) in r.rows.iter().zip(&cold.rows) {
                let ctx = format!("{what}, step {step}, {}", row.structure);
                assert!(
                    row.status == "converged" || row.status == "acceptable",
                    "{ctx}: {row:?}"
                );
                assert!(!row.warm, "{ctx}: the winning start is cold");
                // the same cold starts as the cold point: the same optimum
                // (to the solver's tolerance, far inside 1e-6)
                let (a, b) = (row.cost.unwrap(), want.cost.unwrap());
                assert!((a - b).abs() <= 1e-6 * b, "{ctx}: {a} vs {b}");
                // reported: at a plain step the warm start ran alone and
                // failed; at a net step the cold starts ran beside it anyway
                if step == 1 {
                    let m = row.message.as_deref().unwrap_or("");
                    assert!(
                        m.contains("warm start failed") && m.contains("solved from cold starts"),
                        "{ctx}: message {m:?}"
                    );
                }
            }
            // the next point continues from this point's cold optimum
            assert!(r.neighbour.structures.iter().all(|s| s.is_some()));
        }
    }
}

/// Walk a 1-D speed sweep at fixed D as one continuation block, with or
/// without the secant predictor: per point (cost, warm iterations,
/// predicted) of the one structure.
fn speed_chain(speeds: &[f64], predictor: bool) -> Vec<(f64, u64, bool, bool)> {
    let structures = vec![Structure::walking()];
    let cont = Continuation {
        enabled: true,
        block: speeds.len(),
        // no periodic net after the first point: the warm starts alone
        net_every: speeds.len(),
        predictor,
    };
    let opts = SearchOptions::default();
    let mut prev: Option<Neighbour> = None;
    let mut out = Vec::new();
    for (step, &v) in speeds.iter().enumerate() {
        let mut spec = base(20, 3);
        spec.speed = v;
        spec.stride = gaitopt::spec::Stride::Fixed(0.8);
        let r = solve_point_at(&spec, &[v], &structures, prev.as_ref(), step, &cont, &opts);
        let row = &r.rows[0];
        assert!(row.cost.is_some(), "V = {v}: {row:?}");
        out.push((
            row.cost.unwrap(),
            row.warm_iterations.unwrap_or(0),
            row.predicted,
            r.best.as_ref().is_some_and(|b| b.gait.symmetric),
        ));
        prev = Some(r.neighbour);
    }
    out
}

#[test]
fn the_secant_predictor_reaches_the_plain_warm_starts_optima() {
    // walking (s1 d s2 d) at D = 0.8 from V = 0.30 to 0.55 in steps of
    // 0.05: one walking optimum per speed, so the predictor and the plain
    // neighbour seed must converge to the same point (to the solver's
    // tolerance 1e-8; 1e-6 relative leaves room for round-off)
    let speeds: Vec<f64> = (0..6).map(|i| 0.30 + 0.05 * i as f64).collect();
    let plain = speed_chain(&speeds, false);
    let pred = speed_chain(&speeds, true);
    for (i, (p, q)) in plain.iter().zip(&pred).enumerate() {
        let rel = (p.0 - q.0).abs() / p.0;
        assert!(
            rel <= 1e-6,
            "V = {}: {} vs {} ({rel:e})",
            speeds[i],
            p.0,
            q.0
        );
        assert!(!p.2, "no predictor when it is off");
    }
    // the first point is cold and the second has one neighbour only; from
    // the third on every step continues the last one: the predictor runs
    // unless the last two optima differ in left–right symmetry (a secant
    // across the symmetric and the asymmetric branch; Net::Asymmetric)
    assert!(!pred[0].2 && !pred[1].2, "{pred:?}");
    for i in 2..pred.len() {
        let same_branch = pred[i - 1].3 == pred[i - 2].3;
        assert_eq!(pred[i].2, same_branch, "step {i}: {pred:?}");
    }
    assert!(pred.iter().filter(|p| p.2).count() >= 2, "{pred:?}");
    // not asserted: fewer iterations. Measured (before the asymmetric net
    // changed this chain): 72 warm
    // iterations from the predictor against 60 from the neighbour on this
    // chain, though 7 % fewer on the bench-sweep map (README, Sweeps)
}

#[test]
fn triggered_nets_skip_structures_dominated_at_the_point() {
    // V = 0.45, D = 3.0: running wins; the walking structure s1 d s2 d is
    // ~25 % above it (README, Sweeps), far beyond the 5 % margin
    let mut spec = base(20, 2);
    spec.speed = 0.45;
    spec.stride = gaitopt::spec::Stride::Fixed(3.0);
    let structures = spec.structures();
    let opts = SearchOptions::default();
    let cold = solve_point(&spec, &structures, &opts);
    // a neighbour at this very point whose classes are relabelled: every
    // structure's warm optimum then "changes class" (a class-jump trigger)
    let mut nb = cold.neighbour.clone();
    for s in nb.structures.iter_mut().flatten() {
        s.gait_class = "hop".into();
    }
    let cont = Continuation::default();
    let r = solve_point_warm(&spec, &structures, Some(&nb), 1, &cont, &opts);
    let best = r
        .rows
        .iter()
        .filter_map(|w| w.cost)
        .fold(f64::INFINITY, f64::min);
    let margin = gaitopt_sweep::point::DOMINATED_NET_MARGIN;
    let (mut skipped, mut netted) = (0, 0);
    for row in &r.rows {
        let ctx = format!("{}: {row:?}", row.structure);
        // from its own optimum the warm start stays there: a row either way
        assert_eq!(row.status, "converged", "{ctx}");
        let c = row.cost.unwrap();
        if c > best * (1.0 + margin) {
            // dominated: the full net recorded as skipped, one cold start
            // (the probe) in its place, which cannot make the row worse
            assert_eq!(row.skipped_net.as_deref(), Some("class_jump"), "{ctx}");
            assert_eq!(row.net.as_deref(), Some("probe"), "{ctx}");
            let own = cold.rows.iter().find(|w| w.structure == row.structure);
            let own = own.and_then(|w| w.cost).unwrap();
            assert!(
                c <= own * (1.0 + 1e-6),
                "{ctx}: above its own optimum {own}"
            );
            skipped += 1;
        } else {
            assert_eq!(row.net.as_deref(), Some("class_jump"), "{ctx}");
            assert_eq!(row.skipped_net, None, "{ctx}");
            netted += 1;
        }
    }
    assert!(skipped >= 1 && netted >= 1, "{:?}", r.rows);
}

#[test]
fn a_branch_left_behind_across_the_serpentine_wins_again() {
    // The exact bench-sweep map's V = 1.25, D = 0.3 (60 intervals): the
    // path comes from D = 0.6, where `s1 d s2 d` is a grounded run; across,
    // at V = 1.15, D = 0.3, the same structure wins with a walk of ~92 %
    // double support, and that walk is the point's optimum (cold starts
    // agree). In the bench sweep no net fired there and the run won,
    // 4.5 % dearer; here the point must reach the walk, from a warm start.
    let at = |v: f64, d: f64| {
        let mut s = ProblemSpec::new(v, d);
        s.solver.intervals = 60;
        s
    };
    let spec = at(1.25, 0.3);
    let structures = spec.structures();
    let opts = SearchOptions::default();
    let path = solve_point(&at(1.25, 0.6), &structures, &opts).neighbour;
    let across = solve_point(&at(1.15, 0.3), &structures, &opts).neighbour;
    assert_eq!(across.winner_class.as_deref(), Some("walk"));
    let cont = Continuation::default();
    let r = solve_point_across(
        &spec,
        &[1.25, 0.3],
        &structures,
        Some(&path),
        &[&across],
        1,
        &cont,
        &opts,
    );
    let cold = solve_point(&spec, &structures, &opts);
    let (kw, cw, warm) = winner_row(&r.rows);
    let (kc, cc, _) = winner_row(&cold.rows);
    assert_eq!((kw.as_str(), kc.as_str()), ("walk", "walk"), "{:?}", r.rows);
    assert!(cw <= cc * (1.0 + 1e-3), "continuation {cw} vs cold {cc}");
    assert!(warm, "the walk came from a warm start: {:?}", r.rows);
    // the structure that won across ran its across start here, and only it
    for w in &r.rows {
        assert_eq!(w.across, w.structure == "s1 d s2 d", "{w:?}");
    }
}

fn winner_row(rows: &[gaitopt_sweep::point::Row]) -> (String, f64, bool) {
    let w = rows.iter().find(|w| w.winner).expect("a winner");
    (w.gait_class.clone().unwrap(), w.cost.unwrap(), w.warm)
}
