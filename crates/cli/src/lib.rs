#![allow(clippy::too_many_lines)] // until its long command functions are split
//! The `gaitopt` command line.

/// `outln!` that never panics: a full or closed stdout is ignored.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}
/// `print!` that never panics.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let mut o = std::io::stdout();
        let _ = write!(o, $($t)*);
        let _ = o.flush();
    }};
}
/// `errln!` that never panics: a full or closed stderr is ignored (the
/// exit code still tells).
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

pub mod bench;
pub mod bench_sweep;
pub mod library;
pub mod output;
pub mod problem;
pub mod reproduce;
pub mod robot;
pub mod shm;
pub mod sweep;
pub mod view;
pub mod viewer;

use clap::{Args, Parser, Subcommand};
use gaitopt::search::{optimize, ProgressEvent, SearchError, SearchOptions, Solution};
use indicatif::{ProgressBar, ProgressStyle};
pub use problem::ProblemArgs;
use std::path::PathBuf;

/// Exit code for a bad flag, config file or spec value.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code when no gait was found (infeasible, or no start converged).
pub const EXIT_NO_GAIT: i32 = 1;

/// Energy-optimal gaits of simple biped models (Srinivasan 2011).
///
/// All quantities are non-dimensional: leg length, body mass and gravity are 1,
/// so speeds are in √(g l), lengths in leg lengths, forces in body weights and
/// times in √(l/g).
#[derive(Debug, Parser)]
#[command(name = "gaitopt", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Find the energy-optimal periodic gait for one speed and stride length.
    #[command(allow_negative_numbers = true)]
    Solve(Box<SolveArgs>),
    /// Benchmark the standard cases (figs 4a and 4d), optionally against CasADi + Ipopt.
    Bench(bench::BenchArgs),
    /// Reproduce the paper's figure cases (config/cases) in parallel: JSON,
    /// SVG and a summary.md of each claim beside the measured numbers.
    Reproduce(reproduce::ReproduceArgs),
    /// Write a self-contained HTML page that animates a gait JSON, with linked
    /// plots (no network; opens from file://).
    View(view::ViewArgs),
    /// Solve a grid of points over numeric spec fields (speed, stride_length,
    /// stiffness, …) for several structures: points.csv/.parquet, gaits/,
    /// resumable, shardable; `sweep merge` joins shards.
    Sweep(Box<sweep::SweepArgs>),
    /// Gait libraries over speed for a robot (build, cache, show).
    Library(Box<library::LibraryArgs>),
}

/// `gaitopt solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The problem flags.
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The robot flags (SI units).
    #[command(flatten)]
    pub robot: robot::RobotArgs,
    /// Write gait.json, gait.csv, gait.svg and gait.html into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write the full result as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the sampled trajectories as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write an SVG plot (COM path and leg forces).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write the animated HTML viewer (self-contained; also gait.html under --out).
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// Worker threads for the multi-start search, in [1, 256]. [default: all cores]
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the interior-point iteration log of every start (stderr).
    #[arg(long)]
    pub verbose: bool,
    /// Skip the cross-structure polish (every other structure started once from the multi-start's winner); it only applies when the search tries more than one structure.
    #[arg(long)]
    pub no_polish: bool,
    /// More certainty for more time: four times the starts per structure
    /// (at least 12), none pruned, and the cross-structure polish; the
    /// summary prints what it cost. Conflicts with --no-polish.
    #[arg(long, conflicts_with = "no_polish")]
    pub thorough: bool,
    /// Print nothing but errors and warnings.
    #[arg(long, short)]
    pub quiet: bool,
    /// Publish the gait zero-copy on an iceoryx2 shared-memory service (docs/shm.md), then serve late consumers for --linger seconds. Exit code 3 if publishing fails.
    #[arg(long)]
    pub publish_shm: bool,
    /// Service name for --publish-shm. [default: gaitopt/optimal_gait]
    #[arg(long, value_name = "NAME", requires = "publish_shm")]
    pub shm_service: Option<String>,
    /// With --publish-shm: seconds to stay up after publishing, serving consumers that connect late; 0 exits at once, inf waits for SIGINT/SIGTERM. [default: 5]
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "SECS",
        requires = "publish_shm"
    )]
    pub linger: Option<f64>,
}

