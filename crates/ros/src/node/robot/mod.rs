//! The robot's endpoints: the setpoint stream (`~/setpoint`, fed by its own
//! thread, [`crate::setpoint`]), the speed command `~/cmd_vel`, the library
//! service `~/load_library` and `/diagnostics`. Without a robot
//! (`leg_length_m`, `body_mass_kg`) only `~/load_library` (which answers an
//! error) and `/diagnostics` exist.
//!
//! - `libraries`: the stream's gait library and where a new one goes;
//! - `diagnostics`: the library's and the stream's status on `/diagnostics`;
//! - `load`: the library of the parameters, and `~/load_library`;
//! - `commands`: `~/cmd_vel`.

mod commands;
mod diagnostics;
mod libraries;
mod load;

use super::endpoints::{ros_name, Endpoints};
use super::error::{create_err, NodeError};
use super::qos::{command_qos, sensor_qos, service_qos};
use super::shared::Shared;
use crate::library::{LibraryState, LibraryStatus, LoadPolicy};
use crate::msgs::{
    DiagnosticArray, GaitSetpoint, LoadLibraryRequest, LoadLibraryResponse, Twist, PACKAGE,
};
use crate::params::NodeParams;
use crate::setpoint::{SetpointThread, StreamSettings};
use gaitopt_sweep::reference::units::Robot;
use libraries::{no_robot_message, Libraries};
use ros2_client::{MessageTypeName, Server, ServiceMapping, ServiceTypeName, Subscription};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use tracing::{error, info};

/// The `~/load_library` server.
type LoadServer = Server<LoadLibraryRequest, LoadLibraryResponse>;

/// The robot's endpoints, before their tasks run.
pub(super) struct RobotIo {
    /// Set to the reason when the stream's watchdog stops the node.
    pub(super) fatal: tokio::sync::watch::Receiver<Option<String>>,
    libraries: Arc<Libraries>,
    load_server: Arc<LoadServer>,
    cmd_vel: Option<Subscription<Twist>>,
    thread: Option<SetpointThread>,
}

/// The running tasks of [`RobotIo`].
pub(super) struct RobotTasks {
    tasks: Vec<tokio::task::JoinHandle<()>>,
    libraries: Arc<Libraries>,
    thread: Option<SetpointThread>,
}

impl RobotIo {
    /// Create the robot's endpoints (and, with a robot, the setpoint thread).
    pub(super) fn start(
        node: &mut ros2_client::Node,
        ep: &Endpoints,
        p: &NodeParams,
        robot: Option<Robot>,
    ) -> Result<Self, NodeError> {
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
        let load_server: LoadServer = node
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
                let (sub, thread) = start_stream(node, ep, p, robot)?;
                (Some(sub), Some(thread))
            }
            None => (None, None),
        };
        let base_spec = p.check_default_problem().map_err(|e| NodeError::Create {
            what: "default problem",
            message: e.to_string(),
        })?;
        let max_bytes = u64::from(p.max_library_bytes);
        let remote = if p.library_dir.is_empty() {
            None
        } else {
            let root = std::path::Path::new(&p.library_dir)
                .canonicalize()
                .map_err(|e| NodeError::Create {
                    what: "library_dir",
                    message: format!("`{}`: {e}", p.library_dir),
                })?;
            info!("~/load_library loads from {} only", root.display());
            Some(LoadPolicy {
                root: Some(root),
                max_bytes,
            })
        };
        let (fatal_tx, fatal) = tokio::sync::watch::channel(None);
        let libraries = Arc::new(Libraries {
            params: p.clone(),
            robot,
            status: LibraryStatus::new(&ep.node, initial_state(p, robot.as_ref())),
            diagnostics,
            control: thread.as_ref().map(|t| t.sender()),
            generation: AtomicU64::new(0),
            cancel: Arc::new(AtomicBool::new(false)),
            stats: thread.as_ref().map(|t| Arc::clone(&t.stats)),
            last_stats: Mutex::new(None),
            base_spec,
            remote,
            local: LoadPolicy {
                root: None,
                max_bytes,
            },
            loading: AtomicBool::new(false),
            range_mps: Mutex::new(None),
            fatal: fatal_tx,
        });
        Ok(RobotIo {
            fatal,
            libraries,
            load_server: Arc::new(load_server),
            cmd_vel,
            thread,
        })
    }

    /// Start the tasks: diagnostics at 1 Hz, the library of the parameters,
    /// `~/cmd_vel` and `~/load_library`.
    pub(super) fn spawn(self, shared: Arc<Shared>) -> RobotTasks {
        let RobotIo {
            fatal: _,
            libraries,
            load_server,
            cmd_vel,
            thread,
        } = self;
        let mut tasks = vec![tokio::spawn(diagnostics::every_second(Arc::clone(
            &libraries,
        )))];
        if libraries.robot.is_some() {
            let p = &libraries.params;
            if !p.library.is_empty() {
                tasks.push(tokio::spawn(load::parameter_library(Arc::clone(
                    &libraries,
                ))));
            } else if !p.library_speeds.is_empty() {
                tasks.push(tokio::spawn(load::build_library(Arc::clone(&libraries))));
            }
        } else if libraries.params.setpoints_requested() {
            libraries.publish_diagnostics();
        }
        if let Some(sub) = cmd_vel {
            tasks.push(tokio::spawn(commands::command_loop(
                sub,
                Arc::clone(&libraries),
            )));
        }
        tasks.push(tokio::spawn(load::load_library_loop(
            shared,
            load_server,
            Arc::clone(&libraries),
        )));
        RobotTasks {
            tasks,
            libraries,
            thread,
        }
    }
}

