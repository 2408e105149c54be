//! Multi-start structure search (supplement §1): every requested structure
//! from every start, in parallel (rayon); the lowest-cost converged optimum
//! wins.

use crate::gait::structure::Structure;
use crate::nlp::{self, Status};
use crate::resimulate::{resimulate, Resimulation};
use crate::solution::{decode, Gait};
use crate::spec::{ProblemSpec, SpecError};
use crate::transcription::warm::Multipliers;
use crate::transcription::{
    guess::start_spec_for, transcribe, transcribe_cross, transcribe_warm, GuessKind, Layout, Seed,
    StartSpec, TranscriptionError,
};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Relative cost window within which a start counts as reaching the best.
pub const SAME_OPTIMUM_TOLERANCE: f64 = 1e-3;

/// Options of a search that are not part of the problem.
#[derive(Debug, Clone)]
pub struct SearchOptions {
    /// Worker threads; `None` uses rayon's global pool (all cores).
    pub threads: Option<usize>,
    /// Print the solver's iteration log (stderr).
    pub verbose: bool,
    /// Set to stop the search early: running solves end as interrupted and
    /// no further start is transcribed or launched.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Wall-clock deadline of the whole search (all structures and starts).
    /// A start that has not begun by then is skipped, and a running one stops
    /// with `time_limit`; each start's own limit is the sooner of this and the
    /// spec's `time_limit_s`.
    pub deadline: Option<Instant>,
    /// Run every start to its end, even one that is clearly dominated
    /// ([`dominated`]); by default such starts stop early as `pruned`.
    pub keep_dominated_starts: bool,
    /// After the multi-start, when the winner has a phase of (near) zero
    /// length, start every other structure of the search once from the
    /// winner's gait mapped onto it (cross-structure polish,
    /// [`POLISH_ROUNDS`]), so that the optimum does not hang on one start's
    /// path into its basin; in a search without warm seeds the first round
    /// also gives each of those structures one more cold start
    /// ([`probe_start`]). Default on; a no-op for a one-structure search
    /// and for a winner whose phases are all long.
    pub cross_structure_polish: bool,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            threads: None,
            verbose: false,
            cancel: None,
            deadline: None,
            keep_dominated_starts: false,
            cross_structure_polish: true,
        }
    }
}

/// Rounds of cross-structure polish at most: one from the multi-start's
/// winner and, if a polish start beat it by more than
/// [`SAME_OPTIMUM_TOLERANCE`], one more from the new winner (whose other
/// structures include the old winner's).
pub const POLISH_ROUNDS: usize = 2;

/// Index of the extra cold start that the first polish round adds to every
/// structure other than the winner's, in a search without warm seeds that
/// ran `cold_starts` cold starts: the next *bouncing* start of the start
/// sequence ([`crate::transcription::start_spec`]; index ≥ 3, so randomly perturbed with the
/// spec's seed, hence deterministic). A polish start is the winner's gait
/// and keeps its left–right symmetry, so it cannot reach an asymmetric
/// optimum of a neighbouring structure such as fig. 6a's walk with one
/// short double support (0.29 % of T) and one instantaneous transition;
/// the bouncing family starts farthest from a boundary gait (20 % double
/// support and flight), and its perturbation makes the two transitions
/// unequal. Under the per-iteration kernels no default start and no polish
/// start of fig. 6a reached that optimum (+0.59 % cost); its `s1 d s2 d`
/// bouncing starts 4 and 7 both do.
pub fn probe_start(cold_starts: usize) -> usize {
    let bouncing = GuessKind::ALL
        .iter()
        .position(|k| *k == GuessKind::Bouncing)
        .expect("bouncing is a family");
    let n = GuessKind::ALL.len();
    // the first index ≥ max(cold_starts, n) of the bouncing family
    let from = cold_starts.max(n);
    from + (bouncing + n - from % n) % n
}

/// Whether a solved gait has a phase shorter than
/// [`crate::transcription::cross::DROPPED_PHASE_SHARE`] of its period: its
/// duration sits at (or next to) its bound, the inequality is active, and
/// the gait is also a member of every structure that has its remaining
/// phases, where the cost may fall further (e.g. an `s1 f s2 f` walk with
/// zero flight is the edge of `s1 d s2 d`). A gait whose phases are all
/// long is interior to its structure: no other structure holds a gait near
/// it, so a polish from it starts a different gait and is not run.
fn on_a_structure_boundary(layout: &Layout, x: &[f64]) -> bool {
    let period = layout.period_at(x);
    layout
        .phases
        .iter()
        .any(|p| x[p.duration] < crate::transcription::cross::DROPPED_PHASE_SHARE * period)
}

