//! Transcription of a problem spec into a sparse NLP: phases, trapezoidal
//! collocation, ballistic flight, constraints and starting points.

pub mod cross;
pub mod emit;
pub mod families;
pub mod guess;
pub mod layout;
pub mod nlp;
pub mod node;
pub mod open;
pub mod options;
pub mod pattern;
pub mod warm;

pub use guess::{start_spec, GuessKind, StartSpec};
pub use layout::{Ends, Layout, PhaseLayout};
pub use nlp::GaitNlp;
pub use open::{Boundary, Junctions, LegBoundary};
pub use options::TranscriptionOptions;
pub use warm::{warm_point, Seed, WarmError};

use crate::gait::structure::Structure;
use crate::spec::ProblemSpec;

/// Why a spec could not be transcribed. Validation of the spec catches these
/// first; they are errors here so that no input can reach a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TranscriptionError {
    /// Imposed symmetry needs a structure whose second half is its first
    /// half with the legs swapped (`s1 f s2 f`, `s1 d s2 d`).
    #[error("symmetric: structure `{structure}` is not its own mirror image with the legs swapped (imposed symmetry applies to `s1 f s2 f` and `s1 d s2 d`)")]
    NotSymmetric {
        /// The structure.
        structure: String,
    },
    /// A starting point of the wrong length (a bug in the caller).
    #[error("starting point has {got} entries, the layout {expected}")]
    StartLength {
        /// Variables of the layout.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A warm start's seed does not fit the structure or model.
    #[error(transparent)]
    Warm(#[from] WarmError),
    /// The layout's work slacks and the cost's exactness disagree (a bug
    /// in the caller).
    #[error(
        "internal error: the layout has work slacks if and only if the cost's work term is exact"
    )]
    ExactWorkLayout,
}

/// Transcribe `spec` for one `structure`, starting from `start`.
pub fn transcribe(
    spec: &ProblemSpec,
    structure: &Structure,
    start: StartSpec,
) -> Result<GaitNlp, TranscriptionError> {
    let (layout, options) = setup(spec, structure);
    let mut x0 = guess::initial_point(&layout, spec, &options, start);
    layout.unset_work_slacks(&mut x0);
    finish(spec, layout, options, x0)
}

/// Transcribe `spec` for `seed`'s structure, starting from `seed` resampled
/// to this spec's (V, D) and intervals ([`warm::warm_point`]).
pub fn transcribe_warm(spec: &ProblemSpec, seed: &Seed) -> Result<GaitNlp, TranscriptionError> {
    let (mut layout, options) = setup(spec, &seed.structure);
    start_at_seed_stride(&mut layout, seed);
    let x0 = warm::warm_point(seed, &layout, options.max_leg_force)?;
    finish(spec, layout, options, x0)
}

/// Transcribe `spec` for `structure`, starting from `seed`, a converged
/// gait of another structure of the same spec, mapped onto this structure's
/// phases ([`cross::cross_point`]): the search's cross-structure polish.
pub fn transcribe_cross(
    spec: &ProblemSpec,
    structure: &Structure,
    seed: &Seed,
) -> Result<GaitNlp, TranscriptionError> {
    let (mut layout, options) = setup(spec, structure);
    start_at_seed_stride(&mut layout, seed);
    let mut x0 = cross::cross_point(
        seed,
        &layout,
        options.max_leg_force,
        options.min_stance_time,
    )?;
    layout.unset_work_slacks(&mut x0);
    finish(spec, layout, options, x0)
}

/// The NLP of `layout` from its starting point `x0` (a free stride's D and
/// T entries filled in).
fn finish(
    spec: &ProblemSpec,
    layout: Layout,
    options: TranscriptionOptions,
    mut x0: Vec<f64>,
) -> Result<GaitNlp, TranscriptionError> {
    layout.fill_free_stride(&mut x0);
    GaitNlp::new(
        layout,
        spec.model.leg_model(),
        spec.cost_model(),
        options,
        x0,
    )
}

/// A free stride seeded from a solved gait starts at that gait's optimal D
/// (clipped to the bounds), not at the spec's initial D.
fn start_at_seed_stride(layout: &mut Layout, seed: &Seed) {
    if let Some(f) = layout.free_stride {
        layout.stride_length = seed.stride_length.clamp(f.min, f.max);
        layout.period = layout.stride_length / f.speed;
    }
}

/// The layout and transcription options of `spec` for `structure`.
fn setup(spec: &ProblemSpec, structure: &Structure) -> (Layout, TranscriptionOptions) {
    let model = spec.model.leg_model();
    // a free stride starts from its initial D (the human preferred stride
    // clipped to the bounds): the starting points are laid out for it
    let d0 = spec.stride_length();
    let mut layout = Layout::new(
        structure,
        spec.solver.intervals,
        spec.double_stance_intervals(),
        d0,
        d0 / spec.speed,
        if model.has_force_rate() { 2 } else { 1 },
    );
    if let Some((lo, hi)) = spec.stride.bounds() {
        layout = layout.with_free_stride(spec.speed, lo, hi);
    }
    if spec.cost_model().exact_work().is_some() {
        layout = layout.with_work_slacks();
    }
    (layout, options_of(spec))
}

/// Transcribe an open `layout` (a transition, [`open`]) of `spec`'s model,
/// cost and constraints, starting from `x0` (without work slacks: an exact
/// cost's start on τ [P]⁺ of `x0`, as a warm start's do).
pub fn transcribe_open(
    spec: &ProblemSpec,
    layout: Layout,
    x0: Vec<f64>,
) -> Result<GaitNlp, TranscriptionError> {
    let layout = if spec.cost_model().exact_work().is_some() {
        layout.with_work_slacks()
    } else {
        layout
    };
    // slacks start on τ [P]⁺ of the start, as a warm start's do
    let mut x0 = x0;
    x0.resize(layout.n, 0.0);
    let mut options = options_of(spec);
    options.symmetric = false;
    finish(spec, layout, options, x0)
}

/// The transcription options of `spec`: its bounds and switches.
fn options_of(spec: &ProblemSpec) -> TranscriptionOptions {
    let (linear, ma) = spec.force_velocity_bounds();
    TranscriptionOptions {
        max_leg_force: spec.constraints.max_leg_force,
        max_leg_length: spec.constraints.max_leg_length,
        min_leg_length: spec.constraints.min_leg_length,
        min_stance_time: spec.constraints.min_stance_time,
        force_rate_max: spec.effective_force_rate_max(),
        force_accel_max: spec.constraints.force_accel_max,
        force_velocity_linear: linear,
        force_velocity_ma: ma,
        max_knee_moment: spec.constraints.max_knee_moment,
        symmetric: spec.constraints.symmetric,
        control_regularization: spec.cost.force_regularization,
        swing_cost: spec.cost.swing_cost(),
        speed: spec.speed,
    }
}
