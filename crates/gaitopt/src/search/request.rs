//! A search request: the spec, and what else a caller knows (warm seeds
//! from a neighbour, an objective already reached, how to report progress).

use super::assemble;
use super::jobs;
use super::outcome::{ProgressEvent, SearchError, Solution};
use super::polish;
use super::run::Runner;
use super::SearchOptions;
use crate::spec::ProblemSpec;
use crate::transcription::Seed;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// One search, set up step by step and run once:
///
/// ```no_run
/// # use gaitopt::search::{Search, SearchOptions};
/// # use gaitopt::spec::ProblemSpec;
/// let spec = ProblemSpec::default_case();
/// let walk = Search::new(&spec).options(&SearchOptions::default()).run();
/// ```
pub struct Search<'a> {
    spec: &'a ProblemSpec,
    options: SearchOptions,
    warm: &'a [Seed],
    cold_starts: Option<usize>,
    incumbent: Option<f64>,
    progress: &'a (dyn Fn(&ProgressEvent) + Sync),
}

impl<'a> Search<'a> {
    /// A search of `spec` with default options, no warm seeds, the spec's
    /// `starts` cold starts per structure and no progress reports.
    pub fn new(spec: &'a ProblemSpec) -> Self {
        Search {
            spec,
            options: SearchOptions::default(),
            warm: &[],
            cold_starts: None,
            incumbent: None,
            progress: &|_| {},
        }
    }

    /// How the search runs (threads, cancel flag, deadline, polish).
    pub fn options(mut self, options: &SearchOptions) -> Self {
        self.options = options.clone();
        self
    }

    /// Warm starts first: one per seed (resampled from a neighbour's
    /// solution of that structure, with a warm barrier,
    /// [`super::WARM_MU_INIT`]). Seeds of structures the spec does not
    /// solve are ignored. Pruning applies across warm and cold starts
    /// alike; the warm ones run first, so their optimum usually becomes the
    /// incumbent that prunes the cold ones.
    pub fn warm(mut self, seeds: &'a [Seed]) -> Self {
        self.warm = seeds;
        self
    }

    /// The first `n` cold starts of every structure (default: the spec's
    /// `starts`; 0 with warm seeds runs the seeds alone).
    pub fn cold_starts(mut self, n: usize) -> Self {
        self.cold_starts = Some(n);
        self
    }

    /// An objective already reached for this spec elsewhere (e.g. by a warm
    /// start of the same structure at the same point): starts are pruned
    /// against it from the beginning ([`super::dominated`]). It is not
    /// itself a result: with every start pruned or failed the search has no
    /// gait.
    pub fn incumbent(mut self, objective: Option<f64>) -> Self {
        self.incumbent = objective;
        self
    }

    /// Called as the search starts and after every start.
    pub fn progress(mut self, f: &'a (dyn Fn(&ProgressEvent) + Sync)) -> Self {
        self.progress = f;
        self
    }

    /// Run every job, the polish rounds, and keep the best (least ranked
    /// cost).
    pub fn run(self) -> Result<Solution, SearchError> {
        let (spec, opts) = (self.spec, &self.options);
        spec.validate()?;
        let t_all = Instant::now();
        let structures = spec.structures();
        let cold_starts = self.cold_starts.unwrap_or(spec.solver.starts);
        let mut jobs = jobs::initial(spec, &structures, self.warm, cold_starts);
        (self.progress)(&ProgressEvent::Started { total: jobs.len() });
        let pool = match opts.threads {
            Some(n) => Some(
                crate::thread_pool::lease(n)
                    .map_err(|e| SearchError::NotConverged(format!("thread pool: {e}")))?,
            ),
            None => None,
        };
        let runner = Runner::new(spec, opts, self.incumbent, self.progress, pool);
        runner.total.store(jobs.len(), Ordering::Relaxed);
        let mut results = runner.run_from(&jobs, 0);
        if opts.cross_structure_polish && structures.len() > 1 {
            // a warm-seeded search (a sweep point) follows its seeds instead
            // of probing with one more cold start
            let probe = self
                .warm
                .is_empty()
                .then(|| polish::probe_start(cold_starts));
            polish::rounds(&runner, &mut jobs, &mut results, &structures, probe);
        }
        let total = runner.total.load(Ordering::Relaxed);
        if runner.cancelled() {
            return Err(SearchError::Cancelled);
        }
        let collected = assemble::collect(results, &jobs)?;
        let tried = assemble::structures_tried(&structures, &collected.done);
        let timed_out_now = opts.deadline.is_some() && runner.past_deadline();
        let best = runner.best.into_inner().expect("best lock");
        let Some(best) = best else {
            return Err(assemble::no_gait(collected, total, timed_out_now));
        };
        let job = &jobs[best.job];
        let wall = t_all.elapsed().as_secs_f64();
        assemble::solution(spec, job, &best, collected, tried, wall)
    }
}
