//! Where a complete solution goes besides the reply: the latched
//! `~/reference_trajectory` and `~/knee_joint_trajectory` topics, and the
//! optional [`ResultHook`] (shared memory).

use super::endpoints::{ros_name, Endpoints};
use super::error::{create_err, NodeError};
use super::qos::latched_qos;
use crate::msgs::{GaitTrajectory, JointTrajectory, PACKAGE};
use crate::params::NodeParams;
use crate::request::{knee_trajectory, knee_trajectory_si};
use gaitopt::search::Solution;
use gaitopt_sweep::reference::units::Robot;
use ros2_client::{MessageTypeName, Publisher};
use std::panic::AssertUnwindSafe;
use std::sync::Arc;
use tracing::warn;

/// What the node does with every solution besides publishing it on the ROS
/// topics.
///
/// With the `publish_shm` parameter, `gaitopt_node` passes the shared-memory
/// publisher's `publish` here (see [`crate::app`]). It is called on a
/// blocking-pool thread, once per successful solve.
pub type ResultHook = Box<dyn Fn(&Solution) + Send + Sync>;

/// The publishers of complete solutions.
pub(super) struct Outputs {
    trajectory_pub: Publisher<GaitTrajectory>,
    knee_pub: Publisher<JointTrajectory>,
    on_result: Option<Arc<ResultHook>>,
    /// The robot of the SI knee trajectory, if configured.
    robot: Option<Robot>,
    /// Strides of the SI knee trajectory.
    strides: u32,
    /// Seconds per time unit of the non-dimensional knee trajectory.
    time_scale_s: f64,
}

impl Outputs {
    /// Create the two latched topics and their publishers.
    pub(super) fn create(
        node: &mut ros2_client::Node,
        ep: &Endpoints,
        params: &NodeParams,
        robot: Option<Robot>,
        on_result: Option<ResultHook>,
    ) -> Result<Self, NodeError> {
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
        Ok(Outputs {
            trajectory_pub,
            knee_pub,
            on_result: on_result.map(Arc::new),
            robot,
            strides: params.strides,
            time_scale_s: params.time_scale_s,
        })
    }

    /// Publish `sol` (as `traj`) on the topics and hand it to the hook. A
    /// failed publish is logged, never an error of the request.
    pub(super) fn publish(&self, sol: &Solution, traj: &GaitTrajectory) {
        if let Err(e) = self.trajectory_pub.publish(traj.clone()) {
            warn!("publishing reference_trajectory failed: {e:?}");
        }
        let knee = match &self.robot {
            Some(robot) => knee_trajectory_si(traj, robot, self.strides),
            None => knee_trajectory(traj, self.time_scale_s),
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
}
