//! A gait library: optimal gaits over speed for one model and cost, each at
//! the stride length of a [`StrideLaw`], resampled at load time onto the
//! common phase grid ([`super::grid::PhaseGrid`]) so that [`Library::lookup`] is a
//! weighted sum of two arrays, never a solve.
//!
//! Three sources: [`Library::build`] (one [`optimize`] per speed, in
//! parallel), [`Library::from_sweep_dir`] (a `gaitopt sweep` directory) and
//! the versioned disk cache of [`crate::reference::cache`].

use super::tie_class::keep_class_through_ties;
use crate::journal::{self, JOURNAL};
use crate::{gait_path, MANIFEST};
use gaitopt::search::{optimize, SearchError, SearchOptions, Solution};
use gaitopt::solution::Gait;
use gaitopt::spec::ProblemSpec;
use gaitopt::transcription::Seed;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use super::stride::{PhaseSpan, Reference};
pub use super::stride_law::StrideLaw;

/// Why a library could not be made or asked.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// No gait in the library (no speed given, or no sweep point solved).
    #[error("empty library: {0}")]
    Empty(String),
    /// A requested speed is not a finite number > 0.
    #[error("invalid speed #{index} = {value}: must be a finite number > 0 (non-dimensional)")]
    Speed {
        /// Position in the list.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Two gaits at the same speed.
    #[error("two library gaits at speed {0}: speeds must be distinct")]
    DuplicateSpeed(f64),
    /// A bad stride law.
    #[error("invalid stride law: {0}")]
    StrideLaw(String),
    /// The base spec is unusable for a library.
    #[error("invalid base spec for a library: {0}")]
    Spec(String),
    /// The solve at one speed failed.
    #[error("library speed {speed}: {source}")]
    Solve {
        /// The speed.
        speed: f64,
        /// The search failure.
        #[source]
        source: SearchError,
    },
    /// A lookup speed outside the library's range.
    #[error("speed {speed} outside the library's range [{min}, {max}] (non-dimensional)")]
    OutOfRange {
        /// The speed asked.
        speed: f64,
        /// Slowest gait.
        min: f64,
        /// Fastest gait.
        max: f64,
    },
    /// A lookup speed that is NaN or infinite.
    #[error("speed {0} is not finite")]
    NotFinite(f64),
    /// A sweep directory that cannot make a library.
    #[error("sweep directory {dir}: {message}")]
    Sweep {
        /// The directory.
        dir: String,
        /// What is wrong.
        message: String,
    },
    /// A library that is internally inconsistent (from disk or a sweep).
    #[error("invalid library: {0}")]
    Invalid(String),
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        message: String,
    },
}

impl LibraryError {
    /// Whether this is the caller's bad input (CLI exit code 2) rather than
    /// a solver failure or an I/O error.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, LibraryError::Solve { .. } | LibraryError::Io { .. })
    }
}

/// A set of optimal gaits over speed, one model and one cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Library {
    /// Leg model name.
    pub model: String,
    /// Cost model as written.
    pub cost_model: String,
    /// The stride law the gaits were solved on (None: the sweep's fixed or
    /// varied stride as found).
    pub stride_law: Option<StrideLaw>,
    /// Notes from building (sweep points skipped, …), for the caller to show.
    #[serde(default)]
    pub notes: Vec<String>,
    /// The spec the gaits were solved from (speed and stride aside): with
    /// [`Library::stride_law`], the problem of a stride between library
    /// speeds ([`super::resolve`]). None for a library read from a sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_spec: Option<ProblemSpec>,
    /// The gaits, sorted by speed, strictly increasing.
    gaits: Vec<Reference>,
    /// The converged NLP point of each gait (aligned with `gaits`; empty
    /// for a library read from a sweep, whose gait files hold none): the
    /// warm start of a stride solved between library speeds
    /// ([`super::resolve`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    seeds: Vec<Seed>,
}

/// The knee regularisation of a kneed spec (None for telescoping legs).
pub(crate) fn knee_of(spec: &ProblemSpec) -> Option<f64> {
    use gaitopt::model::LegModel;
    match spec.model.leg_model() {
        LegModel::Kneed { regularization } | LegModel::SpringyKneed { regularization, .. } => {
            Some(regularization)
        }
        _ => None,
    }
}

