//! The node's life: the DDS participant, the ROS node with its parameters
//! and endpoints, the request loops until shutdown, then the cancel of what
//! is in flight and a bounded wait for its replies.

use super::action::{self, Action};
use super::admission::Admission;
use super::delivery::{Delivery, ReplyTopics};
use super::endpoints::Endpoints;
use super::error::{create_err, NodeError};
use super::outputs::{Outputs, ResultHook};
use super::robot::RobotIo;
use super::service;
use super::shared::Shared;
use crate::params::{parameter_values, refuse_parameter_change, NodeParams};
use gaitopt_sweep::reference::units::Robot;
use ros2_client::{Context, NodeName, NodeOptions, ParameterValue};
use rustdds::{DomainParticipant, DomainParticipantBuilder};
use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr};
use std::sync::Arc;
use std::time::Duration;
use tracing::{info, warn};

/// How long the node waits at shutdown for the `cancelled` replies of
/// in-flight requests to be written and delivered.
const SHUTDOWN_REPLY_WAIT: Duration = Duration::from_secs(3);

/// Where and how the node runs.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    /// Parameters (from `--params-file` and `-p`).
    pub params: NodeParams,
    /// Node name (default `gaitopt`).
    pub node_name: String,
    /// Namespace, `/` or `/a/b`.
    pub namespace: String,
    /// Topic/service remaps `from:=to` (full names or `~/x`).
    pub remaps: Vec<(String, String)>,
    /// DDS domain (ROS_DOMAIN_ID).
    pub domain_id: u16,
}

/// Run the node until `shutdown` resolves.
pub async fn run(
    config: NodeConfig,
    on_result: Option<ResultHook>,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), NodeError> {
    let p = &config.params;
    let ep = Endpoints::resolve(&config.namespace, &config.node_name, &config.remaps);
    let participant = participant(config.domain_id, p.loopback_only)?;
    let (mut node, spinner) = ros_node(&participant, &config, &ep)?;
    let robot = robot(p)?;
    let outputs = Outputs::create(&mut node, &ep, p, robot, on_result)?;
    let server = Arc::new(service::create(&mut node, &ep)?);
    let action = Action::create(&mut node, &ep)?;
    let robot_io = RobotIo::start(&mut node, &ep, p, robot)?;
    let shared = Arc::new(Shared {
        params: p.clone(),
        admission: Admission::new(p.max_concurrent_solves),
        outputs,
        delivery: Delivery::new(participant, p.reply_match_timeout()),
        topics: ReplyTopics::new(&ep.service, &ep.action, &ep.load_library),
        inflight: Arc::default(),
    });
    info!(
        "{} ready on domain {}: service {}, action {}, topics {} and {}",
        ep.node,
        config.domain_id,
        ep.service,
        ep.action,
        ep.reference_trajectory,
        ep.knee_joint_trajectory
    );
    let mut fatal = robot_io.fatal.clone();
    let robot_tasks = robot_io.spawn(Arc::clone(&shared));
    let tasks = [
        tokio::spawn(service::receive_loop(
            Arc::clone(&shared),
            Arc::clone(&server),
        )),
        tokio::spawn(action::goal_loop(Arc::clone(&shared), Arc::clone(&action))),
        tokio::spawn(action::cancel_loop(Arc::clone(&action))),
        // idle solver pools end their threads after a while (`threads` > 0)
        tokio::spawn(async {
            let mut every = tokio::time::interval(Duration::from_secs(10));
            loop {
                every.tick().await;
                gaitopt::thread_pool::trim_idle();
            }
        }),
    ];
    let stopped_by = tokio::select! {
        () = shutdown => None,
        reason = async {
            match fatal.wait_for(Option::is_some).await {
                Ok(r) => r.clone(),
                // the watchdog is gone (no robot): wait for the signal alone
                Err(_) => std::future::pending().await,
            }
        } => reason,
    };
    drain(&shared).await;
    // Every endpoint before the node, and the node before the participant
    // (in `shared`): an endpoint dropped after the participant's event loop
    // has stopped cannot unregister, and rustdds logs that as an ERROR.
    for t in &tasks {
        t.abort();
    }
    for t in tasks {
        let _ = t.await;
    }
    robot_tasks.stop().await;
    drop(server);
    drop(action);
    // The node tells its spinner to stop; the spinner owns the parameter
    // services, which it drops as it ends: wait for that, too.
    drop(node);
    if tokio::time::timeout(Duration::from_secs(1), spinner)
        .await
        .is_err()
    {
        warn!("the node's spinner did not stop within 1 s");
    }
    drop(shared);
    match stopped_by {
        None => {
            info!("stopped");
            Ok(())
        }
        Some(why) => Err(NodeError::Stream(why)),
    }
}

