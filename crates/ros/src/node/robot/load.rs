//! Where the stream's library comes from: the `library` parameter (loaded at
//! start-up), `library_speeds` (built at start-up, in the background), and
//! the `~/load_library` service. Loads and builds run on the blocking pool;
//! the latest request wins (`Libraries::generation`).
//!
//! `~/load_library` takes input from anyone on the domain, so: nothing is
//! read unless `library_dir` is set and the path resolves inside it; sizes
//! are bounded (`max_library_bytes`); one load runs at a time (the others
//! answer busy); every failure that involves the file system or a file's
//! contents is answered with one generic message ([`REMOTE_LOAD_FAILED`]),
//! the reason going to the node's log only; and each call is in flight like
//! a solve, so shutdown answers it.

use super::libraries::{no_robot_message, Libraries};
use super::LoadServer;
use crate::library::{
    build_from_params, load_path, validate_library, LibraryState, LoadPolicy, REMOTE_LOAD_FAILED,
};
use crate::msgs::{LoadLibraryRequest, LoadLibraryResponse};
use crate::node::cancel::Cancel;
use crate::node::shared::Shared;
use gaitopt_sweep::reference::library::Library;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::{info, warn};

/// Test hook: `GAITOPT_TEST_LOAD_DELAY_MS` makes every `~/load_library`
/// load wait that long first, so that tests can deterministically overlap
/// two loads or stop the node during one. Unset in production.
const TEST_DELAY_ENV: &str = "GAITOPT_TEST_LOAD_DELAY_MS";

/// What `/diagnostics` shows of a failed load (anyone on the domain reads it).
const PUBLIC_LOAD_FAILED: &str =
    "the last library load failed (the node's log says why); the current library (if any) stays in use";

/// Load `path` under `policy` and check its gaits against the node's
/// default problem; the error is for the log.
fn load_checked(libs: &Libraries, path: &str, policy: &LoadPolicy) -> Result<Library, String> {
    let lib = load_path(path, policy).map_err(|e| e.to_string())?;
    validate_library(&lib, &libs.base_spec).map_err(|e| format!("library `{path}`: {e}"))?;
    Ok(lib)
}

/// Load the `library` parameter's library and hand it to the stream, unless
/// a `~/load_library` call came first.
pub(super) async fn parameter_library(libs: Arc<Libraries>) {
    let path = libs.params.library.clone();
    let l = Arc::clone(&libs);
    let loaded =
        tokio::task::spawn_blocking(move || load_checked(&l, &l.params.library, &l.local)).await;
    match loaded {
        Ok(Ok(_)) if libs.generation.load(Ordering::SeqCst) != 0 => {
            info!("parameter library: superseded by a ~/load_library call; not used");
        }
        Ok(Ok(lib)) => {
            if let Err(e) = libs.install(lib, &path, 0) {
                libs.failed(
                    &format!("parameter library: {e}"),
                    format!("parameter library `{path}`: {e}"),
                );
            }
        }
        Ok(Err(e)) => libs.failed(
            &format!("parameter library: {e}; the node keeps serving (call ~/load_library with a good one)"),
            format!("parameter library `{path}` not loaded (the node's log says why); call ~/load_library with a good one"),
        ),
        Err(_) => {
            let m = "parameter library: the loader failed unexpectedly";
            libs.failed(m, m.into());
        }
    }
}

/// Build the library of `library_speeds` off the async workers, with
/// progress on `/diagnostics`.
pub(super) async fn build_library(libs: Arc<Libraries>) {
    let (Some(robot), p) = (libs.robot, libs.params.clone()) else {
        return;
    };
    let speeds = p.library_speed_grid();
    info!(
        "building the gait library at {} speeds from {} to {} m/s in the background",
        speeds.len(),
        speeds.first().copied().unwrap_or(0.0),
        speeds.last().copied().unwrap_or(0.0)
    );
    let t0 = Instant::now();
    let b = Arc::clone(&libs);
    let built = tokio::task::spawn_blocking(move || {
        let progress = |done: usize, total: usize| {
            info!("library: {done}/{total} speeds solved");
            b.set(LibraryState::Building { done, total });
        };
        std::panic::catch_unwind(AssertUnwindSafe(|| {
            build_from_params(&p, &robot, Arc::clone(&b.cancel), &progress)
        }))
    })
    .await;
    let source = format!("library_speeds {:?}", libs.params.library_speeds);
    let failed = |m: String| libs.failed(&m, m.clone());
    match built {
        Ok(Ok(Ok(_))) if libs.generation.load(Ordering::SeqCst) != 0 => {
            info!("{source}: built, but superseded by a ~/load_library call; not used");
        }
        Ok(Ok(Ok((lib, warnings)))) => {
            for w in warnings {
                warn!("{w}");
            }
            info!("library built in {:.1} s", t0.elapsed().as_secs_f64());
            if let Err(e) = libs.install(lib, &source, 0) {
                failed(format!("{source}: {e}"));
            }
        }
        Ok(Ok(Err(e))) => failed(format!("{e}; the node keeps serving (call ~/load_library)")),
        _ => failed(format!(
            "{source}: the library build failed unexpectedly (panic)"
        )),
    }
}

