//! `gaitopt solve`: one search, its summary, its files.

use super::problem::ProblemArgs;
use super::robot::{RobotArgs, SiPointArgs};
use super::summary::quantity::short;
use super::{output, shm, view, EXIT_BAD_INPUT, EXIT_NO_GAIT};
use clap::Args;
use gaitopt::search::{optimize, ProgressEvent, SearchError, SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;
use gaitopt_sweep::reference::units::Robot;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// `gaitopt solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The problem flags.
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The robot flags (SI units).
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Speed and stride in SI (with a robot).
    #[command(flatten)]
    pub si: SiPointArgs,
    /// Write gait.json, gait.csv, gait.svg and gait.html into this directory.
    #[arg(long, value_name = "DIR", help_heading = "Output")]
    pub out: Option<PathBuf>,
    /// Write the full result as JSON (non-dimensional; with a robot, plus SI
    /// copies in a `units` block).
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub json: Option<PathBuf>,
    /// Write the sampled trajectories as CSV (non-dimensional columns; with a
    /// robot, plus unit-suffixed SI columns).
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub csv: Option<PathBuf>,
    /// Write an SVG plot (COM path and leg forces).
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub plot: Option<PathBuf>,
    /// Write the animated HTML viewer (self-contained; also gait.html under --out).
    #[arg(long, value_name = "FILE", help_heading = "Output")]
    pub html: Option<PathBuf>,
    /// Worker threads for the multi-start search, in [1, 256]. [default: all cores]
    #[arg(long, help_heading = "Search")]
    pub threads: Option<usize>,
    /// Print the interior-point iteration log of every start (stderr).
    #[arg(long, help_heading = "Search")]
    pub verbose: bool,
    /// Skip the cross-structure polish: every other structure started once
    /// from the multi-start's winner, plus one extra (probe) cold start per
    /// other structure. It only applies when the search tries more than one
    /// structure.
    #[arg(long, help_heading = "Search")]
    pub no_polish: bool,
    /// More certainty for more time: four times the starts per structure
    /// (at least 12), none pruned, and the cross-structure polish; the
    /// summary prints what it cost. Conflicts with --no-polish.
    #[arg(long, conflicts_with = "no_polish", help_heading = "Search")]
    pub thorough: bool,
    /// Print nothing but errors and warnings (no summary, no `wrote` lines).
    #[arg(long, short, help_heading = "Output")]
    pub quiet: bool,
    /// Publish the gait zero-copy on an iceoryx2 shared-memory service (docs/src/robots/shm.md), then serve late consumers for --linger seconds. Exit code 3 if publishing fails.
    #[arg(long, help_heading = "Output")]
    pub publish_shm: bool,
    /// Service name for --publish-shm. [default: gaitopt/optimal_gait]
    #[arg(
        long,
        value_name = "NAME",
        requires = "publish_shm",
        help_heading = "Output"
    )]
    pub shm_service: Option<String>,
    /// With --publish-shm: seconds to stay up after publishing, serving consumers that connect late; 0 exits at once, inf waits for SIGINT/SIGTERM. [default: 5]
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "SECS",
        requires = "publish_shm",
        help_heading = "Output"
    )]
    pub linger: Option<f64>,
}

/// The fewest starts per structure of `solve --thorough`, the count the
/// best-known optima of `tests/data/best_known.json` were found with.
const THOROUGH_MIN_STARTS: usize = 12;

/// What `solve` checked before searching.
struct Prepared {
    spec: ProblemSpec,
    /// The starts per structure of the default search (`--thorough` runs
    /// more).
    default_starts: usize,
    robot: Option<Robot>,
    shm_plan: Option<shm::Plan>,
}