impl RobotTasks {
    /// Stop a library build at its next iteration, the tasks, and the
    /// setpoint thread; every endpoint of the robot is dropped when this
    /// returns (before the DDS participant, which must outlive them).
    pub(super) async fn stop(mut self) {
        self.libraries.cancel.store(true, Ordering::SeqCst);
        for t in &self.tasks {
            t.abort();
        }
        for t in self.tasks.drain(..) {
            let _ = t.await;
        }
        if let Some(t) = self.thread.take() {
            // joins the thread, waiting at most setpoint::JOIN_TIMEOUT
            let _ = tokio::task::spawn_blocking(move || drop(t)).await;
        }
    }
}

/// The setpoint stream of `robot`: its topic, the `~/cmd_vel` subscription
/// and the thread (with shared-memory setpoints if asked for).
fn start_stream(
    node: &mut ros2_client::Node,
    ep: &Endpoints,
    p: &NodeParams,
    robot: Robot,
) -> Result<(Subscription<Twist>, SetpointThread), NodeError> {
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
        setpoint_shm(&p.setpoint_shm_service)
    } else {
        None
    };
    let settings = StreamSettings {
        robot,
        rate_hz: p.rate_hz,
        max_accel_mps2: p.max_accel_mps2,
        initial_speed_mps: p.initial_speed_mps,
        frame_id: p.setpoint_frame_id.clone(),
        priority: p.setpoint_priority,
    };
    let thread =
        SetpointThread::start(settings, sp_pub, shm).map_err(create_err("setpoint thread"))?;
    Ok((sub, thread))
}

/// The shared-memory setpoint publisher of `publish_setpoint_shm`; one that
/// cannot be opened is logged, and the stream runs without it.
fn setpoint_shm(service: &str) -> Option<gaitopt_shm::SetpointPublisher> {
    match gaitopt_shm::SetpointPublisher::new(service) {
        Ok(x) => {
            info!("publishing every setpoint on shared-memory service `{service}`");
            Some(x)
        }
        Err(e) => {
            error!("publish_setpoint_shm: {e}; running without shared-memory setpoints");
            None
        }
    }
}

/// The library state at start-up: none without a robot or a library
/// parameter, else building (a file's gait count is unknown until loaded).
fn initial_state(p: &NodeParams, robot: Option<&Robot>) -> LibraryState {
    if robot.is_none() {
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
    }
}
