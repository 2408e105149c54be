//! `gaitopt sweep`, `gaitopt sweep merge` and `gaitopt sweep plot`.

use super::{ProblemArgs, EXIT_BAD_INPUT, EXIT_NO_GAIT};
use clap::{Args, Subcommand};
use gaitopt::gait::structure::Structure;
use gaitopt::search::SearchOptions;
use gaitopt_sweep::grid::{self, Grid};
use gaitopt_sweep::plot::{self as sweep_plot, PlotError};
use gaitopt_sweep::{self as sweep, merge, Plan, SweepError};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Exit code of a sweep stopped by SIGINT or SIGTERM (128 + SIGINT, as a
/// shell reports it).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Interval of the progress lines printed when stderr is not a terminal.
pub const PROGRESS_LINE_INTERVAL: Duration = Duration::from_secs(30);

mod shard;
use shard::shard_from;
pub use shard::SHARD_COUNT_ENV;

/// `gaitopt sweep`: a grid of optimisations over numeric spec fields.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, allow_negative_numbers = true)]
pub struct SweepArgs {
    /// `merge`, `plot`, or nothing to run a sweep.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The sweep to run.
    #[command(flatten)]
    pub run: SweepRunArgs,
}

/// Subcommands of `sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Merge the shard directories of one sweep into OUT, checking that the
    /// manifests agree; reports missing and duplicate points (exit 1 if any
    /// point is missing).
    Merge(MergeArgs),
    /// (Re)write the plots of a sweep directory into DIR/plots/: the phase
    /// diagram with iso-COT contours and the walk–run boundary (two or more
    /// varied axes), or COT per gait class and the optimal stride (one axis).
    Plot(PlotArgs),
}

/// `gaitopt sweep plot DIR`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A sweep (or merged) directory.
    pub dir: PathBuf,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `gaitopt sweep merge OUT DIR...`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Output directory.
    pub out: PathBuf,
    /// Shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Replace the sweep in a non-empty OUT, and merge shards of different
    /// gaitopt versions.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Flags of a sweep run.
#[derive(Debug, Args)]
pub struct SweepRunArgs {
    /// The base spec (flags as for `solve`; `--config` may hold a `[sweep]` table).
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Output directory: points.csv, points.parquet, gaits/, sweep.json,
    /// journal.jsonl and plots/.
    #[arg(long, value_name = "DIR", help_heading = "Sweep")]
    pub out: Option<PathBuf>,
    /// A grid axis FIELD=SPEC over a numeric spec field: a:b:n (linear, ends
    /// included), log:a:b:n, or [x1,x2,...]. Repeat for more axes (the first
    /// is the slowest). Replaces the config's [sweep.grid].
    #[arg(long, value_name = "FIELD=SPEC", help_heading = "Sweep")]
    pub grid: Vec<String>,
    /// Structures at each point: auto (the base spec's: the three of auto, or
    /// its --structure), all (the six primary ones), or a comma-separated list. [default: auto]
    #[arg(long, help_heading = "Sweep")]
    pub structures: Option<String>,
    /// This process's shard I/N (0-based): a contiguous block of the
    /// traversal order. [default: SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT,
    /// or JOB_COMPLETION_INDEX/GAITOPT_SHARD_COUNT (Kubernetes Indexed Job),
    /// else 0/1; a flag that contradicts them wins, with a warning]
    #[arg(long, value_name = "I/N", help_heading = "Sweep")]
    pub shard: Option<String>,
    /// Continue the sweep in --out, skipping journaled points.
    #[arg(long, help_heading = "Sweep")]
    pub resume: bool,
    /// No continuation: every point from cold starts only (default: warm
    /// starts from the previous point, with cold safety nets).
    #[arg(long, help_heading = "Sweep")]
    pub cold: bool,
    /// Points per continuation block, ≥ 1: each block's first point starts
    /// cold and the rest warm from their predecessor. Blocks are the unit of
    /// parallel work and of shards (a shard takes whole blocks, so a sharded
    /// sweep equals a single-process one). [default: 20]
    #[arg(long, value_name = "K", help_heading = "Sweep")]
    pub block: Option<usize>,
    /// Worker threads, in [1, 256]. [default: all cores]
    #[arg(long, help_heading = "Sweep")]
    pub threads: Option<usize>,
    /// Print nothing but errors and warnings.
    #[arg(long, short, help_heading = "Sweep")]
    pub quiet: bool,
    /// Check the sweep (base spec, grid, every point's spec, structures,
    /// shard) and print its size, without solving or writing anything.
    #[arg(long, help_heading = "Sweep")]
    pub dry_run: bool,
}

