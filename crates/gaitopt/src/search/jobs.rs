//! The starts of a search: which structure, from where.

use crate::gait::structure::Structure;
use crate::spec::ProblemSpec;
use crate::transcription::{
    guess::start_spec_for, transcribe, transcribe_cross, transcribe_warm, GaitNlp, GuessKind, Seed,
    TranscriptionError,
};
use std::sync::Arc;

/// One start: a structure, and a cold start index, a warm seed, or a
/// polish source.
pub(super) struct Job<'s> {
    pub structure: Structure,
    pub start: usize,
    /// A warm start's seed; `None` for a cold start `start`.
    pub warm: Option<&'s Seed>,
    /// A polish start's source: the winner of another structure.
    pub cross: Option<Arc<Seed>>,
}

impl Job<'_> {
    /// A cold start of `structure`.
    pub fn cold(structure: &Structure, start: usize) -> Self {
        Job {
            structure: structure.clone(),
            start,
            warm: None,
            cross: None,
        }
    }

    /// The NLP of this start.
    pub fn transcribe(&self, spec: &ProblemSpec) -> Result<GaitNlp, TranscriptionError> {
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
    pub fn seeded(&self) -> bool {
        self.warm.is_some() || self.cross.is_some()
    }
}

/// The multi-start's jobs: one per warm seed of a structure the spec
/// solves, then `cold_starts` cold starts of every structure.
pub(super) fn initial<'s>(
    spec: &ProblemSpec,
    structures: &[Structure],
    warm: &'s [Seed],
    cold_starts: usize,
) -> Vec<Job<'s>> {
    let warm_jobs = warm
        .iter()
        .filter(|seed| structures.contains(&seed.structure))
        .map(|seed| Job {
            structure: seed.structure.clone(),
            start: 0,
            warm: Some(seed),
            cross: None,
        });
    let cold_jobs = structures
        .iter()
        .flat_map(|s| (0..cold_starts).map(move |i| Job::cold(s, i)));
    // spring-mass starts run first among the cold ones (a stable
    // partition; warm seeds stay ahead): they reach the springy optimum in
    // tens of iterations, and the incumbent they set prunes the other
    // starts ([`super::floor_dominated`], [`super::dominated`]) from their
    // beginning
    let (mut cold_first, cold_rest): (Vec<Job>, Vec<Job>) = cold_jobs
        .partition(|j| start_spec_for(j.start, spec, &j.structure).kind == GuessKind::SpringMass);
    cold_first.extend(cold_rest);
    warm_jobs.chain(cold_first).collect()
}
