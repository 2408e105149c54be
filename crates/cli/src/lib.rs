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
pub mod reproduce;
pub mod robot;
pub mod shm;
pub mod sweep;
pub mod view;
pub mod viewer;

use clap::{Args, Parser, Subcommand};
use gaitopt::search::{optimize, ProgressEvent, SearchError, SearchOptions, Solution};
use gaitopt::spec::{ProblemSpec, SpecError, StructureChoice};
use indicatif::{ProgressBar, ProgressStyle};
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

/// Problem flags shared by every command that poses a problem. Each overrides
/// the same field of `--config`.
#[derive(Debug, Args, Clone, Default)]
pub struct ProblemArgs {
    /// TOML problem spec (e.g. config/cases/fig04a_walk.toml). Flags override its fields.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Leg model: telescoping, kneed, springy-telescoping, springy-kneed. [default: telescoping]
    #[arg(long)]
    pub model: Option<String>,
    /// Series spring stiffness k of the springy models, in m·g/l (leg force per
    /// unit compression; for springy-kneed, knee moment per radian). [default: 16]
    #[arg(long, allow_hyphen_values = true, visible_alias = "k")]
    pub stiffness: Option<f64>,
    /// ε of the knee-singularity regularisation (supplement §2.3). [default: 1e-6]
    #[arg(long, allow_hyphen_values = true)]
    pub knee_regularization: Option<f64>,
    /// Cost: work, generalized, minetti-alexander, force-power, or a weighted
    /// sum such as "0.9*work + 0.1*force-power". [default: work]
    #[arg(long)]
    pub cost: Option<String>,
    /// Exponent β of the force-power cost ∫ F_m^β dt (on |M| for kneed legs). [default: 2]
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// g(v) of the generalized cost ∫ F_m g(v_m) dt: "v^2", "(v-0.5)^2", a
    /// polynomial like "0.1 + v^2", or "minetti-alexander". [default: v^2]
    #[arg(long)]
    pub g: Option<String>,
    /// Constant added to g (a linear force cost), per unit force. [default: 0]
    #[arg(long, allow_hyphen_values = true)]
    pub g_constant: Option<f64>,
    /// Muscle isometric force F0 (body weights; knee moment for kneed legs). [no default]
    #[arg(long, allow_hyphen_values = true)]
    pub f0: Option<f64>,
    /// Muscle maximum shortening velocity v_max (√(g l); rad·√(g/l) for kneed legs). [no default]
    #[arg(long, allow_hyphen_values = true)]
    pub vmax: Option<f64>,
    /// Hill curvature G of the Minetti–Alexander muscle. [default: 4]
    #[arg(long, allow_hyphen_values = true)]
    pub curvature: Option<f64>,
    /// Force–velocity bound: linear (F_m ≤ F0 (1 − v_m/v_max); eq. 8.1 for the
    /// knee) or minetti-alexander. Needs --f0 and --vmax. [default: none]
    #[arg(long)]
    pub force_velocity: Option<String>,
    /// Bound on the knee moment |M| (kneed models), body weight × leg length. [default: none]
    #[arg(long, allow_hyphen_values = true)]
    pub max_knee_moment: Option<f64>,
    /// Minimum leg length l_min during stance, leg lengths. [default: none]
    #[arg(long, allow_hyphen_values = true, visible_alias = "min-leg-length")]
    pub lmin: Option<f64>,
    /// Force-rate bound |Ḟ| ≤ r, body weights per √(l/g); forces then start and
    /// end each stance at 0. [default: none; 20 for springy models]
    #[arg(long, allow_hyphen_values = true)]
    pub force_rate_max: Option<f64>,
    /// Second-derivative bound |F̈| ≤ q, body weights per (l/g). [default: none]
    #[arg(long, allow_hyphen_values = true)]
    pub force_accel_max: Option<f64>,
    /// Impose left–right symmetry (stance 2 = stance 1 shifted by D/2).
    #[arg(long)]
    pub symmetric: bool,
    /// Average speed V in √(g·l), in (0, 10]. [default: 0.39 without --config]
    #[arg(long, allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Stride length D in leg lengths, in (0, 10]; or `free`: D is optimised
    /// at the given speed (in [--stride-min, --stride-max]) and the cost of
    /// transport (cost / D) is minimised. [default: 1.36 without --config]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length")]
    pub stride: Option<String>,
    /// Lower bound of a free stride length (--stride free), leg lengths. [default: 0.2]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length-min")]
    pub stride_min: Option<f64>,
    /// Upper bound of a free stride length (--stride free), leg lengths. [default: 4]
    #[arg(long, allow_hyphen_values = true, visible_alias = "stride-length-max")]
    pub stride_max: Option<f64>,
    /// Maximum leg force F_max in body weights, in (0, 100]. [default: 3]
    #[arg(long, allow_hyphen_values = true, visible_alias = "max-leg-force")]
    pub fmax: Option<f64>,
    /// Maximum leg length l_max in leg lengths, in [0.5, 1]. [default: 1]
    #[arg(long, allow_hyphen_values = true, visible_alias = "max-leg-length")]
    pub lmax: Option<f64>,
    /// Gait structure: auto, or a primary structure such as "s1 d s2 d". [default: auto]
    #[arg(long)]
    pub structure: Option<String>,
    /// Collocation intervals per single-stance phase, in [4, 2000]. [default: 240]
    #[arg(long)]
    pub intervals: Option<usize>,
    /// Collocation intervals per double-stance phase. [default: max(4, intervals/4)]
    #[arg(long)]
    pub double_intervals: Option<usize>,
    /// Starts per structure, in [1, 256]. [default: 3]
    #[arg(long)]
    pub starts: Option<usize>,
    /// Seed for the perturbed starts beyond the first three. [default: 0]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Smoothing ε of [P]± (dimensionless power), in (0, 1]. [default: 0.01]
    #[arg(long, allow_hyphen_values = true, visible_alias = "epsilon")]
    pub smoothing: Option<f64>,
    /// Inverse efficiency of positive work, ≥ 0. [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub b1: Option<f64>,
    /// Inverse efficiency of negative work, ≥ 0. [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    pub b2: Option<f64>,
    /// Shortest single stance ε_t in √(l/g). [default: 0.01]
    #[arg(long, allow_hyphen_values = true)]
    pub min_stance_time: Option<f64>,
    /// Interior-point iteration limit per start. [default: 3000]
    #[arg(long)]
    pub max_iter: Option<usize>,
    /// Wall-time limit per start, seconds. [default: none]
    #[arg(long, allow_hyphen_values = true, value_name = "SECS")]
    pub time_limit: Option<f64>,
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

fn bad(field: &'static str, value: &str, allowed: &str) -> SpecError {
    SpecError::Invalid {
        field,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

impl ProblemArgs {
    /// The spec these flags describe: `--config` (or the built-in default
    /// case) with every given flag applied, validated.
    pub fn to_spec(&self) -> Result<ProblemSpec, SpecError> {
        self.to_spec_with_warnings().map(|(s, _)| s)
    }

    /// As [`ProblemArgs::to_spec`], with the warnings to print: flags and
    /// config fields that have no effect, and what the flags dropped.
    ///
    /// A preset's `[meta]` (its name, figure and claim) survives only if the
    /// flags leave its problem unchanged: solver settings
    /// ([`gaitopt::spec::SOLVER_SETTINGS`]) may change, anything else drops it.
    pub fn to_spec_with_warnings(&self) -> Result<(ProblemSpec, Vec<String>), SpecError> {
        let mut s = match &self.config {
            Some(p) => ProblemSpec::from_toml_file(p)?,
            None => ProblemSpec::default_case(),
        };
        let base = s.clone();
        let mut warnings = Vec::new();
        if let Some(m) = &self.model {
            use gaitopt::model::ModelKind;
            let kind = ModelKind::parse(m).ok_or_else(|| {
                bad(
                    "model",
                    m,
                    "must be one of: telescoping, kneed, springy-telescoping, springy-kneed",
                )
            })?;
            // a spring or knee setting of the config that the new leg lacks
            // is dropped, loudly; the same setting given as a flag is an error
            let springy = matches!(
                kind,
                ModelKind::SpringyTelescoping | ModelKind::SpringyKneed
            );
            let kneed = matches!(kind, ModelKind::Kneed | ModelKind::SpringyKneed);
            if !springy && self.stiffness.is_none() {
                if let Some(k) = s.model.stiffness.take() {
                    warnings.push(format!(
                        "`--model {kind}` drops the config's `model.stiffness` = {k} (a {kind} leg has no spring)"
                    ));
                }
            }
            if !kneed && self.knee_regularization.is_none() {
                if let Some(e) = s.model.knee_regularization.take() {
                    warnings.push(format!(
                        "`--model {kind}` drops the config's `model.knee_regularization` = {e} (a {kind} leg has no knee)"
                    ));
                }
            }
            s.model.kind = kind;
        }
        if let Some(c) = &self.cost {
            s.cost = c.parse().map_err(|e: String| bad("cost", c, &e))?;
        }
        if let Some(g) = &self.g {
            s.g = g.parse().map_err(|e: String| bad("g", g, &e))?;
        }
        if let Some(fv) = &self.force_velocity {
            s.force_velocity = Some(match fv.as_str() {
                "linear" => gaitopt::spec::ForceVelocityKind::Linear,
                "minetti-alexander" => gaitopt::spec::ForceVelocityKind::MinettiAlexander,
                _ => {
                    return Err(bad(
                        "force_velocity",
                        fv,
                        "must be linear or minetti-alexander",
                    ))
                }
            });
        }
        if self.stiffness.is_some() {
            s.model.stiffness = self.stiffness;
        }
        if self.knee_regularization.is_some() {
            s.model.knee_regularization = self.knee_regularization;
        }
        macro_rules! set_opt {
            ($flag:ident, $field:ident) => {
                if self.$flag.is_some() {
                    s.$field = self.$flag;
                }
            };
        }
        set_opt!(f0, f0);
        set_opt!(vmax, vmax);
        set_opt!(max_knee_moment, max_knee_moment);
        set_opt!(lmin, min_leg_length);
        set_opt!(force_rate_max, force_rate_max);
        set_opt!(force_accel_max, force_accel_max);
        if self.symmetric {
            s.symmetric = true;
        }
        macro_rules! set {
            ($flag:ident, $field:ident) => {
                if let Some(v) = self.$flag {
                    s.$field = v;
                }
            };
        }
        set!(speed, speed);
        if let Some(d) = &self.stride {
            if d.trim() == "free" {
                s.free_stride = true;
            } else {
                s.free_stride = false;
                s.stride_length = d.trim().parse::<f64>().map_err(|_| {
                    bad(
                        "stride_length",
                        d,
                        "must be a number in (0, 10] (leg lengths) or `free`",
                    )
                })?;
            }
        }
        set_opt!(stride_min, stride_length_min);
        set_opt!(stride_max, stride_length_max);
        if s.free_stride {
            // the initial D follows the final speed and bounds
            s.stride_length = s.initial_stride_length();
        }
        set!(fmax, max_leg_force);
        set!(lmax, max_leg_length);
        set!(intervals, intervals);
        set!(starts, starts);
        set!(seed, seed);
        set!(smoothing, smoothing);
        set!(b1, b1);
        set!(b2, b2);
        set!(min_stance_time, min_stance_time);
        set!(max_iter, max_iterations);
        set!(beta, beta);
        set!(g_constant, g_constant);
        set!(curvature, curvature);
        if let Some(d) = self.double_intervals {
            s.double_intervals = Some(d);
        }
        if let Some(t) = self.time_limit {
            s.time_limit_s = Some(t);
        }
        if let Some(st) = &self.structure {
            s.structure = st
                .parse::<StructureChoice>()
                .map_err(|e| bad("structure", st, &e))?;
        }
        s.validate()?;
        if s.meta.is_some() && !s.same_problem(&base) {
            s.meta = None;
        }
        let explicit: Vec<&str> = [
            ("beta", self.beta.is_some()),
            ("g", self.g.is_some()),
            ("g_constant", self.g_constant.is_some()),
            ("b1", self.b1.is_some()),
            ("b2", self.b2.is_some()),
            ("smoothing", self.smoothing.is_some()),
            ("f0", self.f0.is_some()),
            ("vmax", self.vmax.is_some()),
            ("curvature", self.curvature.is_some()),
            ("double_intervals", self.double_intervals.is_some()),
        ]
        .into_iter()
        .filter(|(_, given)| *given)
        .map(|(f, _)| f)
        .collect();
        warnings.extend(s.warnings(&explicit));
        Ok((s, warnings))
    }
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
        spec.starts,
        spec.intervals
    );
    let opts = SearchOptions {
        threads: args.threads,
        verbose: args.verbose,
        cancel: None,
        deadline: None,
        keep_dominated_starts: false,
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
        .unwrap_or_else(|| format!("V = {}, D = {}", spec.speed, spec.stride_length));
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
        "  cost         {:.6} per stride (metabolic, exact), cost of transport {:.6}; smoothed objective {:.6}",
        g.metabolic_cost, g.cost_of_transport, g.objective
    );
    if let Some(fs) = &g.free_stride {
        let _ = writeln!(
            o,
            "  free stride  optimal D = {:.4} leg lengths (T = {:.4}) in [{}, {}]{}; minimised cost of transport (smoothed) {:.6}",
            fs.stride_length,
            fs.period,
            fs.stride_length_min,
            fs.stride_length_max,
            fs.active_bound
                .as_deref()
                .map_or(String::new(), |b| format!(", at the bound {b} (active)")),
            fs.smoothed_cost_of_transport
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
        "  resimulation max defect {:.2e}; W+ {:.6} ({rel:+.2} % vs collocation)",
        r.max_defect, r.positive_work
    );
    for st in &sol.structures_tried {
        let c = st
            .best_cost
            .map(|c| format!("{c:.6}"))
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
