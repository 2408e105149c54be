//! Solver settings: the resolution and effort of a solve, not its problem.

/// Default collocation intervals per single-stance phase.
pub const DEFAULT_INTERVALS: usize = 240;
/// Default starts per structure (pendular, bouncing, level).
pub const DEFAULT_STARTS: usize = 3;
/// Default interior-point iteration limit per start.
pub const DEFAULT_MAX_ITERATIONS: usize = 3000;
/// Largest accepted number of collocation intervals per stance phase.
pub const MAX_INTERVALS: usize = 2000;
/// Largest accepted number of starts per structure.
pub const MAX_STARTS: usize = 256;

/// How finely and how hard a problem is solved. Changing only these keeps
/// a preset's `[meta]`: the preset's problem is still what is solved.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Collocation intervals per single-stance phase, in [4, 2000]. Default 240.
    pub intervals: usize,
    /// Collocation intervals per double-stance phase. Default max(4, intervals/4).
    pub double_intervals: Option<usize>,
    /// Starts per structure, in [1, 256]. Default 3 (pendular, bouncing, level).
    pub starts: usize,
    /// Seed of the random perturbation of starts beyond the physical ones.
    pub seed: u64,
    /// Interior-point iteration limit per start, in [1, 10⁶]. Default 3000.
    pub max_iterations: usize,
    /// Wall-time limit per start in seconds; `None` means none.
    pub time_limit_s: Option<f64>,
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            intervals: DEFAULT_INTERVALS,
            double_intervals: None,
            starts: DEFAULT_STARTS,
            seed: 0,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            time_limit_s: None,
        }
    }
}

impl SolverSettings {
    /// The spec fields (as in TOML) that are solver settings.
    pub const FIELDS: [&'static str; 6] = [
        "intervals",
        "double_intervals",
        "starts",
        "seed",
        "max_iterations",
        "time_limit_s",
    ];

    /// Intervals used for a double-stance phase.
    pub fn double_stance_intervals(&self) -> usize {
        self.double_intervals
            .unwrap_or_else(|| (self.intervals / 4).max(4))
    }
}
