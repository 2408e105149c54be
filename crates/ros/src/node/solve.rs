//! One solve: admitted ([`super::admission`]), run on tokio's blocking pool
//! (the search itself on rayon) so that it never blocks the tasks that serve
//! DDS, raced against its cancel flag and the node's time limit, and turned
//! into the reply. A complete solution is also published.

use super::admission::Admitted;
use super::cancel::Cancel;
use super::shared::Shared;
use crate::msgs::{GaitTrajectory, OptimizeGaitRequest, OptimizeGaitResponse};
use crate::request::trajectory_message;
use gaitopt::search::{optimize, ProgressEvent, SearchError, SearchOptions, Solution};
use std::panic::AssertUnwindSafe;
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tokio::task::{JoinError, JoinHandle};
use tracing::{debug, info};

/// How long after the time limit a request whose solve has not stopped yet
/// is answered `time_limit` anyway (the solve stops by itself at its next
/// iteration and then releases its slot).
const TIME_LIMIT_GRACE: Duration = Duration::from_millis(500);

/// Most trajectory samples of a reply cut short by the time limit: such a
/// reply goes out at the deadline, and a large one (0.5 MB at 1000
/// intervals) can need DDS repair rounds (a heartbeat period each) to
/// arrive; a few kB arrive in one datagram round, so the bound on arrival
/// holds too.
pub(super) const TRUNCATED_SAMPLES: usize = 256;

/// The cancel reason the node's own time limit gives.
const TIME_LIMIT: &str = "time limit";

/// What the blocking search returns: its panic outside, its own result inside.
type SearchResult = std::thread::Result<Result<(Solution, GaitTrajectory), SearchError>>;

/// What joining the blocking search gives.
type SearchOutcome = Result<SearchResult, JoinError>;

impl Shared {
    /// Validate, admit, solve (off the async workers) and publish one request.
    ///
    /// Returns as soon as `cancel` is set (`cancelled`) or the time limit
    /// plus [`TIME_LIMIT_GRACE`] has passed (`time_limit`), without waiting
    /// for the blocking solve: it stops by itself at its next iteration (the
    /// search polls the cancel flag and its deadline) and only then releases
    /// its slot.
    pub(super) async fn solve(
        &self,
        req: OptimizeGaitRequest,
        cancel: Cancel,
        progress: Option<mpsc::UnboundedSender<ProgressEvent>>,
    ) -> OptimizeGaitResponse {
        if cancel.is_cancelled() {
            return OptimizeGaitResponse::failure("cancelled", cancel.reason());
        }
        let admitted = match self.admission.admit(&self.params, &req) {
            Ok(a) => a,
            Err(refused) => return refused.into(),
        };
        info!(
            "solving: {} structure(s) × {} start(s), {} intervals",
            admitted.spec.structures().len(),
            admitted.spec.solver.starts,
            admitted.spec.solver.intervals
        );
        let t0 = Instant::now();
        let deadline = self.params.time_limit().and_then(|d| t0.checked_add(d));
        let job = self.spawn_search(admitted, &cancel, deadline, progress);
        let joined = match self.race(job, &cancel, deadline, t0).await {
            Ok(j) => j,
            Err(early) => return early,
        };
        if cancel.is_cancelled() && cancel.reason() != TIME_LIMIT {
            return OptimizeGaitResponse::failure("cancelled", cancel.reason());
        }
        self.respond(joined, &cancel, t0)
    }