/// Run `gaitopt solve`; returns the exit code.
pub fn run(args: &SolveArgs) -> i32 {
    let p = match prepare(args) {
        Ok(p) => p,
        Err(e) => {
            errln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let sol = match search(args, &p.spec) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if args.thorough && !args.quiet {
        errln!(
            "thorough: {} starts per structure (the default search runs {}), {} starts run, none pruned, {:.2} s",
            p.spec.solver.starts,
            p.default_starts,
            sol.starts.len(),
            sol.total_wall_time_s
        );
    }
    if !args.quiet {
        let si = args.robot.si_summary(p.robot.as_ref());
        out!("{}", super::summary::summary(&sol, p.robot.as_ref(), si));
    }
    if let Err(e) = write_outputs(args, &sol, &p) {
        errln!("error: {e:#}");
        return EXIT_BAD_INPUT;
    }
    if let Some(plan) = &p.shm_plan {
        return shm::publish(plan, &sol, args.quiet);
    }
    0
}

/// The spec, the robot and the shared-memory plan, every flag checked
/// (a bad one is an error naming it, exit 2); warnings are printed.
fn prepare(args: &SolveArgs) -> Result<Prepared, String> {
    let (mut spec, warnings) = args
        .problem
        .to_spec_with_warnings()
        .map_err(|e| e.to_string())?;
    for w in warnings {
        errln!("warning: {w}");
    }
    let robot = args
        .si
        .apply(&args.robot, &args.problem.point, &mut spec)
        .map_err(|e| e.to_string())?;
    let shm_plan = if args.publish_shm {
        Some(
            shm::plan(args.shm_service.as_deref(), args.linger, &spec)
                .map_err(|e| e.to_string())?,
        )
    } else {
        None
    };
    if let Some(t) = args.threads.filter(|t| !(1..=256).contains(t)) {
        return Err(format!(
            "invalid `threads` = {t}: must be an integer in [1, 256]"
        ));
    }
    if args.no_polish && spec.structures().len() < 2 {
        errln!("warning: --no-polish has no effect: the search tries one structure only");
    }
    let default_starts = spec.solver.starts;
    if args.thorough {
        spec.solver.starts = (4 * default_starts).max(THOROUGH_MIN_STARTS);
    }
    Ok(Prepared {
        spec,
        default_starts,
        robot,
        shm_plan,
    })
}

/// The progress bar of the starts (hidden with `--quiet`).
fn progress_bar(quiet: bool) -> ProgressBar {
    let bar = if quiet {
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
    bar
}

/// Run the search; on failure print why, record it where the result would
/// have gone (no fake gait), and return the exit code.
fn search(args: &SolveArgs, spec: &ProblemSpec) -> Result<Solution, i32> {
    let bar = progress_bar(args.quiet);
    let progress = |ev: &ProgressEvent| match ev {
        ProgressEvent::Started { total } => bar.set_length(*total as u64),
        ProgressEvent::StartFinished { best, outcome, .. } => {
            bar.inc(1);
            if let Some((c, s)) = best {
                bar.set_message(format!(
                    "best cost {c:.5} ({s}); last: {} {}",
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
    let opts = SearchOptions {
        threads: args.threads,
        verbose: args.verbose,
        cancel: None,
        deadline: None,
        keep_dominated_starts: args.thorough,
        cross_structure_polish: !args.no_polish,
    };
    let result = optimize(spec, &opts, &progress);
    bar.finish_and_clear();
    match result {
        Ok(s) => Ok(s),
        Err(SearchError::Spec(e)) => {
            errln!("error: {e}");
            Err(EXIT_BAD_INPUT)
        }
        Err(e) => {
            errln!("status: {}", e.status());
            errln!("error: {e}");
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
            Err(EXIT_NO_GAIT)
        }
    }
}

/// A result file kind.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Json,
    Csv,
    Plot,
    Html,
}

/// Write every file asked for (`--out`, `--json`, `--csv`, `--plot`,
/// `--html`), saying so unless `--quiet`; the first failure stops.
fn write_outputs(args: &SolveArgs, sol: &Solution, p: &Prepared) -> anyhow::Result<()> {
    let mut outputs = Vec::new();
    if let Some(dir) = &args.out {
        outputs.push((dir.join("gait.json"), Kind::Json));
        outputs.push((dir.join("gait.csv"), Kind::Csv));
        outputs.push((dir.join("gait.svg"), Kind::Plot));
        outputs.push((dir.join("gait.html"), Kind::Html));
    }
    for (path, kind) in [
        (&args.json, Kind::Json),
        (&args.csv, Kind::Csv),
        (&args.plot, Kind::Plot),
        (&args.html, Kind::Html),
    ] {
        if let Some(path) = path {
            outputs.push((path.clone(), kind));
        }
    }
    let title = p
        .spec
        .meta
        .as_ref()
        .map(|m| m.name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| format!("V = {}, D = {}", short(sol.speed), short(sol.stride_length)));
    let robot = p.robot.as_ref();
    for (path, kind) in outputs {
        match kind {
            Kind::Json => output::write_json_units(sol, robot, &path),
            Kind::Csv => output::write_csv_units(&sol.gait, robot, &path),
            Kind::Plot => output::write_plot(sol, &title, &path),
            Kind::Html => {
                crate::viewer::page_from_solution(sol).and_then(|h| view::write_page(&h, &path))
            }
        }?;
        if !args.quiet {
            outln!("wrote {}", path.display());
        }
    }
    Ok(())
}
