//! Solving one grid point: one search per structure (the spec's
//! `structure` fixed to it), so every structure gets a full row of gait
//! figures, not only a best cost. The successful structure of least
//! ranked cost ([`gaitopt::resimulate::Resimulation::ranked_cost`]) wins.
//! Continuation ([`Continuation`]) starts each structure warm from the
//! previous point's solution of the same structure.

use gaitopt::gait::structure::Structure;
use gaitopt::search::{SearchOptions, Solution};
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::Seed;
use serde::{Deserialize, Serialize};

mod secant;
mod solve;

pub use secant::{predictor, step_ratio, MAX_PREDICTOR_RATIO};

/// One (point, structure) row. The default is an empty row with no
/// results (every measurement absent).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Structure solved, e.g. `s1 d s2 d`.
    pub structure: String,
    /// Gait class of the optimum (none when the solve failed).
    pub gait_class: Option<String>,
    /// `converged`, `acceptable`, or the failure (`infeasible`,
    /// `not_converged`, `time_limit`, `invalid_request`, …).
    pub status: String,
    /// Cost per stride as minimised (the objective without the control
    /// smoothing), in the row's `cost_formulation`.
    pub cost: Option<f64>,
    /// Exact metabolic cost b1 W⁺ + b2 W⁻ per stride.
    pub metabolic_cost: Option<f64>,
    /// Positive muscle work per stride.
    pub positive_work: Option<f64>,
    /// Negative muscle work per stride (magnitude).
    pub negative_work: Option<f64>,
    /// Cost per unit weight and distance.
    pub cost_of_transport: Option<f64>,
    /// The additive leg-swing cost per stride, included in `cost` and
    /// `metabolic_cost`; none without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing_cost: Option<f64>,
    /// With a free stride length, the optimal D (leg lengths) at this point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimal_stride_length: Option<f64>,
    /// Fraction of T in double stance.
    pub double_support_fraction: Option<f64>,
    /// Fraction of T in flight.
    pub flight_fraction: Option<f64>,
    /// Largest leg force, body weights.
    pub peak_leg_force: Option<f64>,
    /// Whether the gait is left–right symmetric.
    pub symmetric: Option<bool>,
    /// Interior-point iterations of the winning start.
    pub iterations: Option<u64>,
    /// Wall time of this structure's search, seconds.
    pub time_s: f64,
    /// Whether the winning start was warm (from a neighbour).
    pub warm: bool,
    /// Whether this structure is the point's best.
    pub winner: bool,
    /// `exact` or `smoothed` ([`gaitopt::cost::CostFormulation`]); none
    /// when the solve failed.
    #[serde(default)]
    pub cost_formulation: Option<String>,
    /// ε of a smoothed cost ([`gaitopt::solution::Gait::cost_smoothing`]),
    /// 0 when exact.
    #[serde(default)]
    pub cost_smoothing: Option<f64>,
    /// On the winner's row: the other structures whose optimum ties with it
    /// ([`gaitopt::search::is_tie`]) but is another gait class, as
    /// `structure (class)` joined by `; `. The winner of a tie is then only
    /// the first listed, not a better gait.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tied_with: Option<String>,
    /// Whether the resimulation agrees with the gait's work
    /// ([`gaitopt::resimulate::Resimulation::resolved`]); an unresolved row
    /// is ranked at its cost plus its work's resimulation error
    /// ([`ranked_cost`](Row::ranked_cost)). None when the solve failed.
    #[serde(default)]
    pub resolved: Option<bool>,
    /// Error message of a failed solve, or, for a solved one, a note: the
    /// warm start failed and the cold starts solved the structure instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// Why this structure's cold starts ran at this point, if they did
    /// ([`Net::name`]); `None` for a warm start that ran alone. In the
    /// journal only (not a table column): the continuation benchmark
    /// counts and times the nets by it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub net: Option<String>,
    /// A triggered net ([`Net::name`]) not run because the structure's warm
    /// optimum was more than [`DOMINATED_NET_MARGIN`] above the point's
    /// best. Journal only, like `net`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skipped_net: Option<String>,
    /// Interior-point iterations of the warm start (whether or not it won;
    /// `None` without one). Journal only, like `net`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_iterations: Option<u64>,
    /// Cost reached by the warm start (whether or not it won). Journal
    /// only, like `net`: what the cold starts improved on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_cost: Option<f64>,
    /// Whether the warm start was the secant predictor's ([`predictor`]).
    /// Journal only, like `net`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub predicted: bool,
    /// Whether this structure also started warm from its optimum at the
    /// point's other solved grid neighbour in the block, the one across
    /// the serpentine (not the one before it), where it won
    /// ([`solve_point_across`]). A branch the path left behind may win
    /// again here: on the exact bench-sweep map the path reaches V = 1.25,
    /// D = 0.3 from D = 0.6 along a grounded run, while the walk with 92 %
    /// double support that wins at V = 1.15, D = 0.3, across, is 4.5 %
    /// cheaper than the run that won; and at V = 0.25, D = 0.6–1.2 walks
    /// from across are 2.7–4.3 % cheaper than the cold starts' optima.
    /// Journal only, like `net`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub across: bool,
    /// The cost the point's winner is chosen by
    /// ([`gaitopt::resimulate::Resimulation::ranked_cost`]): `cost`, plus
    /// the work's resimulation error where the row is unresolved. Journal
    /// only, like `net`; none when the solve failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranked_cost: Option<f64>,
}

