//! Solved strides between library speeds: the periodic gait at a speed the
//! library does not hold, solved warm from its nearest library gaits, so a
//! stream plays a gait whose forces produce its motion instead of a blend
//! of two (a blend's ΣF/m − g misses its own acceleration by up to 0.4 g).
//!
//! [`solve_at`] is one solve, on the caller's thread. [`Resolver`] runs
//! them in a background worker, one at a time, the latest request first,
//! and keeps the results in a bounded LRU cache, so a speed commanded again
//! is there at once. The setpoint stream ([`super::stream::Stream`]) asks
//! it for the target speed when one is commanded, looks the solved gait up
//! at every stride boundary, and plays a blend only while the solve runs.

use super::failures::Failures;
use super::library::{knee_of, Library, LibraryError, Reference, StrideLaw};
use super::transition::strides_of;
use gaitopt::search::{Search, SearchError, SearchOptions};
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::Seed;
use gaitopt::transition::{solve_transition, TransitionError, TransitionProblem};
use lru::LruCache;
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Why a stride could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum ResolveError {
    /// The speed or the spec at that speed is invalid.
    #[error(transparent)]
    Library(#[from] LibraryError),
    /// The solve found no gait (in time).
    #[error("no gait at V = {speed}: {source}")]
    Solve {
        /// The non-dimensional speed.
        speed: f64,
        /// Why.
        #[source]
        source: SearchError,
    },
    /// A setting is invalid.
    #[error("invalid resolver setting: {0}")]
    Setting(String),
    /// A transition could not be solved (in time).
    #[error("no transition from V = {from} to V = {to}: {source}")]
    Transition {
        /// From speed.
        from: f64,
        /// To speed.
        to: f64,
        /// Why.
        #[source]
        source: TransitionError,
    },
}

/// How the background solves run.
#[derive(Debug, Clone)]
pub struct ResolveOptions {
    /// Wall-time limit of one solve; past it the solve is abandoned and the
    /// stream keeps its blend.
    pub deadline: Duration,
    /// Solved gaits kept (least recently used dropped first).
    pub cache_capacity: usize,
    /// Threads of one solve (1 leaves the other cores to the setpoint
    /// thread and the rest of the robot).
    pub threads: usize,
    /// Strides of a transition between two gaits
    /// ([`gaitopt::transition`]), 1–3; 0 = no transitions.
    pub transition_strides: usize,
}

impl Default for ResolveOptions {
    fn default() -> Self {
        ResolveOptions {
            deadline: Duration::from_secs(2),
            cache_capacity: 32,
            threads: 1,
            transition_strides: 2,
        }
    }
}

/// Where a transition between two speeds stands ([`Resolver::transition`]).
#[derive(Debug, Clone)]
pub enum TransitionState {
    /// Transitions are off (`transition_strides` = 0).
    Off,
    /// Asked for: its destination gait or itself is being solved.
    Pending,
    /// Solved: its strides, to play in order before the destination gait.
    Ready(Arc<Vec<Reference>>),
    /// It cannot be had: why (a speed without a seed, a failed solve).
    Failed(String),
}

/// The problem a library was built on: what a stride between its speeds
/// is solved as.
#[derive(Debug, Clone)]
pub struct ResolveSpec {
    /// The library's base spec (model, cost, constraints, intervals).
    pub base: ProblemSpec,
    /// The stride length at each speed.
    pub stride: StrideLaw,
}

/// The periodic gait at non-dimensional `speed`, warm-started from the
/// seeds of the library gaits on either side of it (cold, with the spec's
/// starts, when the library holds no seeds there). `deadline` bounds the
/// wall time.
pub fn solve_at(
    library: &Library,
    problem: &ResolveSpec,
    speed: f64,
    threads: usize,
    deadline: Duration,
) -> Result<Reference, ResolveError> {
    solve_cancellable(library, problem, speed, threads, deadline, None).map(|s| s.reference)
}

/// A solved stride and the converged point it came from (the seed of a
/// transition to or from it).
#[derive(Debug, Clone)]
struct Solved {
    reference: Reference,
    seed: Seed,
}

/// [`solve_at`], stopped early when `cancel` is set.
fn solve_cancellable(
    library: &Library,
    problem: &ResolveSpec,
    speed: f64,
    threads: usize,
    deadline: Duration,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<Solved, ResolveError> {
    let spec = Library::specs(&problem.base, &[speed], problem.stride)?.remove(0);
    let seeds = library.seeds_around(speed);
    // No cross-structure polish: a stride between two library gaits
    // continues the nearer one's structure (as a sweep's continuation
    // does), and polishing the other structures would triple the latency
    // for the ties the library already settled (`tie_class`).
    let opts = SearchOptions {
        threads: Some(threads.max(1)),
        deadline: Some(Instant::now() + deadline),
        cross_structure_polish: false,
        cancel,
        ..SearchOptions::default()
    };
    // the nearer neighbour's seed alone first (one warm start, the common
    // case); the farther one only if it fails; cold starts only without
    // seeds
    let mut last = None;
    for seed in seeds.iter().map(std::slice::from_ref) {
        match Search::new(&spec)
            .options(&opts)
            .warm(seed)
            .cold_starts(0)
            .run()
        {
            Ok(sol) => return Ok(solved_of(sol, problem)),
            Err(e) => last = Some(e),
        }
    }
    if let Some(source) = last {
        return Err(ResolveError::Solve { speed, source });
    }
    let sol = Search::new(&spec)
        .options(&opts)
        .run()
        .map_err(|source| ResolveError::Solve { speed, source })?;
    Ok(solved_of(sol, problem))
}

/// The library reference of a solved stride, and its seed.
fn solved_of(sol: gaitopt::search::Solution, problem: &ResolveSpec) -> Solved {
    Solved {
        reference: Reference::from_gait(
            &sol.gait,
            sol.speed,
            sol.stride_length,
            sol.period,
            knee_of(&problem.base),
        ),
        seed: sol.seed,
    }
}

/// The cache key of a speed: its value to 1e-9 (speeds commanded in m/s
/// land on the same non-dimensional value up to rounding).
fn key(speed: f64) -> i64 {
    (speed * 1e9).round() as i64
}

/// What the worker has done, for diagnostics.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ResolveStats {
    /// Solves that produced a gait.
    pub solved: u64,
    /// Solves that failed or ran out of time.
    pub failed: u64,
    /// The last failure.
    pub last_error: Option<String>,
    /// Wall time of the last successful solve, s.
    pub last_solve_s: Option<f64>,
    /// Gaits in the cache.
    pub cached: usize,
    /// Transitions solved.
    pub transitions_solved: u64,
    /// Transitions that failed or ran out of time.
    pub transitions_failed: u64,
    /// Wall time of the last transition solved, s.
    pub last_transition_s: Option<f64>,
}

/// A transition's cache key: its two speeds' keys.
type Pair = (i64, i64);

struct State {
    cache: LruCache<i64, Solved>,
    /// Solved transitions.
    transitions: LruCache<Pair, Arc<Vec<Reference>>>,
    /// The destination gait of a wanted transition (solved first: the
    /// stream holds its running gait for it), the next transition to solve
    /// (then), and the one being solved. A commanded speed's gait
    /// (`wanted`) comes after both.
    wanted_hop: Option<f64>,
    wanted_transition: Option<(f64, f64)>,
    running_transition: Option<Pair>,
    /// Transitions that failed, in their back-off.
    failed_transitions: Failures<Pair>,
    /// The next speed to solve (a newer request replaces an older one not
    /// yet started: only the latest command matters).
    wanted: Option<f64>,
    /// The speed being solved now.
    running: Option<f64>,
    /// Speeds that failed, not asked again until their back-off has passed.
    failed: Failures<i64>,
    stats: ResolveStats,
    shutdown: bool,
}

impl State {
    /// Whether the gait at `speed` is cached, or failed within its back-off.
    fn settled(&self, speed: f64) -> bool {
        let k = key(speed);
        self.cache.contains(&k) || self.failed.blocked(k, Instant::now()).is_some()
    }
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
    /// Set on drop: the running solve stops.
    cancel: Arc<AtomicBool>,
}

/// Background solves of strides between library speeds, with an LRU cache
/// of their results. Dropping it cancels the running solve and stops the
/// worker, without waiting for it.
pub struct Resolver {
    shared: Arc<Shared>,
    worker: Option<JoinHandle<()>>,
    library: Arc<Library>,
    transition_strides: usize,
}

impl std::fmt::Debug for Resolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Resolver")
            .field("stats", &self.stats())
            .finish()
    }
}

