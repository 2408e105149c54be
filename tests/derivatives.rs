//! The transcription's exact sparse derivatives agree with central
//! differences, for every primary structure, every leg model, every cost
//! and every constraint family, at perturbed starting points; each case
//! in both formulations of a work cost (exact, with its slack rows, and
//! ε-smoothed) and also with a free stride length (D a variable, objective
//! C/D), except imposed symmetry, which a free stride rejects.

use gaitopt::cost::TermKind;
use gaitopt::gait::structure::Structure;
use gaitopt::model::ModelKind;
use gaitopt::nlp::{check_derivatives, Nlp};
use gaitopt::spec::{ForceVelocityKind, ProblemSpec, StructureChoice};
use gaitopt::transcription::node::{second_pass, second_pass_ad, NodeSecond};
use gaitopt::transcription::{start_spec, transcribe, GaitNlp};

/// Relative tolerance of the derivative check: central differences of step
/// 1e-6 are accurate to about this on the transcription's terms.
const TOLERANCE: f64 = 2e-5;

fn check(spec: &ProblemSpec, structures: &[Structure], label: &str) {
    check_with(spec, structures, label, TOLERANCE);
}

fn check_with(spec: &ProblemSpec, structures: &[Structure], label: &str, tol: f64) {
    check_formulation(spec, structures, label, tol);
    if spec.cost.uses(TermKind::Work) {
        // the paper's ε-smoothing instead of the exact slack rows
        let mut smoothed = spec.clone();
        smoothed.cost.smoothing = 0.01;
        check_formulation(&smoothed, structures, &format!("{label}, smoothed"), tol);
    }
}

fn check_formulation(spec: &ProblemSpec, structures: &[Structure], label: &str, tol: f64) {
    check_one(spec, structures, label, tol);
    if !spec.constraints.symmetric {
        // D free in [1, 3]: the start (2.5 V^0.6 = 2.35 at V = 0.9) is interior
        let mut free = spec.clone();
        free.stride = gaitopt::spec::Stride::free(Some(1.0), Some(3.0));
        check_one(&free, structures, &format!("{label}, free stride"), tol);
    }
}

fn check_one(spec: &ProblemSpec, structures: &[Structure], label: &str, tol: f64) {
    spec.validate().unwrap_or_else(|e| panic!("{label}: {e}"));
    for s in structures {
        for start in [0usize, 4] {
            let nlp = transcribe(spec, s, start_spec(start, 7))
                .unwrap_or_else(|e| panic!("{label}, {s}: {e}"));
            let exact = spec.cost.uses(TermKind::Work) && spec.cost.smoothing == 0.0;
            assert_eq!(
                nlp.layout.work_slacks.is_some(),
                exact,
                "{label}: slack rows exactly when the work cost is exact"
            );
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            let c = check_derivatives(&nlp, &x, 1e-6);
            assert!(c.passes(tol), "{label}, {s}, start {start}: {c:?}");
            hessian_is_linear_in_sigma_and_lambda(&nlp, &x, &format!("{label}, {s}"));
        }
    }
}