fn gerr(field: &str, message: impl Into<String>) -> SweepError {
    SweepError::Grid {
        field: field.into(),
        message: message.into(),
    }
}

/// The `[sweep]` table of a config: (grid axes, structures).
type SweepTable = (Vec<grid::Axis>, Option<String>);

/// Split `--config` into the spec (a temporary file without `[sweep]`) and
/// its `[sweep]` table.
fn split_config(
    problem: &ProblemArgs,
) -> Result<(ProblemArgs, SweepTable, Option<PathBuf>), SweepError> {
    let Some(path) = &problem.spec.config else {
        return Ok((problem.clone(), (Vec::new(), None), None));
    };
    let Ok(text) = std::fs::read_to_string(path) else {
        // to_spec reports the unreadable file
        return Ok((problem.clone(), (Vec::new(), None), None));
    };
    let Ok(mut table) = text.parse::<toml::Table>() else {
        return Ok((problem.clone(), (Vec::new(), None), None));
    };
    let Some(sw) = table.remove("sweep") else {
        return Ok((problem.clone(), (Vec::new(), None), None));
    };
    let toml::Value::Table(sw) = sw else {
        return Err(gerr("sweep", "must be a table"));
    };
    let mut axes = Vec::new();
    let mut structures = None;
    for (k, v) in sw {
        match (k.as_str(), v) {
            ("grid", toml::Value::Table(g)) => {
                let mut keys: Vec<_> = g.into_iter().collect();
                keys.sort_by(|a, b| a.0.cmp(&b.0));
                for (f, val) in keys {
                    axes.push(grid::from_toml(&f, &val)?);
                }
            }
            ("grid", _) => return Err(gerr("sweep.grid", "must be a table FIELD = SPEC")),
            ("structures", toml::Value::String(s)) => structures = Some(s),
            ("structures", _) => return Err(gerr("sweep.structures", "must be a string")),
            (other, _) => {
                return Err(gerr(
                    &format!("sweep.{other}"),
                    "unknown key (expected grid, structures)",
                ))
            }
        }
    }
    let tmp = std::env::temp_dir().join(format!(
        "gaitopt-sweep-base-{}-{}.toml",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0)
    ));
    let body = toml::to_string(&table).map_err(|e| gerr("config", e.to_string()))?;
    std::fs::write(&tmp, body).map_err(|e| gerr("config", format!("temporary file: {e}")))?;
    let mut p = problem.clone();
    p.spec.config = Some(tmp.clone());
    Ok((p, (axes, structures), Some(tmp)))
}

/// The structures of a sweep's `--structures`: `auto` (or nothing: the
/// base spec's), `all` (the six primary ones), or a comma-separated list.
pub fn structures(
    choice: Option<&str>,
    base: &gaitopt::spec::ProblemSpec,
) -> Result<Vec<Structure>, SweepError> {
    match choice.map(str::trim) {
        None | Some("auto") => Ok(base.structures()),
        Some("all") => Ok(Structure::all_primary()),
        Some(list) => list
            .split(',')
            .map(|s| {
                s.trim()
                    .parse::<Structure>()
                    .map_err(|e| gerr("structures", format!("`{}`: {e} (or auto, all)", s.trim())))
            })
            .collect(),
    }
}

fn process_env(name: &str) -> Option<String> {
    std::env::var(name).ok()
}

fn plan(a: &SweepRunArgs) -> Result<Plan, SweepError> {
    let (problem, (cfg_axes, cfg_structures), tmp) = split_config(&a.problem)?;
    let spec = problem.to_spec();
    if let Some(t) = tmp {
        let _ = std::fs::remove_file(t);
    }
    let base = spec.map_err(|e| {
        // name the user's file, not the temporary one
        match (&problem.spec.config, &a.problem.spec.config) {
            (Some(t), Some(orig)) if t != orig => SweepError::Manifest(
                e.to_string()
                    .replace(&t.display().to_string(), &orig.display().to_string()),
            ),
            _ => SweepError::Spec(e),
        }
    })?;
    let axes = if a.grid.is_empty() {
        cfg_axes
    } else {
        a.grid
            .iter()
            .map(|g| grid::parse_flag(g))
            .collect::<Result<Vec<_>, _>>()?
    };
    let grid = Grid { axes };
    grid.check()?;
    let structures = structures(a.structures.as_deref().or(cfg_structures.as_deref()), &base)?;
    let (shard, warning) = shard_from(a.shard.as_deref(), &process_env)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let continuation = continuation(a.cold, a.block)?;
    Ok(Plan {
        base,
        grid,
        structures,
        shard,
        continuation,
    })
}