/// `~/load_library`: load a sweep directory or a cache file, hand it to the
/// stream, answer with its speed range (once the client can receive it).
pub(super) async fn load_library_loop(
    shared: Arc<Shared>,
    server: Arc<LoadServer>,
    libs: Arc<Libraries>,
) {
    loop {
        let (id, req) = match server.async_receive_request().await {
            Ok(x) => x,
            Err(e) => {
                warn!("receiving a load_library request failed: {e:?}");
                tokio::time::sleep(Duration::from_millis(10)).await;
                continue;
            }
        };
        let (shared, server, libs) = (Arc::clone(&shared), Arc::clone(&server), Arc::clone(&libs));
        tokio::spawn(async move {
            // in flight like a solve: shutdown cancels it and waits for its reply
            let cancel = Cancel::default();
            let _guard = shared.inflight.register(&cancel);
            let resp = tokio::select! {
                r = load_library(&libs, req) => r,
                _ = cancel.cancelled() => LoadLibraryResponse::failure(format!(
                    "cancelled: {}; no library was loaded", cancel.reason()
                )),
            };
            if !resp.success {
                warn!("load_library answered: {}", resp.message);
            }
            shared
                .delivery
                .wait_for_reply_reader(&id, &shared.topics.load_library)
                .await;
            if let Err(e) = server.async_send_response(id, resp).await {
                warn!("sending a load_library response failed: {e:?}");
            }
        });
    }
}

/// Clears [`Libraries::loading`] when the load ends, however it ends.
struct LoadSlot<'a>(&'a Libraries);

impl Drop for LoadSlot<'_> {
    fn drop(&mut self) {
        self.0.loading.store(false, Ordering::SeqCst);
    }
}

/// The checks of a call before anything is read: a robot, a path, its
/// size, `library_dir`, and the one load slot.
fn admit<'a>(
    libs: &'a Libraries,
    req: &LoadLibraryRequest,
) -> Result<(LoadSlot<'a>, LoadPolicy), LoadLibraryResponse> {
    if libs.robot.is_none() {
        return Err(LoadLibraryResponse::failure(no_robot_message()));
    }
    if req.path.trim().is_empty() {
        return Err(LoadLibraryResponse::failure(
            "`path` is empty: give a `gaitopt sweep` output directory or a library cache file",
        ));
    }
    if req.path.len() > 4096 {
        return Err(LoadLibraryResponse::failure(format!(
            "`path` is {} bytes, more than the 4096 of a path",
            req.path.len()
        )));
    }
    let Some(policy) = libs.remote.clone() else {
        return Err(LoadLibraryResponse::failure(
            "remote library loads are off: the node parameter library_dir is not set (an operator sets it to the directory ~/load_library may load from); nothing was read",
        ));
    };
    if libs.loading.swap(true, Ordering::SeqCst) {
        return Err(LoadLibraryResponse::failure(
            "busy: another load_library call is loading a library; call again once it has answered",
        ));
    }
    Ok((LoadSlot(libs), policy))
}

/// One `~/load_library` call.
async fn load_library(libs: &Arc<Libraries>, req: LoadLibraryRequest) -> LoadLibraryResponse {
    let (slot, policy) = match admit(libs, &req) {
        Ok(x) => x,
        Err(refused) => return refused,
    };
    let generation = libs.generation.fetch_add(1, Ordering::SeqCst) + 1;
    let shown = crate::request::truncate_message(&req.path, 256);
    info!("load_library `{shown}`: loading");
    let delay = std::env::var(TEST_DELAY_ENV)
        .ok()
        .and_then(|v| v.parse::<u64>().ok());
    let (l, path) = (Arc::clone(libs), req.path.clone());
    let loaded = tokio::task::spawn_blocking(move || {
        if let Some(ms) = delay {
            std::thread::sleep(Duration::from_millis(ms));
        }
        std::panic::catch_unwind(AssertUnwindSafe(|| load_checked(&l, &path, &policy)))
    })
    .await;
    drop(slot);
    let lib = match loaded {
        Ok(Ok(Ok(lib))) => lib,
        Ok(Ok(Err(e))) => {
            libs.failed(
                &format!("load_library `{shown}`: {e}"),
                PUBLIC_LOAD_FAILED.into(),
            );
            return LoadLibraryResponse::failure(format!("library `{shown}` {REMOTE_LOAD_FAILED}"));
        }
        _ => {
            return LoadLibraryResponse::failure(
                "the loader failed unexpectedly (panic); the node keeps serving",
            )
        }
    };
    match libs.install(lib, &shown, generation) {
        Ok((n, lo, hi)) => LoadLibraryResponse {
            success: true,
            message: format!("loaded `{shown}`: {n} gaits over {lo:.4}–{hi:.4} m/s; the stream switches at a stride boundary, moving the speed at most max_accel_mps2"),
            gaits: u32::try_from(n).unwrap_or(u32::MAX),
            min_speed: lo,
            max_speed: hi,
        },
        Err(e) => {
            warn!("load_library `{shown}`: {e}");
            LoadLibraryResponse::failure(format!("library `{shown}`: {e}"))
        }
    }
}
