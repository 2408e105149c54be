//! The `~/optimize_gait_action` action: a goal is the service's request,
//! solved with feedback after every finished start; a cancel is answered at
//! once, and a goal whose client is gone (or never asks for its result) is
//! ended rather than kept executing for the node's lifetime.

use super::cancel::{Cancel, CLIENT_GONE};
use super::endpoints::{ros_name, Endpoints};
use super::error::{create_err, NodeError};
use super::qos::{latched_qos, service_qos};
use super::shared::Shared;
use crate::msgs::{OptimizeGaitFeedback, OptimizeGaitRequest, OptimizeGaitResponse, PACKAGE};
use gaitopt::search::ProgressEvent;
use ros2_client::action::{
    ActionServerQosPolicies, AsyncActionServer, CancelHandle, ExecutingGoalHandle, GoalEndStatus,
    GoalId, NewGoalHandle,
};
use ros2_client::{ActionTypeName, RmwRequestId, ServiceMapping};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;
use tracing::{debug, info, warn};

/// How long an action goal's finished result waits for its GetResult request
/// once its turn has come (results are sent one at a time).
const RESULT_WAIT: Duration = Duration::from_secs(10);

type GoalServer =
    AsyncActionServer<OptimizeGaitRequest, OptimizeGaitResponse, OptimizeGaitFeedback>;

/// The action server and its goals.
pub(super) struct Action {
    server: GoalServer,
    /// The cancel flags of the executing goals.
    goals: Mutex<BTreeMap<GoalId, Cancel>>,
    /// Held while a result is sent: [`AsyncActionServer`] reads the GetResult
    /// requests of all goals from one stream, so one result at a time waits
    /// for its request (storing the others').
    results_lock: tokio::sync::Mutex<()>,
}

impl Action {
    /// Create the action server (Enhanced mapping, as the service).
    pub(super) fn create(
        node: &mut ros2_client::Node,
        ep: &Endpoints,
    ) -> Result<Arc<Self>, NodeError> {
        let qos = ActionServerQosPolicies {
            goal_service: service_qos(),
            result_service: service_qos(),
            cancel_service: service_qos(),
            feedback_publisher: service_qos(),
            status_publisher: latched_qos(),
        };
        let server = node
            .create_action_server(
                ServiceMapping::Enhanced,
                &ros_name(&ep.action)?,
                &ActionTypeName::new(PACKAGE, "OptimizeGait"),
                qos,
            )
            .map_err(create_err("optimize_gait_action action"))?;
        Ok(Arc::new(Action {
            server: AsyncActionServer::new(server),
            goals: Mutex::default(),
            results_lock: tokio::sync::Mutex::new(()),
        }))
    }
}