/// The continuation of `--cold` and `--block K`: warm starts in blocks of
/// K points (default 20), or none; `--block` with `--cold`, or 0, is an error.
pub fn continuation(
    cold: bool,
    block: Option<usize>,
) -> Result<sweep::point::Continuation, SweepError> {
    Ok(match (cold, block) {
        (true, Some(_)) => {
            return Err(SweepError::Grid {
                field: "block".into(),
                message: "--block sets continuation blocks; it contradicts --cold".into(),
            })
        }
        (true, None) => sweep::point::Continuation::COLD,
        (false, Some(0)) => {
            return Err(SweepError::Grid {
                field: "block".into(),
                message: "must be at least 1".into(),
            })
        }
        (false, b) => {
            let mut c = sweep::point::Continuation::default();
            if let Some(b) = b {
                c.block = b;
            }
            c
        }
    })
}

/// Run `gaitopt sweep`; returns the exit code.
pub fn run(args: SweepArgs) -> i32 {
    match args.command {
        Some(SweepCommand::Merge(m)) => run_merge(m),
        Some(SweepCommand::Plot(p)) => run_plot(&p.dir, p.quiet, false),
        None => run_sweep(args.run),
    }
}

fn fail(e: &SweepError) -> i32 {
    eprintln!("error: {e}");
    if e.is_bad_input() {
        EXIT_BAD_INPUT
    } else {
        EXIT_NO_GAIT
    }
}

fn run_sweep(a: SweepRunArgs) -> i32 {
    let mut plan = match plan(&a) {
        Ok(p) => p,
        Err(e) => return fail(&e),
    };
    keep_resumed_continuation(&a, &mut plan);
    if a.dry_run {
        return dry_run(&plan);
    }
    let Some(out) = a.out.clone() else {
        eprintln!("error: invalid `out`: --out DIR is required");
        return EXIT_BAD_INPUT;
    };
    if let Some(t) = a.threads.filter(|t| !(1..=256).contains(t)) {
        eprintln!("error: invalid `threads` = {t}: must be an integer in [1, 256]");
        return EXIT_BAD_INPUT;
    }
    let reporter = Reporter::new(a.quiet);
    let on_start = |total: usize, skipped: usize| reporter.started(total, skipped);
    let on_point = |r: &sweep::journal::Record| reporter.point(r);
    let cancel = interrupt_flag();
    let opts = SearchOptions {
        cancel: Some(cancel.clone()),
        ..SearchOptions::default()
    };
    // a damaged journal is reported (with line numbers) before any solve
    if a.resume {
        match sweep::prepare_resume(&plan, &out) {
            Ok(w) => w.iter().for_each(|w| eprintln!("warning: {w}")),
            Err(e) => return fail_resumable(&e),
        }
    }
    let go = || sweep::run(&plan, &out, a.resume, &opts, &on_start, &on_point);
    let result = match a.threads {
        Some(t) => match rayon::ThreadPoolBuilder::new().num_threads(t).build() {
            Ok(pool) => pool.install(go),
            Err(e) => {
                eprintln!("error: thread pool: {e}");
                return EXIT_NO_GAIT;
            }
        },
        None => go(),
    };
    reporter.bar.finish_and_clear();
    if cancel.load(Ordering::SeqCst) && result.is_ok() {
        let done = sweep::journal::read(&out.join(sweep::journal::JOURNAL))
            .map(|r| r.len())
            .unwrap_or(0);
        eprintln!(
            "interrupted: {done} point(s) journaled in {}; the tables hold them. Resume with:\n  {}",
            out.display(),
            resume_command()
        );
        return EXIT_INTERRUPTED;
    }
    match result {
        Ok(s) => {
            if !a.quiet {
                print_done(&s, &plan, &out);
            }
            run_plot(&out, a.quiet, true)
        }
        Err(e) => fail_resumable(&e),
    }
}