/// Margin of [`dominated`]: a start is pruned only when even its lower
/// estimate is this much (relative) above the best objective found.
pub const PRUNE_MARGIN: f64 = 0.05;

/// Whether a running start is clearly dominated by the incumbent objective
/// `best`: its iterate is feasible (violation ≤ 1e-6) and nearly stationary
/// (dual infeasibility ≤ 1e-3), and its objective minus the complementarity
/// gap Σ sᵢzᵢ — the weak-duality lower bound on where its barrier path
/// ends, exact for a convex problem — still exceeds `best` by
/// [`PRUNE_MARGIN`]. Near a local optimum the interior-point method only
/// removes that gap, so such a start cannot end below the incumbent.
pub fn dominated(it: &nlp::IterateInfo, best: f64) -> bool {
    best.is_finite()
        && it.iteration >= 3
        && it.primal_infeasibility <= 1e-6
        && it.dual_infeasibility <= 1e-3
        && it.objective - it.complementarity_gap > best + PRUNE_MARGIN * best.abs() + 1e-6
}

/// A lower bound on the objective of every gait of `structure` for `spec`,
/// known before solving: the ε-floor of a smoothed work cost (supplement
/// §2.1). With P = F_m v_m the smoothed rate is
/// (b₁ − b₂)/2 · P + (b₁ + b₂)/2 · √(P² + ε²) ≥ (b₁ − b₂)/2 · P + (b₁ + b₂)/2 · ε
/// for every leg on the ground. Over a periodic level stride the muscles'
/// net work ∫ P dt is zero (the body's energy and, for a springy leg, the
/// spring's, which is zero at touchdown and lift-off, return to their
/// start), so the cost is at least (b₁ + b₂)/2 · ε times the legs' total
/// ground time. A structure without flight has a leg on the ground at
/// every instant, so that time is at least T: the floor is
/// Σ w (b₁ + b₂)/2 · ε · T, per distance (÷ D = ÷ V T) with a free stride.
/// `None` for a structure with a flight (its ground time has no bound
/// above zero) and for a cost with a term that may be negative (only work
/// and force-power terms, both ≥ 0, are counted). The collocation's
/// quadrature integrates a constant exactly, so the floor holds for the
/// NLP's objective up to the discrete net work (≈ 1e-13 at the springy
/// k = 16 optimum), far inside [`PRUNE_MARGIN`].
pub fn objective_floor(spec: &ProblemSpec, structure: &Structure) -> Option<f64> {
    use crate::cost::CostTerm;
    if structure
        .phases()
        .contains(&crate::gait::structure::PhaseKind::Flight)
    {
        return None;
    }
    let mut rate = 0.0;
    for (w, term) in &spec.cost_model().terms {
        match term {
            CostTerm::Work { b1, b2, smoothing } => rate += w * 0.5 * (b1 + b2) * smoothing,
            CostTerm::ForcePower { .. } => {}
            _ => return None,
        }
        if *w < 0.0 {
            return None;
        }
    }
    let per_stride = rate * spec.period();
    Some(if spec.free_stride {
        rate / spec.speed
    } else {
        per_stride
    })
    .filter(|f| *f > 0.0)
}

/// Whether a structure whose [`objective_floor`] is `floor` cannot reach
/// the incumbent `best`: the floor exceeds it by [`PRUNE_MARGIN`] (the
/// margin of [`dominated`]). Its starts stop at their first iteration as
/// `pruned`.
pub fn floor_dominated(floor: Option<f64>, best: f64) -> bool {
    floor.is_some_and(|f| best.is_finite() && f > best + PRUNE_MARGIN * best.abs() + 1e-6)
}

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
    /// ([`optimize_seeded`]).
    pub warm: bool,
    /// Whether the start was randomly perturbed.
    pub perturbed: bool,
    /// For a cross-structure polish start, the structure whose optimum it
    /// was mapped from ([`SearchOptions::cross_structure_polish`]); `null`
    /// for a start of the multi-start.
    pub polished_from: Option<String>,
    /// Solver status.
    pub status: Status,
    /// Cost at the end, without the control smoothing (meaningful when
    /// `status` is a success).
    pub cost: f64,
    /// Objective at the end (cost + control smoothing).
    pub objective: f64,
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
    /// Lowest successful cost, if any start succeeded.
    pub best_cost: Option<f64>,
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
    /// Whether the winning start was warm ([`optimize_seeded`]).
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
    /// The search's deadline ([`SearchOptions::deadline`]) passed before any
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

