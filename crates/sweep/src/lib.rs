//! Sweeps: one gait optimisation per point of a grid over numeric spec
//! fields, every structure of a set at every point.
//!
//! - [`grid`]: axes (`a:b:n`, `log:a:b:n`, `[x1, …]`) and setting a field
//!   through serde;
//! - [`order`]: the snake traversal, shards and parallel chunks;
//! - [`point`]: the point solver, with continuation (warm starts from the
//!   previous point of a block or the secant predictor, cold safety nets);
//! - [`journal`]: the fsync'd JSONL journal that makes a sweep resumable;
//! - [`table`]: `points.csv` and `points.parquet`, rebuilt from the journal;
//! - [`merge`]: merging shard directories;
//! - [`plot`]: SVG phase diagrams and cost curves of a sweep directory.

pub mod grid;
pub mod journal;
pub mod merge;
pub mod order;
pub mod plot;
pub mod point;
pub mod reference;
pub mod stride_fit;
pub mod table;

use anyhow::Context;
use gaitopt::gait::structure::Structure;
use gaitopt::search::SearchOptions;
use gaitopt::spec::{ProblemSpec, SpecError};
use grid::Grid;
use journal::{point_id, Journal, Record, JOURNAL};
use order::Shard;
use point::{Continuation, Neighbour};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// File name of the manifest.
pub const MANIFEST: &str = "sweep.json";

/// Directory of the continuation seeds: `warm/<id>.json` holds a journaled
/// point's per-structure NLP points until the next point of its block is
/// journaled, so that `--resume` continues from the same neighbour.
pub const WARM_DIR: &str = "warm";

/// Why a sweep could not run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A bad axis, field or shard; `field` names it.
    #[error("invalid `{field}`: {message}")]
    Grid {
        /// The field (or `grid`, `shard`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A grid point's spec fails validation.
    #[error("grid point {point}: {message}")]
    Point {
        /// The point's field values.
        point: String,
        /// The validation error (names the field).
        message: String,
    },
    /// The base spec is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Manifests disagree (resume into another sweep's directory, or a merge
    /// of different sweeps).
    #[error("{0}")]
    Manifest(String),
    /// Reading or writing files failed.
    #[error("{0:#}")]
    Io(#[from] anyhow::Error),
}

impl SweepError {
    /// Whether this is the caller's bad input (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, SweepError::Io(_))
    }
}

/// The manifest `sweep.json`: what a sweep directory holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// gaitopt's version.
    pub gaitopt_version: String,
    /// The spec every point starts from.
    pub base_spec: ProblemSpec,
    /// The grid.
    pub grid: Grid,
    /// Structures solved at each point.
    pub structures: Vec<String>,
    /// Traversal order (`snake`).
    pub order: String,
    /// Points in the whole grid.
    pub points: usize,
    /// This directory's shard (`null` for a merge).
    pub shard: Option<Shard>,
    /// Positions [lo, hi) of the shard in the traversal order.
    pub positions: [usize; 2],
    /// Directories merged into this one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<String>,
    /// Continuation settings (warm starts or `--cold`). A manifest without
    /// it is of a sweep from before continuation: cold.
    #[serde(default = "cold")]
    pub continuation: Continuation,
}

fn cold() -> Continuation {
    Continuation::COLD
}

impl Manifest {
    /// Whether two manifests describe the same sweep (base spec, grid,
    /// structures), whatever their shards.
    pub fn same_sweep(&self, other: &Manifest) -> Option<String> {
        if self.base_spec != other.base_spec {
            return Some("base specs differ".into());
        }
        if self.grid != other.grid {
            return Some("grids differ".into());
        }
        if self.structures != other.structures {
            return Some(format!(
                "structures differ ({:?} vs {:?})",
                self.structures, other.structures
            ));
        }
        if self.continuation != other.continuation {
            let says = |c: &Continuation| {
                if c.enabled {
                    format!(
                        "continuation (block {}, net every {}, predictor {})",
                        c.block,
                        c.net_every,
                        if c.predictor { "on" } else { "off" }
                    )
                } else {
                    "--cold".to_string()
                }
            };
            return Some(format!(
                "continuation differs ({} vs {})",
                says(&self.continuation),
                says(&other.continuation)
            ));
        }
        None
    }
}