/// [`fail`], and after an I/O error (a full disk, …) the command that
/// continues the sweep once it is fixed: every journaled point is kept.
fn fail_resumable(e: &SweepError) -> i32 {
    let code = fail(e);
    if !e.is_bad_input() {
        eprintln!(
            "the journaled points are kept; resume with:\n  {}",
            resume_command()
        );
    }
    code
}

/// `--resume` continues a sweep with the continuation it was started with
/// (an older gaitopt's defaults included), unless `--block` or `--cold` ask
/// for other settings, which then must match.
fn keep_resumed_continuation(a: &SweepRunArgs, plan: &mut Plan) {
    let (true, None, false, Some(out)) = (a.resume, a.block, a.cold, a.out.as_ref()) else {
        return;
    };
    let Ok(old) = sweep::read_manifest(out) else {
        return;
    };
    if old.continuation == plan.continuation {
        return;
    }
    if !a.quiet {
        eprintln!(
            "note: --resume keeps {}'s continuation settings (block {}, net every {}, predictor {}{})",
            out.display(),
            old.continuation.block,
            old.continuation.net_every,
            if old.continuation.predictor { "on" } else { "off" },
            if old.continuation.enabled { "" } else { "; cold" }
        );
    }
    plan.continuation = old.continuation;
}

/// `--dry-run`: the sweep's size, nothing solved or written.
fn dry_run(plan: &Plan) -> i32 {
    match sweep::shard_points(plan) {
        Ok(points) => {
            let fields: Vec<String> = plan
                .grid
                .axes
                .iter()
                .map(|ax| format!("{} ({} values)", ax.field, ax.values.len()))
                .collect();
            println!(
                "dry run: {} points × {} structures = {} solves in shard {}/{} (grid of {} points over {})",
                points.len(),
                plan.structures.len(),
                points.len() * plan.structures.len(),
                plan.shard.index,
                plan.shard.count,
                plan.grid.len(),
                fields.join(", ")
            );
            0
        }
        Err(e) => fail(&e),
    }
}

/// SIGINT/SIGTERM: stop launching points, cancel the running solves (their
/// points are not journaled, so `--resume` redoes them); a second signal
/// exits at once (the journal is consistent at any moment).
fn interrupt_flag() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let c = cancel.clone();
    if let Err(e) = ctrlc::set_handler(move || {
        if c.swap(true, Ordering::SeqCst) {
            eprintln!("second interrupt: exiting now");
            std::process::exit(EXIT_INTERRUPTED);
        }
        eprintln!("interrupt: finishing or cancelling the running points (again to exit now)");
    }) {
        eprintln!("warning: cannot install the SIGINT/SIGTERM handler ({e}); an interrupt kills the sweep, --resume still continues it");
    }
    cancel
}

/// The closing lines of a finished sweep.
fn print_done(s: &sweep::Summary, plan: &Plan, out: &Path) {
    let rate = if s.wall_time_s > 0.0 {
        s.solved as f64 / s.wall_time_s
    } else {
        0.0
    };
    println!(
        "sweep: {} points in shard {}/{} ({} already done, {} solved, {} without any converged structure) in {:.2} s, {:.3} points/s",
        s.shard_points,
        plan.shard.index,
        plan.shard.count,
        s.skipped,
        s.solved,
        s.failed,
        s.wall_time_s,
        rate
    );
    println!(
        "wrote {0}/points.csv, {0}/points.parquet, {0}/gaits/, {0}/sweep.json",
        out.display()
    );
}

/// The progress of a running sweep: a bar on a terminal, else (unless
/// quiet) a line every [`PROGRESS_LINE_INTERVAL`], for a batch job's log.
struct Reporter {
    bar: ProgressBar,
    lines: bool,
    progress: Mutex<Progress>,
}

