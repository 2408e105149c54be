//! The `publish_shm` output: every solution on an iceoryx2 shared-memory
//! service (`gaitopt_shm`, docs/shm.md), as the node's [`ResultHook`].

use crate::node::ResultHook;
use gaitopt_shm::GaitPublisher;
use std::sync::Mutex;
use std::time::Duration;

/// The shared-memory publisher of `publish_shm` as a result hook. The node
/// handles SIGINT/SIGTERM itself; a background thread serves late
/// subscribers. Failing to open the service is logged and the node runs
/// without it; a failed publish is logged, never fatal.
pub(super) fn shm_hook(service: &str) -> Option<ResultHook> {
    let mut publisher = match GaitPublisher::with_signal_handling(service, false) {
        Ok(p) => p,
        Err(e) => {
            tracing::error!("publish_shm: {e}; running without shared-memory output");
            return None;
        }
    };
    if let Err(e) = publisher.start_background_updates(Duration::from_millis(100)) {
        tracing::warn!(
            "publish_shm: cannot start the connection updates for late subscribers: {e}"
        );
    }
    tracing::info!("publishing every gait on shared-memory service `{service}`");
    // GaitPublisher is Send, not Sync
    let publisher = Mutex::new(publisher);
    Some(Box::new(move |sol| {
        let Ok(p) = publisher.lock() else {
            tracing::warn!("publish_shm: publisher lock poisoned; gait not published");
            return;
        };
        match p.publish(sol) {
            Ok(seq) => tracing::debug!(
                "published gait {seq} on shared memory `{}`",
                p.service_name()
            ),
            Err(e) => tracing::warn!("publish_shm: gait not published: {e}"),
        }
    }))
}
