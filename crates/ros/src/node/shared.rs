//! The state that the node's request tasks share.

use super::admission::Admission;
use super::cancel::InFlight;
use super::delivery::{Delivery, ReplyTopics};
use super::outputs::Outputs;
use crate::params::NodeParams;
use std::sync::Arc;

/// What every service request, action goal and library call needs.
pub(super) struct Shared {
    /// The parameters, read once at start-up.
    pub params: NodeParams,
    /// The solve slots.
    pub admission: Admission,
    /// The publishers of complete solutions.
    pub outputs: Outputs,
    /// Replies written only to clients that can receive them.
    pub delivery: Delivery,
    /// The reply topics that [`Delivery`] watches.
    pub topics: ReplyTopics,
    /// Requests in flight.
    pub inflight: Arc<InFlight>,
}
