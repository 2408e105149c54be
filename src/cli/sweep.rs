//! `gaitopt sweep` and `gaitopt sweep merge`.

use super::{ProblemArgs, EXIT_BAD_INPUT, EXIT_NO_GAIT};
use crate::gait::structure::Structure;
use crate::search::SearchOptions;
use crate::sweep::grid::{self, Grid};
use crate::sweep::order::Shard;
use crate::sweep::{self, merge, Plan, SweepError};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// `gaitopt sweep`: a grid of optimisations over numeric spec fields.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, allow_negative_numbers = true)]
pub struct SweepArgs {
    /// `merge`, or nothing to run a sweep.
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
}

/// `gaitopt sweep merge OUT DIR...`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Output directory.
    pub out: PathBuf,
    /// Shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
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
    /// Output directory: points.csv, points.parquet, gaits/, sweep.json, journal.jsonl.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// A grid axis FIELD=SPEC over a numeric spec field: a:b:n (linear, ends
    /// included), log:a:b:n, or [x1,x2,...]. Repeat for more axes (the first
    /// is the slowest). Replaces the config's [sweep.grid].
    #[arg(long, value_name = "FIELD=SPEC")]
    pub grid: Vec<String>,
    /// Structures at each point: auto (the base spec's: the three of auto, or
    /// its --structure), all (the six primary ones), or a comma-separated list. [default: auto]
    #[arg(long)]
    pub structures: Option<String>,
    /// This process's shard I/N (0-based): a contiguous block of the
    /// traversal order. [default: SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT, else 0/1]
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Continue the sweep in --out, skipping journaled points.
    #[arg(long)]
    pub resume: bool,
    /// No continuation: every point from cold starts only (default: warm
    /// starts from the previous point, with cold safety nets).
    #[arg(long)]
    pub cold: bool,
    /// Worker threads, in [1, 256]. [default: all cores]
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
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
    let Some(path) = &problem.config else {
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
    p.config = Some(tmp.clone());
    Ok((p, (axes, structures), Some(tmp)))
}

fn structures(
    choice: Option<&str>,
    base: &crate::spec::ProblemSpec,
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

fn shard_from(flag: Option<&str>) -> Result<Shard, SweepError> {
    if let Some(s) = flag {
        return Shard::parse(s);
    }
    let id = std::env::var("SLURM_ARRAY_TASK_ID").ok();
    let count = std::env::var("SLURM_ARRAY_TASK_COUNT").ok();
    match (id, count) {
        (None, None) => Ok(Shard::WHOLE),
        (Some(i), Some(n)) => {
            let min = std::env::var("SLURM_ARRAY_TASK_MIN")
                .ok()
                .and_then(|m| m.trim().parse::<usize>().ok())
                .unwrap_or(0);
            let i: usize = i.trim().parse().map_err(|_| {
                gerr(
                    "shard",
                    format!("SLURM_ARRAY_TASK_ID = `{i}` is not an integer"),
                )
            })?;
            Shard::parse(&format!("{}/{}", i.saturating_sub(min), n.trim()))
                .map_err(|e| gerr("shard", format!("from SLURM_ARRAY_TASK_ID/COUNT: {e}")))
        }
        _ => Err(gerr(
            "shard",
            "SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT must be set together",
        )),
    }
}

fn plan(a: &SweepRunArgs) -> Result<Plan, SweepError> {
    let (problem, (cfg_axes, cfg_structures), tmp) = split_config(&a.problem)?;
    let spec = problem.to_spec();
    if let Some(t) = tmp {
        let _ = std::fs::remove_file(t);
    }
    let base = spec.map_err(|e| {
        // name the user's file, not the temporary one
        match (&problem.config, &a.problem.config) {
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
    let shard = shard_from(a.shard.as_deref())?;
    Ok(Plan {
        base,
        grid,
        structures,
        shard,
        continuation: if a.cold {
            sweep::point::Continuation::COLD
        } else {
            sweep::point::Continuation::default()
        },
    })
}

/// Run `gaitopt sweep`; returns the exit code.
pub fn run(args: SweepArgs) -> i32 {
    match args.command {
        Some(SweepCommand::Merge(m)) => run_merge(m),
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
    let plan = match plan(&a) {
        Ok(p) => p,
        Err(e) => return fail(&e),
    };
    let Some(out) = a.out.clone() else {
        eprintln!("error: invalid `out`: --out DIR is required");
        return EXIT_BAD_INPUT;
    };
    if let Some(t) = a.threads.filter(|t| !(1..=256).contains(t)) {
        eprintln!("error: invalid `threads` = {t}: must be an integer in [1, 256]");
        return EXIT_BAD_INPUT;
    }
    let bar = if !a.quiet && std::io::stderr().is_terminal() {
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
    let on_start = |total: usize, skipped: usize| {
        bar.set_length(total as u64);
        bar.set_position(skipped as u64);
        bar.reset_eta();
    };
    let on_point = |r: &sweep::journal::Record| {
        bar.inc(1);
        if let Some(w) = r.rows.iter().find(|w| w.winner) {
            bar.set_message(format!(
                "last {}: {} {}",
                r.id,
                w.gait_class.as_deref().unwrap_or("?"),
                w.cost.map(|c| format!("{c:.5}")).unwrap_or_default()
            ));
        }
    };
    let opts = SearchOptions::default();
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
    bar.finish_and_clear();
    match result {
        Ok(s) => {
            if !a.quiet {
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
            0
        }
        Err(e) => fail(&e),
    }
}

fn run_merge(m: MergeArgs) -> i32 {
    match merge::merge(&m.out, &m.dirs) {
        Ok(r) => {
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
            if !r.missing.is_empty() {
                eprintln!(
                    "error: {} missing point(s): {}",
                    r.missing.len(),
                    r.missing.join(", ")
                );
                return EXIT_NO_GAIT;
            }
            0
        }
        Err(e) => fail(&e),
    }
}