impl ResolveSpec {
    /// The problem `library` was built on, if it kept it (a library built
    /// by [`Library::build`], or its cache; not one read from a sweep).
    pub fn of(library: &Library) -> Result<ResolveSpec, ResolveError> {
        match (&library.base_spec, library.stride_law) {
            (Some(base), Some(stride)) => Ok(ResolveSpec {
                base: base.clone(),
                stride,
            }),
            _ => Err(ResolveError::Setting(
                "the library does not hold the problem it was solved from (a library read \
                 from a sweep, or a cache written before it was kept): strides between its \
                 speeds cannot be solved"
                    .into(),
            )),
        }
    }
}

impl Resolver {
    /// A worker solving strides of the problem `library` was built on
    /// ([`ResolveSpec::of`]).
    pub fn for_library(
        library: Arc<Library>,
        options: ResolveOptions,
    ) -> Result<Resolver, ResolveError> {
        let problem = ResolveSpec::of(&library)?;
        Self::spawn(library, problem, options)
    }

    /// A worker solving strides of `library`'s problem.
    pub fn spawn(
        library: Arc<Library>,
        problem: ResolveSpec,
        options: ResolveOptions,
    ) -> Result<Resolver, ResolveError> {
        let capacity = NonZeroUsize::new(options.cache_capacity)
            .ok_or_else(|| ResolveError::Setting("cache_capacity must be at least 1".into()))?;
        if options.deadline.is_zero() {
            return Err(ResolveError::Setting("deadline must be > 0".into()));
        }
        problem.stride.validate()?;
        problem
            .base
            .validate()
            .map_err(|e| LibraryError::Spec(e.to_string()))?;
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                cache: LruCache::new(capacity),
                transitions: LruCache::new(capacity),
                wanted_hop: None,
                wanted_transition: None,
                running_transition: None,
                failed_transitions: Failures::new(options.deadline),
                wanted: None,
                running: None,
                failed: Failures::new(options.deadline),
                stats: ResolveStats::default(),
                shutdown: false,
            }),
            wake: Condvar::new(),
            cancel: Arc::new(AtomicBool::new(false)),
        });
        if options.transition_strides > gaitopt::transition::MAX_STRIDES {
            return Err(ResolveError::Setting(format!(
                "transition_strides = {} (0 to {})",
                options.transition_strides,
                gaitopt::transition::MAX_STRIDES
            )));
        }
        let s = shared.clone();
        let lib = Arc::clone(&library);
        let strides = options.transition_strides;
        let worker = std::thread::Builder::new()
            .name("gaitopt-resolve".into())
            .spawn(move || work(&s, &lib, &problem, &options))
            .map_err(|e| ResolveError::Setting(format!("cannot start the worker: {e}")))?;
        Ok(Resolver {
            shared,
            worker: Some(worker),
            library,
            transition_strides: strides,
        })
    }

    /// Ask for the gait at `speed` (non-dimensional). Returns at once; a
    /// speed already cached, being solved, or failed within its back-off
    /// ([`super::failures`]) is not asked again.
    pub fn request(&self, speed: f64) {
        if !speed.is_finite() {
            return;
        }
        let mut st = self.lock();
        let k = key(speed);
        let failed = st.failed.blocked(k, Instant::now()).is_some();
        if st.cache.contains(&k) || failed || st.running.map(key) == Some(k) {
            return;
        }
        st.wanted = Some(speed);
        self.shared.wake.notify_one();
    }

    /// The solved gait at `speed`, if it is cached (and marks it used).
    pub fn get(&self, speed: f64) -> Option<Reference> {
        self.lock()
            .cache
            .get(&key(speed))
            .map(|s| s.reference.clone())
    }

    /// The transition from the gait at `from` to the gait at `to` (library
    /// or solved, non-dimensional speeds), asked for if it is not known:
    /// first the destination gait, if neither the library nor the cache
    /// holds it, then the transition.
    pub fn transition(&self, from: f64, to: f64) -> TransitionState {
        if self.transition_strides == 0 {
            return TransitionState::Off;
        }
        let pair = (key(from), key(to));
        let mut st = self.lock();
        if let Some(t) = st.transitions.get(&pair) {
            return TransitionState::Ready(Arc::clone(t));
        }
        let now = Instant::now();
        if let Some(why) = st.failed_transitions.blocked(pair, now) {
            return TransitionState::Failed(why.to_string());
        }
        if st.running_transition == Some(pair) {
            return TransitionState::Pending;
        }
        let has = |st: &mut State, v: f64| self.library.holds(v) || st.cache.contains(&key(v));
        if !has(&mut st, from) {
            return TransitionState::Failed(format!(
                "the gait at V = {from} is no library or solved gait (a blend): no transition from it"
            ));
        }
        if !has(&mut st, to) {
            if let Some(why) = st.failed.blocked(key(to), now) {
                return TransitionState::Failed(format!("no gait at V = {to}: {why}"));
            }
            if st.running.map(key) != Some(key(to)) {
                st.wanted_hop = Some(to);
                self.shared.wake.notify_one();
            }
            return TransitionState::Pending;
        }
        st.wanted_transition = Some((from, to));
        self.shared.wake.notify_one();
        TransitionState::Pending
    }

    /// Strides of its transitions; 0 = none.
    pub fn transition_strides(&self) -> usize {
        self.transition_strides
    }

    /// Whether a solve is queued or running.
    pub fn busy(&self) -> bool {
        let st = self.lock();
        st.wanted.is_some()
            || st.running.is_some()
            || st.wanted_hop.is_some()
            || st.wanted_transition.is_some()
            || st.running_transition.is_some()
    }

    /// What the worker has done.
    pub fn stats(&self) -> ResolveStats {
        let st = self.lock();
        ResolveStats {
            cached: st.cache.len(),
            ..st.stats.clone()
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // a panic in the worker cannot leave the state half-written: every
        // update is a single assignment, so a poisoned lock is still usable
        self.shared.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Drop for Resolver {
    /// Stops the worker without waiting for it: the running solve is
    /// cancelled and the thread ends by itself. The owner may be a
    /// real-time thread (the setpoint stream drops its resolver when a new
    /// library switches in), which must not block on a solve.
    fn drop(&mut self) {
        self.lock().shutdown = true;
        self.shared.cancel.store(true, Ordering::Relaxed);
        self.shared.wake.notify_all();
        drop(self.worker.take());
    }
}

/// One job of the worker.
enum Job {
    Gait(f64),
    Transition(f64, f64),
}

/// The worker: wait for a wanted transition's destination gait, the
/// transition, or a commanded speed's gait (in that order), solve it, cache
/// the result.
fn work(shared: &Shared, library: &Library, problem: &ResolveSpec, options: &ResolveOptions) {
    loop {
        let job = {
            let mut st = shared.state.lock().unwrap_or_else(|e| e.into_inner());
            loop {
                if st.shutdown {
                    return;
                }
                // a speed may be asked twice (a command, then a transition's
                // hop to it): once solved or failed, it is not solved again
                if let Some(v) = st.wanted_hop.take().filter(|&v| !st.settled(v)) {
                    st.running = Some(v);
                    break Job::Gait(v);
                }
                if let Some((a, b)) = st.wanted_transition.take() {
                    st.running_transition = Some((key(a), key(b)));
                    break Job::Transition(a, b);
                }
                if let Some(v) = st.wanted.take().filter(|&v| !st.settled(v)) {
                    st.running = Some(v);
                    break Job::Gait(v);
                }
                st = shared.wake.wait(st).unwrap_or_else(|e| e.into_inner());
            }
        };
        match job {
            Job::Gait(speed) => gait_job(shared, library, problem, options, speed),
            Job::Transition(a, b) => transition_job(shared, library, problem, options, a, b),
        }
    }
}

fn gait_job(
    shared: &Shared,
    library: &Library,
    problem: &ResolveSpec,
    options: &ResolveOptions,
    speed: f64,
) {
    let t0 = Instant::now();
    let got = solve_cancellable(
        library,
        problem,
        speed,
        options.threads,
        options.deadline,
        Some(shared.cancel.clone()),
    );
    let mut st = shared.state.lock().unwrap_or_else(|e| e.into_inner());
    st.running = None;
    match got {
        Ok(r) => {
            st.failed.forget(key(speed));
            st.cache.put(key(speed), r);
            st.stats.solved += 1;
            st.stats.last_solve_s = Some(t0.elapsed().as_secs_f64());
        }
        Err(e) => {
            st.failed.record(key(speed), e.to_string(), Instant::now());
            st.stats.failed += 1;
            st.stats.last_error = Some(e.to_string());
        }
    }
}

/// The seed of the gait at `speed`: the library's, or a solved one's.
fn seed_of(st: &mut State, library: &Library, speed: f64) -> Option<Seed> {
    library
        .seed_at(speed)
        .cloned()
        .or_else(|| st.cache.get(&key(speed)).map(|s| s.seed.clone()))
}

fn transition_job(
    shared: &Shared,
    library: &Library,
    problem: &ResolveSpec,
    options: &ResolveOptions,
    from: f64,
    to: f64,
) {
    let t0 = Instant::now();
    let seeds = {
        let mut st = shared.state.lock().unwrap_or_else(|e| e.into_inner());
        (
            seed_of(&mut st, library, from),
            seed_of(&mut st, library, to),
        )
    };
    let got = match seeds {
        (Some(a), Some(b)) => solve_transition(&TransitionProblem {
            spec: &problem.base,
            from: &a,
            to: &b,
            strides: options.transition_strides,
            deadline: Some(options.deadline),
            cancel: Some(shared.cancel.clone()),
        })
        .map(|t| strides_of(&t, knee_of(&problem.base)))
        .map_err(|source| ResolveError::Transition { from, to, source }),
        _ => Err(ResolveError::Setting(format!(
            "no seed for the gait at V = {from} or V = {to}"
        ))),
    };
    let pair = (key(from), key(to));
    let mut st = shared.state.lock().unwrap_or_else(|e| e.into_inner());
    st.running_transition = None;
    match got {
        Ok(strides) => {
            st.failed_transitions.forget(pair);
            st.transitions.put(pair, Arc::new(strides));
            st.stats.transitions_solved += 1;
            st.stats.last_transition_s = Some(t0.elapsed().as_secs_f64());
        }
        Err(e) => {
            st.failed_transitions
                .record(pair, e.to_string(), Instant::now());
            st.stats.transitions_failed += 1;
            st.stats.last_error = Some(e.to_string());
        }
    }
}
