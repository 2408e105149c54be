//! `gaitopt bench`: solve time, iterations, factorisations and W⁺ for the
//! standard cases ([`CASES`]) from each start, each case's full default
//! search wall time, and — when a Python with CasADi is available — the
//! springless telescoping cases' transcription from the same starting
//! points solved by CasADi + Ipopt (MUMPS), side by side.

use clap::Args;
use gaitopt::gait::structure::Structure;
use gaitopt::nlp::{self, Nlp};
use gaitopt::search::{cold_start_options, optimize, SearchOptions};
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::{guess::start_spec_for, transcribe, GaitNlp};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The benchmark cases: name and what it is. The one list both [`cases`]
/// (what `bench` runs) and the help ([`about`], `--case`) are made from.
pub const CASES: [(&str, &str); 5] = [
    (
        "fig4a-walk",
        "fig. 4a walking, V = 0.39, D = 1.36 (CasADi too)",
    ),
    (
        "fig4d-run",
        "fig. 4d running, V = 1.2, D = 2.8 (CasADi too)",
    ),
    ("fig11-kneed", "fig. 11 kneed walking, robot cost ∫M² dt"),
    ("fig14-springy", "fig. 14 springy work-free running"),
    ("springy-k16", "springy telescoping, k = 16, V = 1, D = 2.4"),
];

/// The names of [`CASES`].
pub fn case_names() -> [&'static str; CASES.len()] {
    CASES.map(|(name, _)| name)
}

/// The one-line help of `gaitopt bench`, naming every case.
pub fn about() -> String {
    format!(
        "Benchmark the standard cases ({}), optionally against CasADi + Ipopt",
        case_names().join(", ")
    )
}

/// The long help of `gaitopt bench`: every case, and what is measured.
pub fn long_about() -> String {
    let mut s = String::from(
        "Benchmark the standard cases: per case, each start solved alone (--starts rows, \
         timed over --repeat runs) and the case's full default search as `gaitopt solve` runs it; \
         with --casadi-python, the springless telescoping cases' starts also solved by \
         CasADi + Ipopt from the same starting points.\n\nCases (--case NAME):",
    );
    for (name, what) in CASES {
        s.push_str(&format!("\n  {name:<14} {what}"));
    }
    s
}

/// `gaitopt bench` flags.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    /// `sweep`: the continuation benchmark; nothing: the standard cases.
    #[command(subcommand)]
    pub command: Option<BenchCommand>,
    /// Collocation intervals per single-stance phase, in [4, 2000] (the
    /// per-start rows and the full search).
    #[arg(long, default_value_t = 240)]
    pub intervals: usize,
    /// Per-start rows per case: its first N cold starts on the case's
    /// structure (the physical families first). The full search keeps the
    /// case's own starts per structure.
    #[arg(long, default_value_t = 3)]
    pub starts: usize,
    /// Repetitions of each per-start solve, the fastest reported (the full
    /// search runs once).
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Python interpreter with `casadi` installed, for the Ipopt comparison.
    /// Without it the comparison is skipped.
    #[arg(long, value_name = "PYTHON")]
    pub casadi_python: Option<PathBuf>,
    /// The CasADi transcription script.
    #[arg(long, default_value = "bench/casadi_gait.py")]
    pub casadi_script: PathBuf,
    /// Write all measurements as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Only export the first start of each case the CasADi script
    /// re-implements (fig4a-walk, fig4d-run) as `<DIR>/<case>.json`, and exit.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Run only this case (repeatable). [default: every case]
    #[arg(long = "case", value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(case_names()))]
    pub only: Vec<String>,
    /// Skip the per-start rows; time only each case's full default search.
    #[arg(long, conflicts_with = "skip_search")]
    pub search_only: bool,
    /// Skip each case's full default search (per-start rows only).
    #[arg(long)]
    pub skip_search: bool,
    /// Print the interior-point iteration log of each per-start solve
    /// (stderr; the log's printing is inside the timed solve).
    #[arg(long)]
    pub verbose: bool,
    /// Work-cost smoothing ε for every case with a work cost, in [0, 1]:
    /// 0 benchmarks the exact formulation. [default: each case's own, the
    /// paper's 0.01, which the CasADi script implements]
    #[arg(long)]
    pub smoothing: Option<f64>,
}