/// Read a directory's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, SweepError> {
    let p = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&p)
        .with_context(|| format!("reading {}", p.display()))
        .map_err(|e| SweepError::Manifest(format!("{e:#}")))?;
    serde_json::from_str(&text).map_err(|e| SweepError::Manifest(format!("{}: {e}", p.display())))
}

/// A sweep to run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base spec.
    pub base: ProblemSpec,
    /// The grid.
    pub grid: Grid,
    /// Structures per point.
    pub structures: Vec<Structure>,
    /// This process's shard.
    pub shard: Shard,
    /// Warm starts and safety nets, or [`Continuation::COLD`].
    pub continuation: Continuation,
}

/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Points of this shard.
    pub shard_points: usize,
    /// Of which already done (resume).
    pub skipped: usize,
    /// Of which solved now.
    pub solved: usize,
    /// Points with no successful structure.
    pub failed: usize,
    /// Wall time of the solves, seconds.
    pub wall_time_s: f64,
    /// What a resume found and set right (journal lines quarantined, gait
    /// files missing), one message each; [`prepare_resume`] returns the same
    /// before the run.
    pub warnings: Vec<String>,
}

/// Check the journal of the sweep in `out` before a resume of `plan`: lines
/// that are not records of its grid are quarantined
/// ([`journal::quarantine`]), and so are records whose winning gait file is
/// missing (their points are solved again). The warnings, one per line,
/// with line numbers. Nothing to do (empty) without a journal, or when `out`
/// holds another sweep ([`run`] refuses that one).
pub fn prepare_resume(plan: &Plan, out: &Path) -> Result<Vec<String>, SweepError> {
    let jpath = out.join(JOURNAL);
    if !jpath.exists() || !out.join(MANIFEST).exists() {
        return Ok(Vec::new());
    }
    let old = read_manifest(out)?;
    if old.same_sweep(&manifest(plan)).is_some() {
        return Ok(Vec::new());
    }
    let text =
        std::fs::read_to_string(&jpath).with_context(|| format!("reading {}", jpath.display()))?;
    let mut checked = journal::parse_checked(&text, &plan.grid);
    // the line number of each record's first occurrence
    let lines = line_numbers(&text);
    for r in &checked.records {
        if r.rows.iter().any(|row| row.winner) && !gait_path(out, &r.id).is_file() {
            let line = lines.get(&r.id).copied().unwrap_or(0);
            checked.bad.push(journal::BadLine {
                line,
                reason: format!(
                    "point {}: its gait file {} is missing, so the point is solved again",
                    r.id,
                    gait_path(out, &r.id).display()
                ),
                text: text
                    .lines()
                    .nth(line.saturating_sub(1))
                    .unwrap_or("")
                    .into(),
            });
        }
    }
    checked.bad.sort_by_key(|b| b.line);
    Ok(journal::quarantine(out, &checked.bad)?)
}

/// The line number (from 1) of the first journal line of each id.
fn line_numbers(text: &str) -> std::collections::HashMap<String, usize> {
    #[derive(Deserialize)]
    struct Id {
        id: String,
    }
    let mut out = std::collections::HashMap::new();
    for (k, line) in text.lines().enumerate() {
        if let Ok(r) = serde_json::from_str::<Id>(line) {
            out.entry(r.id).or_insert(k + 1);
        }
    }
    out
}

/// The grid point specs of the shard, in traversal order: (position,
/// multi-index, spec). Every spec is validated here, before any solve.
pub fn shard_points(plan: &Plan) -> Result<Vec<(usize, Vec<usize>, ProblemSpec)>, SweepError> {
    plan.grid.check()?;
    plan.base.validate()?;
    let order = order::snake(&plan.grid.shape());
    let block = if plan.continuation.enabled {
        plan.continuation.block
    } else {
        1
    };
    let range = plan.shard.block_range(order.len(), block);
    range
        .map(|pos| {
            let idx = order[pos].clone();
            let spec = plan.grid.spec_at(&plan.base, &idx)?;
            Ok((pos, idx, spec))
        })
        .collect()
}

/// The manifest of `plan`.
pub fn manifest(plan: &Plan) -> Manifest {
    let n = plan.grid.len();
    let r = plan.shard.range(n);
    Manifest {
        gaitopt_version: env!("CARGO_PKG_VERSION").to_string(),
        base_spec: plan.base.clone(),
        grid: plan.grid.clone(),
        structures: plan.structures.iter().map(|s| s.to_string()).collect(),
        order: "snake".into(),
        points: n,
        shard: Some(plan.shard),
        positions: [r.start, r.end],
        merged_from: Vec::new(),
        continuation: plan.continuation,
    }
}

