//! The `gaitopt_node` runtime: a ros2-client node on a tokio runtime with
//! the `optimize_gait` service, the `optimize_gait_action` action and the two
//! latched topics. Solves run on tokio's blocking pool (the search itself on
//! rayon), never on the tasks that serve DDS.

use super::library::{build_from_params, load_path, LibraryState, LibraryStatus};
use super::msgs::{
    DiagnosticArray, GaitSetpoint, GaitTrajectory, Header, JointTrajectory, LoadLibraryRequest,
    LoadLibraryResponse, OptimizeGaitFeedback, OptimizeGaitRequest, OptimizeGaitResponse, Time,
    Twist, PACKAGE,
};
use super::params::NodeParams;
use super::request::{build_spec, knee_trajectory, knee_trajectory_si, trajectory_message};
use super::setpoint::{speed_range_mps, Control, SetpointThread, StreamSettings, Throttle};
use gaitopt::search::{optimize, ProgressEvent, SearchError, SearchOptions, Solution};
use gaitopt_sweep::reference::library::Library;
use gaitopt_sweep::reference::units::Robot;
use ros2_client::action::{
    ActionServerQosPolicies, AsyncActionServer, CancelHandle, ExecutingGoalHandle, GoalEndStatus,
    GoalId, NewGoalHandle,
};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    ActionTypeName, Context, MessageTypeName, Name, NodeName, NodeOptions, ParameterValue,
    Publisher, QosProfile, RmwRequestId, Server, ServiceMapping, ServiceTypeName, Subscription,
};
use rustdds::{DomainParticipant, DomainParticipantBuilder, GUID};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::net::{IpAddr, Ipv4Addr};
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, Notify, Semaphore};
use tracing::{debug, error, info, warn};

/// What the node does with every solution besides publishing it on the ROS
/// topics.
///
/// With the `publish_shm` parameter, `gaitopt_node` passes the shared-memory
/// publisher's `publish` here (see `src/bin/gaitopt_node.rs`). It is called
/// on a blocking-pool thread, once per successful solve.
pub type ResultHook = Box<dyn Fn(&Solution) + Send + Sync>;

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

/// Why the node could not start.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// A name is not a valid ROS name.
    #[error("invalid ROS name `{name}`: {message}")]
    Name {
        /// The name.
        name: String,
        /// The problem.
        message: String,
    },
    /// DDS or ros2-client refused to create an entity.
    #[error("cannot create {what}: {message}")]
    Create {
        /// What.
        what: &'static str,
        /// The middleware's message.
        message: String,
    },
}

fn create_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> NodeError {
    move |e| NodeError::Create {
        what,
        message: format!("{e:?}"),
    }
}

/// Resolved names of the node's endpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoints {
    /// Fully qualified node name, e.g. `/gaitopt`.
    pub node: String,
    /// The service, e.g. `/gaitopt/optimize_gait`.
    pub service: String,
    /// The action, e.g. `/gaitopt/optimize_gait_action`.
    pub action: String,
    /// The latched gait topic.
    pub reference_trajectory: String,
    /// The latched knee joint trajectory topic.
    pub knee_joint_trajectory: String,
    /// The setpoint stream, `~/setpoint`.
    pub setpoint: String,
    /// The speed command, `~/cmd_vel`.
    pub cmd_vel: String,
    /// The library service, `~/load_library`.
    pub load_library: String,
    /// The diagnostics topic, `/diagnostics` (remappable as `/diagnostics:=…`).
    pub diagnostics: String,
}

impl Endpoints {
    /// Private names `~/x` of node `name` in `namespace`, after `remaps`.
    pub fn resolve(namespace: &str, name: &str, remaps: &[(String, String)]) -> Self {
        let ns = namespace.trim_end_matches('/');
        let node = format!("{ns}/{name}");
        let private = |base: &str| {
            let full = format!("{node}/{base}");
            for (from, to) in remaps {
                if *from == full || *from == format!("~/{base}") || *from == base {
                    return if to.starts_with('/') {
                        to.clone()
                    } else if let Some(rest) = to.strip_prefix("~/") {
                        format!("{node}/{rest}")
                    } else {
                        format!("{ns}/{to}")
                    };
                }
            }
            full
        };
        let global = |full: &str| {
            remaps
                .iter()
                .find(|(from, _)| from == full || from.as_str() == full.trim_start_matches('/'))
                .map(|(_, to)| {
                    if to.starts_with('/') {
                        to.clone()
                    } else {
                        format!("{ns}/{to}")
                    }
                })
                .unwrap_or_else(|| full.to_string())
        };
        Endpoints {
            setpoint: private("setpoint"),
            cmd_vel: private("cmd_vel"),
            load_library: private("load_library"),
            diagnostics: global("/diagnostics"),
            service: private("optimize_gait"),
            action: private("optimize_gait_action"),
            reference_trajectory: private("reference_trajectory"),
            knee_joint_trajectory: private("knee_joint_trajectory"),
            node,
        }
    }
}

fn ros_name(full: &str) -> Result<Name, NodeError> {
    let err = |m: String| NodeError::Name {
        name: full.to_string(),
        message: m,
    };
    let (ns, base) = full
        .rsplit_once('/')
        .ok_or_else(|| err("not absolute".into()))?;
    Name::new(if ns.is_empty() { "/" } else { ns }, base).map_err(|e| err(format!("{e:?}")))
}

