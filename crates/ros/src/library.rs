//! Where the setpoint stream's gait library comes from (parameter `library`,
//! parameter `library_speeds`, service `~/load_library`) and its state as a
//! `diagnostic_msgs/DiagnosticStatus` on `/diagnostics`.

use super::msgs::{DiagnosticStatus, KeyValue, OptimizeGaitRequest};
use super::params::NodeParams;
use super::request::build_spec;
use gaitopt::gait::structure::PhaseKind;
use gaitopt::search::SearchOptions;
use gaitopt::spec::{ProblemSpec, MAX_PERIOD};
use gaitopt_sweep::reference::cache::{load_or_build_cached, parse_cache_any, CacheStatus};
use gaitopt_sweep::reference::library::{Library, LibraryError, StrideLaw};
use gaitopt_sweep::reference::units::Robot;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// Name of the library's entry in `/diagnostics`.
pub const DIAGNOSTIC_NAME: &str = "gaitopt: gait library";

/// Why a library could not be had. The message names the file or
/// parameter, and may quote what it read: it is for the node's log, never
/// for a remote caller ([`REMOTE_LOAD_FAILED`]).
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The path names nothing.
    #[error("library `{0}`: no such file or directory (expected a `gaitopt sweep` output directory or a library cache file)")]
    NotFound(String),
    /// The path lies outside `library_dir` (after resolving symlinks).
    #[error("library `{path}`: resolves to `{resolved}`, outside library_dir `{root}`")]
    Outside {
        /// The path asked for.
        path: String,
        /// Where it resolves to.
        resolved: String,
        /// The allowed directory.
        root: String,
    },
    /// Not a regular file or directory (a FIFO, a device, …).
    #[error("library `{0}`: not a regular file or directory")]
    NotRegular(String),
    /// Larger than `max_library_bytes`.
    #[error("library `{path}`: more than max_library_bytes = {limit} bytes")]
    TooLarge {
        /// The file that went over the limit.
        path: String,
        /// The limit.
        limit: u64,
    },
    /// A sweep directory that makes no library.
    #[error("{0}")]
    Sweep(String),
    /// A cache file that is not a valid library cache.
    #[error("library cache `{path}` is not usable: {reason}")]
    Cache {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A library whose gaits a request could not have asked for.
    #[error("library `{path}`: {reason}")]
    Invalid {
        /// Where it came from.
        path: String,
        /// The first gait out of bounds.
        reason: String,
    },
    /// The node's defaults do not make a library problem.
    #[error("library_speeds: the node's default problem is not valid for a library: {0}")]
    Spec(String),
    /// Building failed (a speed did not solve, …).
    #[error("building the library from library_speeds failed: {0}")]
    Build(String),
}

/// What a remote `~/load_library` caller is told when a load fails for any
/// reason that involves the file system or the file's contents: one
/// message, so that replies tell nothing of which paths exist or what files
/// hold. The node's log has the reason.
pub const REMOTE_LOAD_FAILED: &str = "not loaded: the path is not a usable gait library inside library_dir (the node's log says why); the current library (if any) stays in use";

/// Where a library may be read from, and how much of it.
#[derive(Debug, Clone)]
pub struct LoadPolicy {
    /// The canonical directory every file read must lie in; `None`: any
    /// (the operator's own `library` parameter).
    pub root: Option<PathBuf>,
    /// Most bytes read in all (a sweep directory's files together).
    pub max_bytes: u64,
}

/// Canonical `p` (symlinks resolved), refused outside `policy.root`.
fn resolve(p: &Path, policy: &LoadPolicy) -> Result<PathBuf, SourceError> {
    let shown = || p.display().to_string();
    let c = p
        .canonicalize()
        .map_err(|_| SourceError::NotFound(shown()))?;
    if let Some(root) = &policy.root {
        if !c.starts_with(root) {
            return Err(SourceError::Outside {
                path: shown(),
                resolved: c.display().to_string(),
                root: root.display().to_string(),
            });
        }
    }
    Ok(c)
}

/// Reads files for one load: each resolved and checked against the policy,
/// opened without following a symlink or blocking (a FIFO), refused unless
/// a regular file, its size checked before reading and the read bounded by
/// what is left of `max_bytes`.
struct Reader<'a> {
    policy: &'a LoadPolicy,
    left: u64,
}