/// Subcommands of `bench`.
#[derive(Debug, clap::Subcommand)]
pub enum BenchCommand {
    /// The continuation benchmark: a (V, D) sweep, 12 × 10 by default, with
    /// continuation and then cold only, compared.
    Sweep(super::bench_sweep::BenchSweepArgs),
    /// The latency of a stride solved between library speeds, warm from
    /// its neighbours (the setpoint stream's background solve), at 60 and
    /// 120 intervals: p50, p99, max.
    Resolve(super::bench_resolve::BenchResolveArgs),
    /// The setpoint stream's tick lateness, idle and with strides solved
    /// in the background: p50, p99, max, and the p99 ratio.
    Jitter(super::bench_jitter::BenchJitterArgs),
}

/// The transcription handed to the CasADi script: the layout, the bounds'
/// parameters and the exact starting point gaitopt uses.
#[derive(Debug, Serialize)]
pub struct ExportedProblem {
    /// Structure string.
    pub structure: String,
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T.
    pub period: f64,
    /// F_max.
    pub max_leg_force: f64,
    /// l_max.
    pub max_leg_length: f64,
    /// ε_t.
    pub min_stance_time: f64,
    /// ε of the work smoothing.
    pub smoothing: f64,
    /// b1.
    pub b1: f64,
    /// b2.
    pub b2: f64,
    /// Per phase: kind, duration index, first node index, intervals, contacts.
    pub phases: Vec<serde_json::Value>,
    /// Indices of x_c1, x_c2.
    pub foot: [usize; 2],
    /// Number of variables.
    pub n: usize,
    /// Number of constraints.
    pub m: usize,
    /// Starting point.
    pub x0: Vec<f64>,
    /// Variable bounds (±1e20 for none, Ipopt's convention).
    pub x_l: Vec<f64>,
    /// Upper variable bounds.
    pub x_u: Vec<f64>,
    /// Constraint bounds, rows in gaitopt's order.
    pub g_l: Vec<f64>,
    /// Upper constraint bounds.
    pub g_u: Vec<f64>,
    /// ρ of the control smoothing ρ Σ (u_{i+1} − 2u_i + u_{i−1})² in the objective.
    pub force_regularization: f64,
    /// Per leg, the control variables (forces) along its stance, in time order.
    pub control_chains: Vec<Vec<usize>>,
    /// gaitopt's objective at x0, for an exactness check of the re-implementation.
    pub f0: f64,
    /// gaitopt's constraints at x0, same purpose.
    pub g0: Vec<f64>,
}

/// Export `problem` for the CasADi script.
pub fn export(spec: &ProblemSpec, problem: &GaitNlp) -> ExportedProblem {
    let lay = &problem.layout;
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut x_l, mut x_u, mut g_l, mut g_u) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    problem.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
    let clip = |v: &mut Vec<f64>| v.iter_mut().for_each(|b| *b = b.clamp(-1e20, 1e20));
    clip(&mut x_l);
    clip(&mut x_u);
    clip(&mut g_l);
    clip(&mut g_u);
    let mut g0 = vec![0.0; m];
    problem.constraints(&problem.x0, &mut g0);
    ExportedProblem {
        structure: lay.structure.to_string(),
        speed: spec.speed,
        stride_length: spec.stride_length(),
        period: lay.period,
        max_leg_force: spec.constraints.max_leg_force,
        max_leg_length: spec.constraints.max_leg_length,
        min_stance_time: spec.constraints.min_stance_time,
        smoothing: spec.cost.smoothing,
        b1: spec.cost.b1,
        b2: spec.cost.b2,
        phases: lay
            .phases
            .iter()
            .map(|p| {
                serde_json::json!({
                    "kind": p.kind,
                    "duration": p.duration,
                    "first_node": p.first_node,
                    "intervals": p.intervals,
                    "contacts": p.contacts.iter().map(|c| serde_json::json!({"leg": c.leg, "foot_shift": c.foot_shift})).collect::<Vec<_>>(),
                })
            })
            .collect(),
        foot: lay.foot,
        n,
        m,
        x0: problem.x0.clone(),
        x_l,
        x_u,
        g_l,
        g_u,
        force_regularization: spec.cost.force_regularization,
        control_chains: problem.control_chains().to_vec(),
        f0: problem.objective(&problem.x0),
        g0,
    }
}

