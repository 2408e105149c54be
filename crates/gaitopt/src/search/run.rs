//! Running starts: one interior-point solve per job, in parallel, sharing
//! the incumbent objective that prunes dominated starts.

use super::jobs::Job;
use super::outcome::{ProgressEvent, StartOutcome};
use super::prune::{dominated, floor_dominated, objective_floor};
use super::warm::{cold_start_options, warm_options};
use super::{SearchOptions, POLISH_MU_INIT};
use crate::nlp;
use crate::resimulate::resimulate;
use crate::spec::ProblemSpec;
use crate::thread_pool::PoolLease;
use crate::transcription::{guess::start_spec_for, GaitNlp, Layout, TranscriptionError};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The successful start of least ranked cost so far: its job and its full report (the
/// only report kept; every other start keeps just its [`StartOutcome`]).
pub(super) struct Best {
    pub job: usize,
    pub cost: f64,
    /// The cost it is ranked by ([`StartOutcome::ranked_cost`]).
    pub ranked_cost: f64,
    pub report: nlp::Report,
    /// The layout of its NLP (the source of a polish round).
    pub layout: Layout,
}

/// Why a start was not run to its end.
pub(super) enum Skipped {
    /// Cancelled or past the deadline before it began.
    NotStarted,
    /// The transcription was rejected by the solver (a bug, reported as such).
    Internal(String),
    /// The spec cannot be transcribed for this structure.
    Invalid(TranscriptionError),
}

/// The shared state of one search's starts.
pub(super) struct Runner<'a> {
    spec: &'a ProblemSpec,
    opts: &'a SearchOptions,
    base_opts: nlp::Options,
    progress: &'a (dyn Fn(&ProgressEvent) + Sync),
    pool: Option<PoolLease>,
    /// Starts finished, and the best successful cost with its structure.
    state: Mutex<(usize, Option<(f64, String)>)>,
    pub best: Mutex<Option<Best>>,
    /// The incumbent objective, as f64 bits, read by every running start.
    incumbent: Arc<AtomicU64>,
    /// Starts launched or to launch (polish rounds add to it).
    pub total: AtomicUsize,
}

/// A start's cost in the objective's units (per stride, or per distance
/// with a free stride), without the regularization. Exact, it is the
/// evaluated cost, not the slacks' sum, which exceeds it by the
/// complementarity gap: so starts compare as their gaits will report.
fn start_cost(problem: &GaitNlp, report: &nlp::Report) -> f64 {
    let x = &report.x;
    if problem.layout.work_slacks.is_none() || !report.status.is_success() {
        return report.objective - problem.regularization(x);
    }
    let per_distance = problem
        .layout
        .free_stride
        .map_or(1.0, |_| problem.layout.stride_length_at(x));
    problem.metabolic_cost(x) / per_distance
}

fn solver_options(spec: &ProblemSpec, opts: &SearchOptions) -> nlp::Options {
    nlp::Options {
        max_iter: spec.solver.max_iterations,
        max_wall_time: spec.solver.time_limit_s.map(Duration::from_secs_f64),
        verbose: opts.verbose,
        ..nlp::Options::default()
    }
}

impl<'a> Runner<'a> {
    pub fn new(
        spec: &'a ProblemSpec,
        opts: &'a SearchOptions,
        incumbent: Option<f64>,
        progress: &'a (dyn Fn(&ProgressEvent) + Sync),
        pool: Option<PoolLease>,
    ) -> Self {
        Runner {
            spec,
            opts,
            base_opts: solver_options(spec, opts),
            progress,
            pool,
            state: Mutex::new((0, None)),
            best: Mutex::new(None),
            incumbent: Arc::new(AtomicU64::new(incumbent.unwrap_or(f64::INFINITY).to_bits())),
            total: AtomicUsize::new(0),
        }
    }

