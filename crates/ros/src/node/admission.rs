//! Admission of a solve: a request becomes a spec within the node's
//! per-request limits (`max_intervals`, `max_starts`, `max_jobs`,
//! `max_request_bytes`: [`crate::request::build_spec`]), then takes one of
//! the `max_concurrent_solves` slots, which the service and the action
//! share. A request over a limit or without a free slot is answered at once:
//! queueing would let a burst of large requests hold the machine for minutes.

use crate::msgs::{OptimizeGaitRequest, OptimizeGaitResponse};
use crate::params::NodeParams;
use crate::request::build_spec;
use gaitopt::spec::ProblemSpec;
use std::sync::Arc;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// The node's solve slots.
pub(super) struct Admission {
    slots: Arc<Semaphore>,
}

/// Why a request is not admitted: the status and message of its reply.
pub(super) struct Refusal {
    /// `invalid_request` (not a valid spec, or over a limit) or `busy`.
    pub status: &'static str,
    /// What is wrong, for the client.
    pub message: String,
}

impl From<Refusal> for OptimizeGaitResponse {
    fn from(r: Refusal) -> Self {
        OptimizeGaitResponse::failure(r.status, r.message)
    }
}

/// An admitted solve: its spec, and its slot (freed when dropped).
pub(super) struct Admitted {
    /// The validated spec, within the node's limits.
    pub spec: ProblemSpec,
    /// The slot; the solve holds it until it has stopped.
    pub slot: OwnedSemaphorePermit,
}

impl Admission {
    /// `max_concurrent_solves` slots.
    pub(super) fn new(max_concurrent_solves: u32) -> Self {
        Admission {
            slots: Arc::new(Semaphore::new(max_concurrent_solves as usize)),
        }
    }

    /// The spec of `req` with a free slot, or why not.
    pub(super) fn admit(
        &self,
        params: &NodeParams,
        req: &OptimizeGaitRequest,
    ) -> Result<Admitted, Refusal> {
        let spec = build_spec(params, req).map_err(|e| Refusal {
            status: "invalid_request",
            message: e.to_string(),
        })?;
        let Ok(slot) = Arc::clone(&self.slots).try_acquire_owned() else {
            return Err(Refusal {
                status: "busy",
                message: format!(
                    "busy: {} solve(s) running (parameter max_concurrent_solves); try again later",
                    params.max_concurrent_solves
                ),
            });
        };
        Ok(Admitted { spec, slot })
    }
}
