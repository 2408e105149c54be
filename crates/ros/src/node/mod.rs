//! The `gaitopt_node` runtime: a ros2-client node on a tokio runtime with
//! the `optimize_gait` service, the `optimize_gait_action` action, the two
//! latched topics and the robot's endpoints. Solves run on tokio's blocking
//! pool (the search itself on rayon), never on the tasks that serve DDS.
//!
//! One concept per file:
//! - `runtime`: [`run`] and [`NodeConfig`]: start-up, the loops, shutdown;
//! - `endpoints`: [`Endpoints`], the resolved names; `qos`: the QoS profiles;
//! - `error`: [`NodeError`];
//! - `cancel`: [`Cancel`] and the requests in flight;
//! - `delivery`: replies written only once the client can receive them, and
//!   gone clients noticed (a workaround that reads rustdds's discovery;
//!   its module doc says why and what would let it go);
//! - `admission`: the per-request limits and the concurrency slots;
//!   `solve`: one solve, its time limit and its reply; `outputs`: the latched
//!   topics and the [`ResultHook`]; `shared`: the state the tasks share;
//! - `service`: `~/optimize_gait`; `action`: `~/optimize_gait_action`;
//! - `robot`: the setpoint stream, `~/cmd_vel`, `~/load_library`,
//!   `/diagnostics`.

mod action;
mod admission;
mod cancel;
mod delivery;
mod endpoints;
mod error;
mod outputs;
mod qos;
mod robot;
mod runtime;
mod service;
mod shared;
mod solve;

pub use crate::params::{parameter_values, refuse_parameter_change};
pub use cancel::Cancel;
pub use endpoints::Endpoints;
pub use error::NodeError;
pub use outputs::ResultHook;
pub use qos::{command_qos, latched_qos, sensor_qos};
pub use runtime::{run, NodeConfig};
