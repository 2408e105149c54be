//! Optimal transitions: N strides (1–[`MAX_STRIDES`]) from one periodic
//! gait to another (a speed change, or walk → run), solved as one
//! non-periodic multi-phase NLP of the same model, cost and constraints,
//! so that its forces produce its motion by construction.
//!
//! The problem, and the choices it makes:
//! - **Phases.** Every stride has the structure of the gait joined, `to`
//!   (its phases may shrink to zero, single stances to `min_stance_time`):
//!   the last stride then leads into `to` as `to` leads into itself.
//! - **Ends.** It starts at `from`'s stride end (y, ẋ, ẏ, and each leg still
//!   on the ground there keeps its foot and force) and ends at `to`'s
//!   stride start alike ([`crate::transcription::open`]).
//! - **Distance and time.** Stride i of N has the mean speed V_i and the
//!   period T_i, both stepped linearly from `from`'s to `to`'s at
//!   i/(N + 1), and covers D_i = V_i T_i: the speed steps by (V_to −
//!   V_from)/(N + 1) at every stride boundary. Within a stride every phase
//!   duration and footfall is free.
//! - **Cost.** The total cost over the transition (the periodic gait's
//!   integrand over all its strides), with the same formulation (exact or
//!   smoothed) as the spec's.
//!
//! Not supported (a [`TransitionError::Unsupported`]): a swing cost and the
//! force second-derivative bound, whose terms are defined per periodic
//! stride.

mod decode;
mod start;

pub use decode::{Footfall, Transition};

use crate::nlp;
use crate::resimulate::resimulate;
use crate::spec::ProblemSpec;
use crate::transcription::open::{Boundary, Junctions, StrideEnd};
use crate::transcription::{transcribe_open, GaitNlp, Layout, Seed, TranscriptionError};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Most strides of a transition.
pub const MAX_STRIDES: usize = 3;

/// Why a transition could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum TransitionError {
    /// A stride count outside 1–[`MAX_STRIDES`].
    #[error("strides = {0}: a transition has 1 to {MAX_STRIDES} strides")]
    Strides(usize),
    /// An option the transition does not carry.
    #[error("{0} is not supported in a transition (its terms are per periodic stride)")]
    Unsupported(&'static str),
    /// The two gaits are not of this spec's model (their layouts differ).
    #[error("the gaits to join do not fit the spec: {0}")]
    Gaits(String),
    /// The NLP could not be built.
    #[error(transparent)]
    Transcription(#[from] TranscriptionError),
    /// The solver rejected the NLP (a bug).
    #[error("internal error: invalid transition NLP: {0}")]
    Internal(String),
    /// The solver ended without a solution.
    #[error("no transition found: the solver ended with `{status}` after {iterations} iterations ({wall_time_s:.2} s)")]
    NotSolved {
        /// Its final status.
        status: nlp::Status,
        /// Iterations run.
        iterations: usize,
        /// Wall time, s.
        wall_time_s: f64,
    },
}

impl TransitionError {
    /// Whether this is the caller's bad input (CLI exit code 2) rather than
    /// a failed or cut-short solve.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            TransitionError::Strides(_)
                | TransitionError::Unsupported(_)
                | TransitionError::Gaits(_)
                | TransitionError::Transcription(_)
        )
    }
}

/// Whether `spec` can pose a transition: not with a swing cost or the
/// force second-derivative bound (both defined per periodic stride).
pub fn supported(spec: &ProblemSpec) -> Result<(), TransitionError> {
    if spec.cost.swing_cost().is_some() {
        return Err(TransitionError::Unsupported("a swing cost"));
    }
    if spec.constraints.force_accel_max.is_some() {
        return Err(TransitionError::Unsupported(
            "force_accel_max (the force second-derivative bound)",
        ));
    }
    Ok(())
}

/// A transition to solve: between two converged periodic gaits of `spec`
/// (their NLP points, as a search or a library keeps them).
#[derive(Debug, Clone)]
pub struct TransitionProblem<'a> {
    /// Model, cost, constraints and intervals (its V and D are the gaits').
    pub spec: &'a ProblemSpec,
    /// The gait left, at its stride end.
    pub from: &'a Seed,
    /// The gait joined, at its stride start.
    pub to: &'a Seed,
    /// N, 1–[`MAX_STRIDES`].
    pub strides: usize,
    /// Wall-time limit of the solve (the spec's `time_limit_s` otherwise).
    pub deadline: Option<Duration>,
    /// Set to stop the solve early (checked every iteration).
    pub cancel: Option<Arc<AtomicBool>>,
}