impl Reporter {
    fn new(quiet: bool) -> Self {
        let tty = std::io::stderr().is_terminal();
        let bar = if !quiet && tty {
            ProgressBar::new(0)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} points, {per_sec}, ETA {eta} {msg}",
            )
            .expect("static template"),
        );
        Reporter {
            bar,
            lines: !quiet && !tty,
            progress: Mutex::new(Progress::default()),
        }
    }

    fn started(&self, total: usize, skipped: usize) {
        self.bar.set_length(total as u64);
        self.bar.set_position(skipped as u64);
        self.bar.reset_eta();
        if let Ok(mut p) = self.progress.lock() {
            *p = Progress {
                total,
                done: skipped,
                skipped,
                t0: Some(Instant::now()),
                last_line: Some(Instant::now()),
            };
        }
    }

    fn point(&self, r: &sweep::journal::Record) {
        self.bar.inc(1);
        if let Some(w) = r.rows.iter().find(|w| w.winner) {
            self.bar.set_message(format!(
                "last {}: {} {}",
                r.id,
                w.gait_class.as_deref().unwrap_or("?"),
                w.cost.map(|c| format!("{c:.5}")).unwrap_or_default()
            ));
        }
        if let Ok(mut p) = self.progress.lock() {
            p.done += 1;
            let due = p
                .last_line
                .is_none_or(|t| t.elapsed() >= PROGRESS_LINE_INTERVAL);
            if self.lines && (due || p.done == p.total) {
                p.last_line = Some(Instant::now());
                eprintln!("{}", p.line());
            }
        }
    }
}

/// Progress of a sweep, for the lines printed without a terminal.
#[derive(Debug, Default)]
struct Progress {
    total: usize,
    done: usize,
    skipped: usize,
    t0: Option<Instant>,
    last_line: Option<Instant>,
}

impl Progress {
    /// `sweep: 12/40 points, 0.52 points/s, ETA 54 s`.
    fn line(&self) -> String {
        let dt = self.t0.map_or(0.0, |t| t.elapsed().as_secs_f64());
        let new = self.done.saturating_sub(self.skipped);
        let rate = if dt > 0.0 { new as f64 / dt } else { 0.0 };
        let left = self.total.saturating_sub(self.done);
        let eta = if rate > 0.0 {
            format!("{:.0} s", left as f64 / rate)
        } else {
            "?".into()
        };
        format!(
            "sweep: {}/{} points, {rate:.3} points/s, ETA {eta}",
            self.done, self.total
        )
    }
}

/// This command line with `--resume` (added if absent), shell-quoted.
fn resume_command() -> String {
    let mut args: Vec<String> = std::env::args().collect();
    if !args.iter().any(|a| a == "--resume") {
        args.push("--resume".into());
    }
    args.iter()
        .map(|a| shell_quote(a))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A word as a POSIX shell would need it: as is when plain, else in single
/// quotes.
fn shell_quote(a: &str) -> String {
    if !a.is_empty()
        && a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c))
    {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', "'\\''"))
    }
}

/// Write the plots of `dir`; returns the exit code. After a sweep or merge
/// (`after_run`) a failure is a warning (the tables are written) and the
/// exit code stays 0.
fn run_plot(dir: &Path, quiet: bool, after_run: bool) -> i32 {
    match sweep_plot::write_plots(dir) {
        Ok((files, notes)) => {
            if !quiet {
                for n in &notes {
                    eprintln!("note: plots: {n}");
                }
                for f in &files {
                    println!("wrote {}", f.display());
                }
                if !files.is_empty() {
                    println!(
                        "the interactive map (hover, click to animate): gaitopt view {}",
                        shell_quote(&dir.display().to_string())
                    );
                }
            }
            0
        }
        Err(e) if after_run => {
            eprintln!("warning: no plots: {e}");
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                PlotError::Manifest(_) | PlotError::Table { .. } => EXIT_BAD_INPUT,
                PlotError::Draw { .. } => EXIT_NO_GAIT,
            }
        }
    }
}

fn run_merge(m: MergeArgs) -> i32 {
    match merge::merge(&m.out, &m.dirs, m.force) {
        Ok(r) => {
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
            if !m.quiet {
                println!(
                    "merge: {} of {} points into {}",
                    r.present,
                    r.points,
                    m.out.display()
                );
            }
            if !r.duplicates.is_empty() {
                eprintln!(
                    "warning: {} duplicate point(s), first kept: {}",
                    r.duplicates.len(),
                    r.duplicates.join(", ")
                );
            }
            let plotted = run_plot(&m.out, m.quiet, true);
            if !r.missing.is_empty() {
                eprintln!(
                    "error: {} missing point(s): {}",
                    r.missing.len(),
                    r.missing.join(", ")
                );
                return EXIT_NO_GAIT;
            }
            plotted
        }
        Err(e) => fail(&e),
    }
}
