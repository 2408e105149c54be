//! The ROS 2 node (`gaitopt_node`): a service, an action and two latched
//! topics over ros2-client (DDS, interoperable with rclpy/rclcpp on Fast DDS).
//!
//! - [`msgs`]: Rust mirrors of `msg/` (`gaitopt_msgs`) and the standard messages used.
//! - [`args`]: `--ros-args` parsing; [`params`]: the node's parameters.
//! - [`request`]: request → `ProblemSpec` (its sizes and limits), solution → messages.
//! - [`node`]: the runtime (one module per concept; see its docs).
//! - [`app`]: the `gaitopt_node` program (its `main`).
//! - [`setpoint`]: the setpoint stream's thread (`~/setpoint`, shared-memory setpoints);
//!   [`library`]: where its gait library comes from, and its `/diagnostics` status.

pub mod app;
pub mod args;
pub mod library;
pub mod msgs;
pub mod node;
pub mod params;
pub mod request;
pub mod setpoint;
