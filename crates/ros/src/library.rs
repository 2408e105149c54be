//! Where the setpoint stream's gait library comes from (parameter `library`,
//! parameter `library_speeds`, service `~/load_library`) and its state as a
//! `diagnostic_msgs/DiagnosticStatus` on `/diagnostics`.

use super::msgs::{DiagnosticStatus, KeyValue, OptimizeGaitRequest};
use super::params::NodeParams;
use super::request::build_spec;
use gaitopt::search::SearchOptions;
use gaitopt_sweep::reference::cache::{load_or_build_cached, read_cache, CacheStatus};
use gaitopt_sweep::reference::library::{Library, StrideLaw};
use gaitopt_sweep::reference::units::Robot;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

/// Name of the library's entry in `/diagnostics`.
pub const DIAGNOSTIC_NAME: &str = "gaitopt: gait library";

/// Why a library could not be had. The message names the file or parameter.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The path names nothing.
    #[error("library `{0}`: no such file or directory (expected a `gaitopt sweep` output directory or a library cache file)")]
    NotFound(String),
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
    /// The node's defaults do not make a library problem.
    #[error("library_speeds: the node's default problem is not valid for a library: {0}")]
    Spec(String),
    /// Building failed (a speed did not solve, …).
    #[error("building the library from library_speeds failed: {0}")]
    Build(String),
}

/// Load a library from `path`: a `gaitopt sweep` output directory, or a
/// library cache file (verified: format, version, checksum, consistency; the
/// build key it carries is not compared, since the caller chose the file).
pub fn load_path(path: &str) -> Result<Library, SourceError> {
    let p = Path::new(path);
    if p.is_dir() {
        return Library::from_sweep_dir(p).map_err(|e| SourceError::Sweep(e.to_string()));
    }
    if !p.is_file() {
        return Err(SourceError::NotFound(path.to_string()));
    }
    let cache_err = |reason: String| SourceError::Cache {
        path: path.to_string(),
        reason,
    };
    let text = std::fs::read_to_string(p).map_err(|e| cache_err(format!("unreadable: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| cache_err(format!("not JSON: {e}")))?;
    let key = v
        .get("key")
        .and_then(|k| k.as_str())
        .ok_or_else(|| cache_err("no `key` field: not a gaitopt library cache".into()))?;
    read_cache(p, key).map_err(cache_err)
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

    #[test]
    fn unknown_paths_and_corrupt_caches_are_named_errors() {
        let dir = std::env::temp_dir().join(format!(
            "gaitopt-ros-library-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("nope.json");
        let e = load_path(missing.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("nope.json") && e.contains("no such file"), "{e}");
        let bad = dir.join("bad.json");
        std::fs::write(&bad, "{ not json").unwrap();
        let e = load_path(bad.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains("not JSON"), "{e}");
        std::fs::write(&bad, "{\"format\": \"x\"}").unwrap();
        let e = load_path(bad.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("no `key`"), "{e}");
        // a directory that is no sweep output
        let e = load_path(dir.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains(dir.to_str().unwrap()), "{e}");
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