/// The winning solution file of a sweep point (`gaits/<id>.json`): the
/// fields a library needs of a serialized [`gaitopt::search::Solution`].
#[derive(Deserialize)]
struct SolutionFile {
    speed: f64,
    stride_length: f64,
    period: f64,
    #[serde(flatten)]
    gait: Gait,
    spec: ProblemSpec,
}

impl Library {
    /// A library from gaits (any order); checks that they are consistent.
    pub fn from_references(
        model: String,
        cost_model: String,
        stride_law: Option<StrideLaw>,
        mut gaits: Vec<Reference>,
    ) -> Result<Library, LibraryError> {
        if gaits.is_empty() {
            return Err(LibraryError::Empty("no gaits".into()));
        }
        gaits.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        let lib = Library {
            model,
            cost_model,
            stride_law,
            notes: Vec::new(),
            base_spec: None,
            gaits,
            seeds: Vec::new(),
        };
        lib.check()?;
        Ok(lib)
    }

    /// Consistency of a library (from a build, a sweep or the disk): every
    /// gait finite on the full grid, speeds strictly increasing, one model.
    pub fn check(&self) -> Result<(), LibraryError> {
        if self.gaits.is_empty() {
            return Err(LibraryError::Empty("no gaits".into()));
        }
        for g in &self.gaits {
            if let Some(e) = g.defect() {
                return Err(LibraryError::Invalid(e));
            }
            if g.kneed != self.gaits[0].kneed {
                return Err(LibraryError::Invalid(
                    "kneed and telescoping gaits mixed".into(),
                ));
            }
        }
        for w in self.gaits.windows(2) {
            if w[1].speed <= w[0].speed {
                return Err(LibraryError::DuplicateSpeed(w[1].speed));
            }
        }
        if !self.seeds.is_empty() && self.seeds.len() != self.gaits.len() {
            return Err(LibraryError::Invalid(format!(
                "{} seeds for {} gaits",
                self.seeds.len(),
                self.gaits.len()
            )));
        }
        Ok(())
    }