impl Reader<'_> {
    fn read(&mut self, p: &Path) -> Result<String, SourceError> {
        use std::io::Read;
        use std::os::unix::fs::OpenOptionsExt;
        let c = resolve(p, self.policy)?;
        let unreadable = |e: std::io::Error| SourceError::Cache {
            path: p.display().to_string(),
            reason: format!("unreadable: {e}"),
        };
        let f = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK | libc::O_NOFOLLOW)
            .open(&c)
            .map_err(unreadable)?;
        let meta = f.metadata().map_err(unreadable)?;
        if !meta.is_file() {
            return Err(SourceError::NotRegular(p.display().to_string()));
        }
        let too_large = || SourceError::TooLarge {
            path: p.display().to_string(),
            limit: self.policy.max_bytes,
        };
        if meta.len() > self.left {
            return Err(too_large());
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        f.take(self.left + 1)
            .read_to_end(&mut bytes)
            .map_err(unreadable)?;
        if bytes.len() as u64 > self.left {
            return Err(too_large());
        }
        self.left -= bytes.len() as u64;
        String::from_utf8(bytes).map_err(|_| SourceError::Cache {
            path: p.display().to_string(),
            reason: "not UTF-8 text".into(),
        })
    }
}

/// Load a library from `path` under `policy`: a `gaitopt sweep` output
/// directory, or a library cache file (verified: format, version, checksum,
/// consistency; the build key it carries is not compared, since the caller
/// chose the file). Every file is read through the policy's checks.
pub fn load_path(path: &str, policy: &LoadPolicy) -> Result<Library, SourceError> {
    let p = Path::new(path);
    let c = resolve(p, policy)?;
    let mut reader = Reader {
        policy,
        left: policy.max_bytes,
    };
    if c.is_dir() {
        let mut failure = None;
        let lib = Library::from_sweep_dir_reading(&c, None, &mut |f: &Path| {
            reader.read(f).map_err(|e| {
                let m = e.to_string();
                failure = Some(e);
                LibraryError::Io {
                    path: f.display().to_string(),
                    message: m,
                }
            })
        });
        return match (lib, failure) {
            (Ok(lib), _) => Ok(lib),
            (Err(_), Some(e)) => Err(e),
            (Err(e), None) => Err(SourceError::Sweep(e.to_string())),
        };
    }
    if !c.is_file() {
        return Err(SourceError::NotRegular(path.to_string()));
    }
    let text = reader.read(&c)?;
    parse_cache_any(&text).map_err(|reason| SourceError::Cache {
        path: path.to_string(),
        reason,
    })
}

/// Largest magnitude of any non-dimensional value of a library gait's phase
/// grid (positions, velocities, forces, knee angles and moments): a solved
/// gait stays orders of magnitude below it.
pub const MAX_GRID_MAGNITUDE: f64 = 1e3;

/// Check `lib`'s gaits as a request would be checked against `spec` (the
/// node's default problem): V and D in the request ranges (0, 10], the
/// period within the spec's bounds and above 4 × `min_stance_time`, every
/// single stance at least `min_stance_time`, and every grid value finite and
/// within [`MAX_GRID_MAGNITUDE`]. A library is input the node did not solve:
/// a gait no request could ask for (a period of 1e-12, a speed of 1e307)
/// would otherwise reach the stream.
pub fn validate_library(lib: &Library, spec: &ProblemSpec) -> Result<(), String> {
    let eps = spec.constraints.min_stance_time;
    for g in lib.gaits() {
        let at = format!("gait at V = {}", g.speed);
        if !(g.speed > 0.0 && g.speed <= 10.0) {
            return Err(format!("{at}: speed must be in (0, 10]"));
        }
        if !(g.stride_length > 0.0 && g.stride_length <= 10.0) {
            return Err(format!(
                "{at}: stride length {} must be in (0, 10]",
                g.stride_length
            ));
        }
        if !(g.period > 4.0 * eps && g.period <= MAX_PERIOD) {
            return Err(format!(
                "{at}: period {} must exceed 4 × min_stance_time = {} and be at most {MAX_PERIOD}",
                g.period,
                4.0 * eps
            ));
        }
        for ph in &g.phases {
            let single = matches!(ph.kind, PhaseKind::Stance1 | PhaseKind::Stance2);
            // the solver meets the bound to its tolerance, not exactly
            if single && ph.duration * g.period < eps * (1.0 - 1e-3) {
                return Err(format!(
                    "{at}: a single stance of {} is shorter than min_stance_time = {eps}",
                    ph.duration * g.period
                ));
            }
        }
        let grid = &g.grid;
        let series = [&grid.x, &grid.y, &grid.vx, &grid.vy]
            .into_iter()
            .chain(grid.leg_force.iter())
            .chain(grid.foot_x.iter())
            .chain(grid.leg_length.iter());
        for v in series.flatten() {
            if !v.is_finite() || v.abs() > MAX_GRID_MAGNITUDE {
                return Err(format!(
                    "{at}: a trajectory value {v} is beyond ±{MAX_GRID_MAGNITUDE}"
                ));
            }
        }
    }
    Ok(())
}