/// The DDS participant on `domain_id`; with `loopback_only`, on 127.0.0.1
/// alone (every socket bound there: vendor/rustdds patch 4).
fn participant(domain_id: u16, loopback_only: bool) -> Result<DomainParticipant, NodeError> {
    let mut builder = DomainParticipantBuilder::new(domain_id);
    if loopback_only {
        builder = builder
            .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
            .same_host_loopback(true);
    }
    builder.build().map_err(create_err("DDS participant"))
}

/// The ROS node, its parameters declared, with its spinner running (without
/// it rclpy's graph queries do not see the node), and the spinner's task.
fn ros_node(
    participant: &DomainParticipant,
    config: &NodeConfig,
    ep: &Endpoints,
) -> Result<(ros2_client::Node, tokio::task::JoinHandle<()>), NodeError> {
    let context =
        Context::from_domain_participant(participant.clone()).map_err(create_err("ROS context"))?;
    let mut options = NodeOptions::new().enable_rosout(true);
    let declared: BTreeMap<&'static str, ParameterValue> =
        parameter_values(&config.params).into_iter().collect();
    for (k, v) in &declared {
        options = options.declare_parameter(k, v.clone());
    }
    // Parameters are read once at start-up: `set_parameters` refuses any
    // change, with the reason, instead of reporting a success that changes
    // nothing. Setting a parameter to its current value is accepted.
    options = options.parameter_validator(Box::new(move |name, value| {
        refuse_parameter_change(&declared, name, value)
    }));
    let ns = if config.namespace.is_empty() {
        "/"
    } else {
        config.namespace.as_str()
    };
    let node_name = NodeName::new(ns, &config.node_name).map_err(|e| NodeError::Name {
        name: ep.node.clone(),
        message: format!("{e:?}"),
    })?;
    let mut node = context
        .new_node(node_name, options)
        .map_err(create_err("ROS node"))?;
    let spinner = node.spinner().map_err(create_err("node spinner"))?;
    let task = tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            warn!("node spinner ended: {e:?}");
        }
    });
    Ok((node, task))
}

/// The robot of the parameters (checked at start-up, so an error here is
/// unexpected).
fn robot(p: &NodeParams) -> Result<Option<Robot>, NodeError> {
    match p.robot() {
        Some(Ok(r)) => Ok(Some(r)),
        Some(Err(e)) => Err(NodeError::Create {
            what: "robot (leg_length_m, body_mass_kg, gravity_mps2)",
            message: e.to_string(),
        }),
        None => Ok(None),
    }
}

/// Cancel every request in flight (and every one that still arrives) and
/// wait, bounded, until their replies are written.
async fn drain(shared: &Shared) {
    let n = shared.inflight.len();
    info!("shutting down: cancelling {n} request(s) in flight");
    // Requests that arrive from now on are answered `cancelled` at once (the
    // receive loops keep running until the in-flight replies are out).
    shared.inflight.cancel_all("the node is shutting down");
    if !shared.inflight.drained(SHUTDOWN_REPLY_WAIT).await {
        warn!(
            "{} request(s) still without a reply after {SHUTDOWN_REPLY_WAIT:?}; exiting anyway",
            shared.inflight.len()
        );
    }
    if n > 0 {
        // The replies are written; give the DDS event loop a moment to put
        // them on the wire (and repair a lost fragment) before it stops.
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
}
