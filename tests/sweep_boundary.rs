//! Walk–run maps of the springless telescoping biped under the work cost
//! C_w, through the library API: the corners of the (V, D)
//! map, the walk→run boundary along the human stride curve D = 2.5 V^0.6
//! (sweep vs single-point solves vs bisection vs Appendix C), and
//! continuation vs cold starts on a small map.

mod common;

use gaitopt::search::{optimize, SearchOptions};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::grid::{Axis, Grid};
use gaitopt_sweep::journal::{self, Record};
use gaitopt_sweep::order::Shard;
use gaitopt_sweep::point::{solve_point_warm, Continuation, Neighbour};
use gaitopt_sweep::{self as sweep, Plan};

/// Modest resolution: the classes and the boundary are resolved at 30
/// intervals (fig. 4's gaits keep their class from 20 intervals up), and
/// the whole file stays well under a minute.
const INTERVALS: usize = 30;

/// The paper's smoothed work cost (ε = 0.01), whose Appendix C limits
/// these tests check. Exact, at 30 intervals the long-stride walks are not
/// resolved (at V = 0.3, D = 1.2 the resimulated W⁺ is 28 % above the
/// collocation's) and their local optima differ by a few per cent, so
/// continuation and cold starts reach different ones; smoothed, they agree.
fn base() -> ProblemSpec {
    let mut s = ProblemSpec::new(1.0, 1.0);
    s.solver.intervals = INTERVALS;
    s.cost.smoothing = 0.01;
    s
}

fn plan(speeds: &[f64], strides: &[f64], continuation: Continuation) -> Plan {
    let base = base();
    Plan {
        structures: base.structures(),
        base,
        grid: Grid {
            axes: vec![
                Axis {
                    field: "speed".into(),
                    values: speeds.to_vec(),
                },
                Axis {
                    field: "stride_length".into(),
                    values: strides.to_vec(),
                },
            ],
        },
        shard: Shard::WHOLE,
        continuation,
    }
}

/// Run a sweep into a fresh temporary directory; its records by linear index.
fn run(plan: &Plan, name: &str) -> Vec<Record> {
    let dir = common::scratch(&format!("sweep-boundary-{name}"));
    let opts = SearchOptions::default();
    sweep::run(plan, &dir, false, &opts, &|_, _| {}, &|_| {}).expect("sweep runs");
    let mut r = journal::read(&dir.join(journal::JOURNAL)).unwrap();
    r.sort_by_key(|r| r.linear);
    assert!(
        !dir.join(sweep::WARM_DIR).exists(),
        "continuation seeds are removed at the end"
    );
    let _ = std::fs::remove_dir_all(&dir);
    r
}

/// The winning row's (class, cost, warm).
fn winner(r: &Record) -> (String, f64, bool) {
    let w = r
        .rows
        .iter()
        .find(|w| w.winner)
        .unwrap_or_else(|| panic!("{:?}: no structure converged", r.values));
    (w.gait_class.clone().unwrap(), w.cost.unwrap(), w.warm)
}

/// Appendix C, impulsive limits, W⁺ per stride (physics notes, with the
/// factor-2 correction): walking V² tan²θ with tan θ = (D/4)/√(1 − D²/16),
/// taking the speed before push-off as V; running D²/(16 V²).
fn appendix_c(v: f64, d: f64) -> (f64, f64) {
    let tan = (d / 4.0) / (1.0 - d * d / 16.0).sqrt();
    (v * v * tan * tan, d * d / (16.0 * v * v))
}

#[test]
fn walking_wins_at_low_speed_and_small_stride_running_at_high_speed() {
    // Appendix C: W⁺_walk / W⁺_run ≈ V⁴ for small D, so at V = 0.2 walking
    // is ~600× cheaper and at V = 1.8 running ~10× cheaper; F_max = 3 makes
    // both dearer but cannot reverse such ratios.
    let p = plan(&[0.2, 0.8, 1.8], &[0.4, 1.0], Continuation::default());
    let rec = run(&p, "corners");
    assert_eq!(rec.len(), 6);
    let at = |v: f64, d: f64| rec.iter().find(|r| r.values == [v, d]).map(winner).unwrap();
    assert_eq!(at(0.2, 0.4).0, "walk", "{:?}", at(0.2, 0.4));
    for d in [0.4, 1.0] {
        assert_eq!(at(1.8, d).0, "run", "V = 1.8, D = {d}: {:?}", at(1.8, d));
        // and the walk at the slow corner is the cheap one of Appendix C:
        // finite forces cost more than the impulsive limit, never less
    }
    let (walk_imp, run_imp) = appendix_c(0.2, 0.4);
    let w = rec.iter().find(|r| r.values == [0.2, 0.4]).unwrap();
    let row = w.rows.iter().find(|r| r.winner).unwrap();
    let wp = row.positive_work.unwrap();
    assert!(
        wp >= 0.9 * walk_imp && wp < run_imp,
        "W+ = {wp}, impulsive walk {walk_imp}, run {run_imp}"
    );
}

/// The human stride curve (Alexander), physics notes.
fn human_stride(v: f64) -> f64 {
    2.5 * v.powf(0.6)
}

fn spec_at(v: f64) -> ProblemSpec {
    let mut s = base();
    s.speed = v;
    s.stride = gaitopt::spec::Stride::Fixed(human_stride(v));
    s
}

fn is_walk(v: f64) -> bool {
    let sol = optimize(&spec_at(v), &SearchOptions::default(), &|_| {}).expect("solves");
    sol.gait.gait_class.name() == "walk"
}

