//! What a search reports: progress, each start's outcome, the solution,
//! and why there is none.

use crate::nlp::Status;
use crate::resimulate::Resimulation;
use crate::solution::Gait;
use crate::spec::{ProblemSpec, SpecError};
use crate::transcription::{GuessKind, Seed, TranscriptionError};
use serde::Serialize;

/// Progress reported while the search runs.
#[derive(Debug, Clone)]
pub enum ProgressEvent {
    /// The search starts `total` solves.
    Started {
        /// Number of (structure, start) solves.
        total: usize,
    },
    /// One solve ended.
    StartFinished {
        /// Its outcome.
        outcome: StartOutcome,
        /// Solves finished so far.
        finished: usize,
        /// Total solves.
        total: usize,
        /// Best successful cost so far, with its structure.
        best: Option<(f64, String)>,
    },
}

/// The outcome of one start.
#[derive(Debug, Clone, Serialize)]
pub struct StartOutcome {
    /// Structure solved.
    pub structure: String,
    /// Start index within the structure (cold starts; 0 for a warm start).
    pub start: usize,
    /// The start's family (`null` for a warm or a polish start).
    pub guess: Option<GuessKind>,
    /// Whether the start was warm: resampled from a neighbour's solution
    /// ([`super::Search::warm`]).
    pub warm: bool,
    /// Whether the start was randomly perturbed.
    pub perturbed: bool,
    /// For a cross-structure polish start, the structure whose optimum it
    /// was mapped from ([`super::SearchOptions::cross_structure_polish`]); `null`
    /// for a start of the multi-start.
    pub polished_from: Option<String>,
    /// Solver status.
    pub status: Status,
    /// Cost at the end, without the control smoothing (meaningful when
    /// `status` is a success).
    pub cost: f64,
    /// Objective at the end (cost + control smoothing).
    pub objective: f64,
    /// For a successful start, whether its resimulation agrees with its
    /// work ([`crate::resimulate::Resimulation::resolved`]); `null` else.
    pub resolved: Option<bool>,
    /// For a successful start, the cost the search ranks it by
    /// ([`crate::resimulate::Resimulation::ranked_cost`]: its cost, plus
    /// its work's resimulation error if it is unresolved); `null` else.
    /// The best start is the one of least ranked cost.
    pub ranked_cost: Option<f64>,
    /// Interior-point iterations.
    pub iterations: usize,
    /// Numerical LDLᵀ factorisations of the start, inertia-correcting
    /// retries included.
    pub factorizations: usize,
    /// Wall time of this solve.
    pub wall_time_s: f64,
    /// Phase durations reached, in stride order.
    pub durations: Vec<f64>,
    /// Foot positions reached.
    pub foot_positions: [f64; 2],
}

/// Best result per structure.
#[derive(Debug, Clone, Serialize)]
pub struct StructureResult {
    /// The structure.
    pub structure: String,
    /// Cost of its best successful start, if any succeeded: the one of
    /// least ranked cost ([`StartOutcome::ranked_cost`]).
    pub best_cost: Option<f64>,
    /// Whether that start is resolved ([`StartOutcome::resolved`]).
    pub resolved: Option<bool>,
    /// Starts that converged (or ended acceptable).
    pub successful_starts: usize,
    /// Starts stopped early as dominated by another start (not failures).
    pub pruned_starts: usize,
    /// Starts tried.
    pub starts: usize,
}