/// The stride law of parameter `library_stride`: `[D]` is a fixed stride,
/// `[c, e]` the law D = c·V^e (non-dimensional).
pub fn stride_law(params: &NodeParams) -> StrideLaw {
    match params.library_stride[..] {
        [d] => StrideLaw::Fixed(d),
        [coefficient, exponent] => StrideLaw::Power {
            coefficient,
            exponent,
        },
        // checked at start-up; the default law otherwise
        _ => StrideLaw::Power {
            coefficient: 2.5,
            exponent: 0.6,
        },
    }
}

/// Build (or load from `library_cache`) the library of `library_speeds`, the
/// node's default problem at each speed; `progress(done, total)` after each
/// speed. Returns the library and warnings (a rebuilt cache, …).
pub fn build_from_params(
    params: &NodeParams,
    robot: &Robot,
    cancel: Arc<AtomicBool>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Library, Vec<String>), SourceError> {
    let speeds: Vec<f64> = params
        .library_speed_grid()
        .iter()
        .map(|&v| robot.speed_to_nondim(v))
        .collect();
    let law = stride_law(params);
    let v0 = speeds.first().copied().unwrap_or(0.0);
    let req = OptimizeGaitRequest {
        speed: v0,
        stride_length: law.stride_length(v0),
        ..Default::default()
    };
    let base = build_spec(params, &req).map_err(|e| SourceError::Spec(e.to_string()))?;
    let opts = SearchOptions {
        threads: (params.threads > 0).then_some(params.threads as usize),
        verbose: false,
        cancel: Some(cancel),
        deadline: None,
        keep_dominated_starts: false,
        cross_structure_polish: true,
    };
    if params.library_cache.is_empty() {
        let lib = Library::build(&base, &speeds, law, &opts, progress)
            .map_err(|e| SourceError::Build(e.to_string()))?;
        return Ok((lib, Vec::new()));
    }
    let cached = load_or_build_cached(
        Path::new(&params.library_cache),
        &base,
        &speeds,
        law,
        &opts,
        progress,
    )
    .map_err(|e| SourceError::Build(e.to_string()))?;
    let mut warnings = cached.warnings;
    if cached.status == CacheStatus::Loaded {
        warnings.insert(
            0,
            format!(
                "library loaded from the cache `{}` (nothing solved)",
                params.library_cache
            ),
        );
    }
    Ok((cached.library, warnings))
}

/// The library's state, as `/diagnostics` reports it.
#[derive(Debug, Clone, PartialEq)]
pub enum LibraryState {
    /// No library source was given and none was loaded.
    None {
        /// Why (e.g. no robot).
        reason: String,
    },
    /// Being built from `library_speeds`.
    Building {
        /// Speeds solved.
        done: usize,
        /// Speeds in all.
        total: usize,
    },
    /// In use by the stream.
    Ready {
        /// Gaits.
        gaits: usize,
        /// Speed range, m/s.
        min_mps: f64,
        /// Speed range, m/s.
        max_mps: f64,
        /// Where it came from.
        source: String,
    },
    /// The last attempt failed (an older library may still be in use).
    Failed {
        /// The error.
        message: String,
        /// Whether an older library is still in use.
        still_serving: bool,
    },
}

/// The shared library state of the node.
#[derive(Debug)]
pub struct LibraryStatus {
    state: Mutex<LibraryState>,
    hardware_id: String,
}

impl LibraryStatus {
    /// A status for the node `hardware_id` (its full name).
    pub fn new(hardware_id: &str, initial: LibraryState) -> Self {
        LibraryStatus {
            state: Mutex::new(initial),
            hardware_id: hardware_id.to_string(),
        }
    }

    /// Replace the state.
    pub fn set(&self, s: LibraryState) {
        if let Ok(mut g) = self.state.lock() {
            *g = s;
        }
    }

    /// The state now.
    pub fn get(&self) -> LibraryState {
        self.state
            .lock()
            .map(|g| g.clone())
            .unwrap_or(LibraryState::None {
                reason: "state lock poisoned".into(),
            })
    }

    /// Whether a library is (or was, before a failed attempt) in use.
    pub fn serving(&self) -> bool {
        match self.get() {
            LibraryState::Ready { .. } => true,
            LibraryState::Failed { still_serving, .. } => still_serving,
            _ => false,
        }
    }