/// Reliable, transient-local, keep-last-1: late subscribers get the last gait.
pub fn latched_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Sensor-data QoS of `~/setpoint` (rclpy's `qos_profile_sensor_data`
/// with depth 1): best effort, volatile, keep last 1. A late or lost
/// setpoint is replaced by the next one; nothing queues.
pub fn sensor_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

/// QoS of the `~/cmd_vel` subscription: best effort, volatile, keep last
/// 10. A best-effort reader matches both reliable (rclpy's default) and
/// best-effort (teleop with sensor QoS) publishers.
pub fn command_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// rclpy's service default: reliable, volatile, keep-last 10.
fn service_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// How long after the time limit a request whose solve has not stopped yet
/// is answered `time_limit` anyway (the solve stops by itself at its next
/// iteration and then releases its slot).
const TIME_LIMIT_GRACE: Duration = Duration::from_millis(500);

/// How often a running service request or action goal checks that its
/// client can still receive the reply.
const CLIENT_CHECK_PERIOD: Duration = Duration::from_millis(200);

/// How many known clients trigger a prune of those no longer discovered.
const KNOWN_CLIENTS_PRUNE: usize = 256;

/// How long an action goal's finished result waits for its GetResult request
/// once its turn has come (results are sent one at a time).
const RESULT_WAIT: Duration = Duration::from_secs(10);

/// The cancel reason of a solve whose client (service or action) is gone.
const CLIENT_GONE: &str = "the client is gone";

/// How long the node waits at shutdown for the `cancelled` replies of
/// in-flight requests to be written and delivered.
const SHUTDOWN_REPLY_WAIT: Duration = Duration::from_secs(3);

/// The cancel flag of one request: the search polls the flag; the request's
/// task awaits [`Cancel::cancelled`] to reply as soon as it is set.
#[derive(Clone, Default)]
pub struct Cancel {
    inner: Arc<CancelInner>,
}

#[derive(Default)]
struct CancelInner {
    flag: Arc<AtomicBool>,
    notify: Notify,
    reason: Mutex<Option<String>>,
}

impl Cancel {
    /// Set the flag (the first reason given is kept) and wake the waiters.
    pub fn cancel(&self, reason: &str) {
        if let Ok(mut r) = self.inner.reason.lock() {
            if r.is_none() {
                *r = Some(reason.to_string());
            }
        }
        self.inner.flag.store(true, Ordering::SeqCst);
        self.inner.notify.notify_waiters();
    }

    /// Whether the flag is set.
    pub fn is_cancelled(&self) -> bool {
        self.inner.flag.load(Ordering::SeqCst)
    }

    /// Why it was cancelled.
    pub fn reason(&self) -> String {
        self.inner
            .reason
            .lock()
            .ok()
            .and_then(|r| r.clone())
            .unwrap_or_else(|| "cancelled".into())
    }

    /// The flag the search polls.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.inner.flag)
    }

    /// Resolves once the flag is set.
    pub async fn cancelled(&self) {
        loop {
            let notified = self.inner.notify.notified();
            tokio::pin!(notified);
            notified.as_mut().enable();
            if self.is_cancelled() {
                return;
            }
            notified.await;
        }
    }
}

/// Requests in flight (service calls and action goals), so that shutdown can
/// cancel them and wait for their replies.
#[derive(Default)]
struct InFlight {
    next: AtomicU64,
    map: Mutex<HashMap<u64, Cancel>>,
    changed: Notify,
    /// Set at shutdown: new requests are answered `cancelled` at once.
    closing: AtomicBool,
}

/// Removes its request from [`InFlight`] when dropped (reply sent or task ended).
struct InFlightGuard {
    inflight: Arc<InFlight>,
    id: u64,
}

impl Drop for InFlightGuard {
    fn drop(&mut self) {
        if let Ok(mut m) = self.inflight.map.lock() {
            m.remove(&self.id);
        }
        self.inflight.changed.notify_waiters();
    }
}

impl InFlight {
    fn register(self: &Arc<Self>, cancel: &Cancel) -> InFlightGuard {
        let id = self.next.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut m) = self.map.lock() {
            m.insert(id, cancel.clone());
        }
        if self.closing.load(Ordering::SeqCst) {
            cancel.cancel("the node is shutting down");
        }
        InFlightGuard {
            inflight: Arc::clone(self),
            id,
        }
    }

    fn cancel_all(&self, reason: &str) {
        self.closing.store(true, Ordering::SeqCst);
        let all: Vec<Cancel> = self
            .map
            .lock()
            .map(|m| m.values().cloned().collect())
            .unwrap_or_default();
        for c in all {
            c.cancel(reason);
        }
    }

    fn len(&self) -> usize {
        self.map.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// Wait until no request is in flight, at most `limit`.
    async fn drained(&self, limit: Duration) -> bool {
        let until = tokio::time::Instant::now() + limit;
        loop {
            let changed = self.changed.notified();
            tokio::pin!(changed);
            changed.as_mut().enable();
            if self.len() == 0 {
                return true;
            }
            if tokio::time::timeout_at(until, changed).await.is_err() {
                return self.len() == 0;
            }
        }
    }
}

struct Shared {
    params: NodeParams,
    permits: Arc<Semaphore>,
    trajectory_pub: Publisher<GaitTrajectory>,
    knee_pub: Publisher<JointTrajectory>,
    on_result: Option<Arc<ResultHook>>,
    participant: DomainParticipant,
    /// DDS topic of the service replies, `rr/<service>Reply`.
    reply_topic: String,
    /// DDS topic of the action's goal replies,
    /// `rr/<action>/_action/send_goalReply`: an action client's presence.
    goal_reply_topic: String,
    /// DDS topic of the action's result replies,
    /// `rr/<action>/_action/get_resultReply`.
    result_reply_topic: String,
    /// (reply topic, client participant) whose reply reader has been seen.
    known_clients: Mutex<HashSet<(String, [u8; 12])>>,
    /// Requests in flight.
    inflight: Arc<InFlight>,
    /// The robot of the SI outputs, if configured.
    robot: Option<Robot>,
}

impl Shared {
    /// Wait (at most `reply_match_timeout_s`) until our participant has
    /// discovered the reply reader of the client that sent `req`, so that the
    /// reply is not written before the reply writer matched it (a reply written
    /// before would reach the client only on a later heartbeat, or never).
    async fn wait_for_reply_reader(&self, req: &RmwRequestId) -> Duration {
        let topic = self.reply_topic.clone();
        self.wait_for_reply_reader_on(req, &topic).await
    }

