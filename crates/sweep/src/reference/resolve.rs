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

use super::library::{knee_of, Library, LibraryError, Reference, StrideLaw};
use gaitopt::search::{Search, SearchError, SearchOptions};
use gaitopt::spec::ProblemSpec;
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
}

impl Default for ResolveOptions {
    fn default() -> Self {
        ResolveOptions {
            deadline: Duration::from_secs(2),
            cache_capacity: 32,
            threads: 1,
        }
    }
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
    solve_cancellable(library, problem, speed, threads, deadline, None)
}

/// [`solve_at`], stopped early when `cancel` is set.
fn solve_cancellable(
    library: &Library,
    problem: &ResolveSpec,
    speed: f64,
    threads: usize,
    deadline: Duration,
    cancel: Option<Arc<AtomicBool>>,
) -> Result<Reference, ResolveError> {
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
            Ok(sol) => return Ok(reference_of(&sol, problem)),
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
    Ok(reference_of(&sol, problem))
}

/// The library reference of a solved stride.
fn reference_of(sol: &gaitopt::search::Solution, problem: &ResolveSpec) -> Reference {
    Reference::from_gait(
        &sol.gait,
        sol.speed,
        sol.stride_length,
        sol.period,
        knee_of(&problem.base),
    )
}

/// The cache key of a speed: its value to 1e-9 (speeds commanded in m/s
/// land on the same non-dimensional value up to rounding).
fn key(speed: f64) -> i64 {
    (speed * 1e9).round() as i64
}

/// Failed speeds remembered (not asked again), oldest forgotten first.
const MAX_FAILED: usize = 64;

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
}

struct State {
    cache: LruCache<i64, Reference>,
    /// The next speed to solve (a newer request replaces an older one not
    /// yet started: only the latest command matters).
    wanted: Option<f64>,
    /// The speed being solved now.
    running: Option<f64>,
    /// Speeds that failed, not asked again until the library changes.
    failed: Vec<i64>,
    stats: ResolveStats,
    shutdown: bool,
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
                wanted: None,
                running: None,
                failed: Vec::new(),
                stats: ResolveStats::default(),
                shutdown: false,
            }),
            wake: Condvar::new(),
            cancel: Arc::new(AtomicBool::new(false)),
        });
        let s = shared.clone();
        let worker = std::thread::Builder::new()
            .name("gaitopt-resolve".into())
            .spawn(move || work(&s, &library, &problem, &options))
            .map_err(|e| ResolveError::Setting(format!("cannot start the worker: {e}")))?;
        Ok(Resolver {
            shared,
            worker: Some(worker),
        })
    }

    /// Ask for the gait at `speed` (non-dimensional). Returns at once; a
    /// speed already cached, being solved, or failed before is not asked
    /// again.
    pub fn request(&self, speed: f64) {
        if !speed.is_finite() {
            return;
        }
        let mut st = self.lock();
        let k = key(speed);
        if st.cache.contains(&k) || st.failed.contains(&k) || st.running.map(key) == Some(k) {
            return;
        }
        st.wanted = Some(speed);
        self.shared.wake.notify_one();
    }

    /// The solved gait at `speed`, if it is cached (and marks it used).
    pub fn get(&self, speed: f64) -> Option<Reference> {
        self.lock().cache.get(&key(speed)).cloned()
    }

    /// Whether a solve is queued or running.
    pub fn busy(&self) -> bool {
        let st = self.lock();
        st.wanted.is_some() || st.running.is_some()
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

/// The worker: wait for a wanted speed, solve it, cache the result.
fn work(shared: &Shared, library: &Library, problem: &ResolveSpec, options: &ResolveOptions) {
    loop {
        let speed = {
            let mut st = shared.state.lock().unwrap_or_else(|e| e.into_inner());
            loop {
                if st.shutdown {
                    return;
                }
                if let Some(v) = st.wanted.take() {
                    st.running = Some(v);
                    break v;
                }
                st = shared.wake.wait(st).unwrap_or_else(|e| e.into_inner());
            }
        };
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
                st.cache.put(key(speed), r);
                st.stats.solved += 1;
                st.stats.last_solve_s = Some(t0.elapsed().as_secs_f64());
            }
            Err(e) => {
                if st.failed.len() >= MAX_FAILED {
                    st.failed.remove(0);
                }
                st.failed.push(key(speed));
                st.stats.failed += 1;
                st.stats.last_error = Some(e.to_string());
            }
        }
    }
}