#[derive(Debug, Serialize)]
struct Row {
    case: String,
    start: usize,
    solver: String,
    status: String,
    iterations: usize,
    factorizations: Option<usize>,
    wall_time_s: f64,
    objective: f64,
    positive_work: f64,
}

/// One benchmark case: a problem, the structure its per-start rows solve,
/// and whether the CasADi script can re-implement it (springless
/// telescoping legs only).
pub struct BenchCase {
    /// Short name, as printed.
    pub name: &'static str,
    /// The problem (the full search solves it as given: `auto` structures
    /// and its starts).
    pub spec: ProblemSpec,
    /// Structure of the per-start rows.
    pub structure: Structure,
    /// Whether `bench/casadi_gait.py` re-implements this transcription
    /// (springless telescoping legs, work cost).
    pub casadi: bool,
}

/// The benchmark cases, in the order of [`CASES`], with the paper's
/// smoothed work cost (ε = 0.01, as the CasADi script implements it;
/// `--smoothing 0` benchmarks the exact one). The presets are embedded so
/// that the bench does not depend on the working directory.
pub fn cases() -> Vec<BenchCase> {
    case_names().into_iter().filter_map(case).collect()
}

/// The case `name` of [`CASES`] (`None` for a name without a definition:
/// `tests/help.rs` checks that every listed case runs).
fn case(name: &'static str) -> Option<BenchCase> {
    let paper = |mut s: ProblemSpec| {
        s.cost.smoothing = 0.01;
        s
    };
    let preset = |text: &str, origin: &str| {
        ProblemSpec::from_toml_str(text, origin).expect("embedded preset parses")
    };
    let parse = |s: &str| s.parse::<Structure>().expect("valid structure");
    let (spec, structure, casadi) = match name {
        "fig4a-walk" => (
            paper(ProblemSpec::new(0.39, 1.36)),
            Structure::walking(),
            true,
        ),
        "fig4d-run" => (
            paper(ProblemSpec::new(1.2, 2.8)),
            Structure::running(),
            true,
        ),
        "fig11-kneed" => (
            preset(
                include_str!("../../../config/cases/fig11_kneed_walk.toml"),
                "fig11_kneed_walk.toml",
            ),
            parse("f s1 d s2"),
            false,
        ),
        "fig14-springy" => (
            preset(
                include_str!("../../../config/cases/fig14_springy_work_free.toml"),
                "fig14_springy_work_free.toml",
            ),
            Structure::running(),
            false,
        ),
        // the long tail this case keeps in view: `f s1 d s2` from the
        // pendular start once crept at α ≈ 1e-4 to the iteration limit
        "springy-k16" => (
            preset(
                "model = { kind = \"springy-telescoping\", stiffness = 16.0 }\n\
                 speed = 1.0\nstride_length = 2.4\nsmoothing = 0.01\n",
                "springy-k16",
            ),
            parse("f s1 d s2"),
            false,
        ),
        _ => return None,
    };
    Some(BenchCase {
        name,
        spec,
        structure,
        casadi,
    })
}