    /// The state as a diagnostic status.
    pub fn diagnostic(&self) -> DiagnosticStatus {
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let (level, message, values) = match self.get() {
            LibraryState::None { reason } => (
                DiagnosticStatus::WARN,
                format!("no gait library: {reason}"),
                vec![kv("state", "none".into())],
            ),
            LibraryState::Building { done, total } => (
                DiagnosticStatus::OK,
                format!("building the gait library: {done}/{total} speeds solved"),
                vec![
                    kv("state", "building".into()),
                    kv("done", done.to_string()),
                    kv("total", total.to_string()),
                ],
            ),
            LibraryState::Ready {
                gaits,
                min_mps,
                max_mps,
                source,
            } => (
                DiagnosticStatus::OK,
                format!("gait library ready: {gaits} gaits over {min_mps:.4}–{max_mps:.4} m/s"),
                vec![
                    kv("state", "ready".into()),
                    kv("gaits", gaits.to_string()),
                    kv("min_speed_mps", format!("{min_mps}")),
                    kv("max_speed_mps", format!("{max_mps}")),
                    kv("source", source),
                ],
            ),
            LibraryState::Failed {
                message,
                still_serving,
            } => (
                DiagnosticStatus::ERROR,
                message,
                vec![
                    kv("state", "failed".into()),
                    kv("still_serving", still_serving.to_string()),
                ],
            ),
        };
        DiagnosticStatus {
            level,
            name: DIAGNOSTIC_NAME.into(),
            message,
            hardware_id: self.hardware_id.clone(),
            values,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "gaitopt-ros-library-{tag}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir.canonicalize().unwrap()
    }

    fn anywhere() -> LoadPolicy {
        LoadPolicy {
            root: None,
            max_bytes: 1 << 20,
        }
    }

    #[test]
    fn unknown_paths_and_corrupt_caches_are_named_errors() {
        let dir = temp_dir("named");
        let load = |p: &Path| load_path(p.to_str().unwrap(), &anywhere());
        let missing = dir.join("nope.json");
        let e = load(&missing).unwrap_err().to_string();
        assert!(e.contains("nope.json") && e.contains("no such file"), "{e}");
        let bad = dir.join("bad.json");
        std::fs::write(&bad, "{ not json").unwrap();
        let e = load(&bad).unwrap_err().to_string();
        assert!(
            e.contains("bad.json") && e.contains("not a valid cache"),
            "{e}"
        );
        // a directory that is no sweep output
        let e = load(&dir).unwrap_err().to_string();
        assert!(e.contains(dir.to_str().unwrap()), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn paths_outside_the_root_fifos_and_oversize_files_are_refused() {
        let dir = temp_dir("policy");
        let root = dir.join("libs");
        std::fs::create_dir_all(&root).unwrap();
        let policy = LoadPolicy {
            root: Some(root.clone()),
            max_bytes: 4096,
        };
        let outside = dir.join("secret.json");
        std::fs::write(&outside, "{\"password\": 1}").unwrap();
        let e = load_path(outside.to_str().unwrap(), &policy).unwrap_err();
        assert!(matches!(e, SourceError::Outside { .. }), "{e}");
        // a symlink inside that points out, and `..` out of the root
        let link = root.join("link.json");
        std::os::unix::fs::symlink(&outside, &link).unwrap();
        let e = load_path(link.to_str().unwrap(), &policy).unwrap_err();
        assert!(matches!(e, SourceError::Outside { .. }), "{e}");
        let dotdot = format!("{}/../secret.json", root.display());
        let e = load_path(&dotdot, &policy).unwrap_err();
        assert!(matches!(e, SourceError::Outside { .. }), "{e}");
        // over the size limit: refused by its size, nothing read
        let big = root.join("big.json");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(1 << 30)
            .unwrap();
        let e = load_path(big.to_str().unwrap(), &policy).unwrap_err();
        assert!(matches!(e, SourceError::TooLarge { .. }), "{e}");
        // a FIFO neither blocks nor loads
        let fifo = root.join("fifo.json");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = load_path(fifo.to_str().unwrap(), &policy).unwrap_err();
            assert!(matches!(e, SourceError::NotRegular(_)), "{e}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn diagnostic_levels_follow_the_state() {
        let s = LibraryStatus::new("/gaitopt", LibraryState::Building { done: 2, total: 5 });
        let d = s.diagnostic();
        assert_eq!(d.level, DiagnosticStatus::OK);
        assert!(d.message.contains("2/5"), "{}", d.message);
        assert_eq!(d.name, DIAGNOSTIC_NAME);
        s.set(LibraryState::Failed {
            message: "boom".into(),
            still_serving: false,
        });
        assert_eq!(s.diagnostic().level, DiagnosticStatus::ERROR);
        assert!(!s.serving());
    }
}
