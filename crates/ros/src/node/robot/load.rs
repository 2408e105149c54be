//! Where the stream's library comes from: the `library` parameter (loaded at
//! start-up), `library_speeds` (built at start-up, in the background), and
//! the `~/load_library` service. Loads and builds run on the blocking pool;
//! the latest request wins (`Libraries::generation`).

use super::libraries::{no_robot_message, Libraries};
use super::LoadServer;
use crate::library::{build_from_params, load_path, LibraryState};
use crate::msgs::{LoadLibraryRequest, LoadLibraryResponse};
use crate::node::shared::Shared;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::{info, warn};

/// Load the `library` parameter's library and hand it to the stream, unless
/// a `~/load_library` call came first.
pub(super) async fn parameter_library(libs: Arc<Libraries>) {
    let path = libs.params.library.clone();
    let loaded = tokio::task::spawn_blocking(move || load_path(&path)).await;
    match loaded {
        Ok(Ok(_)) if libs.generation.load(Ordering::SeqCst) != 0 => {
            info!("parameter library: superseded by a ~/load_library call; not used");
        }
        Ok(Ok(lib)) => {
            let src = libs.params.library.clone();
            if let Err(e) = libs.install(lib, &src, 0) {
                libs.failed(format!("parameter library: {e}"));
            }
        }
        Ok(Err(e)) => libs.failed(format!(
            "parameter library: {e}; the node keeps serving (call ~/load_library with a good one)"
        )),
        Err(_) => libs.failed("parameter library: the loader failed unexpectedly".into()),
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
                libs.failed(format!("{source}: {e}"));
            }
        }
        Ok(Ok(Err(e))) => libs.failed(format!("{e}; the node keeps serving (call ~/load_library)")),
        _ => libs.failed(format!(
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
            let resp = load_library(&libs, req).await;
            if !resp.success {
                warn!("load_library: {}", resp.message);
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

/// One `~/load_library` call.
async fn load_library(libs: &Arc<Libraries>, req: LoadLibraryRequest) -> LoadLibraryResponse {
    if libs.robot.is_none() {
        return LoadLibraryResponse::failure(no_robot_message());
    }
    if req.path.trim().is_empty() {
        return LoadLibraryResponse::failure(
            "`path` is empty: give a `gaitopt sweep` output directory or a library cache file",
        );
    }
    if req.path.len() > libs.params.max_request_bytes as usize {
        return LoadLibraryResponse::failure(format!(
            "`path` is {} bytes, more than max_request_bytes = {}",
            req.path.len(),
            libs.params.max_request_bytes
        ));
    }
    let generation = libs.generation.fetch_add(1, Ordering::SeqCst) + 1;
    let path = req.path.clone();
    let loaded = tokio::task::spawn_blocking(move || {
        std::panic::catch_unwind(AssertUnwindSafe(|| load_path(&path)))
    })
    .await;
    let lib = match loaded {
        Ok(Ok(Ok(lib))) => lib,
        Ok(Ok(Err(e))) => {
            let m = format!("{e}; the current library (if any) stays in use");
            libs.failed(m.clone());
            return LoadLibraryResponse::failure(m);
        }
        _ => {
            return LoadLibraryResponse::failure(
                "the loader failed unexpectedly (panic); the node keeps serving",
            )
        }
    };
    match libs.install(lib, &req.path, generation) {
        Ok((n, lo, hi)) => LoadLibraryResponse {
            success: true,
            message: format!("loaded `{}`: {n} gaits over {lo:.4}–{hi:.4} m/s; the stream switches at the next stride boundary", req.path),
            gaits: u32::try_from(n).unwrap_or(u32::MAX),
            min_speed: lo,
            max_speed: hi,
        },
        Err(e) => LoadLibraryResponse::failure(e),
    }
}
