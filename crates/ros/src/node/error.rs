//! Why the node could not start, or had to stop.

/// Why the node could not start, or had to stop.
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
    /// The setpoint stream died or stalled past recovery: the node stopped
    /// rather than leave a robot on a frozen setpoint.
    #[error("stopped: {0}")]
    Stream(String),
}

/// `map_err` of a failed creation of `what`.
pub(super) fn create_err<E: std::fmt::Debug>(what: &'static str) -> impl FnOnce(E) -> NodeError {
    move |e| NodeError::Create {
        what,
        message: format!("{e:?}"),
    }
}