    /// [`Shared::wait_for_reply_reader`] for the service whose reply topic is `reply_topic`.
    async fn wait_for_reply_reader_on(&self, req: &RmwRequestId, reply_topic: &str) -> Duration {
        let t0 = Instant::now();
        let prefix = GUID::from(req.writer_gid).prefix;
        let mut key = [0u8; 12];
        key.copy_from_slice(&req.writer_gid.as_bytes()[..12]);
        let known = (reply_topic.to_string(), key);
        if self.known_clients.lock().is_ok_and(|k| k.contains(&known)) {
            return Duration::ZERO;
        }
        let limit = self.params.reply_match_timeout();
        loop {
            let readers = self.participant.discovered_readers();
            let found = readers.iter().any(|r| {
                r.reader_proxy.remote_reader_guid.prefix == prefix
                    && r.subscription_topic_data.topic_name == reply_topic
            });
            if found {
                if let Ok(mut k) = self.known_clients.lock() {
                    if k.len() >= KNOWN_CLIENTS_PRUNE {
                        // clients that left between requests: else one entry
                        // stayed per client ever seen (`ros2 service call`
                        // is a new participant per call)
                        k.retain(|(topic, key)| {
                            readers.iter().any(|r| {
                                r.reader_proxy.remote_reader_guid.prefix.as_ref() == &key[..]
                                    && &r.subscription_topic_data.topic_name == topic
                            })
                        });
                    }
                    k.insert(known);
                }
                // discovery hands the reader to the writer through a channel
                tokio::time::sleep(Duration::from_millis(2)).await;
                return t0.elapsed();
            }
            if t0.elapsed() >= limit {
                warn!(
                    "reply reader of client {prefix:?} not discovered within {limit:?}; replying anyway"
                );
                return t0.elapsed();
            }
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
    }

    /// Whether the reader on `reply_topic` of the client that sent `req` is
    /// discovered now.
    fn reply_reader_present(&self, req: &RmwRequestId, reply_topic: &str) -> bool {
        let prefix = GUID::from(req.writer_gid).prefix;
        self.participant.discovered_readers().iter().any(|r| {
            r.reader_proxy.remote_reader_guid.prefix == prefix
                && r.subscription_topic_data.topic_name == reply_topic
        })
    }

    /// Resolves when the client of `req`, whose reader on `reply_topic` had
    /// been discovered, has lost it (the client was destroyed or killed and
    /// its participant's lease ran out): its reply can no longer be delivered.
    /// `reply_topic` is the service's reply topic, or for an action goal the
    /// action's `send_goal` reply topic.
    async fn client_gone(&self, req: &RmwRequestId, reply_topic: &str) {
        let mut seen = false;
        loop {
            let present = self.reply_reader_present(req, reply_topic);
            if present {
                seen = true;
            } else if seen {
                let mut key = [0u8; 12];
                key.copy_from_slice(&req.writer_gid.as_bytes()[..12]);
                if let Ok(mut k) = self.known_clients.lock() {
                    k.remove(&(reply_topic.to_string(), key));
                }
                return;
            }
            tokio::time::sleep(CLIENT_CHECK_PERIOD).await;
        }
    }

    fn publish(&self, sol: &Solution, traj: &GaitTrajectory) {
        if let Err(e) = self.trajectory_pub.publish(traj.clone()) {
            warn!("publishing reference_trajectory failed: {e:?}");
        }
        let knee = match &self.robot {
            Some(robot) => knee_trajectory_si(traj, robot, self.params.strides),
            None => knee_trajectory(traj, self.params.time_scale_s),
        };
        if let Some(k) = knee {
            if let Err(e) = self.knee_pub.publish(k) {
                warn!("publishing knee_joint_trajectory failed: {e:?}");
            }
        }
        if let Some(hook) = &self.on_result {
            let hook = Arc::clone(hook);
            let sol = sol.clone();
            // the hook may block (shared memory); keep it off the async workers
            tokio::task::spawn_blocking(move || {
                if std::panic::catch_unwind(AssertUnwindSafe(|| hook(&sol))).is_err() {
                    warn!("the result hook panicked");
                }
            });
        }
    }

    /// Validate, admit, solve (off the async workers) and publish one request.
    ///
    /// Returns as soon as `cancel` is set (`cancelled`) or the time limit
    /// plus [`TIME_LIMIT_GRACE`] has passed (`time_limit`), without waiting
    /// for the blocking solve: it stops by itself at its next iteration (the
    /// search polls the cancel flag and its deadline) and only then releases
    /// its slot.
    async fn solve(
        self: &Arc<Self>,
        req: OptimizeGaitRequest,
        cancel: Cancel,
        progress: Option<mpsc::UnboundedSender<ProgressEvent>>,
    ) -> OptimizeGaitResponse {
        if cancel.is_cancelled() {
            return OptimizeGaitResponse::failure("cancelled", cancel.reason());
        }
        let spec = match build_spec(&self.params, &req) {
            Ok(s) => s,
            Err(e) => return OptimizeGaitResponse::failure("invalid_request", e.to_string()),
        };
        let Ok(permit) = Arc::clone(&self.permits).try_acquire_owned() else {
            return OptimizeGaitResponse::failure(
                "busy",
                format!(
                    "busy: {} solve(s) running (parameter max_concurrent_solves); try again later",
                    self.params.max_concurrent_solves
                ),
            );
        };
        info!(
            "solving: {} structure(s) × {} start(s), {} intervals",
            spec.structures().len(),
            spec.solver.starts,
            spec.solver.intervals
        );
        let t0 = Instant::now();
        let limit = self.params.time_limit();
        let deadline = limit.and_then(|d| t0.checked_add(d));
        let opts = SearchOptions {
            threads: (self.params.threads > 0).then_some(self.params.threads as usize),
            verbose: false,
            cancel: Some(cancel.flag()),
            deadline,
            keep_dominated_starts: false,
            cross_structure_polish: true,
        };
        let frame = self.params.frame_id.clone();
        let mut job = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            let report = |ev: &ProgressEvent| {
                if let Some(tx) = &progress {
                    let _ = tx.send(ev.clone());
                }
            };
            let r = std::panic::catch_unwind(AssertUnwindSafe(|| optimize(&spec, &opts, &report)));
            r.map(|r| {
                r.map(|sol| {
                    let traj = trajectory_message(&sol, &frame);
                    (sol, traj)
                })
            })
        });
        let limit_s = self.params.time_limit_s;
        let hard_stop = async {
            match deadline.and_then(|d| d.checked_add(TIME_LIMIT_GRACE)) {
                Some(d) => tokio::time::sleep_until(tokio::time::Instant::from_std(d)).await,
                None => std::future::pending().await,
            }
        };
        let joined = tokio::select! {
            j = &mut job => j,
            _ = cancel.cancelled() => {
                debug!("request cancelled after {:?}: {}", t0.elapsed(), cancel.reason());
                return OptimizeGaitResponse::failure("cancelled", cancel.reason());
            }
            _ = hard_stop => {
                cancel.cancel("time limit");
                return OptimizeGaitResponse::failure(
                    "time_limit",
                    format!("stopped at the node's time limit of {limit_s} s (parameter time_limit_s); no start converged in time"),
                );
            }
        };
        if cancel.is_cancelled() && cancel.reason() != "time limit" {
            return OptimizeGaitResponse::failure("cancelled", cancel.reason());
        }
        match joined {
            Ok(Ok(Ok((sol, traj)))) => {
                let total = sol.starts.len() + sol.starts_not_run;
                let truncated = sol.starts_not_run > 0;
                info!(
                    "solved {} V={} D={}: {} metabolic cost {:.6} in {:.2} s{}",
                    sol.model,
                    sol.speed,
                    sol.stride_length,
                    sol.gait.structure,
                    sol.gait.metabolic_cost,
                    t0.elapsed().as_secs_f64(),
                    if truncated {
                        " (truncated by the time limit)"
                    } else {
                        ""
                    }
                );
                let summary = format!(
                    "{} gait, metabolic cost {:.6} per stride (objective {:.6}), W+ {:.6}, {} iterations, {:.3} s",
                    sol.gait.structure,
                    sol.gait.metabolic_cost,
                    sol.gait.objective,
                    sol.gait.positive_work,
                    sol.solver.iterations,
                    sol.total_wall_time_s
                );
                if truncated {
                    // the best of the starts that ran: returned, not published
                    return OptimizeGaitResponse {
                        success: true,
                        status: "time_limit".into(),
                        message: format!(
                            "time limit of {limit_s} s (parameter time_limit_s) reached: best of the {} of {total} starts that finished, {} not run; not published. {summary}",
                            sol.starts.len(),
                            sol.starts_not_run
                        ),
                        trajectory: traj,
                    };
                }
                self.publish(&sol, &traj);
                OptimizeGaitResponse {
                    success: true,
                    status: sol.status.to_string(),
                    message: summary,
                    trajectory: traj,
                }
            }
            Ok(Ok(Err(SearchError::Cancelled))) => {
                OptimizeGaitResponse::failure("cancelled", cancel.reason())
            }
            Ok(Ok(Err(SearchError::TimeLimit(m)))) => OptimizeGaitResponse::failure(
                "time_limit",
                format!(
                    "stopped at the node's time limit of {limit_s} s (parameter time_limit_s): {m}"
                ),
            ),
            Ok(Ok(Err(e))) => OptimizeGaitResponse::failure(e.status(), e.to_string()),
            Ok(Err(_)) | Err(_) => OptimizeGaitResponse::failure(
                "internal_error",
                "the solver failed unexpectedly (panic); the node keeps serving",
            ),
        }
    }
}