struct Job<'s> {
    structure: Structure,
    start: usize,
    /// A warm start's seed; `None` for a cold start `start`.
    warm: Option<&'s Seed>,
    /// A polish start's source: the winner of another structure.
    cross: Option<Arc<Seed>>,
}

impl Job<'_> {
    fn transcribe(
        &self,
        spec: &ProblemSpec,
    ) -> Result<crate::transcription::GaitNlp, TranscriptionError> {
        match (self.warm, &self.cross) {
            (Some(seed), _) => transcribe_warm(spec, seed),
            (None, Some(seed)) => transcribe_cross(spec, &self.structure, seed),
            (None, None) => transcribe(
                spec,
                &self.structure,
                start_spec_for(self.start, spec, &self.structure),
            ),
        }
    }

    /// A warm or polish start: seeded from a solution, failing alone.
    fn seeded(&self) -> bool {
        self.warm.is_some() || self.cross.is_some()
    }
}

/// Initial barrier parameter μ₀ of a primal-only warm start (the
/// neighbour's multipliers do not fit the target's layout). A converged
/// neighbour sits near the central path's end, so starting at the cold μ₀ =
/// 0.1 would first pull it back into the interior; the bound multipliers
/// restart at 1, so μ₀ is not taken lower (a choice, not tuned).
pub const WARM_MU_INIT: f64 = 1e-3;

/// Initial barrier parameter μ₀ of a cross-structure polish start. Its
/// source is a converged optimum (complementarity about 1e-9), and many of
/// its bounds are nearly active (the leg straight on 87 % of fig. 11's
/// stance nodes). At [`WARM_MU_INIT`] the barrier term, about μ per nearly
/// active bound, outweighed the kneed walk's cost of 0.0087 forty-fold: the
/// polish start climbed to 0.67 in ten iterations and ended at the 4× worse
/// long-double-support walk, or reached the good one, as rounding fell. At
/// 1e-4 it stays in the source's basin: fig. 11 keeps its walk and fig. 13a
/// reaches a walk with double support 3.1 % below the zero-flight one.
pub const POLISH_MU_INIT: f64 = 1e-4;

/// Bound push κ₁ = κ₂ of a primal-only warm start (cold: 1e-2): the
/// neighbour's active bounds (F = F_max, ε_t stances) stay nearly active.
pub const WARM_BOUND_PUSH: f64 = 1e-3;

/// μ₀ of a warm start with the neighbour's multipliers (Ipopt's
/// `warm_start_init_point`): this many times the neighbour's final mean
/// complementarity, within [`WARM_DUAL_MU_RANGE`]. The neighbour's point is
/// not the new optimum, so its final μ (about 1e-9) would leave no room to
/// move: the barrier is raised a little above it.
pub const WARM_DUAL_MU_FACTOR: f64 = 1e3;

/// Bounds of the μ₀ of a dual warm start. On the bench-sweep map the
/// neighbour's mean complementarity is ~1e-9, so μ₀ is the lower bound;
/// 1e-8 and 1e-5 gave the same iteration counts (21 on average, against 30
/// for a primal-only warm start), under load, one run each.
pub const WARM_DUAL_MU_RANGE: (f64, f64) = (1e-6, 1e-4);

/// Bound pushes (primal κ₁ = κ₂ and the multiplier floor) of a dual warm
/// start: small, so the neighbour's active set starts nearly active and its
/// inactive bounds with nearly zero multipliers, as in its own optimum.
pub const WARM_DUAL_BOUND_PUSH: f64 = 1e-6;

/// The solver options of a warm start: primal-only (μ₀ =
/// [`WARM_MU_INIT`]) or, with the neighbour's multipliers, Ipopt's
/// `warm_start_init_point` with μ₀ from the neighbour's complementarity.
fn warm_options(o: &mut nlp::Options, duals: Option<&Multipliers>) {
    match duals {
        None => {
            o.mu_init = WARM_MU_INIT;
            o.bound_push = WARM_BOUND_PUSH;
            o.bound_frac = WARM_BOUND_PUSH;
        }
        Some(d) => {
            let (lo, hi) = WARM_DUAL_MU_RANGE;
            o.warm_start_init_point = true;
            o.mu_init = (d.mean_complementarity * WARM_DUAL_MU_FACTOR).clamp(lo, hi);
            o.warm_start_bound_push = WARM_DUAL_BOUND_PUSH;
            o.warm_start_bound_frac = WARM_DUAL_BOUND_PUSH;
            o.warm_start_mult_bound_push = WARM_DUAL_BOUND_PUSH;
        }
    }
}

