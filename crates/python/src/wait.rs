//! Running a solve or a sweep on a worker thread while the calling thread
//! waits with the GIL released, reports progress and answers Ctrl-C.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

/// How often the waiting thread looks for a signal (Ctrl-C) and progress:
/// well inside the 100 ms in which an interrupt must be answered.
pub(crate) const POLL: Duration = Duration::from_millis(10);

/// A progress report of the worker: `done` of `total` (starts or points),
/// and a short message (the best cost so far, the last point).
#[derive(Debug, Clone)]
pub(crate) struct Event {
    /// Finished so far (starts, or points including resumed ones).
    pub done: usize,
    /// In all.
    pub total: usize,
    /// What to show beside the bar.
    pub message: String,
}

/// A `RuntimeError` for what should not happen (a bug of gaitopt's).
pub(crate) fn internal(what: &str) -> PyErr {
    PyRuntimeError::new_err(format!("gaitopt internal error (please report it): {what}"))
}

/// The message of a panic payload.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic".into()
    }
}

/// Run `work` on a worker thread and wait for it with the GIL released.
/// Every [`POLL`], the waiting thread takes the GIL back briefly to call
/// `progress(done, total, message)` with the latest [`Event`] and to run
/// Python's signal handlers: when one raises (Ctrl-C: `KeyboardInterrupt`),
/// or `progress` does, `cancel` is set, and the worker, whose solves stop
/// at their next iteration, is waited for. Returns the worker's result and
/// that exception, for the caller to raise once it has kept what the
/// worker finished (a sweep's journal). A panic of the worker is a
/// `RuntimeError`.
///
/// With `grace`, an interrupted worker is waited for that long at most and
/// then left to stop on its own (it holds no Python object), so that the
/// exception is raised at once: `Ok((None, Some(exception)))`. Without it,
/// the worker is always waited for (a sweep, whose files it writes).
pub(crate) fn run_interruptible<T, F>(
    py: Python<'_>,
    cancel: &AtomicBool,
    progress: Option<&Bound<'_, PyAny>>,
    events: Receiver<Event>,
    grace: Option<Duration>,
    work: F,
) -> PyResult<(Option<T>, Option<PyErr>)>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let handle = std::thread::Builder::new()
        .name("gaitopt-worker".into())
        .spawn(work)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut interrupt: Option<PyErr> = None;
    // a Receiver is Send but not Sync: the detached closure takes it whole
    let mut events = Some(events);
    loop {
        // the worker's sender is dropped when `work` ends
        let rx = events
            .take()
            .ok_or_else(|| internal("the progress channel is gone"))?;
        let (latest, ended, rx) = py.detach(move || match rx.recv_timeout(POLL) {
            Ok(first) => (Some(rx.try_iter().last().unwrap_or(first)), false, rx),
            Err(RecvTimeoutError::Timeout) => (None, false, rx),
            Err(RecvTimeoutError::Disconnected) => (None, true, rx),
        });
        events = Some(rx);
        if interrupt.is_none() {
            let reported = match (progress, latest) {
                (Some(cb), Some(ev)) => cb.call1((ev.done, ev.total, ev.message)).map(|_| ()),
                _ => Ok(()),
            };
            if let Err(e) = reported.and_then(|()| py.check_signals()) {
                cancel.store(true, Ordering::SeqCst);
                interrupt = Some(e);
            }
        }
        if ended || handle.is_finished() {
            break;
        }
        if let (Some(g), Some(_)) = (grace, &interrupt) {
            let deadline = std::time::Instant::now() + g;
            py.detach(|| {
                while !handle.is_finished() && std::time::Instant::now() < deadline {
                    std::thread::sleep(Duration::from_millis(1));
                }
            });
            if !handle.is_finished() {
                // detached: it stops at its solves' next iteration
                return Ok((None, interrupt));
            }
            break;
        }
    }
    let joined = py.detach(|| handle.join());
    match joined {
        Ok(t) => Ok((Some(t), interrupt)),
        Err(p) => Err(internal(&format!(
            "the worker thread panicked: {}",
            panic_message(p.as_ref())
        ))),
    }
}