/// A solved point: its rows, the winning solution and the neighbour it
/// leaves for the next point.
pub struct PointResult {
    /// One row per structure, in the order given.
    pub rows: Vec<Row>,
    /// The winning structure's solution, if any structure succeeded.
    pub best: Option<Solution>,
    /// Per-structure seeds of this point, for the next point's warm starts.
    pub neighbour: Neighbour,
}

/// What a solved point leaves for the next one: per structure (in the
/// sweep's order) its converged NLP point and gait class, and the point's
/// winning class. Serialisable, so that a resumed sweep continues from the
/// same neighbour as an uninterrupted one.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Neighbour {
    /// Per structure: its last successful solve, or `None`.
    pub structures: Vec<Option<StructureSeed>>,
    /// The point's winning gait class, if any structure succeeded.
    pub winner_class: Option<String>,
    /// The winning structure's index in the sweep's order (`None` in a
    /// seed written before the field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub winner: Option<usize>,
    /// The point's grid values (empty when the caller gave none: then no
    /// secant predictor starts from it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<f64>,
    /// The point before it in its block (with its own `previous` dropped),
    /// the second point of the secant predictor ([`predictor`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub previous: Option<Box<Neighbour>>,
}

/// One structure's converged solve at a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StructureSeed {
    /// The NLP point and layout.
    pub seed: Seed,
    /// Its gait class.
    pub gait_class: String,
    /// Whether its gait is left–right symmetric
    /// ([`gaitopt::solution::Gait::symmetric`]); `None` in a seed written
    /// before the field.
    #[serde(default)]
    pub symmetric: Option<bool>,
}

/// A warm start that needs more interior-point iterations than this gets
/// the cold safety net at once. A warm start from a close neighbour on the
/// same branch of optima takes ~15–25 (bench sweep: 23.6 on average from
/// the neighbour, 18.6 from the secant predictor); many more mean the
/// optimum moved far from the neighbour's, which is where the branch
/// followed may no longer be the cheapest (e.g. V = 0.5, D = 0.8 at 30
/// intervals, without the predictor: `s1 d s2 d` warm in 33 iterations to
/// a walk 0.28 % above the cold starts' optimum). 40 is twice the
/// predictor's average: of the 30 long-way nets a threshold of 30 gives on
/// the bench-sweep map, the 18 at 31 to 40 iterations changed no winner by
/// more than 0.014 %, and that 30-interval map agrees with cold starts at
/// 40 (`tests/sweep_warm.rs`, which passes even with no long-way net at
/// all).
pub const WARM_NET_ITERATIONS: usize = 40;

/// A structure whose warm optimum at a point is more than this (relative)
/// above the point's best gets no triggered net (class jump, long way,
/// boundary; the periodic nets still run, and a class jump or long way
/// still gets one cold start, [`Net::Probe`]): for its cold starts to change
/// the point's winner they would have to find an optimum more than this
/// below its own warm one. 5 %, the margin by which the search prunes a
/// start as clearly dominated ([`gaitopt::search::PRUNE_MARGIN`]). On the
/// bench-sweep map the triggered nets of structures above it improved
/// them by up to 7.4 % (where they lost by 21 %) and never changed a
/// winner.
pub const DOMINATED_NET_MARGIN: f64 = 0.05;

/// The margin of [`DOMINATED_NET_MARGIN`] for the asymmetric net
/// ([`Net::Asymmetric`]): the rival branches it looks for are near-ties
/// (0.11 % apart on `tests/sweep_warm.rs`'s map, 0.6 % at fig. 6a), so a
/// structure more than 1 % above the point's best gets none.
pub const ASYMMETRIC_NET_MARGIN: f64 = 0.01;