/// The solver options of cold start `start`: the defaults, except that the
/// spring-mass start ([`GuessKind::SpringMass`]) is primal-only warm
/// ([`WARM_MU_INIT`], [`WARM_BOUND_PUSH`]). It is a work-free gait whose
/// smoothed cost is within ~10 % of the springy optimum; the cold μ₀ = 0.1
/// pulled it to 50 × that cost in three iterations (springy k = 16,
/// `s1 f s2 f`: 246 iterations cold, as many as the other families; 25
/// warm).
pub fn cold_start_options(o: &mut nlp::Options, start: StartSpec) {
    if start.kind == GuessKind::SpringMass {
        warm_options(o, None);
    }
}

/// Mean complementarity Σ sᵢzᵢ / (number of finite variable bounds) of a
/// solve's end point: about the barrier parameter it ended at.
fn mean_complementarity(problem: &crate::transcription::GaitNlp, r: &nlp::Report) -> f64 {
    use nlp::Nlp;
    let (n, m) = (problem.num_variables(), problem.num_constraints());
    let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
    let (mut gl, mut gu) = (vec![0.0; m], vec![0.0; m]);
    problem.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..n {
        if xl[i] == xu[i] {
            continue;
        }
        if xl[i].is_finite() {
            sum += (r.x[i] - xl[i]).abs() * r.z_l[i].abs();
            count += 1;
        }
        if xu[i].is_finite() {
            sum += (xu[i] - r.x[i]).abs() * r.z_u[i].abs();
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// The lowest-cost successful start so far: its job and its full report (the
/// only report kept; every other start keeps just its [`StartOutcome`]).
struct Best {
    job: usize,
    cost: f64,
    report: nlp::Report,
    /// The layout of its NLP (the source of a polish round).
    layout: Layout,
}

fn solver_options(spec: &ProblemSpec, opts: &SearchOptions) -> nlp::Options {
    nlp::Options {
        max_iter: spec.max_iterations,
        max_wall_time: spec.time_limit_s.map(Duration::from_secs_f64),
        verbose: opts.verbose,
        ..nlp::Options::default()
    }
}

/// Why a start was not run to its end.
enum Skipped {
    /// Cancelled or past the deadline before it began.
    NotStarted,
    /// The transcription was rejected by the solver (a bug, reported as such).
    Internal(String),
    /// The spec cannot be transcribed for this structure.
    Invalid(TranscriptionError),
}
/// Cluster starts into physically distinct gaits. Phases shorter than 1 % of
/// T are dropped first (so `s1 f s2 f` with no flight and `s1 d s2 d` with no
/// double support are the same `s1 s2` gait); then gaits match when their
/// phase sequences agree up to rotation, their sorted durations within 1 % of
/// T, and their step lengths |x_c2 − x_c1| (mod D) within 1 % of D.
fn distinct_gaits(starts: &[&StartOutcome], period: f64, stride: f64) -> usize {
    let reduced = |s: &StartOutcome| -> (Vec<String>, Vec<f64>, f64) {
        let kinds: Vec<&str> = s.structure.split_whitespace().collect();
        let (mut k, mut d) = (Vec::new(), Vec::new());
        for (kind, dur) in kinds.iter().zip(&s.durations) {
            if *dur >= 0.01 * period {
                k.push(kind.to_string());
                d.push(*dur);
            }
        }
        d.sort_by(f64::total_cmp);
        let step = (s.foot_positions[1] - s.foot_positions[0]).rem_euclid(stride);
        (k, d, step)
    };
    let same = |a: &(Vec<String>, Vec<f64>, f64), b: &(Vec<String>, Vec<f64>, f64)| {
        let n = a.0.len();
        let rotation =
            n == b.0.len() && (0..n.max(1)).any(|r| (0..n).all(|i| a.0[i] == b.0[(i + r) % n]));
        let step = (a.2 - b.2).abs();
        rotation
            && a.1
                .iter()
                .zip(&b.1)
                .all(|(p, q)| (p - q).abs() <= 0.01 * period)
            && step.min(stride - step) <= 0.01 * stride
    };
    let mut reps: Vec<(Vec<String>, Vec<f64>, f64)> = Vec::new();
    for s in starts {
        let r = reduced(s);
        if !reps.iter().any(|q| same(q, &r)) {
            reps.push(r);
        }
    }
    reps.len()
}

/// Solve `spec`: every structure × every start, keep the cheapest.
///
/// The work is bounded: once [`SearchOptions::cancel`] is set or
/// [`SearchOptions::deadline`] has passed, no further start is transcribed or
/// launched and running ones stop at their next iteration; only the best
/// start's solver report is kept in memory.
pub fn optimize(
    spec: &ProblemSpec,
    opts: &SearchOptions,
    progress: &(dyn Fn(&ProgressEvent) + Sync),
) -> Result<Solution, SearchError> {
    optimize_seeded(spec, opts, &[], spec.starts, progress)
}

/// [`optimize`] with warm starts: first one start per seed in `warm`
/// (resampled from a neighbour's solution of that structure,
/// [`transcribe_warm`], with a warm barrier [`WARM_MU_INIT`]), then the
/// first `cold_starts` cold starts of every structure of the spec. Seeds of
/// structures the spec does not solve are ignored. Pruning of dominated
/// starts applies across warm and cold starts alike; the warm ones run
/// first, so their optimum usually becomes the incumbent that prunes the
/// cold ones. With no seeds and `cold_starts = spec.starts` this is
/// [`optimize`].
pub fn optimize_seeded(
    spec: &ProblemSpec,
    opts: &SearchOptions,
    warm: &[Seed],
    cold_starts: usize,
    progress: &(dyn Fn(&ProgressEvent) + Sync),
) -> Result<Solution, SearchError> {
    optimize_against(spec, opts, warm, cold_starts, None, progress)
}

/// [`optimize_seeded`] with an `incumbent`: an objective already reached
/// for this spec elsewhere (e.g. by a warm start of the same structure at
/// the same point), against which starts are pruned from the beginning
/// ([`dominated`]) as against an incumbent of this search. It is not itself
/// a result: with every start pruned or failed the search has no gait.
pub fn optimize_against(
    spec: &ProblemSpec,
    opts: &SearchOptions,
    warm: &[Seed],
    cold_starts: usize,
    incumbent: Option<f64>,
    progress: &(dyn Fn(&ProgressEvent) + Sync),
) -> Result<Solution, SearchError> {
    spec.validate()?;
    let t_all = Instant::now();
    let structures = spec.structures();
    let warm_jobs = warm
        .iter()
        .filter(|seed| structures.contains(&seed.structure))
        .map(|seed| Job {
            structure: seed.structure.clone(),
            start: 0,
            warm: Some(seed),
            cross: None,
        });
    let cold_jobs = structures.iter().flat_map(|s| {
        (0..cold_starts).map(move |i| Job {
            structure: s.clone(),
            start: i,
            warm: None,
            cross: None,
        })
    });
    // spring-mass starts run first among the cold ones (a stable
    // partition; warm seeds stay ahead): they reach the springy optimum in
    // tens of iterations, and the incumbent they set prunes the other
    // starts ([`floor_dominated`], [`dominated`]) from their beginning
    let (mut cold_first, cold_rest): (Vec<Job>, Vec<Job>) = cold_jobs
        .partition(|j| start_spec_for(j.start, spec, &j.structure).kind == GuessKind::SpringMass);
    cold_first.extend(cold_rest);
    let mut jobs: Vec<Job> = warm_jobs.chain(cold_first).collect();
    // polish rounds add to the total as they are launched
    let total = AtomicUsize::new(jobs.len());
    progress(&ProgressEvent::Started { total: jobs.len() });
    let base_opts = solver_options(spec, opts);
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    };
    let past_deadline = || opts.deadline.is_some_and(|d| Instant::now() >= d);
    let state = Mutex::new((0usize, None::<(f64, String)>));
    let best: Mutex<Option<Best>> = Mutex::new(None);
    // the incumbent objective, as f64 bits, read by every running start
    let incumbent = Arc::new(AtomicU64::new(incumbent.unwrap_or(f64::INFINITY).to_bits()));
    let run = |(j, job): (usize, &Job)| -> Result<StartOutcome, Skipped> {
        if cancelled() || past_deadline() {
            return Err(Skipped::NotStarted);
        }
        let mut nlp_opts = base_opts.clone();
        let mut hooks = nlp::Hooks {
            cancel: opts.cancel.clone(),
            ..nlp::Hooks::default()
        };
        if !opts.keep_dominated_starts {
            let inc = Arc::clone(&incumbent);
            let floor = objective_floor(spec, &job.structure);
            hooks.monitor = Some(Arc::new(move |it: &nlp::IterateInfo| {
                let best = f64::from_bits(inc.load(Ordering::Relaxed));
                floor_dominated(floor, best) || dominated(it, best)
            }));
        }
        if let Some(d) = opts.deadline {
            let left = d.saturating_duration_since(Instant::now());
            nlp_opts.max_wall_time = Some(nlp_opts.max_wall_time.map_or(left, |t| t.min(left)));
        }
        let start = start_spec_for(job.start, spec, &job.structure);
        let problem = job.transcribe(spec).map_err(Skipped::Invalid)?;
        let duals = job.warm.and_then(|s| s.multipliers_for(&problem.layout));
        if job.seeded() {
            // a polish start is primal-only warm: its source is a converged
            // gait, whose multipliers belong to another layout
            warm_options(&mut nlp_opts, duals);
            if job.cross.is_some() {
                nlp_opts.mu_init = POLISH_MU_INIT;
            }
        } else {
            cold_start_options(&mut nlp_opts, start);
        }
        if cancelled() || past_deadline() {
            return Err(Skipped::NotStarted);
        }
        let t0 = Instant::now();
        let solved = match duals {
            Some(d) => nlp::solve_with_hooks(
                &nlp::WarmStarted {
                    inner: &problem,
                    lambda: &d.lambda,
                    z_l: &d.z_l,
                    z_u: &d.z_u,
                },
                &nlp_opts,
                &hooks,
            ),
            None => nlp::solve_with_hooks(&problem, &nlp_opts, &hooks),
        };
        // A rejected NLP would be a transcription bug; report it, don't panic.
        let report = solved.map_err(|e| {
            Skipped::Internal(format!(
                "internal error: {} #{}: invalid NLP: {e}",
                job.structure, job.start
            ))
        })?;
        let outcome = StartOutcome {
            structure: job.structure.to_string(),
            start: job.start,
            guess: (!job.seeded()).then_some(start.kind),
            warm: job.warm.is_some(),
            perturbed: !job.seeded() && start.perturbation.is_some(),
            polished_from: job.cross.as_ref().map(|s| s.structure.to_string()),
            status: report.status,
            cost: report.objective - problem.regularization(&report.x),
            objective: report.objective,
            iterations: report.stats.iterations,
            factorizations: report.stats.factorizations,
            wall_time_s: t0.elapsed().as_secs_f64(),
            durations: problem
                .layout
                .phases
                .iter()
                .map(|p| report.x[p.duration])
                .collect(),
            foot_positions: problem.layout.foot.map(|i| report.x[i]),
        };
        if report.status.is_success() {
            let mut b = best.lock().expect("best lock");
            if report.objective < f64::from_bits(incumbent.load(Ordering::Relaxed)) {
                incumbent.store(report.objective.to_bits(), Ordering::Relaxed);
            }
            if b.as_ref().is_none_or(|b| outcome.cost < b.cost) {
                *b = Some(Best {
                    job: j,
                    cost: outcome.cost,
                    report,
                    layout: problem.layout.clone(),
                });
            }
        }
        {
            let mut st = state.lock().expect("progress lock");
            st.0 += 1;
            if outcome.status.is_success() && st.1.as_ref().is_none_or(|(c, _)| outcome.cost < *c) {
                st.1 = Some((outcome.cost, outcome.structure.clone()));
            }
            progress(&ProgressEvent::StartFinished {
                outcome: outcome.clone(),
                finished: st.0,
                total: total.load(Ordering::Relaxed),
                best: st.1.clone(),
            });
        }
        Ok(outcome)
    };
    let pool = match opts.threads {
        Some(n) => Some(
            crate::thread_pool::lease(n)
                .map_err(|e| SearchError::NotConverged(format!("thread pool: {e}")))?,
        ),
        None => None,
    };
    // run jobs[base..] in parallel (job indices stay global)
    let run_from = |jobs: &[Job], base: usize| -> Vec<Result<StartOutcome, Skipped>> {
        let go = || {
            jobs[base..]
                .par_iter()
                .enumerate()
                .map(|(i, job)| run((base + i, job)))
                .collect()
        };
        match &pool {
            Some(p) => p.install(go),
            None => go(),
        }
    };
    let mut results = run_from(&jobs, 0);
    // Cross-structure polish: every other structure once from the winner's
    // gait. Which basin a structure's default starts fall into can turn on
    // rounding (issue 11); a start at the winner's contact schedule, with
    // the structure's extra phases short, reaches a better optimum of that
    // structure whenever one lies next to the winner's gait.
    if opts.cross_structure_polish && structures.len() > 1 {
        for round in 0..POLISH_ROUNDS {
            if cancelled() || past_deadline() {
                break;
            }
            let (source, from, cost) = {
                let b = best.lock().expect("best lock");
                let Some(b) = b.as_ref() else { break };
                if !on_a_structure_boundary(&b.layout, &b.report.x) {
                    break;
                }
                (
                    Arc::new(Seed::new(&b.layout, b.report.x.clone())),
                    b.job,
                    b.cost,
                )
            };
            let base = jobs.len();
            // the first round also probes each other structure with one
            // more (perturbed bouncing) cold start, [`probe_start`]; a
            // warm-seeded search (a sweep point) follows its seeds instead
            let probe = (round == 0 && warm.is_empty()).then(|| probe_start(cold_starts));
            for s in structures.iter().filter(|s| **s != source.structure) {
                jobs.push(Job {
                    structure: s.clone(),
                    start: 0,
                    warm: None,
                    cross: Some(Arc::clone(&source)),
                });
                if let Some(start) = probe {
                    jobs.push(Job {
                        structure: s.clone(),
                        start,
                        warm: None,
                        cross: None,
                    });
                }
            }
            total.store(jobs.len(), Ordering::Relaxed);
            results.extend(run_from(&jobs, base));
            let b = best.lock().expect("best lock");
            let improved = b.as_ref().is_some_and(|b| {
                b.job != from && b.cost < cost - SAME_OPTIMUM_TOLERANCE * cost.abs()
            });
            if !improved {
                break;
            }
        }
    }
    let total = total.into_inner();
    if cancelled() {
        return Err(SearchError::Cancelled);
    }
    let mut done: Vec<StartOutcome> = Vec::with_capacity(results.len());
    let mut not_started = 0usize;
    // a warm start whose seed cannot start this NLP (a neighbour that does
    // not fit) fails alone: the cold starts beside it still count
    let mut warm_error = None;
    for (r, job) in results.into_iter().zip(&jobs) {
        match r {
            Ok(o) => done.push(o),
            Err(Skipped::NotStarted) => not_started += 1,
            Err(Skipped::Internal(e)) if job.seeded() => {
                warm_error.get_or_insert(SearchError::NotConverged(e));
            }
            Err(Skipped::Invalid(e)) if job.seeded() => {
                warm_error.get_or_insert(SearchError::Transcription(e));
            }
            Err(Skipped::Internal(e)) => return Err(SearchError::NotConverged(e)),
            Err(Skipped::Invalid(e)) => return Err(SearchError::Transcription(e)),
        }
    }

    let structures_tried: Vec<StructureResult> = structures
        .iter()
        .map(|s| {
            let name = s.to_string();
            let mine: Vec<&StartOutcome> = done.iter().filter(|d| d.structure == name).collect();
            let ok: Vec<&&StartOutcome> = mine.iter().filter(|d| d.status.is_success()).collect();
            StructureResult {
                structure: name,
                best_cost: ok.iter().map(|d| d.cost).reduce(f64::min),
                successful_starts: ok.len(),
                pruned_starts: mine.iter().filter(|d| d.status == Status::Pruned).count(),
                starts: mine.len(),
            }
        })
        .collect();
    let best = best.into_inner().expect("best lock");
    let Some(best) = best else {
        if let (true, Some(e)) = (done.is_empty(), warm_error) {
            return Err(e);
        }
        let summary: Vec<String> = done
            .iter()
            .map(|d| format!("{} #{}: {}", d.structure, d.start, d.status))
            .collect();
        let timed_out = not_started > 0 || done.iter().any(|d| d.status == Status::TimeLimit);
        if timed_out && opts.deadline.is_some() && past_deadline() {
            return Err(SearchError::TimeLimit(format!(
                "{} of {total} starts finished before the deadline, none converged ({})",
                done.len(),
                summary.join(", ")
            )));
        }
        if !done.is_empty() && done.iter().all(|d| d.status == Status::LocallyInfeasible) {
            return Err(SearchError::Infeasible(summary.join(", ")));
        }
        return Err(SearchError::NotConverged(summary.join(", ")));
    };
    let c_best = best.cost;
    let at_best: Vec<&StartOutcome> = done
        .iter()
        .filter(|d| {
            d.status.is_success()
                && (d.cost - c_best).abs() <= SAME_OPTIMUM_TOLERANCE * c_best.abs()
        })
        .collect();
    let starts_at_best = at_best.len();
    let distinct_gaits_at_best = distinct_gaits(&at_best, spec.period(), spec.stride_length);
    // rebuild the winning NLP to decode and check it
    let job = &jobs[best.job];
    let problem = job.transcribe(spec)?;
    let x = &best.report.x;
    let gait = decode(&problem, x, best.report.objective);
    let resim = resimulate(&problem, x);
    let r = &best.report;
    Ok(Solution {
        status: r.status,
        model: spec.model.to_string(),
        cost_model: spec.cost.to_string(),
        speed: spec.speed,
        // the solved D and T (a free stride's optimum, else the spec's)
        stride_length: problem.layout.stride_length_at(x),
        period: problem.layout.period_at(x),
        gait,
        starts_at_best,
        distinct_gaits_at_best,
        solver: SolverSummary {
            status: r.status,
            iterations: r.stats.iterations,
            factorizations: r.stats.factorizations,
            inertia_corrections: r.stats.inertia_corrections,
            kkt_residual: r.kkt.scaled_error,
            primal_infeasibility: r.kkt.primal_infeasibility,
            dual_infeasibility: r.kkt.dual_infeasibility,
            complementarity: r.kkt.complementarity,
            wall_time_s: r.stats.total_time.as_secs_f64(),
            eval_time_s: r.stats.eval_time.as_secs_f64(),
            linear_solver_time_s: r.stats.linear_solver_time.as_secs_f64(),
            variables: nlp::Nlp::num_variables(&problem),
            constraints: nlp::Nlp::num_constraints(&problem),
        },
        total_wall_time_s: t_all.elapsed().as_secs_f64(),
        resimulation: resim,
        structures_tried,
        starts_not_run: not_started,
        starts: done,
        warm: job.warm.is_some(),
        polished_from: job.cross.as_ref().map(|s| s.structure.to_string()),
        spec: spec.clone(),
        seed: Seed::new(&problem.layout, x.clone()).with_multipliers(Multipliers {
            lambda: r.lambda.clone(),
            z_l: r.z_l.clone(),
            z_u: r.z_u.clone(),
            mean_complementarity: mean_complementarity(&problem, r),
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(structure: &str, durations: &[f64], feet: [f64; 2]) -> StartOutcome {
        StartOutcome {
            structure: structure.into(),
            start: 0,
            guess: Some(GuessKind::Pendular),
            warm: false,
            perturbed: false,
            polished_from: None,
            status: Status::Converged,
            cost: 1.0,
            objective: 1.0,
            iterations: 1,
            factorizations: 1,
            wall_time_s: 0.0,
            durations: durations.to_vec(),
            foot_positions: feet,
        }
    }

    #[test]
    fn zero_length_phases_do_not_make_gaits_distinct_but_different_timing_does() {
        // s1 s2 walking reached through three structures is one gait
        let a = start("s1 f s2 f", &[1.7, 0.0001, 1.7, 0.0001], [0.34, 1.02]);
        let b = start("s1 d s2 d", &[1.7, 0.0002, 1.7, 0.0002], [0.34, 1.02]);
        let c = start("f s1 d s2", &[0.0001, 1.7, 0.0001, 1.7], [0.34, 1.02]);
        assert_eq!(distinct_gaits(&[&a, &b, &c], 3.4, 1.36), 1);
        // a skip-like running gait with unequal flights is another
        let d = start("s1 f s2 f", &[0.73, 0.0, 0.73, 0.94], [0.2, 1.3]);
        let e = start("s1 f s2 f", &[0.73, 0.47, 0.73, 0.47], [0.2, 1.4]);
        assert_eq!(distinct_gaits(&[&d, &e], 2.4, 2.4), 2);
    }
}

#[cfg(test)]
mod pruning_tests {
    use super::*;

    fn it(objective: f64, gap: f64, inf_pr: f64, inf_du: f64) -> nlp::IterateInfo {
        nlp::IterateInfo {
            iteration: 10,
            objective,
            primal_infeasibility: inf_pr,
            dual_infeasibility: inf_du,
            complementarity_gap: gap,
            mu: 1e-4,
        }
    }

    #[test]
    fn only_feasible_stationary_starts_whose_lower_estimate_clears_the_margin_are_pruned() {
        let best = 1.0;
        assert!(dominated(&it(1.2, 0.1, 1e-8, 1e-5), best));
        // the gap could still close below best·(1 + margin)
        assert!(!dominated(&it(1.2, 0.2, 1e-8, 1e-5), best));
        // infeasible or far from stationary: the objective says nothing yet
        assert!(!dominated(&it(2.0, 0.0, 1e-3, 1e-5), best));
        assert!(!dominated(&it(2.0, 0.0, 1e-8, 1.0), best));
        // no incumbent yet
        assert!(!dominated(&it(2.0, 0.0, 1e-8, 1e-5), f64::INFINITY));
    }
}