/// Run the CLI; returns the process exit code.
pub fn run(cli: Cli) -> i32 {
    match cli.command {
        Command::Solve(a) => solve(*a),
        Command::Bench(a) => bench::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::View(a) => view::run(a),
        Command::Sweep(a) => sweep::run(*a),
        Command::Library(a) => library::run(*a),
    }
}

/// The fewest starts per structure of `solve --thorough`, the count the
/// best-known optima of `tests/data/best_known.json` were found with.
const THOROUGH_MIN_STARTS: usize = 12;

fn solve(args: SolveArgs) -> i32 {
    let mut spec = match args.problem.to_spec_with_warnings() {
        Ok((s, warnings)) => {
            for w in warnings {
                errln!("warning: {w}");
            }
            s
        }
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let robot = match args.robot.apply(&args.problem, &mut spec) {
        Ok(r) => r,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let shm_plan = if args.publish_shm {
        match shm::plan(args.shm_service.as_deref(), args.linger, &spec) {
            Ok(p) => Some(p),
            Err(e) => {
                errln!("error: {e}");
                return EXIT_BAD_INPUT;
            }
        }
    } else {
        None
    };
    if let Some(t) = args.threads.filter(|t| !(1..=256).contains(t)) {
        errln!("error: invalid `threads` = {t}: must be an integer in [1, 256]");
        return EXIT_BAD_INPUT;
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} starts {msg}",
        )
        .expect("static template"),
    );
    let progress = |ev: &ProgressEvent| match ev {
        ProgressEvent::Started { total } => bar.set_length(*total as u64),
        ProgressEvent::StartFinished { best, outcome, .. } => {
            bar.inc(1);
            if let Some((c, s)) = best {
                bar.set_message(format!(
                    "best {c:.5} ({s}); last: {} {}",
                    outcome.structure, outcome.status
                ));
            }
        }
    };
    tracing::info!(
        "solving {} structure(s) × {} start(s) at {} intervals per stance",
        spec.structures().len(),
        spec.solver.starts,
        spec.solver.intervals
    );
    let default_starts = spec.solver.starts;
    if args.thorough {
        spec.solver.starts = (4 * default_starts).max(THOROUGH_MIN_STARTS);
    }
    let opts = SearchOptions {
        threads: args.threads,
        verbose: args.verbose,
        cancel: None,
        deadline: None,
        keep_dominated_starts: args.thorough,
        cross_structure_polish: !args.no_polish,
    };
    if args.no_polish && spec.structures().len() < 2 {
        errln!("warning: --no-polish has no effect: the search tries one structure only");
    }
    let result = optimize(&spec, &opts, &progress);
    bar.finish_and_clear();
    let sol = match result {
        Ok(s) => s,
        Err(SearchError::Spec(e)) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
        Err(e) => {
            errln!("status: {}", e.status());
            errln!("error: {e}");
            // record the failure where the result would have gone; no fake gait
            let path = args
                .json
                .clone()
                .or_else(|| args.out.as_ref().map(|d| d.join("gait.json")));
            if let Some(p) = path {
                let doc = serde_json::json!({"status": e.status(), "message": e.to_string(), "spec": spec});
                if let Err(err) = output::write_value(&doc, &p) {
                    errln!("error: {err:#}");
                }
            }
            return EXIT_NO_GAIT;
        }
    };
    if args.thorough && !args.quiet {
        errln!(
            "thorough: {} starts per structure (the default search runs {default_starts}), {} starts run, none pruned, {:.2} s",
            spec.solver.starts,
            sol.starts.len(),
            sol.total_wall_time_s
        );
    }
    if !args.quiet {
        out!("{}", summary(&sol));
        if let Some(r) = robot.as_ref().filter(|r| args.robot.si_summary(Some(r))) {
            out!("{}", output::units_summary(&sol, r));
        }
    }
    let mut outputs = Vec::new();
    if let Some(dir) = &args.out {
        outputs.push((dir.join("gait.json"), 0));
        outputs.push((dir.join("gait.csv"), 1));
        outputs.push((dir.join("gait.svg"), 2));
        outputs.push((dir.join("gait.html"), 3));
    }
    if let Some(p) = &args.json {
        outputs.push((p.clone(), 0));
    }
    if let Some(p) = &args.csv {
        outputs.push((p.clone(), 1));
    }
    if let Some(p) = &args.plot {
        outputs.push((p.clone(), 2));
    }
    if let Some(p) = &args.html {
        outputs.push((p.clone(), 3));
    }
    let title = spec
        .meta
        .as_ref()
        .map(|m| m.name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| format!("V = {}, D = {}", spec.speed, spec.stride_length()));
    for (path, kind) in outputs {
        let r = match kind {
            0 => output::write_json_units(&sol, robot.as_ref(), &path),
            1 => output::write_csv_units(&sol.gait, robot.as_ref(), &path),
            2 => output::write_plot(&sol, &title, &path),
            _ => crate::viewer::page_from_solution(&sol).and_then(|h| view::write_page(&h, &path)),
        };
        match r {
            Ok(()) => {
                if !args.quiet {
                    outln!("wrote {}", path.display());
                }
            }
            Err(e) => {
                errln!("error: {e:#}");
                return EXIT_BAD_INPUT;
            }
        }
    }
    if let Some(plan) = &shm_plan {
        return shm::publish(plan, &sol, args.quiet);
    }
    0
}