type GoalServer =
    AsyncActionServer<OptimizeGaitRequest, OptimizeGaitResponse, OptimizeGaitFeedback>;

/// Run the node until `shutdown` resolves.
pub async fn run(
    config: NodeConfig,
    on_result: Option<ResultHook>,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), NodeError> {
    let p = &config.params;
    let ep = Endpoints::resolve(&config.namespace, &config.node_name, &config.remaps);
    let mut builder = DomainParticipantBuilder::new(config.domain_id);
    if p.loopback_only {
        builder = builder
            .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
            .same_host_loopback(true);
    }
    let participant = builder.build().map_err(create_err("DDS participant"))?;
    let context =
        Context::from_domain_participant(participant.clone()).map_err(create_err("ROS context"))?;
    let mut options = NodeOptions::new().enable_rosout(true);
    let declared: BTreeMap<&'static str, ParameterValue> =
        parameter_values(p).into_iter().collect();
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
    tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            warn!("node spinner ended: {e:?}");
        }
    });

    let traj_topic = node
        .create_topic(
            &ros_name(&ep.reference_trajectory)?,
            MessageTypeName::new(PACKAGE, "GaitTrajectory"),
            &latched_qos(),
        )
        .map_err(create_err("reference_trajectory topic"))?;
    let trajectory_pub = node
        .create_publisher::<GaitTrajectory>(&traj_topic, None)
        .map_err(create_err("reference_trajectory publisher"))?;
    let knee_topic = node
        .create_topic(
            &ros_name(&ep.knee_joint_trajectory)?,
            MessageTypeName::new("trajectory_msgs", "JointTrajectory"),
            &latched_qos(),
        )
        .map_err(create_err("knee_joint_trajectory topic"))?;
    let knee_pub = node
        .create_publisher::<JointTrajectory>(&knee_topic, None)
        .map_err(create_err("knee_joint_trajectory publisher"))?;

    let service_name = ros_name(&ep.service)?;
    let server: Server<OptimizeGaitRequest, OptimizeGaitResponse> = node
        .create_server(
            ServiceMapping::Enhanced,
            &service_name,
            &ServiceTypeName::new(PACKAGE, "OptimizeGait"),
            service_qos(),
            service_qos(),
        )
        .map_err(create_err("optimize_gait service"))?;
    let server = Arc::new(server);
    let reply_topic = format!("rr{}Reply", ep.service);
    let goal_reply_topic = format!("rr{}/_action/send_goalReply", ep.action);
    let result_reply_topic = format!("rr{}/_action/get_resultReply", ep.action);

    let action_qos = ActionServerQosPolicies {
        goal_service: service_qos(),
        result_service: service_qos(),
        cancel_service: service_qos(),
        feedback_publisher: service_qos(),
        status_publisher: latched_qos(),
    };
    let action_server: Arc<GoalServer> = Arc::new(AsyncActionServer::new(
        node.create_action_server(
            ServiceMapping::Enhanced,
            &ros_name(&ep.action)?,
            &ActionTypeName::new(PACKAGE, "OptimizeGait"),
            action_qos,
        )
        .map_err(create_err("optimize_gait_action action"))?,
    ));

    let robot = match p.robot() {
        Some(Ok(r)) => Some(r),
        Some(Err(e)) => {
            return Err(NodeError::Create {
                what: "robot (leg_length_m, body_mass_kg, gravity_mps2)",
                message: e.to_string(),
            })
        }
        None => None,
    };
    let robot_io = start_robot_io(&mut node, &ep, p, robot)?;

    let shared = Arc::new(Shared {
        params: p.clone(),
        permits: Arc::new(Semaphore::new(p.max_concurrent_solves as usize)),
        trajectory_pub,
        knee_pub,
        on_result: on_result.map(Arc::new),
        participant,
        reply_topic,
        goal_reply_topic,
        result_reply_topic,
        known_clients: Mutex::new(HashSet::new()),
        inflight: Arc::default(),
        robot,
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

    let service_loop = {
        let shared = Arc::clone(&shared);
        let server = Arc::clone(&server);
        async move {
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
    };

    let goals: Arc<Mutex<BTreeMap<GoalId, Cancel>>> = Arc::default();
    let results_lock = Arc::new(tokio::sync::Mutex::new(()));
    let goal_loop = {
        let shared = Arc::clone(&shared);
        let server = Arc::clone(&action_server);
        let goals = Arc::clone(&goals);
        async move {
            loop {
                match server.receive_new_goal().await {
                    Ok(handle) => {
                        tokio::spawn(run_goal(
                            Arc::clone(&shared),
                            Arc::clone(&server),
                            Arc::clone(&goals),
                            Arc::clone(&results_lock),
                            handle,
                        ));
                    }
                    Err(e) => {
                        warn!("receiving a goal failed: {e:?}");
                        tokio::time::sleep(Duration::from_millis(10)).await;
                    }
                }
            }
        }
    };
    let cancel_loop = {
        let server = Arc::clone(&action_server);
        let goals = Arc::clone(&goals);
        async move {
            loop {
                match server.receive_cancel_request().await {
                    Ok(handle) => cancel_goals(&server, &goals, handle).await,
                    Err(e) => {
                        warn!("receiving a cancel request failed: {e:?}");
                        tokio::time::sleep(Duration::from_millis(10)).await;
                    }
                }
            }
        }
    };
    let robot_tasks = robot_io.spawn(Arc::clone(&shared));
    let service_task = tokio::spawn(service_loop);
    let goal_task = tokio::spawn(goal_loop);
    let cancel_task = tokio::spawn(cancel_loop);
    shutdown.await;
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
    service_task.abort();
    goal_task.abort();
    cancel_task.abort();
    robot_tasks.stop().await;
    drop(node);
    info!("stopped");
    Ok(())
}

/// The robot's endpoints: setpoint stream, `cmd_vel`, `load_library` and
/// `/diagnostics`, before their tasks run.
struct RobotIo {
    libraries: Arc<Libraries>,
    load_server: Arc<Server<LoadLibraryRequest, LoadLibraryResponse>>,
    load_reply_topic: String,
    cmd_vel: Option<Subscription<Twist>>,
    thread: Option<SetpointThread>,
}

/// The gait library of the stream: its status, where it goes, and which
/// load is the latest.
struct Libraries {
    params: NodeParams,
    robot: Option<Robot>,
    status: LibraryStatus,
    diagnostics: Publisher<DiagnosticArray>,
    control: Option<std::sync::mpsc::Sender<Control>>,
    /// Bumped by every `load_library` call: a load or build that finishes
    /// after a later one started is discarded (the latest request wins).
    generation: AtomicU64,
    /// Set at shutdown: a running build stops at its next iteration.
    cancel: Arc<AtomicBool>,
    /// Counters of the setpoint thread (with a robot).
    stats: Option<Arc<super::setpoint::TickStats>>,
    /// (time, published, skipped) at the last diagnostics, for the rates.
    last_stats: Mutex<Option<(Instant, u64, u64)>>,
}

impl Libraries {
    fn publish_diagnostics(&self) {
        let msg = DiagnosticArray {
            header: Header {
                stamp: Time::now(),
                frame_id: String::new(),
            },
            status: vec![self.status.diagnostic(), self.stream_diagnostic()],
        };
        if let Err(e) = self.diagnostics.publish(msg) {
            debug!("publishing /diagnostics failed: {e:?}");
        }
    }

    /// The setpoint thread's rate and missed deadlines since the last call.
    fn stream_diagnostic(&self) -> super::msgs::DiagnosticStatus {
        use super::msgs::{DiagnosticStatus, KeyValue};
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let mut d = DiagnosticStatus {
            level: DiagnosticStatus::OK,
            name: "gaitopt: setpoint stream".into(),
            message: String::new(),
            hardware_id: self.status.diagnostic().hardware_id,
            values: Vec::new(),
        };
        let Some(stats) = &self.stats else {
            d.level = DiagnosticStatus::WARN;
            d.message = no_robot_message();
            return d;
        };
        let now = Instant::now();
        let published = stats.published.load(Ordering::Relaxed);
        let skipped = stats.skipped.load(Ordering::Relaxed);
        let last = self
            .last_stats
            .lock()
            .ok()
            .and_then(|mut g| g.replace((now, published, skipped)));
        let (rate, missed) = match last {
            Some((t, p, s)) if now > t => {
                let dt = now.duration_since(t).as_secs_f64();
                ((published - p) as f64 / dt, skipped - s)
            }
            _ => (0.0, 0),
        };
        if published == 0 {
            d.message = "waiting for a gait library".into();
        } else {
            d.message = format!(
                "{rate:.1} Hz (rate_hz {}), {missed} deadline(s) missed since the last report",
                self.params.rate_hz
            );
            if missed > 0 {
                d.level = DiagnosticStatus::WARN;
            }
        }
        d.values = vec![
            kv("rate_hz", format!("{rate:.3}")),
            kv("published", published.to_string()),
            kv("missed_deadlines", skipped.to_string()),
        ];
        d
    }

    fn set(&self, s: LibraryState) {
        self.status.set(s);
        self.publish_diagnostics();
    }

    /// Hand `lib` to the stream if `generation` is still the latest; the
    /// speed range in m/s.
    fn install(
        &self,
        lib: Library,
        source: &str,
        generation: u64,
    ) -> Result<(usize, f64, f64), String> {
        let (Some(robot), Some(control)) = (&self.robot, &self.control) else {
            return Err(no_robot_message());
        };
        if self.generation.load(Ordering::SeqCst) != generation {
            return Err(format!(
                "library `{source}` loaded, but a later load_library request superseded it; not used"
            ));
        }
        for n in &lib.notes {
            warn!("library `{source}`: {n}");
        }
        let (lo, hi) = speed_range_mps(&lib, robot);
        let n = lib.len();
        if control.send(Control::Library(Arc::new(lib))).is_err() {
            return Err("the setpoint stream has stopped".into());
        }
        info!("gait library `{source}`: {n} gaits over {lo:.4}–{hi:.4} m/s");
        self.set(LibraryState::Ready {
            gaits: n,
            min_mps: lo,
            max_mps: hi,
            source: source.to_string(),
        });
        Ok((n, lo, hi))
    }

    fn failed(&self, message: String) {
        error!("{message}");
        let still_serving = self.status.serving();
        self.set(LibraryState::Failed {
            message,
            still_serving,
        });
    }
}

fn no_robot_message() -> String {
    "no robot: the setpoint stream needs leg_length_m and body_mass_kg (node parameters, set at start-up); \
     the optimize_gait service and action are unaffected"
        .to_string()
}

/// Create the robot's endpoints (and, with a robot, the setpoint thread).
fn start_robot_io(
    node: &mut ros2_client::Node,
    ep: &Endpoints,
    p: &NodeParams,
    robot: Option<Robot>,
) -> Result<RobotIo, NodeError> {
    let diag_topic = node
        .create_topic(
            &ros_name(&ep.diagnostics)?,
            MessageTypeName::new("diagnostic_msgs", "DiagnosticArray"),
            &service_qos(),
        )
        .map_err(create_err("diagnostics topic"))?;
    let diagnostics = node
        .create_publisher::<DiagnosticArray>(&diag_topic, None)
        .map_err(create_err("diagnostics publisher"))?;
    let load_server: Server<LoadLibraryRequest, LoadLibraryResponse> = node
        .create_server(
            ServiceMapping::Enhanced,
            &ros_name(&ep.load_library)?,
            &ServiceTypeName::new(PACKAGE, "LoadLibrary"),
            service_qos(),
            service_qos(),
        )
        .map_err(create_err("load_library service"))?;
    let (cmd_vel, thread) = match robot {
        Some(robot) => {
            let sp_topic = node
                .create_topic(
                    &ros_name(&ep.setpoint)?,
                    MessageTypeName::new(PACKAGE, "GaitSetpoint"),
                    &sensor_qos(),
                )
                .map_err(create_err("setpoint topic"))?;
            let sp_pub = node
                .create_publisher::<GaitSetpoint>(&sp_topic, None)
                .map_err(create_err("setpoint publisher"))?;
            let cmd_topic = node
                .create_topic(
                    &ros_name(&ep.cmd_vel)?,
                    MessageTypeName::new("geometry_msgs", "Twist"),
                    &command_qos(),
                )
                .map_err(create_err("cmd_vel topic"))?;
            let sub = node
                .create_subscription::<Twist>(&cmd_topic, None)
                .map_err(create_err("cmd_vel subscription"))?;
            let shm = if p.publish_setpoint_shm {
                match gaitopt_shm::SetpointPublisher::new(&p.setpoint_shm_service) {
                    Ok(x) => {
                        info!(
                            "publishing every setpoint on shared-memory service `{}`",
                            p.setpoint_shm_service
                        );
                        Some(x)
                    }
                    Err(e) => {
                        error!(
                            "publish_setpoint_shm: {e}; running without shared-memory setpoints"
                        );
                        None
                    }
                }
            } else {
                None
            };
            let settings = StreamSettings {
                robot,
                rate_hz: p.rate_hz,
                max_accel_mps2: p.max_accel_mps2,
                initial_speed_mps: p.initial_speed_mps,
                frame_id: p.setpoint_frame_id.clone(),
            };
            let thread = SetpointThread::start(settings, sp_pub, shm)
                .map_err(create_err("setpoint thread"))?;
            (Some(sub), Some(thread))
        }
        None => (None, None),
    };
    let initial = if robot.is_none() {
        LibraryState::None {
            reason: no_robot_message(),
        }
    } else if !p.library.is_empty() || !p.library_speeds.is_empty() {
        LibraryState::Building {
            done: 0,
            total: if p.library.is_empty() {
                p.library_speed_grid().len()
            } else {
                0
            },
        }
    } else {
        LibraryState::None {
            reason: "no library parameter given; call ~/load_library".into(),
        }
    };
    let libraries = Arc::new(Libraries {
        params: p.clone(),
        robot,
        status: LibraryStatus::new(&ep.node, initial),
        diagnostics,
        control: thread.as_ref().map(|t| t.sender()),
        generation: AtomicU64::new(0),
        cancel: Arc::new(AtomicBool::new(false)),
        stats: thread.as_ref().map(|t| Arc::clone(&t.stats)),
        last_stats: Mutex::new(None),
    });
    Ok(RobotIo {
        libraries,
        load_server: Arc::new(load_server),
        load_reply_topic: format!("rr{}Reply", ep.load_library),
        cmd_vel,
        thread,
    })
}

/// The running tasks of [`RobotIo`].
struct RobotTasks {
    tasks: Vec<tokio::task::JoinHandle<()>>,
    libraries: Arc<Libraries>,
    thread: Option<SetpointThread>,
}

impl RobotTasks {
    async fn stop(mut self) {
        self.libraries.cancel.store(true, Ordering::SeqCst);
        for t in &self.tasks {
            t.abort();
        }
        if let Some(t) = self.thread.take() {
            // joins the thread (it wakes within one period)
            let _ = tokio::task::spawn_blocking(move || drop(t)).await;
        }
    }
}

impl RobotIo {
    fn spawn(self, shared: Arc<Shared>) -> RobotTasks {
        let RobotIo {
            libraries,
            load_server,
            load_reply_topic,
            cmd_vel,
            thread,
        } = self;
        let mut tasks = Vec::new();
        // diagnostics at 1 Hz, so that a late subscriber sees the state
        {
            let libs = Arc::clone(&libraries);
            tasks.push(tokio::spawn(async move {
                let mut tick = tokio::time::interval(Duration::from_secs(1));
                tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
                loop {
                    tick.tick().await;
                    libs.publish_diagnostics();
                }
            }));
        }
        if libraries.robot.is_some() {
            let p = &libraries.params;
            if !p.library.is_empty() {
                let libs = Arc::clone(&libraries);
                tasks.push(tokio::spawn(async move {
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
                        Ok(Err(e)) => libs.failed(format!("parameter library: {e}; the node keeps serving (call ~/load_library with a good one)")),
                        Err(_) => libs.failed("parameter library: the loader failed unexpectedly".into()),
                    }
                }));
            } else if !p.library_speeds.is_empty() {
                let libs = Arc::clone(&libraries);
                tasks.push(tokio::spawn(build_library(libs)));
            }
        } else if libraries.params.setpoints_requested() {
            libraries.publish_diagnostics();
        }
        if let Some(sub) = cmd_vel {
            let libs = Arc::clone(&libraries);
            tasks.push(tokio::spawn(command_loop(sub, libs)));
        }
        tasks.push(tokio::spawn(load_library_loop(
            shared,
            load_server,
            load_reply_topic,
            Arc::clone(&libraries),
        )));
        RobotTasks {
            tasks,
            libraries,
            thread,
        }
    }
}

/// Build the library of `library_speeds` off the async workers, with
/// progress on `/diagnostics`.
async fn build_library(libs: Arc<Libraries>) {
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

/// `~/cmd_vel`: `linear.x` (m/s) to the stream; everything else of the
/// Twist is ignored, with a throttled warning when it is not zero.
async fn command_loop(sub: Subscription<Twist>, libs: Arc<Libraries>) {
    let Some(control) = libs.control.clone() else {
        return;
    };
    let mut other_warn = Throttle::new(Duration::from_secs(1));
    let mut err_warn = Throttle::new(Duration::from_secs(1));
    loop {
        match sub.async_take().await {
            Ok((twist, _)) => {
                let t = twist;
                if [
                    t.linear.y,
                    t.linear.z,
                    t.angular.x,
                    t.angular.y,
                    t.angular.z,
                ]
                .iter()
                .any(|v| *v != 0.0)
                {
                    if let Some(n) = other_warn.pass(Instant::now()) {
                        warn!("cmd_vel: only linear.x (forward speed, m/s) is used; linear.y/z and angular are ignored (the biped walks straight) ({n} more not shown)");
                    }
                }
                if control.send(Control::Command(t.linear.x)).is_err() {
                    return;
                }
            }
            Err(e) => {
                if let Some(n) = err_warn.pass(Instant::now()) {
                    warn!("cmd_vel: a message could not be read: {e:?} ({n} more not shown)");
                }
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
        }
    }
}

/// `~/load_library`: load a sweep directory or a cache file, hand it to the
/// stream, answer with its speed range.
async fn load_library_loop(
    shared: Arc<Shared>,
    server: Arc<Server<LoadLibraryRequest, LoadLibraryResponse>>,
    reply_topic: String,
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
        let (shared, server, libs, topic) = (
            Arc::clone(&shared),
            Arc::clone(&server),
            Arc::clone(&libs),
            reply_topic.clone(),
        );
        tokio::spawn(async move {
            let resp = load_library(&libs, req).await;
            if !resp.success {
                warn!("load_library: {}", resp.message);
            }
            shared.wait_for_reply_reader_on(&id, &topic).await;
            if let Err(e) = server.async_send_response(id, resp).await {
                warn!("sending a load_library response failed: {e:?}");
            }
        });
    }
}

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

/// One service call: solve (or refuse), then reply once the client's reply
/// reader is known. The solve is cancelled when the node shuts down or when
/// the client's reply reader disappears (the reply could not be delivered),
/// so that its slot is freed.
async fn serve_request(
    shared: Arc<Shared>,
    server: Arc<Server<OptimizeGaitRequest, OptimizeGaitResponse>>,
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
            shared.client_gone(&id, &shared.reply_topic).await;
            warn!(
                "client of request {} is gone; cancelling its solve",
                id.sequence_number
            );
            cancel.cancel(CLIENT_GONE);
        })
    };
    let resp = shared.solve(req, cancel.clone(), None).await;
    watch.abort();
    if cancel.is_cancelled() && cancel.reason() == CLIENT_GONE {
        debug!("request {} dropped: its client is gone", id.sequence_number);
        return;
    }
    let waited = shared.wait_for_reply_reader(&id).await;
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

