//! From a service request to a validated [`ProblemSpec`], and from a
//! [`Solution`] to the published messages.
//!
//! The spec is built in layers of TOML tables, so that any `ProblemSpec`
//! field, present or future, can be set without changes here:
//! the node's defaults ([`NodeParams::default_problem_table`]), then the
//! request's set typed fields, then the request's `options` table; the result
//! is deserialised into `ProblemSpec` and validated.
//!
//! - `spec`: [`build_spec`], request → spec; `error`: [`RequestError`];
//! - `limits`: the sizes and work limits of a request, and the length of a
//!   reply's message;
//! - `messages`: solution → `GaitTrajectory` and the knee `JointTrajectory`.
//!
//! The property-based tests of [`build_spec`] are `tests/request_fuzz.rs`.
//!
//! [`ProblemSpec`]: gaitopt::spec::ProblemSpec
//! [`Solution`]: gaitopt::search::Solution
//! [`NodeParams::default_problem_table`]: crate::params::NodeParams::default_problem_table

mod error;
mod limits;
mod messages;
mod spec;

pub use error::RequestError;
pub use limits::{apply_limits, check_size, truncate_message, MAX_MESSAGE_BYTES, MAX_NAME_BYTES};
pub use messages::{
    knee_trajectory, knee_trajectory_si, strictly_increasing_indices, trajectory_message,
    KNEE_JOINTS,
};
pub use spec::build_spec;

/// A request of the paper's fig. 4a point (V = 0.39, D = 1.36), everything
/// else unset: the base of the unit tests.
#[cfg(test)]
fn fig4a_request() -> crate::msgs::OptimizeGaitRequest {
    crate::msgs::OptimizeGaitRequest {
        speed: 0.39,
        stride_length: 1.36,
        ..Default::default()
    }
}