/// Continuation settings of a sweep.
///
/// Policy: the traversal order is cut into blocks of
/// [`Continuation::block`] points, fixed on the global order (so results do
/// not depend on thread count); the first point of a block, and any
/// structure without a converged neighbour, is solved from every cold start.
/// Every other point starts each structure warm from the previous point of
/// its block (from the secant [`predictor`] where the last two points
/// allow, [`Continuation::predictor`]). Every [`Continuation::net_every`]-th
/// point of a block adds the full set of cold starts as a safety net (by
/// default only the block's first point, which is cold anyway:
/// `net_every` = `block` = 20), because a warm start follows
/// its branch of local optima past where another branch becomes cheaper and
/// only a cold start can find that branch. The net is also added at once
/// when the warm start fails (its cold starts replace it), when the
/// structure's warm optimum changes gait class from its neighbour's (a
/// branch jump) or took more than [`WARM_NET_ITERATIONS`] iterations (the
/// optimum moved far from the neighbour's), and, for every
/// structure, when the point's winning class differs from the previous
/// point's (near a boundary between gait classes, where being on the wrong
/// branch flips the winner) or the point's winner is left–right asymmetric
/// ([`Net::Asymmetric`]: near-tied rival branches). These triggered nets are
/// skipped for a structure more than [`DOMINATED_NET_MARGIN`] above the
/// point's best ([`ASYMMETRIC_NET_MARGIN`] for the asymmetric net); a
/// skipped class-jump or long-way net still runs one cold start
/// ([`Net::Probe`]). The
/// defaults are measured on the bench-sweep map (README, Sweeps): mid-block
/// periodic nets and blocks of 30 or 40 changed no winner class, but with a
/// block start not at V = 0.35 (blocks of 30 or 40) `s1 d s2 d` followed a
/// walking branch 0.2–0.7 % above the cold optimum at two points, so blocks
/// stay at 20 (two rows of the snake). A cost-ratio test is not used: between grid
/// neighbours costs change by large factors (W⁺ ∝ V²D² for walking) without
/// anything being wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Continuation {
    /// Whether warm starts are used at all (`--cold` turns them off).
    pub enabled: bool,
    /// Points per block of the traversal order (default 20).
    pub block: usize,
    /// A cold safety net every this many points of a block (default 20:
    /// the block's first point only).
    pub net_every: usize,
    /// Warm starts from the secant [`predictor`] where the last two points
    /// allow it (a manifest without the field is of a sweep from before
    /// the predictor: off).
    #[serde(default)]
    pub predictor: bool,
}

impl Continuation {
    /// Warm starts off: every point solved from cold starts only.
    pub const COLD: Continuation = Continuation {
        enabled: false,
        block: 1,
        net_every: 1,
        predictor: false,
    };
}

impl Default for Continuation {
    fn default() -> Self {
        Continuation {
            enabled: true,
            block: 20,
            net_every: 20,
            predictor: true,
        }
    }
}

/// Solve one point for every structure, cold only (no neighbour).
pub fn solve_point(
    spec: &ProblemSpec,
    structures: &[Structure],
    opts: &SearchOptions,
) -> PointResult {
    solve_point_warm(spec, structures, None, 0, &Continuation::COLD, opts)
}