/// The varied field names.
pub fn fields(grid: &Grid) -> Vec<String> {
    grid.axes.iter().map(|a| a.field.clone()).collect()
}

/// Run (or resume) a sweep into `out`. Points run in parallel in contiguous
/// chunks of the traversal order; each finished point is journaled (after
/// its winning gait is written to `gaits/<id>.json`), and the tables are
/// rebuilt from the journal at the end. `on_point` is called after each
/// journaled point.
pub fn run(
    plan: &Plan,
    out: &Path,
    resume: bool,
    opts: &SearchOptions,
    on_start: &(dyn Fn(usize, usize) + Sync),
    on_point: &(dyn Fn(&Record) + Sync),
) -> Result<Summary, SweepError> {
    let points = shard_points(plan)?;
    let man = manifest(plan);
    let jpath = out.join(JOURNAL);
    let existing = journal::read(&jpath)?;
    let mut warnings = Vec::new();
    if out.join(MANIFEST).exists() || !existing.is_empty() {
        if !resume {
            return Err(SweepError::Manifest(format!(
                "{} already holds a sweep; pass --resume to continue it or choose another --out",
                out.display()
            )));
        }
        let old = read_manifest(out)?;
        if let Some(why) = old.same_sweep(&man) {
            return Err(SweepError::Manifest(format!(
                "--resume: {} holds a different sweep: {why}",
                out.display()
            )));
        }
        if old.shard != man.shard {
            return Err(SweepError::Manifest(format!(
                "--resume: {} holds shard {:?}, not {:?}",
                out.display(),
                old.shard,
                man.shard
            )));
        }
        warnings = prepare_resume(plan, out)?;
    }
    let existing = journal::read_checked(&jpath, &plan.grid)?.records;
    std::fs::create_dir_all(out.join("gaits"))
        .with_context(|| format!("creating {}", out.display()))?;
    journal::write_atomic(
        &out.join(MANIFEST),
        &serde_json::to_vec_pretty(&man).map_err(anyhow::Error::from)?,
    )?;
    // temporary files of gait writes that a kill interrupted
    for sub in ["gaits", WARM_DIR] {
        if let Ok(entries) = std::fs::read_dir(out.join(sub)) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with('.') && name.contains(".tmp") {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
    let done: std::collections::HashSet<String> = existing.iter().map(|r| r.id.clone()).collect();
    let is_done = |idx: &[usize]| done.contains(&point_id(plan.grid.linear(idx)));
    let skipped = points.iter().filter(|(_, idx, _)| is_done(idx)).count();
    on_start(points.len(), skipped);
    std::fs::create_dir_all(out.join(WARM_DIR))
        .with_context(|| format!("creating {}", out.join(WARM_DIR).display()))?;
    let j = Journal::open(&jpath)?;
    let t0 = std::time::Instant::now();
    let cont = plan.continuation;
    // Blocks are fixed on the global traversal order (not on the thread
    // count), so a point's neighbour, and so its result, is the same for any
    // thread count and on resume; shards cut blocks only at their ends.
    let first = points.first().map_or(0, |p| p.0);
    let block = if cont.enabled { cont.block.max(1) } else { 1 };
    let blocks = order::blocks(first..first + points.len(), block);
    let failed = std::sync::atomic::AtomicUsize::new(0);
    blocks
        .into_par_iter()
        .try_for_each(|range| -> Result<(), SweepError> {
            let mut prev: Option<(String, Neighbour)> = None;
            // the block's points so far (grid index, id, what each left):
            // a point's grid neighbours among them seed it across
            let mut solved: Vec<(Vec<usize>, String, Neighbour)> = Vec::new();
            let mut interrupted = false;
            for item in &points[range.start - first..range.end - first] {
                // an interrupt: launch no further point
                if stop_requested(opts) {
                    interrupted = true;
                    break;
                }
                let (pos, idx, spec) = (item.0, &item.1, &item.2);
                let linear = plan.grid.linear(idx);
                let id = point_id(linear);
                if is_done(idx) {
                    // resume: the neighbour a journaled point left, if kept
                    prev = read_seed(out, &id).map(|n| (id.clone(), n));
                    if let Some((_, n)) = &prev {
                        solved.push((idx.clone(), id, n.clone()));
                    }
                    continue;
                }
                let step = pos % block;
                let nb = prev.as_ref().map(|p| &p.1);
                let across = across_of(&solved, idx, prev.as_ref().map(|p| p.0.as_str()));
                let values = plan.grid.values(idx);
                let res = point::solve_point_across(
                    spec,
                    &values,
                    &plan.structures,
                    nb,
                    &across,
                    step,
                    &cont,
                    opts,
                );
                // a point the interrupt reached is not journaled: --resume
                // redoes it. Not only a cancelled row marks one: a cold net
                // cut short leaves its structure's warm row converged but
                // without the net's optimum (an interrupted run then kept a
                // walk 4.6e-4 above the uninterrupted one's; sweep_cli).
                if stop_requested(opts) {
                    interrupted = true;
                    break;
                }
                if let Some(best) = &res.best {
                    let text = serde_json::to_vec_pretty(best).map_err(anyhow::Error::from)?;
                    journal::write_atomic(&gait_path(out, &id), &text)?;
                } else {
                    failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                }
                let last_of_block = pos + 1 == range.end;
                if cont.enabled && !last_of_block {
                    let text = serde_json::to_vec(&res.neighbour).map_err(anyhow::Error::from)?;
                    journal::write_atomic(&seed_path(out, &id), &text)?;
                }
                let rec = Record {
                    id: id.clone(),
                    linear,
                    position: pos,
                    index: idx.clone(),
                    values: plan.grid.values(idx),
                    rows: res.rows,
                };
                j.append(&rec)?;
                on_point(&rec);
                if cont.enabled {
                    solved.push((idx.clone(), id.clone(), res.neighbour.clone()));
                }
                prev = Some((id, res.neighbour));
            }
            // an interrupted block keeps its seeds, so --resume warms the
            // next point exactly as an uninterrupted run would
            if !interrupted {
                for (_, pid, _) in &solved {
                    let _ = std::fs::remove_file(seed_path(out, pid));
                }
            }
            Ok(())
        })?;
    // Seeds are kept only for a later --resume of an interrupted run; after
    // a complete one none is needed (a kill between a journal append and a
    // seed's removal would otherwise leave it behind for good).
    if !stop_requested(opts) {
        let _ = std::fs::remove_dir_all(out.join(WARM_DIR));
    }
    let wall = t0.elapsed().as_secs_f64();
    let records = journal::read_checked(&jpath, &plan.grid)?.records;
    table::write_tables(out, &fields(&plan.grid), &records)?;
    Ok(Summary {
        shard_points: points.len(),
        skipped,
        solved: points.len() - skipped,
        failed: failed.into_inner(),
        wall_time_s: wall,
        warnings,
    })
}

/// The points of `solved` next to grid point `idx` (one step along one
/// axis), but for the one before it on the path (`prev`, its neighbour).
fn across_of<'s>(
    solved: &'s [(Vec<usize>, String, Neighbour)],
    idx: &[usize],
    prev: Option<&str>,
) -> Vec<&'s Neighbour> {
    solved
        .iter()
        .filter(|(i, id, _)| Some(id.as_str()) != prev && grid_step(i, idx))
        .map(|(_, _, n)| n)
        .collect()
}

/// Whether two grid indices are one step apart along one axis.
fn grid_step(a: &[usize], b: &[usize]) -> bool {
    a.len() == b.len() && a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).sum::<usize>() == 1
}

fn seed_path(dir: &Path, id: &str) -> PathBuf {
    dir.join(WARM_DIR).join(format!("{id}.json"))
}

/// The neighbour a journaled point left (`None` if gone or unreadable: the
/// next point then starts cold, which is only slower).
fn read_seed(dir: &Path, id: &str) -> Option<Neighbour> {
    let text = std::fs::read(seed_path(dir, id)).ok()?;
    serde_json::from_slice(&text).ok()
}

/// Whether [`SearchOptions::cancel`] is set (an interrupt of the sweep).
fn stop_requested(opts: &SearchOptions) -> bool {
    opts.cancel
        .as_ref()
        .is_some_and(|c| c.load(std::sync::atomic::Ordering::SeqCst))
}

/// Directory helper for callers: `dir/gaits/<id>.json`.
pub fn gait_path(dir: &Path, id: &str) -> PathBuf {
    dir.join("gaits").join(format!("{id}.json"))
}
