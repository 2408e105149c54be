//! The springy telescoping leg's spring-mass start and
//! the work cost's ε-floor that prunes walks of a springy search.
//!
//! - The spring-mass (SLIP) orbit the start is built from is a periodic
//!   orbit of the spring-mass model at the spec's V and D, checked by an
//!   independent integration (other step, other scheme).
//! - From it the springy k = 16, V = 1, D = 2.4 run (`s1 f s2 f`) reaches
//!   the optimum that the pendular and level starts reach on their own.
//! - The floor (b₁ + b₂)/2 · ε · T lies below every converged walk.

use gaitopt::gait::structure::Structure;
use gaitopt::nlp::Status;
use gaitopt::search::{objective_floor, optimize, SearchOptions};
use gaitopt::spec::{ProblemSpec, StructureChoice};
use gaitopt::transcription::guess::{spring_mass_orbit, SPRING_MASS_PEAK_FORCE_SHARE};
use gaitopt::transcription::GuessKind;

/// Fig. 14's springy run (k = 16, V = 1, D = 2.4) with the paper's
/// smoothed work cost (ε = 0.01); `extra` adds TOML lines.
fn springy_k16(extra: &str) -> ProblemSpec {
    ProblemSpec::from_toml_str(
        &format!(
            "model = {{ kind = \"springy-telescoping\", stiffness = 16.0 }}\n\
             speed = 1.0\nstride_length = 2.4\nsmoothing = 0.01\n{extra}"
        ),
        "springy-k16",
    )
    .expect("valid spec")
}

/// Stance of the spring-mass model, foot at the origin, m = g = 1,
/// integrated by the explicit midpoint rule (not the module's RK4) at a
/// fixed step: the state when the leg first returns to `rest` length.
fn reintegrate(k: f64, rest: f64, s0: [f64; 4], h: f64) -> (f64, [f64; 4]) {
    let f = |s: &[f64; 4]| {
        let l = s[0].hypot(s[1]);
        let force = (k * (rest - l)).max(0.0);
        [s[2], s[3], force * s[0] / l, force * s[1] / l - 1.0]
    };
    let mut s = s0;
    let mut t = 0.0;
    // leave the touchdown point (l = L) first
    let mut compressed = false;
    loop {
        let d1 = f(&s);
        let mid: [f64; 4] = std::array::from_fn(|i| s[i] + 0.5 * h * d1[i]);
        let d2 = f(&mid);
        let next: [f64; 4] = std::array::from_fn(|i| s[i] + h * d2[i]);
        let l = next[0].hypot(next[1]);
        if l < rest - 1e-9 {
            compressed = true;
        }
        if compressed && l >= rest {
            // linear interpolation of the crossing within the step
            let l0 = s[0].hypot(s[1]);
            let a = (rest - l0) / (l - l0);
            let out = std::array::from_fn(|i| s[i] + a * (next[i] - s[i]));
            return (t + a * h, out);
        }
        s = next;
        t += h;
        assert!(t < 10.0, "no lift-off");
    }
}

#[test]
fn spring_mass_orbit_is_a_periodic_work_free_orbit_at_the_specs_speed_and_stride() {
    let spec = springy_k16("");
    let o = spring_mass_orbit(&spec)
        .expect("springy leg")
        .expect("an orbit exists at k = 16, V = 1, D = 2.4");
    let (k, rest) = (o.stiffness, o.rest_length);
    assert_eq!(k, 16.0);
    // peak force at mid-stance (leg vertical, body lowest) is the target
    let peak = k * (rest - o.mid_height);
    assert!(
        (peak - SPRING_MASS_PEAK_FORCE_SHARE * spec.constraints.max_leg_force).abs() < 1e-9,
        "peak force {peak}"
    );
    assert!(rest <= spec.constraints.max_leg_length);
    // touchdown at rest length: F = 0, the spring unloaded
    let td = o.touchdown;
    assert!((td[0].hypot(td[1]) - rest).abs() < 1e-9);
    assert!(o.leg_force(&td).abs() < 1e-8);
    // independent integration (midpoint rule, h = 1e-5: error ~1e-7 over
    // the stance) ends at the mirror image of touchdown (time-reversal
    // symmetric stance) after the orbit's stance time
    let (t_stance, lo) = reintegrate(k, rest, td, 1e-5);
    assert!(
        (t_stance - o.stance_time).abs() < 1e-5,
        "stance {t_stance} vs {}",
        o.stance_time
    );
    let mirror = [-td[0], td[1], td[2], -td[3]];
    for i in 0..4 {
        assert!(
            (lo[i] - mirror[i]).abs() < 1e-5,
            "lift-off {lo:?} vs mirrored touchdown {mirror:?}"
        );
    }
    // ballistic flight (g = 1) from lift-off back to touchdown height
    let flight = 2.0 * lo[3];
    assert!((flight - o.flight_time).abs() < 1e-4);
    // one step: T/2 in time, D/2 in distance (the orbit's own tolerance is
    // 1e-10; the bound covers the re-integration's error)
    let step_time = o.stance_time + o.flight_time;
    assert!(
        (step_time - 0.5 * spec.period()).abs() < 1e-8,
        "{step_time}"
    );
    let step_length = (lo[0] - td[0]) + lo[2] * flight;
    assert!(
        (step_length - 0.5 * spec.stride_length()).abs() < 1e-4,
        "{step_length}"
    );
    // work-free: mechanical energy ½v² + y + ½k(L − l)² is conserved along
    // the stance samples the start is laid out from (RK4 at ≤ 5e-4)
    let energy = |s: &[f64; 4]| {
        let c = (rest - s[0].hypot(s[1])).max(0.0);
        0.5 * (s[2] * s[2] + s[3] * s[3]) + s[1] + 0.5 * k * c * c
    };
    let samples = o.stance_samples(240);
    let e0 = energy(&samples[0]);
    for s in &samples {
        assert!((energy(s) - e0).abs() < 1e-9, "{} vs {e0}", energy(s));
        // the leg is compressed throughout stance: F ≥ 0, below F_max
        assert!(o.leg_force(s) <= spec.constraints.max_leg_force);
    }
}