/// The `set_parameters` answer: every change is refused, naming the
/// parameter and why; a set to the current value (as at start-up) is accepted.
pub fn refuse_parameter_change(
    declared: &BTreeMap<&'static str, ParameterValue>,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    match declared.get(name) {
        Some(v) if v == value => Ok(()),
        Some(_) => Err(format!(
            "parameter `{name}` is read-only: gaitopt_node reads its parameters once at start-up; restart it with `-p {name}:=VALUE`"
        )),
        None => Err(format!(
            "unknown parameter `{name}`: gaitopt_node has no such parameter (and its parameters are read-only)"
        )),
    }
}

async fn cancel_goals(
    server: &GoalServer,
    goals: &Mutex<BTreeMap<GoalId, Cancel>>,
    handle: CancelHandle,
) {
    let running: Vec<(GoalId, Cancel)> = {
        let g = goals.lock().map(|g| g.clone()).unwrap_or_default();
        handle
            .goals()
            .filter_map(|id| g.get(&id).map(|f| (id, f.clone())))
            .collect()
    };
    // set the flags first: the goals' results go out while the cancel
    // response is written
    for (_, c) in &running {
        c.cancel("the goal was canceled by the client");
    }
    let ids: Vec<GoalId> = running.iter().map(|(id, _)| *id).collect();
    if let Err(e) = server
        .respond_to_cancel_requests(&handle, ids.into_iter())
        .await
    {
        warn!("answering a cancel request failed: {e:?}");
    }
}