fn casadi(args: &BenchArgs, py: &Path, exported: &ExportedProblem) -> Result<Row, String> {
    let dir = std::env::temp_dir().join(format!("gaitopt-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let file = dir.join("problem.json");
    std::fs::write(
        &file,
        serde_json::to_string(exported).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    let out = Command::new(py)
        .arg(&args.casadi_script)
        .arg(&file)
        .arg("--repeat")
        .arg(args.repeat.to_string())
        .output()
        .map_err(|e| format!("running {}: {e}", py.display()))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).to_string());
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("bad JSON from the CasADi script: {e}"))?;
    Ok(Row {
        case: String::new(),
        start: 0,
        solver: "casadi+ipopt".into(),
        status: v["status"].as_str().unwrap_or("?").to_string(),
        iterations: v["iterations"].as_u64().unwrap_or(0) as usize,
        factorizations: None,
        wall_time_s: v["wall_time_s"].as_f64().unwrap_or(f64::NAN),
        objective: v["objective"].as_f64().unwrap_or(f64::NAN),
        positive_work: v["positive_work"].as_f64().unwrap_or(f64::NAN),
    })
}

/// Run the benchmark; returns the exit code.
pub fn run(args: BenchArgs) -> i32 {
    match args.command {
        Some(BenchCommand::Sweep(a)) => return super::bench_sweep::run(a),
        Some(BenchCommand::Resolve(a)) => return super::bench_resolve::run(a),
        Some(BenchCommand::Jitter(a)) => return super::bench_jitter::run(a),
        None => {}
    }
    if !(4..=gaitopt::spec::MAX_INTERVALS).contains(&args.intervals)
        || args.starts == 0
        || args.repeat == 0
    {
        errln!("error: --intervals must be in [4, 2000], --starts and --repeat at least 1");
        return super::EXIT_BAD_INPUT;
    }
    // `--case` names are checked by clap against `CASES`
    if let Some(e) = args.smoothing.filter(|e| !(0.0..=1.0).contains(e)) {
        errln!("error: invalid `smoothing` = {e}: must be a finite number in [0, 1]");
        return super::EXIT_BAD_INPUT;
    }
    let selected: Vec<BenchCase> = cases()
        .into_iter()
        .filter(|c| args.only.is_empty() || args.only.iter().any(|n| n == c.name))
        .map(|mut c| {
            if let Some(e) = args.smoothing {
                c.spec.cost.smoothing = e;
            }
            c
        })
        .collect();
    let result = match &args.export {
        Some(dir) => export_cases(&args, &selected, dir),
        None => measure(&args, &selected),
    };
    match result {
        Ok(()) => 0,
        Err(code) => code,
    }
}

/// The case's spec at the benchmark's intervals.
fn spec_of(args: &BenchArgs, case: &BenchCase) -> ProblemSpec {
    let mut spec = case.spec.clone();
    spec.solver.intervals = args.intervals;
    spec
}