/// H(σ, λ) = σ H(1, 0) + H(0, λ) entry by entry. The solver calls the
/// Hessian with σ = 0 in feasibility restoration; an entry whose emission
/// depended on σ or λ would shift every later value in the pattern, which a
/// derivative check at σ = 1 cannot see.
fn hessian_is_linear_in_sigma_and_lambda(nlp: &impl Nlp, x: &[f64], label: &str) {
    let nnz = nlp.hessian_structure().len();
    let m = nlp.num_constraints();
    let lambda: Vec<f64> = (0..m)
        .map(|i| ((i * 7919) % 13) as f64 / 6.5 - 1.0)
        .collect();
    let h = |sigma: f64, l: &[f64]| {
        let mut v = vec![f64::NAN; nnz];
        nlp.hessian_values(x, sigma, l, &mut v);
        v
    };
    let (full, obj, cons) = (h(0.7, &lambda), h(1.0, &vec![0.0; m]), h(0.0, &lambda));
    for i in 0..nnz {
        let want = 0.7 * obj[i] + cons[i];
        assert!(
            (full[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
            "{label}: Hessian entry {i} of {nnz} is {} at σ = 0.7, but 0.7 H(1, 0) + H(0, λ) = {want}",
            full[i]
        );
    }
}

fn base() -> ProblemSpec {
    let mut spec = ProblemSpec::new(0.9, 2.0);
    spec.solver.intervals = 6;
    spec.solver.double_intervals = Some(3);
    spec
}

#[test]
fn work_cost_telescoping_all_structures() {
    check(&base(), &Structure::all_primary(), "telescoping work");
}

/// The chain-rule node Hessian ([`second_pass`]) equals the hyper-dual
/// reference over every local ([`second_pass_ad`]) at every stance node of
/// the start, with weights on every output (accelerations, rate, path
/// rows), to 1e-9 relative: both are exact, so they differ by rounding only.
fn node_pass_matches_reference(nlp: &GaitNlp, label: &str) {
    let x = nlp.x0.clone();
    let npath = nlp.node.path.len();
    let close = |a: f64, b: f64, what: &str, k: usize| {
        assert!(
            (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs())),
            "{label}: node {k}: {what}: chain rule {a} vs hyper-dual {b}"
        );
    };
    let mut checked = 0;
    for ph in nlp.layout.phases.iter().filter(|p| p.is_collocated()) {
        for k in 0..ph.nodes() {
            for c in 0..ph.contacts.len() {
                let (v, n) = nlp.leg_locals(&x, ph, k, c);
                // weights of mixed signs and sizes, different per node
                let s = (k * 7 + c * 3) as f64;
                let w_tau = [0.3 + 0.1 * s.sin(), -1.7 + 0.2 * s.cos(), 0.9 + 0.05 * s];
                let w_path: Vec<f64> = (0..npath).map(|j| 0.5 - 0.7 * j as f64).collect();
                // the exact work's τ-scaled weight on P = F_m v_m
                let w_power = -0.4 + 0.03 * s;
                let a: NodeSecond = second_pass(&nlp.node, &v[..n], w_tau, &w_path, w_power);
                let b: NodeSecond = second_pass_ad(&nlp.node, &v[..n], w_tau, &w_path, w_power);
                for i in 0..n {
                    close(a.g_tau[i], b.g_tau[i], &format!("∂ψ/∂z{i}"), k);
                    for j in 0..n {
                        close(a.h_tau[i][j], b.h_tau[i][j], &format!("∂²ψ/∂z{i}∂z{j}"), k);
                        close(
                            a.h_path[i][j],
                            b.h_path[i][j],
                            &format!("∂²path/∂z{i}∂z{j}"),
                            k,
                        );
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "{label}: no stance node checked");
}

/// Every model with every cost (work, generalized with g = (v − 0.5)² + 0.3,
/// Minetti–Alexander, force-power, a weighted sum), F0 = 3 and v_max = 1.5;
/// kneed legs kept away from the regularised singularity at the start.
/// `kneed_extra` sets what one test adds for the kneed models.
fn every_model_and_cost(kneed_extra: impl Fn(&mut ProblemSpec)) -> Vec<(String, ProblemSpec)> {
    let costs = [
        ("work", None),
        ("generalized", Some("(v-0.5)^2")),
        ("minetti-alexander", None),
        ("force-power", None),
        ("0.75*work + 0.25*force-power", None),
    ];
    let mut out = Vec::new();
    for kind in ModelKind::ALL {
        for (cost, g) in costs {
            let mut spec = base();
            spec.model.kind = kind;
            spec.cost.expr = cost.parse().unwrap();
            if let Some(g) = g {
                spec.cost.g = g.parse().unwrap();
                spec.cost.g_constant = 0.3;
            }
            spec.muscle.f0 = Some(3.0);
            spec.muscle.vmax = Some(1.5);
            spec.cost.beta = 2.0;
            if kind == ModelKind::Kneed || kind == ModelKind::SpringyKneed {
                spec.constraints.max_leg_length = 0.95;
                spec.model.knee_regularization = Some(1e-4);
                kneed_extra(&mut spec);
            }
            out.push((format!("{kind} / {cost}"), spec));
        }
    }
    out
}

#[test]
fn node_hessian_chain_rule_matches_hyper_dual_reference() {
    let specs = every_model_and_cost(|spec| {
        spec.constraints.max_knee_moment = Some(0.6);
        spec.constraints.force_velocity = Some(ForceVelocityKind::MinettiAlexander);
    });
    for (label, mut spec) in specs {
        if spec.constraints.force_velocity.is_none() {
            spec.constraints.force_velocity = Some(ForceVelocityKind::Linear);
        }
        spec.validate().unwrap_or_else(|e| panic!("{label}: {e}"));
        for s in [Structure::running(), Structure::walking()] {
            for start in [0usize, 4] {
                let nlp = transcribe(&spec, &s, start_spec(start, 7))
                    .unwrap_or_else(|e| panic!("{label}, {s}: {e}"));
                assert!(!nlp.node.path.is_empty(), "{label}: path rows exercised");
                node_pass_matches_reference(&nlp, &format!("{label}, {s}, start {start}"));
            }
        }
    }
}

#[test]
fn every_model_with_every_cost() {
    for (label, spec) in every_model_and_cost(|_| {}) {
        check(&spec, &[Structure::running(), Structure::walking()], &label);
    }
}

#[test]
fn constraint_families() {
    let mut a = base();
    a.constraints.force_velocity = Some(ForceVelocityKind::Linear);
    a.muscle.f0 = Some(3.0);
    a.muscle.vmax = Some(2.0);
    a.constraints.min_leg_length = Some(0.8);
    check(
        &a,
        &[Structure::walking(), Structure::skipping()],
        "linear F–V, l_min",
    );

    let mut b = base();
    b.constraints.force_velocity = Some(ForceVelocityKind::MinettiAlexander);
    b.muscle.f0 = Some(3.0);
    b.muscle.vmax = Some(1.0);
    b.model.kind = ModelKind::Kneed;
    b.constraints.max_knee_moment = Some(0.6);
    b.constraints.max_leg_length = 0.95;
    check(&b, &[Structure::walking()], "kneed MA F–V, knee moment");

    let mut c = base();
    c.constraints.force_rate_max = Some(4.0);
    check(&c, &Structure::all_primary(), "force-rate");

    let mut d = base();
    d.constraints.force_accel_max = Some(20.0);
    check(&d, &Structure::all_primary(), "second derivative");

    let mut e = base();
    e.constraints.symmetric = true;
    e.structure = StructureChoice::Auto;
    check(
        &e,
        &[Structure::running(), Structure::walking()],
        "symmetric",
    );

    let mut f = base();
    f.model.kind = ModelKind::SpringyTelescoping;
    f.model.stiffness = Some(16.0);
    f.constraints.symmetric = true;
    f.constraints.force_accel_max = Some(50.0);
    check(&f, &[Structure::walking()], "springy symmetric + F̈");
}

/// Both additive swing costs, on every primary structure (flight phases
/// swing both legs), fixed and free stride, exact and smoothed, and on the
/// kneed leg; the power law's D-only terms appear with the free stride.
#[test]
fn swing_costs() {
    use gaitopt::cost::swing::SwingKind;
    let mut bcb = base();
    bcb.cost.swing.kind = SwingKind::BangCoastBang;
    bcb.cost.swing.foot_mass = 0.08;
    bcb.cost.b2 = 0.7;
    // a start's short swing (s1 d s1 f swings leg 1 in its flight only)
    // has curvature ∝ 1/t_sw⁴: the differences' error is about step/t_sw
    check_with(
        &bcb,
        &Structure::all_primary(),
        "bang-coast-bang swing",
        1e-4,
    );
    let mut kneed = bcb.clone();
    kneed.model.kind = ModelKind::Kneed;
    check(
        &kneed,
        &[Structure::walking()],
        "kneed, bang-coast-bang swing",
    );
    let mut pl = base();
    pl.cost.swing.kind = SwingKind::PowerLaw;
    pl.cost.swing.coefficient = 0.3;
    pl.cost.swing.exponent = 3.5;
    check(
        &pl,
        &[Structure::running(), Structure::walking()],
        "power-law swing",
    );
}

/// Transitions (open layouts: no periodicity, junction rows at both ends,
/// a footfall per run of contact): walk → run and run → walk, springless
/// and springy, exact and smoothed, at the starting point and perturbed.
#[test]
fn transitions() {
    use gaitopt::search::{optimize, SearchOptions};
    use gaitopt::transition::TransitionProblem;
    let solve = |spec: &ProblemSpec, s: Structure, v: f64, d: f64| {
        let mut spec = spec.clone();
        spec.structure = StructureChoice::Fixed(s);
        spec.speed = v;
        spec.stride = gaitopt::spec::Stride::Fixed(d);
        spec.solver.starts = 1;
        optimize(&spec, &SearchOptions::default(), &|_| {}).unwrap()
    };
    let mut springy = base();
    springy.model.kind = ModelKind::SpringyTelescoping;
    springy.model.stiffness = Some(16.0);
    let mut smoothed = base();
    smoothed.cost.smoothing = 0.01;
    for (label, spec) in [
        ("springless", base()),
        ("springless, smoothed", smoothed),
        ("springy", springy),
    ] {
        let walk = solve(&spec, Structure::walking(), 0.4, 1.0);
        let run = solve(&spec, Structure::running(), 0.9, 2.0);
        for (a, b, n) in [(&walk, &run, 2), (&run, &walk, 1)] {
            let p = TransitionProblem {
                spec: &spec,
                from: &a.seed,
                to: &b.seed,
                strides: n,
                deadline: None,
                cancel: None,
            };
            let nlp = p.nlp().unwrap_or_else(|e| panic!("{label}: {e}"));
            let mut x = vec![0.0; nlp.num_variables()];
            nlp.initial_point(&mut x);
            for (k, scale) in [0.0, 1e-3].into_iter().enumerate() {
                let y: Vec<f64> = x
                    .iter()
                    .enumerate()
                    .map(|(i, v)| v + scale * (((i * 7919) % 17) as f64 / 8.5 - 1.0))
                    .collect();
                let c = check_derivatives(&nlp, &y, 1e-6);
                let what = format!(
                    "{label}, {} → {}, {n} strides, point {k}",
                    a.gait.structure, b.gait.structure
                );
                assert!(c.passes(TOLERANCE), "{what}: {c:?}");
                hessian_is_linear_in_sigma_and_lambda(&nlp, &y, &what);
            }
        }
    }
}