async fn run_goal(
    shared: Arc<Shared>,
    server: Arc<GoalServer>,
    goals: Arc<Mutex<BTreeMap<GoalId, Cancel>>>,
    results_lock: Arc<tokio::sync::Mutex<()>>,
    handle: NewGoalHandle<OptimizeGaitRequest>,
) {
    let cancel = Cancel::default();
    let _guard = shared.inflight.register(&cancel);
    let id = handle.goal_id();
    let client = handle.request_id();
    let Some(goal) = server.get_new_goal(handle.clone()) else {
        warn!("goal {id:?} vanished before it was accepted");
        return;
    };
    // As for the service: the acceptance is a reply, and one written before
    // our reply writer matched the new client's reader is lost (the client
    // then never learns its goal was accepted).
    shared
        .wait_for_reply_reader_on(&client, &shared.goal_reply_topic)
        .await;
    let accepted = match server.accept_goal(handle).await {
        Ok(a) => a,
        Err(e) => {
            warn!("accepting goal {id:?} failed: {e:?}");
            return;
        }
    };
    let executing: ExecutingGoalHandle<OptimizeGaitRequest> =
        match server.start_executing_goal(accepted).await {
            Ok(x) => x,
            Err(e) => {
                warn!("starting goal {id:?} failed: {e:?}");
                return;
            }
        };
    if let Ok(mut g) = goals.lock() {
        g.insert(id, cancel.clone());
    }
    // A killed client never cancels and never asks for the result: its solve
    // is cancelled, or its result's wait ended, once its goal reply reader is
    // gone (its lease ran out). The task ends only then.
    let mut watch = {
        let shared = Arc::clone(&shared);
        let cancel = cancel.clone();
        tokio::spawn(async move {
            shared.client_gone(&client, &shared.goal_reply_topic).await;
            warn!("client of goal {id:?} is gone; cancelling its solve");
            cancel.cancel(CLIENT_GONE);
        })
    };
    let (tx, mut rx) = mpsc::unbounded_channel::<ProgressEvent>();
    let mut solve = {
        let shared = Arc::clone(&shared);
        let cancel = cancel.clone();
        tokio::spawn(async move { shared.solve(goal, cancel, Some(tx)).await })
    };
    // forward progress until the solve answers (not until the blocking solve
    // drops its sender: after a cancel it may run on for an iteration)
    let resp = loop {
        let ev = tokio::select! {
            biased;
            r = &mut solve => break r,
            ev = rx.recv() => ev,
        };
        let Some(ev) = ev else {
            break (&mut solve).await;
        };
        let fb = match ev {
            ProgressEvent::Started { total } => OptimizeGaitFeedback {
                starts_finished: 0,
                starts_total: total as u32,
                best_cost: f64::NAN,
                current_structure: String::new(),
            },
            ProgressEvent::StartFinished {
                outcome,
                finished,
                total,
                best,
            } => OptimizeGaitFeedback {
                starts_finished: finished as u32,
                starts_total: total as u32,
                best_cost: best.as_ref().map_or(f64::NAN, |b| b.0),
                current_structure: best.map_or(outcome.structure, |b| b.1),
            },
        };
        if let Err(e) = server.publish_feedback(executing.clone(), fb).await {
            debug!("feedback for goal {id:?} not sent: {e:?}");
        }
    };
    let resp = resp.unwrap_or_else(|_| {
        OptimizeGaitResponse::failure("internal_error", "the solve task failed unexpectedly")
    });
    let end = if resp.success {
        GoalEndStatus::Succeeded
    } else if cancel.is_cancelled() && cancel.reason() == CLIENT_GONE {
        // the server ended it (ROS's aborted), not the client (canceled)
        GoalEndStatus::Aborted
    } else if resp.status == "cancelled" {
        GoalEndStatus::Canceled
    } else {
        GoalEndStatus::Aborted
    };
    // One result at a time: each waits for its own GetResult request and
    // stores the others' (AsyncActionServer's design), at most RESULT_WAIT
    // once its turn has come; a client that dies meanwhile ends the wait.
    let claimed: Result<(), String> = if watch.is_finished() {
        Err("its client is gone".into())
    } else {
        let sent = {
            let shared = Arc::clone(&shared);
            let server = Arc::clone(&server);
            let results_lock = Arc::clone(&results_lock);
            let executing = executing.clone();
            async move {
                shared
                    .wait_for_reply_reader_on(&client, &shared.result_reply_topic)
                    .await;
                let _one = results_lock.lock().await;
                tokio::time::timeout(
                    RESULT_WAIT,
                    server.send_result_response(executing, end, resp),
                )
                .await
            }
        };
        tokio::select! {
            biased;
            _ = &mut watch => Err("its client is gone".into()),
            r = sent => match r {
                Ok(Ok(())) => Ok(()),
                Ok(Err(e)) => {
                    warn!("sending the result of goal {id:?} failed: {e:?}");
                    Err("its result could not be sent".into())
                }
                Err(_) => Err(format!(
                    "no client asked for its result within {} s",
                    RESULT_WAIT.as_secs()
                )),
            },
        }
    };
    watch.abort();
    if let Err(why) = claimed {
        info!("goal {id:?} ends unclaimed ({end:?}): {why}");
        end_unclaimed_goal(&server, executing, end, id).await;
    }
    if let Ok(mut g) = goals.lock() {
        g.remove(&id);
    }
}