impl TransitionProblem<'_> {
    /// (D_i, T_i) of each stride: its mean speed V_i and its period T_i
    /// stepped linearly from `from`'s to `to`'s at i/(N + 1), D_i = V_i T_i
    /// (so the speed steps by the same amount at every stride boundary).
    pub fn strides(&self) -> Vec<(f64, f64)> {
        let n = self.strides;
        let (va, vb) = (
            self.from.stride_length / self.from.period,
            self.to.stride_length / self.to.period,
        );
        (1..=n)
            .map(|i| {
                let w = i as f64 / (n + 1) as f64;
                let v = va + w * (vb - va);
                let t = self.from.period + w * (self.to.period - self.from.period);
                (v * t, t)
            })
            .collect()
    }

    fn check(&self) -> Result<(), TransitionError> {
        if !(1..=MAX_STRIDES).contains(&self.strides) {
            return Err(TransitionError::Strides(self.strides));
        }
        supported(self.spec)?;
        let per_contact = if self.spec.model.leg_model().has_force_rate() {
            2
        } else {
            1
        };
        for (name, s) in [("from", self.from), ("to", self.to)] {
            let n = crate::transcription::open::seed_layout(s).n;
            if s.per_contact != per_contact || s.x.len() < n {
                return Err(TransitionError::Gaits(format!(
                    "`{name}` ({}) is not a gait of the {} model",
                    s.structure,
                    self.spec.model.leg_model()
                )));
            }
            if !(s.stride_length > 0.0 && s.period > 0.0) {
                return Err(TransitionError::Gaits(format!(
                    "`{name}` has stride length {} and period {}",
                    s.stride_length, s.period
                )));
            }
        }
        Ok(())
    }

    /// The open layout of this transition, without work slacks (after
    /// [`Self::check`]).
    fn layout(&self) -> Layout {
        let strides = self.strides();
        let per = self.to.structure.phases().len();
        let mut x = 0.0;
        let stride_ends = strides[..strides.len() - 1]
            .iter()
            .enumerate()
            .map(|(i, &(d, t))| {
                x += d;
                StrideEnd {
                    phases: (i * per, (i + 1) * per - 1),
                    x,
                    duration: t,
                }
            })
            .collect();
        let junctions = Junctions {
            start: Boundary::end_of(self.from),
            end: Boundary::start_of(self.to),
            distance: strides.iter().map(|s| s.0).sum(),
            stride_ends,
        };
        Layout::open(
            &self.to.structure,
            self.strides,
            self.spec.solver.intervals,
            self.spec.double_stance_intervals(),
            junctions.distance,
            strides.iter().map(|s| s.1).sum(),
            self.to.per_contact,
            junctions,
        )
    }
}

impl TransitionProblem<'_> {
    /// The transcribed NLP, at its starting point.
    pub fn nlp(&self) -> Result<GaitNlp, TransitionError> {
        self.check()?;
        let layout = self.layout();
        let x0 = start::initial_point(self, &layout);
        Ok(transcribe_open(self.spec, layout, x0)?)
    }
}

/// The two starts of a transition solve, the better optimum kept. The
/// start (the two gaits blended) is near an optimum, often with phases
/// near zero (a walk's short double stances). A barrier of μ₀ = 1e-5 with
/// bound pushes of 1e-6 keeps it in that basin, where μ₀ ≥ 1e-4 pushed a
/// gait-into-itself transition 0.8 % above the gait's own cost; the primal
/// warm start (μ₀ = 1e-3) is the robust one from a start far from
/// feasible.
const START_OPTIONS: [fn(&mut nlp::Options); 2] = [
    |o| {
        o.mu_init = 1e-5;
        o.bound_push = 1e-6;
        o.bound_frac = 1e-6;
    },
    |o| crate::search::warm::warm_options(o, None),
];

/// Solve the transition `problem`: from both starts of [`START_OPTIONS`],
/// the lower objective kept.
pub fn solve_transition(problem: &TransitionProblem) -> Result<Transition, TransitionError> {
    let nlp_problem = problem.nlp()?;
    let limit = problem.deadline.or(problem
        .spec
        .solver
        .time_limit_s
        .map(Duration::from_secs_f64));
    let base = nlp::Options {
        max_iter: problem.spec.solver.max_iterations,
        max_wall_time: limit,
        ..nlp::Options::default()
    };
    let t0 = Instant::now();
    let mut best: Option<nlp::Report> = None;
    let mut last_failure = None;
    for start in START_OPTIONS {
        let mut options = base.clone();
        start(&mut options);
        if let Some(l) = limit {
            options.max_wall_time = Some(l.saturating_sub(t0.elapsed()));
        }
        let hooks = nlp::Hooks {
            cancel: problem.cancel.clone(),
            ..nlp::Hooks::default()
        };
        let report = nlp::solve_with_hooks(&nlp_problem, &options, &hooks)
            .map_err(|e| TransitionError::Internal(e.to_string()))?;
        if !report.status.is_success() {
            last_failure = Some((report.status, report.stats.iterations));
            continue;
        }
        if best.as_ref().is_none_or(|b| report.objective < b.objective) {
            best = Some(report);
        }
    }
    let wall_time_s = t0.elapsed().as_secs_f64();
    let Some(report) = best else {
        let (status, iterations) = last_failure.unwrap_or((nlp::Status::IterationLimit, 0));
        return Err(TransitionError::NotSolved {
            status,
            iterations,
            wall_time_s,
        });
    };
    let resim = resimulate(&nlp_problem, &report.x);
    Ok(decode::decode(
        problem,
        &nlp_problem,
        &report,
        resim,
        wall_time_s,
    ))
}