/// `--export DIR`: write the first start of every CasADi case.
fn export_cases(args: &BenchArgs, selected: &[BenchCase], dir: &Path) -> Result<(), i32> {
    for case in selected.iter().filter(|c| c.casadi) {
        let (name, structure) = (case.name, &case.structure);
        let spec = spec_of(args, case);
        let problem =
            transcribe(&spec, structure, start_spec_for(0, &spec, structure)).map_err(|e| {
                errln!("error: {name}: {e}");
                super::EXIT_BAD_INPUT
            })?;
        let path = dir.join(format!("{name}.json"));
        std::fs::create_dir_all(dir)
            .and_then(|_| {
                std::fs::write(
                    &path,
                    serde_json::to_string(&export(&spec, &problem)).unwrap_or_default(),
                )
            })
            .map_err(|e| {
                errln!("error: writing {}: {e}", path.display());
                super::EXIT_BAD_INPUT
            })?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}

/// What the benchmark measured: every row, every full search, and the
/// gaitopt/Ipopt time ratios of starts that reached the same optimum.
#[derive(Default)]
struct Measured {
    rows: Vec<Row>,
    searches: Vec<SearchRow>,
    ratios: Vec<f64>,
}

/// The per-start rows and full searches of the selected cases, printed
/// as they come, then the ratios and the JSON.
fn measure(args: &BenchArgs, selected: &[BenchCase]) -> Result<(), i32> {
    outln!(
        "{:<13} {:>5} {:<13} {:<15} {:>6} {:>6} {:>10} {:>11} {:>11}",
        "case",
        "start",
        "solver",
        "status",
        "iter",
        "fact",
        "time [s]",
        "objective",
        "W+"
    );
    let mut m = Measured::default();
    for case in selected {
        let spec = spec_of(args, case);
        let per_start = if args.search_only { 0 } else { args.starts };
        for i in 0..per_start {
            start_row(args, case, &spec, i, &mut m)?;
        }
        if !args.skip_search {
            let r = search_row(case.name, &spec).map_err(|e| {
                errln!("error: {}: full search: {e}", case.name);
                1
            })?;
            print_search(&r);
            m.searches.push(r);
        }
    }
    print_ratios(&m.ratios);
    if let Some(p) = &args.json {
        let doc = serde_json::json!({"starts": m.rows, "searches": m.searches});
        let text = serde_json::to_string_pretty(&doc).unwrap_or_default();
        std::fs::write(p, text).map_err(|e| {
            errln!("error: writing {}: {e}", p.display());
            super::EXIT_BAD_INPUT
        })?;
    }
    Ok(())
}

/// Start `i` of `case` solved alone, the fastest of `--repeat` runs, and
/// (with `--casadi-python`) by CasADi + Ipopt from the same point.
fn start_row(
    args: &BenchArgs,
    case: &BenchCase,
    spec: &ProblemSpec,
    i: usize,
    m: &mut Measured,
) -> Result<(), i32> {
    let (name, structure) = (case.name, &case.structure);
    let start = start_spec_for(i, spec, structure);
    let problem = transcribe(spec, structure, start).map_err(|e| {
        errln!("error: {name}: {e}");
        super::EXIT_BAD_INPUT
    })?;
    // the spec's iteration limit, as the search uses it
    let mut opts = nlp::Options {
        max_iter: spec.solver.max_iterations,
        verbose: args.verbose,
        ..nlp::Options::default()
    };
    cold_start_options(&mut opts, start);
    let mut best: Option<(f64, nlp::Report)> = None;
    for _ in 0..args.repeat {
        let t0 = Instant::now();
        let r = nlp::solve(&problem, &opts).map_err(|e| {
            errln!("error: {e}");
            1
        })?;
        let t = t0.elapsed().as_secs_f64();
        if best.as_ref().is_none_or(|(b, _)| t < *b) {
            best = Some((t, r));
        }
    }
    let (t, r) = best.expect("repeat >= 1");
    let (wp, _) = problem.work(&r.x);
    let row = Row {
        case: name.into(),
        start: i,
        solver: "gaitopt".into(),
        status: r.status.to_string(),
        iterations: r.stats.iterations,
        factorizations: Some(r.stats.factorizations),
        wall_time_s: t,
        objective: r.objective,
        positive_work: wp,
    };
    print_row(&row);
    if let Some(py) = args.casadi_python.as_ref().filter(|_| case.casadi) {
        compare_casadi(args, py, (spec, &problem), &row, r.status.is_success(), m);
    }
    m.rows.push(row);
    Ok(())
}

/// The CasADi + Ipopt row of the start of `ours`, and the time ratio when
/// both reached the same optimum (W⁺ within 0.5 %).
fn compare_casadi(
    args: &BenchArgs,
    py: &Path,
    (spec, problem): (&ProblemSpec, &GaitNlp),
    ours: &Row,
    ours_ok: bool,
    m: &mut Measured,
) {
    let mut c = match casadi(args, py, &export(spec, problem)) {
        Ok(c) => c,
        Err(e) => {
            errln!("casadi comparison failed: {e}");
            return;
        }
    };
    c.case = ours.case.clone();
    c.start = ours.start;
    print_row(&c);
    if c.status == "converged" && ours_ok {
        let wp = ours.positive_work;
        let same = (c.positive_work - wp).abs() <= 0.005 * wp.abs().max(1e-9);
        let ratio = ours.wall_time_s / c.wall_time_s;
        outln!(
            "{:<11} {:>5} ratio gaitopt/ipopt = {ratio:.3}{}",
            ours.case,
            ours.start,
            if same {
                ""
            } else {
                "  (different local optima: W+ differs by > 0.5 %)"
            }
        );
        if same {
            m.ratios.push(ratio);
        }
    }
    m.rows.push(c);
}

/// The time ratios' geometric mean, median and maximum.
fn print_ratios(ratios: &[f64]) {
    if ratios.is_empty() {
        return;
    }
    let mut s = ratios.to_vec();
    s.sort_by(f64::total_cmp);
    let geo = (s.iter().map(|r| r.ln()).sum::<f64>() / s.len() as f64).exp();
    outln!(
        "time ratio gaitopt/ipopt at equal W+: geometric mean {:.3}, median {:.3}, max {:.3} over {} starts",
        geo,
        s[s.len() / 2],
        s[s.len() - 1],
        s.len()
    );
}

/// One case's full default search (every structure × every start, pruning
/// on), as `gaitopt solve` runs it.
#[derive(Debug, Serialize)]
struct SearchRow {
    case: String,
    /// Wall time of the whole search, s.
    wall_time_s: f64,
    /// Winning structure.
    structure: String,
    /// Smoothed objective of the winner.
    objective: f64,
    /// Starts run.
    starts: usize,
    /// Iterations summed over every start.
    iterations: usize,
    /// Starts that ended at the iteration limit.
    at_iteration_limit: usize,
    /// Wall time of the slowest start, s.
    slowest_start_s: f64,
    /// Cross-structure polish starts among `starts`.
    polish_starts: usize,
    /// The structure the winner was mapped from, if a polish start won.
    winner_polished_from: Option<String>,
}

fn search_row(name: &str, spec: &ProblemSpec) -> Result<SearchRow, String> {
    let t0 = Instant::now();
    let sol = optimize(spec, &SearchOptions::default(), &|_| {}).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    Ok(SearchRow {
        case: name.into(),
        wall_time_s: wall,
        structure: sol.gait.structure.clone(),
        objective: sol.gait.objective,
        starts: sol.starts.len(),
        iterations: sol.starts.iter().map(|s| s.iterations).sum(),
        at_iteration_limit: sol
            .starts
            .iter()
            .filter(|s| s.status == nlp::Status::IterationLimit)
            .count(),
        slowest_start_s: sol.starts.iter().map(|s| s.wall_time_s).fold(0.0, f64::max),
        polish_starts: sol
            .starts
            .iter()
            .filter(|s| s.polished_from.is_some())
            .count(),
        winner_polished_from: sol.polished_from.clone(),
    })
}

fn print_search(r: &SearchRow) {
    outln!(
        "{:<13} full search {:>8.3} s  winner {} smoothed objective {:.6}{}; {} starts run ({} polish), {} iterations, {} at the iteration limit, slowest start {:.3} s",
        r.case,
        r.wall_time_s,
        r.structure,
        r.objective,
        r.winner_polished_from
            .as_deref()
            .map_or(String::new(), |f| format!(" (a polish start, mapped from the optimum of {f})")),
        r.starts,
        r.polish_starts,
        r.iterations,
        r.at_iteration_limit,
        r.slowest_start_s
    );
}

fn print_row(r: &Row) {
    outln!(
        "{:<13} {:>5} {:<13} {:<15} {:>6} {:>6} {:>10.4} {:>11.6} {:>11.6}",
        r.case,
        r.start,
        r.solver,
        r.status,
        r.iterations,
        r.factorizations
            .map(|f| f.to_string())
            .unwrap_or_else(|| "-".into()),
        r.wall_time_s,
        r.objective,
        r.positive_work
    );
}