/// Ends a goal whose result nobody will ask for (its client is gone, or did
/// not ask in time, or the result could not be sent) with status `end`, so
/// that the status topic shows it ended and the action server drops it (at
/// its next goal) instead of listing it as executing for the node's lifetime.
async fn end_unclaimed_goal(
    server: &GoalServer,
    executing: ExecutingGoalHandle<OptimizeGaitRequest>,
    end: GoalEndStatus,
    id: GoalId,
) {
    if let Err(e) = server.end_unclaimed_goal(executing, end).await {
        warn!("ending the unclaimed goal {id:?} failed: {e:?}");
    }
}

/// The parameters as ROS parameter values (declared on the node, so that
/// `ros2 param list /gaitopt` shows them; they are read once, at start-up,
/// and `set_parameters` refuses to change them: [`refuse_parameter_change`]).
pub fn parameter_values(p: &NodeParams) -> Vec<(&'static str, ParameterValue)> {
    use ParameterValue::{Boolean, Double, DoubleArray, Integer, String as S};
    vec![
        ("model", S(p.model.clone())),
        ("cost", S(p.cost.clone())),
        ("structure", S(p.structure.clone())),
        ("speed", Double(p.speed)),
        ("stride_length", Double(p.stride_length)),
        ("max_leg_force", Double(p.max_leg_force)),
        ("intervals", Integer(p.intervals.into())),
        ("starts", Integer(p.starts.into())),
        ("seed", Integer(i64::try_from(p.seed).unwrap_or(i64::MAX))),
        ("options", S(p.options.clone())),
        (
            "max_concurrent_solves",
            Integer(p.max_concurrent_solves.into()),
        ),
        ("time_limit_s", Double(p.time_limit_s)),
        ("threads", Integer(p.threads.into())),
        ("frame_id", S(p.frame_id.clone())),
        ("time_scale_s", Double(p.time_scale_s)),
        ("publish_shm", Boolean(p.publish_shm)),
        ("shm_service", S(p.shm_service.clone())),
        ("loopback_only", Boolean(p.loopback_only)),
        ("reply_match_timeout_s", Double(p.reply_match_timeout_s)),
        ("max_intervals", Integer(p.max_intervals.into())),
        ("max_starts", Integer(p.max_starts.into())),
        ("max_jobs", Integer(p.max_jobs.into())),
        ("max_request_bytes", Integer(p.max_request_bytes.into())),
        ("leg_length_m", Double(p.leg_length_m)),
        ("body_mass_kg", Double(p.body_mass_kg)),
        ("gravity_mps2", Double(p.gravity_mps2)),
        ("library", S(p.library.clone())),
        ("library_speeds", DoubleArray(p.library_speeds.clone())),
        ("library_stride", DoubleArray(p.library_stride.clone())),
        ("library_cache", S(p.library_cache.clone())),
        ("rate_hz", Double(p.rate_hz)),
        ("max_accel_mps2", Double(p.max_accel_mps2)),
        ("initial_speed_mps", Double(p.initial_speed_mps)),
        ("strides", Integer(p.strides.into())),
        ("setpoint_frame_id", S(p.setpoint_frame_id.clone())),
        ("publish_setpoint_shm", Boolean(p.publish_setpoint_shm)),
        ("setpoint_shm_service", S(p.setpoint_shm_service.clone())),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoint_names_follow_namespace_node_and_remaps() {
        let e = Endpoints::resolve("/", "gaitopt", &[]);
        assert_eq!(e.service, "/gaitopt/optimize_gait");
        assert_eq!(e.action, "/gaitopt/optimize_gait_action");
        assert_eq!(e.reference_trajectory, "/gaitopt/reference_trajectory");
        let e = Endpoints::resolve(
            "/robot",
            "planner",
            &[("reference_trajectory".into(), "/ref".into())],
        );
        assert_eq!(e.node, "/robot/planner");
        assert_eq!(
            e.knee_joint_trajectory,
            "/robot/planner/knee_joint_trajectory"
        );
        assert_eq!(e.reference_trajectory, "/ref");
        assert!(ros_name(&e.service).is_ok());
        // the robot's endpoints: private names, and the global /diagnostics
        let e = Endpoints::resolve(
            "/robot",
            "gaitopt",
            &[
                ("cmd_vel".into(), "/cmd_vel".into()),
                ("/diagnostics".into(), "/robot/diag".into()),
            ],
        );
        assert_eq!(e.setpoint, "/robot/gaitopt/setpoint");
        assert_eq!(e.load_library, "/robot/gaitopt/load_library");
        assert_eq!(e.cmd_vel, "/cmd_vel");
        assert_eq!(e.diagnostics, "/robot/diag");
        assert_eq!(
            Endpoints::resolve("/", "gaitopt", &[]).diagnostics,
            "/diagnostics"
        );
    }
}
