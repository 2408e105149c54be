//! Cross-structure polish: every other structure started once from the
//! multi-start's winner, so that the optimum does not hang on one start's
//! path into its basin.

use super::jobs::Job;
use super::outcome::StartOutcome;
use super::run::{Runner, Skipped};
use super::SAME_OPTIMUM_TOLERANCE;
use crate::gait::structure::Structure;
use crate::transcription::{GuessKind, Layout, Seed};
use std::sync::atomic::Ordering;
use std::sync::Arc;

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

/// Run up to [`POLISH_ROUNDS`] rounds of polish after the multi-start:
/// which basin a structure's default starts fall into can turn on
/// rounding, and a start at the winner's contact schedule, with the
/// structure's extra phases short, reaches a better optimum of that
/// structure whenever one lies next to the winner's gait. `probe` adds the
/// first round's extra cold start ([`probe_start`]) per structure.
pub(super) fn rounds<'s>(
    runner: &Runner,
    jobs: &mut Vec<Job<'s>>,
    results: &mut Vec<Result<StartOutcome, Skipped>>,
    structures: &[Structure],
    probe: Option<usize>,
) {
    for round in 0..POLISH_ROUNDS {
        if runner.cancelled() || runner.past_deadline() {
            break;
        }
        let (source, from, cost) = {
            let b = runner.best.lock().expect("best lock");
            let Some(b) = b.as_ref() else { break };
            if !on_a_structure_boundary(&b.layout, &b.report.x) {
                break;
            }
            (
                Arc::new(Seed::new(&b.layout, b.report.x.clone())),
                b.job,
                b.ranked_cost,
            )
        };
        let base = jobs.len();
        let probe = probe.filter(|_| round == 0);
        for s in structures.iter().filter(|s| **s != source.structure) {
            jobs.push(Job {
                structure: s.clone(),
                start: 0,
                warm: None,
                cross: Some(Arc::clone(&source)),
            });
            if let Some(start) = probe {
                jobs.push(Job::cold(s, start));
            }
        }
        runner.total.store(jobs.len(), Ordering::Relaxed);
        results.extend(runner.run_from(jobs, base));
        let b = runner.best.lock().expect("best lock");
        let improved = b.as_ref().is_some_and(|b| {
            b.job != from && b.ranked_cost < cost - SAME_OPTIMUM_TOLERANCE * cost.abs()
        });
        if !improved {
            break;
        }
    }
}
