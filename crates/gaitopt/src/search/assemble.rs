//! From the starts' outcomes to the search's result: the solution of the
//! best start (least ranked cost), decoded and checked, or the reason
//! there is none.

use super::jobs::Job;
use super::outcome::{SearchError, Solution, SolverSummary, StartOutcome, StructureResult};
use super::run::{Best, Skipped};
use super::warm::mean_complementarity;
use super::SAME_OPTIMUM_TOLERANCE;
use crate::gait::structure::Structure;
use crate::nlp::{self, Status};
use crate::resimulate::resimulate;
use crate::solution::decode;
use crate::spec::ProblemSpec;
use crate::transcription::warm::Multipliers;
use crate::transcription::Seed;

/// The starts that ran, how many never began, and the first error of a
/// seeded start (which fails alone).
pub(super) struct Collected {
    pub done: Vec<StartOutcome>,
    pub not_started: usize,
    pub warm_error: Option<SearchError>,
}

/// Sort the results: a failed cold start is the search's failure, a failed
/// warm or polish start only its own.
pub(super) fn collect(
    results: Vec<Result<StartOutcome, Skipped>>,
    jobs: &[Job],
) -> Result<Collected, SearchError> {
    let mut c = Collected {
        done: Vec::with_capacity(results.len()),
        not_started: 0,
        warm_error: None,
    };
    // a warm start whose seed cannot start this NLP (a neighbour that does
    // not fit) fails alone: the cold starts beside it still count
    for (r, job) in results.into_iter().zip(jobs) {
        match r {
            Ok(o) => c.done.push(o),
            Err(Skipped::NotStarted) => c.not_started += 1,
            Err(Skipped::Internal(e)) if job.seeded() => {
                c.warm_error.get_or_insert(SearchError::NotConverged(e));
            }
            Err(Skipped::Invalid(e)) if job.seeded() => {
                c.warm_error.get_or_insert(SearchError::Transcription(e));
            }
            Err(Skipped::Internal(e)) => return Err(SearchError::NotConverged(e)),
            Err(Skipped::Invalid(e)) => return Err(SearchError::Transcription(e)),
        }
    }
    Ok(c)
}

/// The best cost and start counts of every structure.
pub(super) fn structures_tried(
    structures: &[Structure],
    done: &[StartOutcome],
) -> Vec<StructureResult> {
    structures
        .iter()
        .map(|s| {
            let name = s.to_string();
            let mine: Vec<&StartOutcome> = done.iter().filter(|d| d.structure == name).collect();
            let ok: Vec<&&StartOutcome> = mine.iter().filter(|d| d.status.is_success()).collect();
            // the best start as the search ranks them (by ranked cost)
            let rank = |d: &StartOutcome| d.ranked_cost.unwrap_or(d.cost);
            let best = ok
                .iter()
                .copied()
                .fold(None, |b: Option<&&StartOutcome>, d| match b {
                    Some(b) if rank(b) <= rank(d) => Some(b),
                    _ => Some(d),
                });
            StructureResult {
                structure: name,
                best_cost: best.map(|d| d.cost),
                resolved: best.and_then(|d| d.resolved),
                successful_starts: ok.len(),
                pruned_starts: mine.iter().filter(|d| d.status == Status::Pruned).count(),
                starts: mine.len(),
            }
        })
        .collect()
}

/// Why no start converged: cancelled, past the deadline, infeasible, or not
/// converged, with every start's status.
pub(super) fn no_gait(c: Collected, total: usize, timed_out_now: bool) -> SearchError {
    if let (true, Some(e)) = (c.done.is_empty(), c.warm_error) {
        return e;
    }
    let summary: Vec<String> = c
        .done
        .iter()
        .map(|d| format!("{} #{}: {}", d.structure, d.start, d.status))
        .collect();
    let timed_out = c.not_started > 0 || c.done.iter().any(|d| d.status == Status::TimeLimit);
    if timed_out && timed_out_now {
        return SearchError::TimeLimit(format!(
            "{} of {total} starts finished before the deadline, none converged ({})",
            c.done.len(),
            summary.join(", ")
        ));
    }
    if !c.done.is_empty() && c.done.iter().all(|d| d.status == Status::LocallyInfeasible) {
        return SearchError::Infeasible(summary.join(", "));
    }
    SearchError::NotConverged(summary.join(", "))
}

/// Cluster starts into physically distinct gaits. Phases shorter than 1 % of
/// T are dropped first (so `s1 f s2 f` with no flight and `s1 d s2 d` with no
/// double support are the same `s1 s2` gait); then gaits match when their
/// phase sequences agree up to rotation, their sorted durations within 1 % of
/// T, and their step lengths |x_c2 − x_c1| (mod D) within 1 % of D.
pub(super) fn distinct_gaits(starts: &[&StartOutcome], period: f64, stride: f64) -> usize {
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

/// The solution of the best start: its NLP rebuilt, decoded and
/// re-simulated, with the search's counts.
pub(super) fn solution(
    spec: &ProblemSpec,
    job: &Job,
    best: &Best,
    c: Collected,
    structures_tried: Vec<StructureResult>,
    total_wall_time_s: f64,
) -> Result<Solution, SearchError> {
    let c_best = best.cost;
    let at_best: Vec<&StartOutcome> = c
        .done
        .iter()
        .filter(|d| {
            d.status.is_success()
                && (d.cost - c_best).abs() <= SAME_OPTIMUM_TOLERANCE * c_best.abs()
        })
        .collect();
    let starts_at_best = at_best.len();
    let distinct_gaits_at_best = distinct_gaits(&at_best, spec.period(), spec.stride_length());
    // rebuild the winning NLP to decode and check it
    let problem = job.transcribe(spec)?;
    let r = &best.report;
    let x = &r.x;
    let gait = decode(&problem, x, r.objective);
    let resim = resimulate(&problem, x);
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
        total_wall_time_s,
        resimulation: resim,
        structures_tried,
        starts_not_run: c.not_started,
        starts: c.done,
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
    use crate::transcription::GuessKind;

    fn start(structure: &str, durations: &[f64], feet: [f64; 2]) -> StartOutcome {
        StartOutcome {
            resolved: Some(true),
            ranked_cost: Some(1.0),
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
