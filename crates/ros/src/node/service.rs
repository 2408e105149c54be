//! The `~/optimize_gait` service: each request on its own task, which
//! solves (or refuses) and replies once the client can receive the reply.

use super::cancel::{Cancel, CLIENT_GONE};
use super::endpoints::{ros_name, Endpoints};
use super::error::{create_err, NodeError};
use super::qos::service_qos;
use super::shared::Shared;
use crate::msgs::{OptimizeGaitRequest, OptimizeGaitResponse, PACKAGE};
use ros2_client::{RmwRequestId, Server, ServiceMapping, ServiceTypeName};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tracing::{debug, warn};

/// The service's server.
pub(super) type GaitServer = Server<OptimizeGaitRequest, OptimizeGaitResponse>;

/// Create the service (Enhanced mapping: the only one rclpy on Fast DDS
/// understands).
pub(super) fn create(
    node: &mut ros2_client::Node,
    ep: &Endpoints,
) -> Result<GaitServer, NodeError> {
    node.create_server(
        ServiceMapping::Enhanced,
        &ros_name(&ep.service)?,
        &ServiceTypeName::new(PACKAGE, "OptimizeGait"),
        service_qos(),
        service_qos(),
    )
    .map_err(create_err("optimize_gait service"))
}

/// Receive requests until the task is aborted, each served on its own task.
pub(super) async fn receive_loop(shared: Arc<Shared>, server: Arc<GaitServer>) {
    loop {
        match server.async_receive_request().await {
            Ok((id, req)) => {
                tokio::spawn(serve_request(
                    Arc::clone(&shared),
                    Arc::clone(&server),
                    id,
                    req,
                ));
            }
            Err(e) => {
                warn!("receiving a request failed: {e:?}");
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        }
    }
}

/// One service call: solve (or refuse), then reply once the client's reply
/// reader is known. The solve is cancelled when the node shuts down or when
/// the client's reply reader disappears (the reply could not be delivered),
/// so that its slot is freed.
async fn serve_request(
    shared: Arc<Shared>,
    server: Arc<GaitServer>,
    id: RmwRequestId,
    req: OptimizeGaitRequest,
) {
    let t0 = Instant::now();
    let cancel = Cancel::default();
    let _guard = shared.inflight.register(&cancel);
    let watch = {
        let shared = Arc::clone(&shared);
        let cancel = cancel.clone();
        tokio::spawn(async move {
            shared
                .delivery
                .client_gone(&id, &shared.topics.service)
                .await;
            warn!(
                "client of request {} is gone; cancelling its solve",
                id.sequence_number
            );
            cancel.cancel(CLIENT_GONE);
        })
    };
    let resp = shared.solve(req, cancel.clone(), None).await;
    watch.abort();
    if cancel.client_gone() {
        debug!("request {} dropped: its client is gone", id.sequence_number);
        return;
    }
    let waited = shared
        .delivery
        .wait_for_reply_reader(&id, &shared.topics.service)
        .await;
    debug!(
        "request {} answered `{}` after {:?} (waited {:?} for the reply reader)",
        id.sequence_number,
        resp.status,
        t0.elapsed(),
        waited
    );
    if let Err(e) = server.async_send_response(id, resp).await {
        warn!("sending a response failed: {e:?}");
    }
}