/// Convergence figures of the start that produced the optimum.
#[derive(Debug, Clone, Serialize)]
pub struct SolverSummary {
    /// Final status.
    pub status: Status,
    /// Interior-point iterations.
    pub iterations: usize,
    /// KKT factorisations (including inertia-correction retries).
    pub factorizations: usize,
    /// Iterations whose KKT matrix needed inertia correction.
    pub inertia_corrections: usize,
    /// Scaled KKT error E_0 at the end (Ipopt's termination measure).
    pub kkt_residual: f64,
    /// Unscaled max constraint violation.
    pub primal_infeasibility: f64,
    /// Unscaled dual infeasibility.
    pub dual_infeasibility: f64,
    /// Complementarity.
    pub complementarity: f64,
    /// Wall time of this one start.
    pub wall_time_s: f64,
    /// Of which in function and derivative evaluation.
    pub eval_time_s: f64,
    /// Of which in KKT factorisation and solves.
    pub linear_solver_time_s: f64,
    /// NLP size: variables.
    pub variables: usize,
    /// NLP size: constraints.
    pub constraints: usize,
}

/// The search result.
#[derive(Debug, Clone, Serialize)]
pub struct Solution {
    /// `converged` or `acceptable`.
    pub status: Status,
    /// Leg model.
    pub model: String,
    /// Cost model.
    pub cost_model: String,
    /// V.
    pub speed: f64,
    /// D.
    pub stride_length: f64,
    /// T = D/V.
    pub period: f64,
    /// The optimal gait.
    #[serde(flatten)]
    pub gait: Gait,
    /// Starts (over all structures) within 0.1 % of the best cost.
    pub starts_at_best: usize,
    /// How many different gaits (same structure, phase durations or foot
    /// placement differing by more than 1 % of T or D) those starts reached.
    /// More than one flags a degenerate optimum, e.g. the family of work-free
    /// spring-mass gaits of a springy biped (§9).
    pub distinct_gaits_at_best: usize,
    /// Solver figures of the winning start.
    pub solver: SolverSummary,
    /// Wall time of the whole search.
    pub total_wall_time_s: f64,
    /// RK45 re-simulation check.
    pub resimulation: Resimulation,
    /// Best cost per structure tried.
    pub structures_tried: Vec<StructureResult>,
    /// Starts skipped because the search's deadline passed before they began
    /// (0 for a complete search: the optimum is then the best of every start).
    pub starts_not_run: usize,
    /// Every start's outcome (starts that ran).
    pub starts: Vec<StartOutcome>,
    /// Whether the winning start was warm ([`super::Search::warm`]).
    pub warm: bool,
    /// If the winning start was a cross-structure polish start, the
    /// structure whose optimum it was mapped from (`null` when the winner is
    /// a start of the multi-start).
    pub polished_from: Option<String>,
    /// The spec solved.
    pub spec: ProblemSpec,
    /// The winning NLP point and its layout: the neighbour of a
    /// continuation (not serialised).
    #[serde(skip)]
    pub seed: Seed,
}

/// Why a search produced no gait.
#[derive(Debug, thiserror::Error)]
pub enum SearchError {
    /// The spec failed validation.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Every start ended locally infeasible: no periodic gait satisfies the constraints.
    #[error("infeasible: no start found a gait satisfying the constraints ({0})")]
    Infeasible(String),
    /// No start converged, for other reasons (iteration/time limit, numerical failure).
    #[error("no start converged: {0}")]
    NotConverged(String),
    /// The spec cannot be transcribed (e.g. imposed symmetry on a structure
    /// that is not its own mirror image).
    #[error(transparent)]
    Transcription(#[from] TranscriptionError),
    /// The search was cancelled.
    #[error("cancelled")]
    Cancelled,
    /// The search's deadline ([`super::SearchOptions::deadline`]) passed before any
    /// start converged.
    #[error("time limit: {0}")]
    TimeLimit(String),
}

impl SearchError {
    /// Short status word, as used in service responses.
    pub fn status(&self) -> &'static str {
        match self {
            SearchError::Spec(_) | SearchError::Transcription(_) => "invalid_request",
            SearchError::Infeasible(_) => "infeasible",
            SearchError::NotConverged(_) => "not_converged",
            SearchError::Cancelled => "cancelled",
            SearchError::TimeLimit(_) => "time_limit",
        }
    }
}