    /// Whether the search was cancelled.
    pub fn cancelled(&self) -> bool {
        self.opts
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// Whether the search's deadline has passed.
    pub fn past_deadline(&self) -> bool {
        self.opts.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Run `jobs[base..]` in parallel (job indices stay global).
    pub fn run_from(&self, jobs: &[Job], base: usize) -> Vec<Result<StartOutcome, Skipped>> {
        let go = || {
            jobs[base..]
                .par_iter()
                .enumerate()
                .map(|(i, job)| self.run(base + i, job))
                .collect()
        };
        match &self.pool {
            Some(p) => p.install(go),
            None => go(),
        }
    }

    /// The hooks of `job`'s solve: the search's cancel flag, and the
    /// monitor that prunes it once the incumbent dominates it.
    fn job_hooks(&self, job: &Job) -> nlp::Hooks {
        let mut hooks = nlp::Hooks {
            cancel: self.opts.cancel.clone(),
            ..nlp::Hooks::default()
        };
        if !self.opts.keep_dominated_starts {
            let inc = Arc::clone(&self.incumbent);
            let floor = objective_floor(self.spec, &job.structure);
            hooks.monitor = Some(Arc::new(move |it: &nlp::IterateInfo| {
                let best = f64::from_bits(inc.load(Ordering::Relaxed));
                floor_dominated(floor, best) || dominated(it, best)
            }));
        }
        hooks
    }

    /// The solver options of `job`: the search's, with the deadline, and
    /// the warm or cold start's initial point settings.
    fn job_options(&self, job: &Job, problem: &GaitNlp) -> nlp::Options {
        let mut o = self.base_opts.clone();
        if let Some(d) = self.opts.deadline {
            let left = d.saturating_duration_since(Instant::now());
            o.max_wall_time = Some(o.max_wall_time.map_or(left, |t| t.min(left)));
        }
        if job.seeded() {
            // a polish start is primal-only warm: its source is a converged
            // gait, whose multipliers belong to another layout
            let duals = job.warm.and_then(|s| s.multipliers_for(&problem.layout));
            warm_options(&mut o, duals);
            if job.cross.is_some() {
                o.mu_init = POLISH_MU_INIT;
            }
        } else {
            cold_start_options(&mut o, start_spec_for(job.start, self.spec, &job.structure));
        }
        o
    }

    /// Solve one start, record it as the best if it is, report progress.
    fn run(&self, j: usize, job: &Job) -> Result<StartOutcome, Skipped> {
        if self.cancelled() || self.past_deadline() {
            return Err(Skipped::NotStarted);
        }
        let problem = job.transcribe(self.spec).map_err(Skipped::Invalid)?;
        let nlp_opts = self.job_options(job, &problem);
        let hooks = self.job_hooks(job);
        if self.cancelled() || self.past_deadline() {
            return Err(Skipped::NotStarted);
        }
        let t0 = Instant::now();
        let duals = job.warm.and_then(|s| s.multipliers_for(&problem.layout));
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
        let outcome = self.outcome(job, &problem, &report, t0.elapsed().as_secs_f64());
        if report.status.is_success() {
            self.record_best(j, &outcome, report, &problem.layout);
        }
        self.report_progress(&outcome);
        Ok(outcome)
    }

    fn outcome(
        &self,
        job: &Job,
        problem: &GaitNlp,
        report: &nlp::Report,
        wall_time_s: f64,
    ) -> StartOutcome {
        let start = start_spec_for(job.start, self.spec, &job.structure);
        let cost = start_cost(problem, report);
        let resim = report
            .status
            .is_success()
            .then(|| resimulate(problem, &report.x));
        StartOutcome {
            structure: job.structure.to_string(),
            start: job.start,
            guess: (!job.seeded()).then_some(start.kind),
            warm: job.warm.is_some(),
            perturbed: !job.seeded() && start.perturbation.is_some(),
            polished_from: job.cross.as_ref().map(|s| s.structure.to_string()),
            status: report.status,
            cost,
            objective: report.objective,
            resolved: resim.map(|r| r.resolved),
            // a free stride's cost is per distance: so is its error
            ranked_cost: resim.map(|r| {
                let d = problem
                    .layout
                    .free_stride
                    .map_or(1.0, |_| problem.layout.stride_length_at(&report.x));
                cost + r.rank_penalty() / d
            }),
            iterations: report.stats.iterations,
            factorizations: report.stats.factorizations,
            wall_time_s,
            durations: problem
                .layout
                .phases
                .iter()
                .map(|p| report.x[p.duration])
                .collect(),
            foot_positions: problem.layout.foot.map(|i| report.x[i]),
        }
    }

    /// Lower the incumbent objective, and keep the report of the start of
    /// least ranked cost ([`StartOutcome::ranked_cost`]): an under-resolved
    /// optimum prunes no other start, and is ranked at its cost plus its
    /// work's resimulation error.
    fn record_best(&self, j: usize, outcome: &StartOutcome, report: nlp::Report, layout: &Layout) {
        let mut b = self.best.lock().expect("best lock");
        let resolved = outcome.resolved == Some(true);
        if resolved && report.objective < f64::from_bits(self.incumbent.load(Ordering::Relaxed)) {
            self.incumbent
                .store(report.objective.to_bits(), Ordering::Relaxed);
        }
        let ranked_cost = outcome.ranked_cost.unwrap_or(outcome.cost);
        let better = b.as_ref().is_none_or(|b| ranked_cost < b.ranked_cost);
        if better {
            *b = Some(Best {
                job: j,
                cost: outcome.cost,
                ranked_cost,
                report,
                layout: layout.clone(),
            });
        }
    }

    fn report_progress(&self, outcome: &StartOutcome) {
        let mut st = self.state.lock().expect("progress lock");
        st.0 += 1;
        if outcome.status.is_success() && st.1.as_ref().is_none_or(|(c, _)| outcome.cost < *c) {
            st.1 = Some((outcome.cost, outcome.structure.clone()));
        }
        (self.progress)(&ProgressEvent::StartFinished {
            outcome: outcome.clone(),
            finished: st.0,
            total: self.total.load(Ordering::Relaxed),
            best: st.1.clone(),
        });
    }
}