/// Receive goals until the task is aborted, each run on its own task.
pub(super) async fn goal_loop(shared: Arc<Shared>, action: Arc<Action>) {
    loop {
        match action.server.receive_new_goal().await {
            Ok(handle) => {
                tokio::spawn(run_goal(Arc::clone(&shared), Arc::clone(&action), handle));
            }
            Err(e) => {
                warn!("receiving a goal failed: {e:?}");
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        }
    }
}

/// Receive cancel requests until the task is aborted.
pub(super) async fn cancel_loop(action: Arc<Action>) {
    loop {
        match action.server.receive_cancel_request().await {
            Ok(handle) => cancel_goals(&action, handle).await,
            Err(e) => {
                warn!("receiving a cancel request failed: {e:?}");
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        }
    }
}

/// Cancel the executing goals a cancel request names, and answer it with
/// those goals.
async fn cancel_goals(action: &Action, handle: CancelHandle) {
    let running: Vec<(GoalId, Cancel)> = {
        let g = action.goals.lock().map(|g| g.clone()).unwrap_or_default();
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
    if let Err(e) = action
        .server
        .respond_to_cancel_requests(&handle, ids.into_iter())
        .await
    {
        warn!("answering a cancel request failed: {e:?}");
    }
}

/// One goal: accept it once its client can receive the acceptance, solve it
/// with feedback, send its result once asked (or end it unclaimed).
async fn run_goal(
    shared: Arc<Shared>,
    action: Arc<Action>,
    handle: NewGoalHandle<OptimizeGaitRequest>,
) {
    let cancel = Cancel::default();
    let _guard = shared.inflight.register(&cancel);
    let id = handle.goal_id();
    let client = handle.request_id();
    let Some((goal, executing)) = accept(&shared, &action, handle).await else {
        return;
    };
    if let Ok(mut g) = action.goals.lock() {
        g.insert(id, cancel.clone());
    }
    // A killed client never cancels and never asks for the result: its solve
    // is cancelled, or its result's wait ended, once its goal reply reader is
    // gone (its lease ran out). The task ends only then.
    let mut watch = {
        let shared = Arc::clone(&shared);
        let cancel = cancel.clone();
        tokio::spawn(async move {
            shared
                .delivery
                .client_gone(&client, &shared.topics.goal)
                .await;
            warn!("client of goal {id:?} is gone; cancelling its solve");
            cancel.cancel(CLIENT_GONE);
        })
    };
    let resp = solve_with_feedback(&shared, &action, &executing, goal, &cancel).await;
    let end = end_status(&resp, &cancel);
    let claimed = if watch.is_finished() {
        Err("its client is gone".into())
    } else {
        send_result(&shared, &action, &executing, client, end, resp, &mut watch).await
    };
    watch.abort();
    if let Err(why) = claimed {
        info!("goal {id:?} ends unclaimed ({end:?}): {why}");
        end_unclaimed_goal(&action.server, executing, end, id).await;
    }
    if let Ok(mut g) = action.goals.lock() {
        g.remove(&id);
    }
}

/// Accept the goal of `handle` and start executing it: its request and its
/// handle, or `None` (logged) if it vanished or the server refused.
async fn accept(
    shared: &Shared,
    action: &Action,
    handle: NewGoalHandle<OptimizeGaitRequest>,
) -> Option<(
    OptimizeGaitRequest,
    ExecutingGoalHandle<OptimizeGaitRequest>,
)> {
    let id = handle.goal_id();
    let client = handle.request_id();
    let Some(goal) = action.server.get_new_goal(handle.clone()) else {
        warn!("goal {id:?} vanished before it was accepted");
        return None;
    };
    // As for the service: the acceptance is a reply, and one written before
    // our reply writer matched the new client's reader is lost (the client
    // then never learns its goal was accepted).
    shared
        .delivery
        .wait_for_reply_reader(&client, &shared.topics.goal)
        .await;
    let accepted = match action.server.accept_goal(handle).await {
        Ok(a) => a,
        Err(e) => {
            warn!("accepting goal {id:?} failed: {e:?}");
            return None;
        }
    };
    match action.server.start_executing_goal(accepted).await {
        Ok(executing) => Some((goal, executing)),
        Err(e) => {
            warn!("starting goal {id:?} failed: {e:?}");
            None
        }
    }
}

/// Solve `goal`, publishing its progress as feedback, until the solve
/// answers (not until the blocking solve drops its sender: after a cancel it
/// may run on for an iteration).
async fn solve_with_feedback(
    shared: &Arc<Shared>,
    action: &Action,
    executing: &ExecutingGoalHandle<OptimizeGaitRequest>,
    goal: OptimizeGaitRequest,
    cancel: &Cancel,
) -> OptimizeGaitResponse {
    let id = executing.goal_id();
    let (tx, mut rx) = mpsc::unbounded_channel::<ProgressEvent>();
    let mut solve = {
        let shared = Arc::clone(shared);
        let cancel = cancel.clone();
        tokio::spawn(async move { shared.solve(goal, cancel, Some(tx)).await })
    };
    let resp = loop {
        let ev = tokio::select! {
            biased;
            r = &mut solve => break r,
            ev = rx.recv() => ev,
        };
        let Some(ev) = ev else {
            break (&mut solve).await;
        };
        if let Err(e) = action
            .server
            .publish_feedback(executing.clone(), feedback(ev))
            .await
        {
            debug!("feedback for goal {id:?} not sent: {e:?}");
        }
    };
    resp.unwrap_or_else(|_| {
        OptimizeGaitResponse::failure("internal_error", "the solve task failed unexpectedly")
    })
}

/// The feedback message of a search's progress event.
fn feedback(ev: ProgressEvent) -> OptimizeGaitFeedback {
    match ev {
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
    }
}

/// The end status of a goal whose solve answered `resp`.
fn end_status(resp: &OptimizeGaitResponse, cancel: &Cancel) -> GoalEndStatus {
    if resp.success {
        GoalEndStatus::Succeeded
    } else if cancel.client_gone() {
        // the server ended it (ROS's aborted), not the client (canceled)
        GoalEndStatus::Aborted
    } else if resp.status == "cancelled" {
        GoalEndStatus::Canceled
    } else {
        GoalEndStatus::Aborted
    }
}

/// Send a goal's result once its GetResult request arrives: `Err` says why
/// nobody got it.
///
/// One result at a time: each waits for its own GetResult request and
/// stores the others' (AsyncActionServer's design), at most [`RESULT_WAIT`]
/// once its turn has come; a client that dies meanwhile (`watch` ends) ends
/// the wait.
async fn send_result(
    shared: &Shared,
    action: &Action,
    executing: &ExecutingGoalHandle<OptimizeGaitRequest>,
    client: RmwRequestId,
    end: GoalEndStatus,
    resp: OptimizeGaitResponse,
    watch: &mut JoinHandle<()>,
) -> Result<(), String> {
    let id = executing.goal_id();
    let sent = async {
        shared
            .delivery
            .wait_for_reply_reader(&client, &shared.topics.result)
            .await;
        let _one = action.results_lock.lock().await;
        tokio::time::timeout(
            RESULT_WAIT,
            action
                .server
                .send_result_response(executing.clone(), end, resp),
        )
        .await
    };
    tokio::select! {
        biased;
        _ = watch => Err("its client is gone".into()),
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
