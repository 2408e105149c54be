//! `gaitopt.sweep`: a grid of solves, as `gaitopt sweep` runs it (the same
//! plan, journal, continuation and tables), handed back as columns.

use crate::spec::{spec_of, to_toml};
use crate::wait::{self, Event};
use gaitopt::search::SearchOptions;
use gaitopt_sweep::grid::{self, Grid};
use gaitopt_sweep::order::Shard;
use gaitopt_sweep::table::{self, Column};
use gaitopt_sweep::{journal, Plan, SweepError};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// One column handed to Python: its name, its kind (`str`, `f64`, `u64`
/// or `bool`) and its cells (`None` where missing).
type PyColumn = (String, &'static str, Py<PyAny>);

/// A sweep error as Python's: bad input is a `ValueError`, files an
/// `OSError`. The command line's flag names become keyword arguments.
fn sweep_error(e: &SweepError) -> PyErr {
    let text = e
        .to_string()
        .replace("pass --resume", "pass resume=True")
        .replace("another --out", "another out")
        .replace("--resume:", "resume:")
        .replace("--block", "block")
        .replace("--cold", "cold=True");
    if e.is_bad_input() {
        PyValueError::new_err(text)
    } else {
        PyOSError::new_err(text)
    }
}

/// The axes of `grid`: (field, values or an axis spec such as `0.2:2:10`).
fn axes(grid: &[(String, Bound<'_, PyAny>)]) -> PyResult<Grid> {
    let axes = grid
        .iter()
        .map(|(field, v)| {
            let value = to_toml(field, v)?;
            grid::from_toml(field, &value).map_err(|e| sweep_error(&e))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let g = Grid { axes };
    g.check().map_err(|e| sweep_error(&e))?;
    Ok(g)
}

/// A count argument in [`lo`, ∞), or an error naming it.
fn count(name: &str, v: Option<i64>, lo: i64) -> PyResult<Option<usize>> {
    match v {
        None => Ok(None),
        Some(n) if n >= lo => Ok(Some(n as usize)),
        Some(n) => Err(PyValueError::new_err(format!(
            "invalid `{name}` = {n}: must be at least {lo}"
        ))),
    }
}

/// The cells of a column as a Python list.
fn py_column(py: Python<'_>, c: Column) -> PyResult<(&'static str, Py<PyAny>)> {
    Ok(match c {
        Column::Str(v) => ("str", v.into_pyobject(py)?.into_any().unbind()),
        Column::F64(v) => ("f64", v.into_pyobject(py)?.into_any().unbind()),
        Column::U64(v) => ("u64", v.into_pyobject(py)?.into_any().unbind()),
        Column::Bool(v) => ("bool", v.into_pyobject(py)?.into_any().unbind()),
    })
}

/// Run (or resume) a sweep into `out`, or into a temporary directory that
/// is removed afterwards, and return the table's columns (those of
/// `points.csv`). The base spec is made as for `solve`; `structures` is
/// `auto`, `all` or a comma-separated list, as `--structures`. A Ctrl-C
/// stops launching points and cancels the running ones: the finished
/// points stay journaled (and the tables written), so the same call with
/// `resume=True` continues where it stopped; then `KeyboardInterrupt` is
/// raised.
#[pyfunction]
#[pyo3(signature = (config, fields, grid, structures=None, out=None, resume=false, cold=false, block=None, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)] // the Python keyword arguments
pub(crate) fn sweep(
    py: Python<'_>,
    config: Option<PathBuf>,
    fields: &Bound<'_, PyDict>,
    grid: Vec<(String, Bound<'_, PyAny>)>,
    structures: Option<String>,
    out: Option<PathBuf>,
    resume: bool,
    cold: bool,
    block: Option<i64>,
    threads: Option<i64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<(Vec<PyColumn>, Vec<String>)> {
    let (base, warnings) = spec_of(config.as_deref(), fields)?;
    let grid = axes(&grid)?;
    let structures = gaitopt_cli::sweep::structures(structures.as_deref(), &base)
        .map_err(|e| sweep_error(&e))?;
    let block = count("block", block, 0)?;
    let mut continuation =
        gaitopt_cli::sweep::continuation(cold, block).map_err(|e| sweep_error(&e))?;
    let threads = crate::threads(threads)?;
    let temp = match &out {
        Some(_) => None,
        None => Some(
            tempfile::Builder::new()
                .prefix("gaitopt-sweep-")
                .tempdir()
                .map_err(|e| PyOSError::new_err(format!("a temporary directory: {e}")))?,
        ),
    };
    let dir: PathBuf = match (&out, &temp) {
        (Some(o), _) => o.clone(),
        (None, Some(t)) => t.path().to_path_buf(),
        (None, None) => unreachable!("a temporary directory when there is no out"),
    };
    // resume continues with the continuation the sweep was started with,
    // unless `block` or `cold` ask for another (which then must match), as
    // `gaitopt sweep --resume` does
    if resume && block.is_none() && !cold {
        if let Ok(old) = gaitopt_sweep::read_manifest(&dir) {
            continuation = old.continuation;
        }
    }
    let plan = Plan {
        base,
        grid,
        structures,
        shard: Shard::WHOLE,
        continuation,
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel::<Event>();
    let worker_dir = dir.clone();
    let worker_cancel = cancel.clone();
    let work = move || run(&plan, &worker_dir, resume, threads, worker_cancel, tx);
    let (result, interrupt) =
        wait::run_interruptible(py, &cancel, progress.as_ref(), rx, None, work)?;
    let Some(result) = result else {
        return Err(wait::internal("a sweep ended without its result"));
    };
    let records = result.map_err(|e| sweep_error(&e))?;
    if let Some(e) = interrupt {
        return Err(e);
    }
    if out.is_some() {
        // the plots of `gaitopt sweep`; as there, a failure only warns
        if let Err(e) = gaitopt_sweep::plot::write_plots(&dir) {
            let mut w = warnings;
            w.push(format!("no plots: {e}"));
            return Ok((columns(py, &records.0, &records.1)?, w));
        }
    }
    Ok((columns(py, &records.0, &records.1)?, warnings))
}

/// The columns of the table of `records`.
fn columns(
    py: Python<'_>,
    fields: &[String],
    records: &[journal::Record],
) -> PyResult<Vec<PyColumn>> {
    table::columns(fields, records)
        .into_iter()
        .map(|(name, c)| {
            let (kind, cells) = py_column(py, c)?;
            Ok((name, kind, cells))
        })
        .collect()
}

/// The worker: run the sweep (in a pool of `threads`, if given), then read
/// its journal back: (varied fields, records).
fn run(
    plan: &Plan,
    dir: &Path,
    resume: bool,
    threads: Option<usize>,
    cancel: Arc<AtomicBool>,
    tx: std::sync::mpsc::Sender<Event>,
) -> Result<(Vec<String>, Vec<journal::Record>), SweepError> {
    let opts = SearchOptions {
        cancel: Some(cancel),
        ..SearchOptions::default()
    };
    let progress = std::sync::Mutex::new((0usize, 0usize));
    let send = |done: usize, total: usize, message: String| {
        let _ = tx.send(Event {
            done,
            total,
            message,
        });
    };
    let on_start = |total: usize, skipped: usize| {
        if let Ok(mut p) = progress.lock() {
            *p = (skipped, total);
        }
        send(skipped, total, String::new());
    };
    let on_point = |r: &journal::Record| {
        let (done, total) = match progress.lock() {
            Ok(mut p) => {
                p.0 += 1;
                *p
            }
            Err(_) => return,
        };
        let message = r
            .rows
            .iter()
            .find(|w| w.winner)
            .map(|w| {
                format!(
                    "last {}: {} {}",
                    r.id,
                    w.gait_class.as_deref().unwrap_or("?"),
                    w.cost.map(|c| format!("{c:.5}")).unwrap_or_default()
                )
            })
            .unwrap_or_default();
        send(done, total, message);
    };
    let go = || gaitopt_sweep::run(plan, dir, resume, &opts, &on_start, &on_point);
    match threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| SweepError::Io(anyhow::anyhow!("thread pool: {e}")))?
            .install(go),
        None => go(),
    }?;
    let records = journal::read(&dir.join(journal::JOURNAL))?;
    Ok((gaitopt_sweep::fields(&plan.grid), records))
}
