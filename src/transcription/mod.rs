//! Transcription of a problem spec into a sparse NLP: phases, trapezoidal
//! collocation, ballistic flight, constraints and starting points.

pub mod guess;
pub mod layout;
pub mod nlp;

pub use guess::{start_spec, GuessKind, StartSpec};
pub use layout::{Layout, PhaseLayout};
pub use nlp::{GaitNlp, TranscriptionOptions};

use crate::gait::structure::Structure;
use crate::spec::ProblemSpec;

/// Transcribe `spec` for one `structure`, starting from `start`.
pub fn transcribe(spec: &ProblemSpec, structure: &Structure, start: StartSpec) -> GaitNlp {
    let layout = Layout::new(
        structure,
        spec.intervals,
        spec.double_stance_intervals(),
        spec.stride_length,
        spec.period(),
    );
    let x0 = guess::initial_point(
        &layout,
        spec.speed,
        spec.max_leg_force,
        spec.max_leg_length,
        spec.min_stance_time,
        start,
    );
    GaitNlp::new(
        layout,
        spec.model,
        spec.cost_model(),
        TranscriptionOptions {
            max_leg_force: spec.max_leg_force,
            max_leg_length: spec.max_leg_length,
            min_stance_time: spec.min_stance_time,
        },
        x0,
    )
}