    /// Start the search of `admitted` on the blocking pool; it holds its
    /// slot until it has stopped, and sends its progress to `progress`.
    fn spawn_search(
        &self,
        admitted: Admitted,
        cancel: &Cancel,
        deadline: Option<Instant>,
        progress: Option<mpsc::UnboundedSender<ProgressEvent>>,
    ) -> JoinHandle<SearchResult> {
        let opts = SearchOptions {
            threads: (self.params.threads > 0).then_some(self.params.threads as usize),
            verbose: false,
            cancel: Some(cancel.flag()),
            deadline,
            keep_dominated_starts: false,
            cross_structure_polish: true,
        };
        let frame = self.params.frame_id.clone();
        let Admitted { spec, slot } = admitted;
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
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
        })
    }

    /// The search's outcome, or the early reply when `cancel` is set or the
    /// deadline plus [`TIME_LIMIT_GRACE`] passes first (the search is left
    /// to stop by itself).
    async fn race(
        &self,
        mut job: JoinHandle<SearchResult>,
        cancel: &Cancel,
        deadline: Option<Instant>,
        t0: Instant,
    ) -> Result<SearchOutcome, OptimizeGaitResponse> {
        let limit_s = self.params.time_limit_s;
        let hard_stop = async {
            match deadline.and_then(|d| d.checked_add(TIME_LIMIT_GRACE)) {
                Some(d) => tokio::time::sleep_until(tokio::time::Instant::from_std(d)).await,
                None => std::future::pending().await,
            }
        };
        tokio::select! {
            j = &mut job => Ok(j),
            _ = cancel.cancelled() => {
                debug!("request cancelled after {:?}: {}", t0.elapsed(), cancel.reason());
                Err(OptimizeGaitResponse::failure("cancelled", cancel.reason()))
            }
            _ = hard_stop => {
                cancel.cancel(TIME_LIMIT);
                Err(OptimizeGaitResponse::failure(
                    "time_limit",
                    format!("stopped at the node's time limit of {limit_s} s (parameter time_limit_s); no start converged in time"),
                ))
            }
        }
    }

    /// The reply of a search that ended by itself.
    fn respond(&self, joined: SearchOutcome, cancel: &Cancel, t0: Instant) -> OptimizeGaitResponse {
        let limit_s = self.params.time_limit_s;
        match joined {
            Ok(Ok(Ok((sol, traj)))) => self.solved(&sol, traj, t0),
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

    /// The reply of a solution. A solution cut short by the time limit (some
    /// starts not run) is returned but not published: the topics carry only
    /// gaits of complete searches.
    fn solved(&self, sol: &Solution, traj: GaitTrajectory, t0: Instant) -> OptimizeGaitResponse {
        let limit_s = self.params.time_limit_s;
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
            let mut traj = traj;
            let full = traj.t.len();
            decimate(&mut traj, TRUNCATED_SAMPLES);
            let summary = if traj.t.len() < full {
                format!(
                    "{summary}; trajectory thinned to {} of its {full} samples (re-run without the time limit for all)",
                    traj.t.len()
                )
            } else {
                summary
            };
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
        self.outputs.publish(sol, &traj);
        OptimizeGaitResponse {
            success: true,
            status: sol.status.to_string(),
            message: summary,
            trajectory: traj,
        }
    }
}

/// Keep at most `max` evenly spaced samples of `traj` (the first and the
/// last always).
fn decimate(traj: &mut GaitTrajectory, max: usize) {
    let n = traj.t.len();
    if n <= max || max < 2 {
        return;
    }
    let keep: Vec<usize> = (0..max).map(|k| k * (n - 1) / (max - 1)).collect();
    for v in [
        &mut traj.t,
        &mut traj.x,
        &mut traj.y,
        &mut traj.vx,
        &mut traj.vy,
        &mut traj.leg_force_1,
        &mut traj.leg_force_2,
        &mut traj.leg_length_1,
        &mut traj.leg_length_2,
        &mut traj.knee_moment_1,
        &mut traj.knee_moment_2,
        &mut traj.knee_angle_1,
        &mut traj.knee_angle_2,
    ] {
        if v.len() == n {
            *v = keep.iter().map(|&i| v[i]).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_truncated_reply_keeps_a_bounded_even_sample_of_its_trajectory() {
        let n = 4001;
        let mut t = GaitTrajectory {
            t: (0..n).map(f64::from).collect(),
            x: (0..n).map(|i| f64::from(i) * 2.0).collect(),
            ..GaitTrajectory::default()
        };
        decimate(&mut t, TRUNCATED_SAMPLES);
        assert_eq!(t.t.len(), TRUNCATED_SAMPLES);
        assert_eq!(t.x.len(), TRUNCATED_SAMPLES);
        assert_eq!((t.t[0], *t.t.last().unwrap()), (0.0, 4000.0));
        assert!(t.x.iter().zip(&t.t).all(|(x, t)| *x == 2.0 * t));
        assert!(t.y.is_empty());
    }
}
