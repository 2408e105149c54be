//! `gaitopt._native`: the Rust side of the Python package `gaitopt`.
//!
//! The functions here take plain Python values (a dict of spec fields, a
//! list of grid axes, a progress callable) and return plain ones (the
//! solution's JSON text, the table's columns); the package's Python code
//! (python/gaitopt) turns them into a `Gait` and a DataFrame. Specs are
//! made exactly as the command line makes them
//! ([`gaitopt_cli::problem::spec_from_patch`]), so a keyword argument and
//! a flag or TOML field of the same name mean the same thing and fail with
//! the same message.
//!
//! Every solve runs on a worker thread while the calling thread waits with
//! the GIL released ([`wait::run_interruptible`]), polling for signals: a
//! Ctrl-C sets the search's cancel flag and raises `KeyboardInterrupt`. A
//! panic in the worker is a `RuntimeError`, never a crash.

mod spec;
mod sweep;
mod wait;

use gaitopt::search::{ProgressEvent, Search, SearchError, SearchOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use wait::Event;

/// What a solve returns to Python: the solution's JSON text (as `gaitopt
/// solve --json` writes it) or `None`, the status word, the error message
/// (empty on success) and the spec's warnings.
type SolveResult = (Option<String>, String, String, Vec<String>);

/// How long an interrupted solve is waited for before `KeyboardInterrupt`
/// is raised: its starts stop at their next iteration, usually sooner.
const GRACE: std::time::Duration = std::time::Duration::from_millis(20);

/// The threads of `--threads`: `None` (all cores) or a count in [1, 256].
fn threads(t: Option<i64>) -> PyResult<Option<usize>> {
    match t {
        None => Ok(None),
        Some(t) if (1..=256).contains(&t) => Ok(Some(t as usize)),
        Some(t) => Err(PyValueError::new_err(format!(
            "invalid `threads` = {t}: must be an integer in [1, 256]"
        ))),
    }
}

/// Solve one problem: the spec of `config` (or the default case) with
/// `fields` set, as `gaitopt solve` would. A bad spec raises `ValueError`;
/// a search that finds no gait returns its status and message (the Python
/// side raises `NoGaitError`).
#[pyfunction]
#[pyo3(signature = (config, fields, threads=None, polish=true, verbose=false, progress=None))]
fn solve(
    py: Python<'_>,
    config: Option<PathBuf>,
    fields: &Bound<'_, PyDict>,
    threads: Option<i64>,
    polish: bool,
    verbose: bool,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<SolveResult> {
    let (spec, warnings) = spec::spec_of(config.as_deref(), fields)?;
    let cancel = Arc::new(AtomicBool::new(false));
    let opts = SearchOptions {
        threads: self::threads(threads)?,
        verbose,
        cancel: Some(cancel.clone()),
        cross_structure_polish: polish,
        ..SearchOptions::default()
    };
    let (tx, rx) = std::sync::mpsc::channel::<Event>();
    let work = move || {
        let report = |ev: &ProgressEvent| {
            let e = match ev {
                ProgressEvent::Started { total } => Event {
                    done: 0,
                    total: *total,
                    message: String::new(),
                },
                ProgressEvent::StartFinished {
                    finished,
                    total,
                    best,
                    ..
                } => Event {
                    done: *finished,
                    total: *total,
                    message: best
                        .as_ref()
                        .map(|(c, s)| format!("best {c:.5} ({s})"))
                        .unwrap_or_default(),
                },
            };
            let _ = tx.send(e);
        };
        let result = Search::new(&spec).options(&opts).progress(&report).run();
        result.map(|sol| serde_json::to_string_pretty(&sol).map_err(|e| e.to_string()))
    };
    let (result, interrupt) =
        wait::run_interruptible(py, &cancel, progress.as_ref(), rx, Some(GRACE), work)?;
    if let Some(e) = interrupt {
        return Err(e);
    }
    let Some(result) = result else {
        return Err(wait::internal("a solve ended without its result"));
    };
    match result {
        Ok(Ok(json)) => Ok((Some(json), "converged".into(), String::new(), warnings)),
        Ok(Err(e)) => Err(wait::internal(&format!("serialising the solution: {e}"))),
        Err(e @ (SearchError::Spec(_) | SearchError::Transcription(_))) => {
            Err(PyValueError::new_err(e.to_string()))
        }
        Err(e) => Ok((None, e.status().into(), e.to_string(), warnings)),
    }
}

/// The spec of `config` (or the default case) with `fields` set, validated,
/// as JSON text (the fields of the TOML), with its warnings; nothing is
/// solved.
#[pyfunction]
#[pyo3(signature = (config, fields))]
fn problem_spec(
    config: Option<PathBuf>,
    fields: &Bound<'_, PyDict>,
) -> PyResult<(String, Vec<String>)> {
    let (spec, warnings) = spec::spec_of(config.as_deref(), fields)?;
    let text = serde_json::to_string(&spec)
        .map_err(|e| wait::internal(&format!("writing the spec: {e}")))?;
    Ok((text, warnings))
}

/// The self-contained viewer page (`gaitopt view`) of a gait's JSON text.
#[pyfunction]
fn view_page(json: &str) -> PyResult<String> {
    gaitopt_cli::viewer::page_from_json_text(json, std::path::Path::new("<gait>"))
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// gaitopt's version.
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

/// Every spec field name and alias a keyword argument may use.
#[pyfunction]
fn field_names() -> Vec<&'static str> {
    spec::field_names()
}

/// The module `gaitopt._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(problem_spec, m)?)?;
    m.add_function(wrap_pyfunction!(view_page, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    m.add_function(wrap_pyfunction!(field_names, m)?)?;
    Ok(())
}