#[test]
fn walk_run_boundary_along_the_human_stride_curve() {
    // a 1-D sweep along D = 2.5 V^0.6 with continuation (the grid axes are
    // independent fields, so the curve is walked point by point through the
    // sweep's point solver, as a block of the traversal order would be)
    let step = 0.1;
    let speeds: Vec<f64> = (0..8).map(|i| (35.0 + 10.0 * i as f64) / 100.0).collect();
    let structures = base().structures();
    let cont = Continuation::default();
    let opts = SearchOptions::default();
    let mut prev: Option<Neighbour> = None;
    let mut classes = Vec::new();
    for (i, &v) in speeds.iter().enumerate() {
        let r = solve_point_warm(&spec_at(v), &structures, prev.as_ref(), i, &cont, &opts);
        let best = r.best.as_ref().expect("a gait at every point");
        classes.push(best.gait.gait_class.name().to_string());
        prev = Some(r.neighbour);
    }
    // walking at the slow end, not walking at the fast end, one switch
    assert_eq!(classes[0], "walk", "{classes:?}");
    assert_ne!(classes.last().unwrap(), "walk", "{classes:?}");
    let k = classes.iter().position(|c| c != "walk").unwrap();
    assert!(
        classes[k..].iter().all(|c| c != "walk"),
        "one walk→run switch along the curve: {classes:?}"
    );
    let (v_walk, v_run) = (speeds[k - 1], speeds[k]);
    let v_sweep = 0.5 * (v_walk + v_run);
    // the single-point solves put the bracketing points on the same sides
    assert!(is_walk(v_walk), "single solve at V = {v_walk}");
    assert!(!is_walk(v_run), "single solve at V = {v_run}");
    // bisection by single solves over the whole range, independent of the
    // sweep, to a tenth of a grid step
    let (mut lo, mut hi) = (speeds[0], *speeds.last().unwrap());
    while hi - lo > 0.1 * step {
        let mid = 0.5 * (lo + hi);
        if is_walk(mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    let v_bisect = 0.5 * (lo + hi);
    eprintln!("along D = 2.5 V^0.6: {speeds:?} -> {classes:?}; boundary {v_sweep} (sweep), {v_bisect:.3} (bisection)");
    assert!(
        (v_bisect - v_sweep).abs() <= step,
        "sweep boundary {v_sweep} vs bisection {v_bisect} (classes {classes:?})"
    );
    // Appendix C. As D → 0 the impulsive walk and run cost V²D²/16 and
    // D²/(16V²), so the boundary is V = 1. At human strides D is not small:
    // with tan θ = (D/4)/√(1 − D²/16) the impulsive walk and run cross where
    // V⁴ = 1 − D²/16, i.e. V ≈ 0.90 on this curve; pendular running, which
    // the impulsive analysis leaves out, beats both near that crossing, so
    // the numerical walk→run boundary must lie below it (the physics notes:
    // "well below V = 1"). It must also lie above V = 0.35, where the
    // impulsive walk is ~50× cheaper than the run: finite forces do not
    // reverse such a ratio.
    let mut v_cross = 0.9;
    for _ in 0..50 {
        let (w, r) = appendix_c(v_cross, human_stride(v_cross));
        v_cross *= (r / w).powf(0.25).clamp(0.9, 1.1);
    }
    assert!(
        (v_cross - 0.90).abs() < 0.01,
        "impulsive crossing {v_cross}"
    );
    let (w, r) = appendix_c(0.35, human_stride(0.35));
    assert!(r / w > 40.0);
    assert!(
        v_bisect < v_cross && v_bisect > 0.35,
        "boundary {v_bisect}: Appendix C puts it below the impulsive crossing {v_cross:.3} and above 0.35"
    );
}

#[test]
fn continuation_and_cold_sweeps_agree_on_class_and_cost() {
    // 4 × 3 points: one block, so point 0 is cold, point 10 has the cold
    // safety net, the others are warm only unless a class changes.
    let speeds = [0.3, 0.6, 0.9, 1.2];
    let strides = [0.6, 1.2, 1.8];
    let warm = run(&plan(&speeds, &strides, Continuation::default()), "warm");
    let cold = run(&plan(&speeds, &strides, Continuation::COLD), "cold");
    assert_eq!(warm.len(), 12);
    let mut warm_winners = 0;
    for (w, c) in warm.iter().zip(&cold) {
        assert_eq!(w.values, c.values);
        let (kw, cw, is_warm) = winner(w);
        let (kc, cc, was_warm) = winner(c);
        assert!(!was_warm, "a cold sweep has no warm rows");
        warm_winners += is_warm as usize;
        assert_eq!(kw, kc, "{:?}: class {kw} vs {kc}", w.values);
        // an unresolved winner (V = 0.3, D = 1.2 at 30 intervals: every
        // structure's work hides between quadrature points) is ranked by
        // its cost plus its resimulation error, no one NLP's optimum: there
        // the class is what both runs must agree on
        let resolved = |r: &Record| r.rows.iter().any(|x| x.winner && x.resolved != Some(false));
        if !(resolved(w) && resolved(c)) {
            assert_eq!(w.values[0], 0.3, "{:?}: unresolved off V = 0.3", w.values);
            continue;
        }
        // the tolerance: same optimum reached from another start
        assert!(
            (cw - cc).abs() <= 1e-3 * cc.abs(),
            "{:?}: cost {cw} (warm) vs {cc} (cold)",
            w.values
        );
    }
    // the test exercises warm starts: most winners come from one
    assert!(warm_winners >= 6, "{warm_winners} of 12 winners warm");
}