/// Why a structure's cold starts ran at a point (the row's `net`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Net {
    /// No converged neighbour of the structure (the first point of a block,
    /// or the neighbour's solve failed): cold starts only.
    First,
    /// The periodic safety net, every [`Continuation::net_every`]-th point
    /// of a block, beside the warm start.
    Periodic,
    /// The warm start failed; the cold starts replaced it.
    WarmFailed,
    /// The warm optimum changed gait class from its neighbour's.
    ClassJump,
    /// The warm start took more than [`WARM_NET_ITERATIONS`] iterations.
    LongWarm,
    /// The point's winning class differs from its neighbour's.
    Boundary,
    /// The point's winner is left–right asymmetric (not
    /// [`gaitopt::solution::Gait::symmetric`]). The models are left–right
    /// symmetric, so an asymmetric optimum is one of a mirror pair, and it
    /// marks a region of several near-tied optima in the same structures
    /// (symmetric and asymmetric branches, and asymmetric variants) whose
    /// costs cross: at fig. 6a the asymmetric walk (one double support of
    /// 0.3 % of T) is 0.6 % below the symmetric one. A warm start stays on
    /// its neighbour's branch and cannot see a crossing: on
    /// `tests/sweep_warm.rs`'s map, warm `s1 d s2 d` and `f s1 d s2`
    /// followed an asymmetric walk (one double support of 1.3 % of T) to
    /// V = 0.5, D = 1.0, 0.11 % above another asymmetric walk (double
    /// supports of 0.9 and 0.3 % of T) that a cold start finds. Only
    /// structures within [`ASYMMETRIC_NET_MARGIN`] of the best get it.
    Asymmetric,
    /// The point's winner is symmetric, but another structure's optimum
    /// within [`ASYMMETRIC_NET_MARGIN`] of it is asymmetric: the same
    /// region of crossing branches, seen from the other side. One cold
    /// start (the first) of each structure within the margin: at V = 0.5,
    /// D = 1.0 of `tests/sweep_warm.rs`'s map the continuation's symmetric
    /// `s1 d s2 d` walk is 0.11 % above the asymmetric walk a cold start
    /// finds, while its `f s1 d s2` walk, asymmetric, is 0.16 % above it.
    NearAsymmetric,
    /// One cold start (the structure's first) in place of a
    /// [`Net::ClassJump`] or [`Net::LongWarm`] net skipped as dominated
    /// (the row's `skipped_net` names it). Such a warm start may sit on a
    /// branch far above the structure's own optimum: at V = 0.26, D = 2.64
    /// of the springless C_w map, exact, `s1 f s2 f` warm stayed on a walk
    /// of 0.969 m g l (155 iterations, 35 % above the point's best, a skip
    /// at 0.716) while every cold start reaches its run at 0.702, the
    /// point's optimum.
    Probe,
    /// The point's cheapest optimum is unresolved
    /// ([`gaitopt::resimulate::Resimulation::resolved`]), whether it won
    /// or a dearer resolved one did: its cost may have been found between
    /// the quadrature points, and says nothing of
    /// where a resolved optimum lies, so no structure is skipped as
    /// dominated. Warm starts follow their neighbour's branch: on the exact
    /// bench-sweep map at V = 0.25, D = 0.6 every warm walk kept a double
    /// support of 0.07–0.14 % of T (unresolved, 0.005491 m g l), while a
    /// cold `f s1 d s2` start finds a resolved walk with 2.3 % double
    /// support at 0.005352; smoothed, at V = 0.15, D = 2.4, the warm
    /// starts reach unresolved walks at 0.644 and a resolved one at 0.941,
    /// and cold starts a resolved gallop at 0.755.
    Unresolved,
}

impl Net {
    /// The name in the row's `net`.
    pub fn name(self) -> &'static str {
        match self {
            Net::First => "first",
            Net::Periodic => "periodic",
            Net::WarmFailed => "warm_failed",
            Net::ClassJump => "class_jump",
            Net::LongWarm => "long_warm",
            Net::Boundary => "boundary",
            Net::Asymmetric => "asymmetric",
            Net::NearAsymmetric => "near_asymmetric",
            Net::Probe => "probe",
            Net::Unresolved => "unresolved",
        }
    }
}

/// Solve one point for every structure, warm-starting each from
/// `neighbour` by the policy of [`Continuation`]; `step` is the point's
/// position within its block (0 = the block's first point, all cold).
/// Without the point's grid values there is no secant predictor: see
/// [`solve_point_at`].
pub fn solve_point_warm(
    spec: &ProblemSpec,
    structures: &[Structure],
    neighbour: Option<&Neighbour>,
    step: usize,
    cont: &Continuation,
    opts: &SearchOptions,
) -> PointResult {
    solve_point_at(spec, &[], structures, neighbour, step, cont, opts)
}

/// [`solve_point_warm`] at the grid point `values`: when the neighbour and
/// the point before it in the block lie on one line with this point
/// ([`step_ratio`]) and a structure had the same class and symmetry at
/// both, its warm start is the secant [`predictor`]'s, and the plain
/// neighbour seed is tried if that fails.
///
/// A warm start that fails (no convergence, or a neighbour that cannot be
/// resampled onto this point) falls back to the structure's cold starts
/// here; the row's `message` says so.
pub fn solve_point_at(
    spec: &ProblemSpec,
    values: &[f64],
    structures: &[Structure],
    neighbour: Option<&Neighbour>,
    step: usize,
    cont: &Continuation,
    opts: &SearchOptions,
) -> PointResult {
    solve_point_across(spec, values, structures, neighbour, &[], step, cont, opts)
}

/// [`solve_point_at`], with the point's other solved grid neighbours of
/// its block (`across`): each one's winning structure also starts warm
/// from its optimum there ([`Row::across`]), before the nets, and the
/// better optimum is kept.
#[allow(clippy::too_many_arguments)]
pub fn solve_point_across(
    spec: &ProblemSpec,
    values: &[f64],
    structures: &[Structure],
    neighbour: Option<&Neighbour>,
    across: &[&Neighbour],
    step: usize,
    cont: &Continuation,
    opts: &SearchOptions,
) -> PointResult {
    solve::PointSolver::new(spec, values, structures, neighbour, step, cont, opts)
        .across(across)
        .solve()
}