#[test]
fn spring_mass_start_reaches_the_springy_optimum_the_other_families_reach() {
    let spec = springy_k16("structure = \"s1 f s2 f\"\n");
    // every start to its end: the pendular and level starts are the
    // independent reference for the optimum
    let opts = SearchOptions {
        keep_dominated_starts: true,
        ..SearchOptions::default()
    };
    let best = optimize(&spec, &opts, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(best.starts.len(), 3);
    let sm = best
        .starts
        .iter()
        .find(|s| s.guess == Some(GuessKind::SpringMass))
        .expect("the bouncing start of a springy run is the spring-mass orbit");
    assert_eq!(sm.status, Status::Converged);
    for s in &best.starts {
        assert_ne!(s.status, Status::IterationLimit, "{:?}", s.guess);
        assert!(s.status.is_success(), "{:?}: {}", s.guess, s.status);
        // same optimum within 0.1 % (compare_reproduce's tolerance)
        assert!(
            (sm.cost - s.cost).abs() <= 1e-3 * s.cost,
            "spring-mass {} vs {:?} {}",
            sm.cost,
            s.guess,
            s.cost
        );
        // the point of the start: it is already a work-free gait, so it
        // needs fewer iterations than a family that must find one
        // (deterministic counts; 25 against 290 and 411 when written)
        if s.guess != sm.guess {
            assert!(
                sm.iterations < s.iterations,
                "{} vs {}",
                sm.iterations,
                s.iterations
            );
        }
    }
    // the optimum is the paper's work-free spring-mass run (§9, fig. 14)
    assert!(best.gait.work_free);
    assert_eq!(best.gait.structure, "s1 f s2 f");
}

#[test]
fn work_cost_floor_lies_below_every_converged_walk() {
    // fig. 4a: springless telescoping walk, work cost (b1 = b2 = 1)
    let spec = ProblemSpec::from_toml_file(std::path::Path::new("config/cases/fig04a_walk.toml"))
        .expect("preset");
    let walk = Structure::walking();
    let floor = objective_floor(&spec, &walk).expect("a walk has a floor");
    // (b1 + b2)/2 · ε per unit ground time, at least T of it
    let expected = 0.5 * (spec.cost.b1 + spec.cost.b2) * spec.cost.smoothing * spec.period();
    assert!((floor - expected).abs() < 1e-15);
    // a structure with a flight has no floor: its ground time can shrink
    assert!(objective_floor(&spec, &Structure::running()).is_none());
    // every start of the walk, run to its end, ends above the floor
    let mut only_walk = spec.clone();
    only_walk.structure = StructureChoice::Fixed(walk.clone());
    let opts = SearchOptions {
        keep_dominated_starts: true,
        cross_structure_polish: false,
        ..SearchOptions::default()
    };
    let best = optimize(&only_walk, &opts, &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(best.starts.iter().any(|s| s.status.is_success()));
    for s in best.starts.iter().filter(|s| s.status.is_success()) {
        assert!(
            s.objective >= floor,
            "{} below the floor {floor}",
            s.objective
        );
    }
    // with a free stride the objective is per distance: the floor is the
    // rate over V, whatever D
    let free = ProblemSpec::from_toml_str(
        "speed = 0.39\nstride_length = \"free\"\nsmoothing = 0.01\n",
        "free",
    )
    .expect("valid");
    let f = objective_floor(&free, &walk).expect("floor");
    assert!(
        (f - 0.5 * (free.cost.b1 + free.cost.b2) * free.cost.smoothing / free.speed).abs() < 1e-15
    );
}

#[test]
fn the_exact_work_cost_has_no_floor_and_the_springy_run_costs_nothing() {
    // the exact work cost (the default, ε = 0) is zero for a work-free
    // gait, so no structure has a positive floor to prune by
    let exact =
        ProblemSpec::from_toml_str("speed = 0.39\nstride_length = 0.5\n", "exact").expect("valid");
    assert_eq!(exact.cost.smoothing, 0.0);
    assert!(objective_floor(&exact, &Structure::walking()).is_none());
    // §9, fig. 14: at k = 16 the springy run is work-free, so its exact
    // optimum is zero work. The bound 1e-5 is the interior point's
    // complementarity residual (cost ≈ n·μ at μ ≈ 1e-9), five orders
    // below the impulsive running limit D²/16V² = 0.36.
    let mut spec = springy_k16("structure = \"s1 f s2 f\"\n");
    spec.cost.smoothing = 0.0;
    let best =
        optimize(&spec, &SearchOptions::default(), &|_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(best.gait.work_free);
    assert!(
        best.gait.metabolic_cost < 1e-5,
        "exact springy run costs {}",
        best.gait.metabolic_cost
    );
}