/// The human-readable summary of a solution.
pub fn summary(sol: &Solution) -> String {
    use std::fmt::Write;
    let g = &sol.gait;
    let v = sol.speed;
    let d = sol.stride_length;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "gaitopt: {} biped, {} cost, V = {v}, D = {d} (T = {:.4})",
        sol.model, sol.cost_model, sol.period
    );
    if let Some(m) = &sol.spec.meta {
        if !m.claim.is_empty() {
            let _ = writeln!(
                o,
                "  case         {} (fig. {}): {}",
                m.name, m.figure, m.claim
            );
        }
    }
    let _ = writeln!(
        o,
        "  gait         {} (structure {})   ({} of {} starts within 0.1 % of the best{})",
        g.gait_class,
        g.structure,
        sol.starts_at_best,
        sol.starts.len(),
        if sol.distinct_gaits_at_best > 1 {
            format!(
                ", reaching {} different gaits at equal cost: a degenerate optimum",
                sol.distinct_gaits_at_best
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        o,
        "  cost         {:.6} per stride (metabolic, unsmoothed), cost of transport {:.6}; solved {}, objective {:.6}",
        g.metabolic_cost,
        g.cost_of_transport,
        g.formulation_label(),
        g.objective
    );
    if let Some(fs) = &g.free_stride {
        let _ = writeln!(
            o,
            "  free stride  optimal D = {:.4} leg lengths (T = {:.4}) in [{}, {}]{}; minimised cost of transport ({}) {:.6}",
            fs.stride_length,
            fs.period,
            fs.stride_length_min,
            fs.stride_length_max,
            fs.active_bound
                .as_deref()
                .map_or(String::new(), |b| format!(", at the bound {b} (active)")),
            g.cost_formulation,
            fs.minimised_cost_of_transport
        );
    }
    let pruned = sol
        .starts
        .iter()
        .filter(|s| s.status == gaitopt::nlp::Status::Pruned)
        .count();
    if pruned > 0 {
        let _ = writeln!(
            o,
            "  search       {pruned} start(s) pruned: dominated by the best found (not failures)"
        );
    }
    let polished = sol
        .starts
        .iter()
        .filter(|s| s.polished_from.is_some())
        .count();
    if polished > 0 {
        let _ = writeln!(
            o,
            "  polish       {polished} cross-structure polish start(s){}",
            sol.polished_from.as_deref().map_or(
                "; the winner is a multi-start start".to_string(),
                |f| format!("; the WINNER came from a polish, mapped from the optimum of `{f}`")
            )
        );
    }
    let walk = v * v * d * d / 16.0;
    let run = d * d / (16.0 * v * v);
    let _ = writeln!(
        o,
        "  W+ / W-      {:.6} / {:.6}   (impulsive limits: walking V²D²/16 = {walk:.6}, running D²/16V² = {run:.6})",
        g.positive_work, g.negative_work
    );
    let phases: Vec<String> = g
        .phases
        .iter()
        .map(|p| format!("{} {:.4}", p.kind, p.duration))
        .collect();
    if g.leg_positive_work > g.positive_work * 1.01 + 1e-12 || g.work_free {
        let _ = writeln!(
            o,
            "  muscle work  W+ {:.6}, W- {:.6} vs the legs' {:.6}{}",
            g.positive_work,
            g.negative_work,
            g.leg_positive_work,
            if g.work_free {
                " — work-free: the springs do the work (a spring-mass gait)"
            } else {
                ""
            }
        );
    }
    let bound: Vec<String> = g
        .active_constraints
        .iter()
        .filter(|a| a.active_fraction > 0.0)
        .map(|a| format!("{} {:.0} %", a.name, 100.0 * a.active_fraction))
        .collect();
    if !bound.is_empty() {
        let _ = writeln!(o, "  active       {} of stance nodes", bound.join(", "));
    }
    let _ = writeln!(
        o,
        "  phases       {}   (double support {:.2} %, flight {:.2} % of T)",
        phases.join(", "),
        100.0 * g.double_support_fraction,
        100.0 * g.flight_fraction
    );
    let _ = writeln!(
        o,
        "  feet         x_c1 = {:.5}, x_c2 = {:.5};  peak leg force {:.4}",
        g.foot_positions[0], g.foot_positions[1], g.peak_leg_force
    );
    let _ = writeln!(
        o,
        "  symmetric    {} (asymmetry {:.2} %)",
        if g.symmetric { "yes" } else { "no" },
        100.0 * g.symmetry_error
    );
    let s = &sol.solver;
    let _ = writeln!(
        o,
        "  solver       {} in {} iterations, {} factorizations; KKT error {:.1e}, infeasibility {:.1e}; {:.3} s ({:.3} s eval, {:.3} s linear algebra); n = {}, m = {}",
        s.status, s.iterations, s.factorizations, s.kkt_residual, s.primal_infeasibility,
        s.wall_time_s, s.eval_time_s, s.linear_solver_time_s, s.variables, s.constraints
    );
    let r = &sol.resimulation;
    let rel = if g.positive_work > 0.0 {
        100.0 * (r.positive_work - g.positive_work) / g.positive_work
    } else {
        0.0
    };
    let _ = writeln!(
        o,
        "  resimulation max defect {:.2e}; W+ {:.6} ({rel:+.2} % vs collocation){}",
        r.max_defect,
        r.positive_work,
        if r.resolved {
            ""
        } else {
            "\n  warning      the collocation does not resolve this gait's work (no resolved start \
             was found): its cost is a discretisation artefact; raise --intervals"
        }
    );
    for st in &sol.structures_tried {
        let c = st
            .best_cost
            .map(|c| {
                let note = if st.resolved == Some(false) {
                    " (unresolved: its resimulated work disagrees)"
                } else {
                    ""
                };
                format!("{c:.6}{note}")
            })
            .unwrap_or_else(|| "no converged start".into());
        let _ = writeln!(
            o,
            "  tried        {:<10} {}  ({}/{} starts succeeded)",
            st.structure, c, st.successful_starts, st.starts
        );
    }
    let _ = writeln!(o, "  total time   {:.3} s", sol.total_wall_time_s);
    o
}