    /// Solve each speed of `speeds` (non-dimensional) with
    /// `base` at the stride length of `stride`, in parallel (rayon), and
    /// resample the optima. `progress(done, total)` is called after each
    /// speed. Any failed speed fails the build, naming the speed.
    pub fn build(
        base: &ProblemSpec,
        speeds: &[f64],
        stride: StrideLaw,
        opts: &SearchOptions,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Library, LibraryError> {
        let specs = Self::specs(base, speeds, stride)?;
        let done = AtomicUsize::new(0);
        let total = specs.len();
        let knee = knee_of(base);
        let mut sols: Vec<Solution> = specs
            .par_iter()
            .map(|spec| {
                let sol = optimize(spec, opts, &|_| {}).map_err(|source| LibraryError::Solve {
                    speed: spec.speed,
                    source,
                })?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                Ok(sol)
            })
            .collect::<Result<_, LibraryError>>()?;
        let notes = keep_class_through_ties(&specs, &mut sols, opts)
            .map_err(|(speed, source)| LibraryError::Solve { speed, source })?;
        sols.sort_by(|a, b| a.speed.total_cmp(&b.speed));
        let gaits = sols
            .iter()
            .map(|s| Reference::from_gait(&s.gait, s.speed, s.stride_length, s.period, knee))
            .collect();
        let mut lib = Self::from_references(
            base.model.to_string(),
            base.cost.to_string(),
            Some(stride),
            gaits,
        )?;
        lib.notes = notes;
        lib.base_spec = Some(base.clone());
        lib.seeds = sols.into_iter().map(|s| s.seed).collect();
        Ok(lib)
    }

    /// The spec of each library speed, validated before any solve.
    pub fn specs(
        base: &ProblemSpec,
        speeds: &[f64],
        stride: StrideLaw,
    ) -> Result<Vec<ProblemSpec>, LibraryError> {
        stride.validate()?;
        if speeds.is_empty() {
            return Err(LibraryError::Empty("no speeds given".into()));
        }
        let mut sorted: Vec<f64> = Vec::with_capacity(speeds.len());
        for (index, &value) in speeds.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(LibraryError::Speed { index, value });
            }
            sorted.push(value);
        }
        sorted.sort_by(f64::total_cmp);
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(LibraryError::DuplicateSpeed(w[0]));
        }
        if matches!(stride, StrideLaw::Optimal { .. }) && base.cost.swing_cost().is_none() {
            return Err(LibraryError::StrideLaw(
                "the optimal stride law needs a swing cost (`swing_cost`, --swing-cost): \
                 with massless legs that swing for free the cost of transport rises with D, \
                 and every optimal stride would be the lower bound"
                    .into(),
            ));
        }
        speeds
            .iter()
            .map(|&v| {
                let mut s = base.clone();
                s.speed = v;
                s.stride = stride.stride(v);
                s.validate()
                    .map_err(|e| LibraryError::Spec(format!("at speed {v}: {e}")))?;
                Ok(s)
            })
            .collect()
    }

    /// A library from a `gaitopt sweep` directory: a 1-D sweep over `speed`,
    /// or a 2-D sweep over `speed` and `stride_length` (use
    /// [`Library::from_sweep_dir_with_law`] to say which stride to take).
    /// Points without a solved gait are skipped and listed in
    /// [`Library::notes`].
    pub fn from_sweep_dir(dir: &Path) -> Result<Library, LibraryError> {
        Self::from_sweep_dir_with_law(dir, None)
    }

    /// As [`Library::from_sweep_dir`]; with a 2-D speed × stride_length
    /// sweep, `law` picks at each speed the grid stride nearest D(V), which
    /// must lie within 1 % of it.
    pub fn from_sweep_dir_with_law(
        dir: &Path,
        law: Option<StrideLaw>,
    ) -> Result<Library, LibraryError> {
        if !dir.join(MANIFEST).is_file() {
            return Err(LibraryError::Sweep {
                dir: dir.display().to_string(),
                message: format!("no {MANIFEST} (not a gaitopt sweep output)"),
            });
        }
        Self::from_sweep_dir_reading(dir, law, &mut |p: &Path| {
            std::fs::read_to_string(p).map_err(|e| LibraryError::Io {
                path: p.display().to_string(),
                message: e.to_string(),
            })
        })
    }

    /// As [`Library::from_sweep_dir_with_law`], every file (the manifest,
    /// the journal, the gait files) read through `read`, which may refuse a
    /// path or bound what it reads. Journal lines that are not records of
    /// the sweep's grid (see [`journal::parse_checked`]) fail the load,
    /// naming their line numbers: a library is never made of part of a
    /// damaged journal.
    pub fn from_sweep_dir_reading(
        dir: &Path,
        law: Option<StrideLaw>,
        read: &mut dyn FnMut(&Path) -> Result<String, LibraryError>,
    ) -> Result<Library, LibraryError> {
        let shown = dir.display().to_string();
        let err = |message: String| LibraryError::Sweep {
            dir: shown.clone(),
            message,
        };
        let man: crate::Manifest = serde_json::from_str(&read(&dir.join(MANIFEST))?)
            .map_err(|e| err(format!("{MANIFEST}: {e}")))?;
        if let Some(l) = &law {
            l.validate()?;
            if matches!(l, StrideLaw::Optimal { .. }) {
                return Err(err(
                    "the optimal stride law solves each speed's stride; it selects nothing \
                     from a sweep (build the library with it, or sweep with stride_length = \"free\")"
                        .into(),
                ));
            }
        }
        let fields: Vec<&str> = man.grid.axes.iter().map(|a| a.field.as_str()).collect();
        let speed_axis = fields.iter().position(|f| *f == "speed").ok_or_else(|| {
            err(format!(
                "the sweep varies {fields:?}; a library needs a sweep over `speed`"
            ))
        })?;
        let stride_axis = match fields.len() {
            1 => {
                if law.is_some() {
                    return Err(err(
                        "a stride law was given, but the sweep is over speed only \
                         (its stride length is the base spec's)"
                            .into(),
                    ));
                }
                None
            }
            2 => {
                let s = fields
                    .iter()
                    .position(|f| *f == "stride_length")
                    .ok_or_else(|| {
                        err(format!(
                            "a 2-D sweep must be over speed and stride_length, not {fields:?}"
                        ))
                    })?;
                if law.is_none() {
                    return Err(err(
                        "a 2-D speed × stride_length sweep needs a stride law to select \
                         one stride per speed"
                            .into(),
                    ));
                }
                Some(s)
            }
            _ => {
                return Err(err(format!(
                    "a {}-D sweep over {fields:?}: a library needs a 1-D sweep over speed \
                     or a 2-D one over speed and stride_length",
                    fields.len()
                )))
            }
        };
        let checked = journal::parse_checked(&read(&dir.join(JOURNAL))?, &man.grid);
        if !checked.bad.is_empty() {
            let lines: Vec<String> = checked
                .bad
                .iter()
                .take(10)
                .map(|b| format!("line {}: {}", b.line, b.reason))
                .collect();
            return Err(err(format!(
                "{JOURNAL} has {} line(s) that are not records of this sweep: {}",
                checked.bad.len(),
                lines.join("; ")
            )));
        }
        let records = checked.records;
        if records.is_empty() {
            return Err(err(format!("no finished points in {JOURNAL}")));
        }
        // the points to take: every point (1-D), or per speed the stride
        // nearest the law
        let mut chosen: Vec<&journal::Record> = Vec::new();
        let mut notes = Vec::new();
        match (stride_axis, law) {
            (Some(sa), Some(law)) => {
                for &v in &man.grid.axes[speed_axis].values {
                    let want = law.stride_length(v);
                    let best = records
                        .iter()
                        .filter(|r| r.values.get(speed_axis) == Some(&v))
                        .min_by(|a, b| {
                            (a.values[sa] - want)
                                .abs()
                                .total_cmp(&(b.values[sa] - want).abs())
                        });
                    match best {
                        Some(r) if (r.values[sa] - want).abs() <= 0.01 * want => chosen.push(r),
                        Some(r) => notes.push(format!(
                            "speed {v}: nearest swept stride {} is more than 1 % from {law} = {want}; skipped",
                            r.values[sa]
                        )),
                        None => notes.push(format!("speed {v}: no finished point; skipped")),
                    }
                }
            }
            _ => chosen.extend(records.iter()),
        }
        let knee = knee_of(&man.base_spec);
        let mut gaits = Vec::new();
        for r in chosen {
            if !r.rows.iter().any(|row| row.winner) {
                notes.push(format!(
                    "point {} ({:?}): no structure succeeded; skipped",
                    r.id, r.values
                ));
                continue;
            }
            let p = gait_path(dir, &r.id);
            let text = read(&p)?;
            let sol: SolutionFile = serde_json::from_str(&text).map_err(|e| LibraryError::Io {
                path: p.display().to_string(),
                message: format!("not a gait solution: {e}"),
            })?;
            if sol.spec.model != man.base_spec.model {
                return Err(err(format!(
                    "{}: another leg model than the base spec",
                    p.display()
                )));
            }
            gaits.push(Reference::from_gait(
                &sol.gait,
                sol.speed,
                sol.stride_length,
                sol.period,
                knee,
            ));
        }
        if gaits.is_empty() {
            return Err(LibraryError::Empty(format!(
                "no solved gait in {shown} ({})",
                notes.join("; ")
            )));
        }
        let mut lib = Self::from_references(
            man.base_spec.model.to_string(),
            man.base_spec.cost.to_string(),
            law,
            gaits,
        )?;
        lib.notes = notes;
        Ok(lib)
    }

    /// The library for (`base`, `speeds`, `stride`) from the versioned disk
    /// cache `cache` when it is valid for exactly these inputs, else built
    /// and written there; a stale or corrupt cache is rebuilt with a warning
    /// in [`crate::reference::cache::Cached::warnings`]. See
    /// [`crate::reference::cache::load_or_build_cached`].
    pub fn load_or_build_cached(
        cache: &Path,
        base: &ProblemSpec,
        speeds: &[f64],
        stride: StrideLaw,
        opts: &SearchOptions,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<super::cache::Cached, LibraryError> {
        super::cache::load_or_build_cached(cache, base, speeds, stride, opts, progress)
    }

    /// The slowest and fastest library speed (non-dimensional).
    pub fn speed_range(&self) -> (f64, f64) {
        (
            self.gaits.first().map_or(f64::NAN, |g| g.speed),
            self.gaits.last().map_or(f64::NAN, |g| g.speed),
        )
    }

    /// Number of gaits.
    pub fn len(&self) -> usize {
        self.gaits.len()
    }

    /// Whether the library has no gait (never, for a library that passed
    /// [`Library::check`]).
    pub fn is_empty(&self) -> bool {
        self.gaits.is_empty()
    }

    /// The gaits, sorted by speed.
    pub fn gaits(&self) -> &[Reference] {
        &self.gaits
    }

    /// Whether the gaits have knees.
    pub fn kneed(&self) -> bool {
        self.gaits.first().is_some_and(|g| g.kneed)
    }

    /// Whether a library gait sits exactly at `speed`.
    pub fn holds(&self, speed: f64) -> bool {
        self.gaits
            .binary_search_by(|g| g.speed.total_cmp(&speed))
            .is_ok()
    }

    /// The seed of the library gait at exactly `speed`, if it holds one.
    pub fn seed_at(&self, speed: f64) -> Option<&Seed> {
        if self.seeds.len() != self.gaits.len() {
            return None;
        }
        let i = self
            .gaits
            .binary_search_by(|g| g.speed.total_cmp(&speed))
            .ok()?;
        self.seeds.get(i)
    }

    /// The seeds of the library gaits on either side of `speed`, the
    /// nearer first (one at an end of the range, none for a library
    /// without seeds).
    pub fn seeds_around(&self, speed: f64) -> Vec<Seed> {
        if self.seeds.len() != self.gaits.len() {
            return Vec::new();
        }
        let j = self.gaits.partition_point(|g| g.speed < speed);
        let mut near: Vec<usize> = [j.checked_sub(1), Some(j)]
            .into_iter()
            .flatten()
            .filter(|&i| i < self.gaits.len())
            .collect();
        near.sort_by(|&a, &b| {
            (self.gaits[a].speed - speed)
                .abs()
                .total_cmp(&(self.gaits[b].speed - speed).abs())
        });
        near.into_iter().map(|i| self.seeds[i].clone()).collect()
    }

    /// The reference at speed `speed` (non-dimensional, inside
    /// [`Library::speed_range`]): the blend, in normalised phase, of the two
    /// neighbouring gaits when they are of the same gait class, weighted
    /// linearly in speed. Where the neighbours differ in class there is no
    /// blend across classes: the nearer gait's class is used, extrapolated
    /// to `speed` from that gait and its same-class neighbour on the far
    /// side (at most half a library gap), or, when the nearer gait is the
    /// only one of its class, that gait itself at its own speed. No solve: a
    /// binary search and a weighted sum of the phase grids.
    pub fn lookup(&self, speed: f64) -> Result<Reference, LibraryError> {
        if !speed.is_finite() {
            return Err(LibraryError::NotFinite(speed));
        }
        let (min, max) = self.speed_range();
        if self.gaits.is_empty() || speed < min || speed > max {
            return Err(LibraryError::OutOfRange { speed, min, max });
        }
        let j = self.gaits.partition_point(|g| g.speed < speed);
        if j < self.gaits.len() && self.gaits[j].speed == speed {
            return Ok(self.gaits[j].clone());
        }
        // min < speed < max, so 0 < j < len
        let (a, b) = (&self.gaits[j - 1], &self.gaits[j]);
        let w = (speed - a.speed) / (b.speed - a.speed);
        if a.gait_class == b.gait_class {
            return Ok(Reference::blend(a, b, w));
        }
        // Different classes: the nearer gait's class, extended to `speed`
        // along its own class (a linear extrapolation in speed from its
        // same-class neighbour, at most half a library gap), so the speed is
        // still the one asked; with no same-class neighbour, the nearer gait
        // itself at its own speed.
        let g = &self.gaits;
        if w < 0.5 {
            match j.checked_sub(2).map(|i| &g[i]) {
                Some(p) if p.gait_class == a.gait_class => Ok(Reference::blend(
                    p,
                    a,
                    (speed - p.speed) / (a.speed - p.speed),
                )),
                _ => Ok(a.clone()),
            }
        } else {
            match g.get(j + 1) {
                Some(q) if q.gait_class == b.gait_class => Ok(Reference::blend(
                    b,
                    q,
                    (speed - b.speed) / (q.speed - b.speed),
                )),
                _ => Ok(b.clone()),
            }
        }
    }
}
