//! The on-disk library cache: JSON with a header (format, format version,
//! gaitopt version, a hash of what the library was built from, a checksum
//! of the payload). A cache is used only when every header field matches
//! and the payload re-checks; anything else — missing, truncated, not JSON,
//! another version, another problem, a flipped digit — is rebuilt, with a
//! warning for the caller, and never trusted.

use super::grid::PHASE_INTERVALS;
use super::library::{Library, LibraryError, StrideLaw};
use gaitopt::search::SearchOptions;
use gaitopt::spec::ProblemSpec;
use serde::{Deserialize, Serialize};
use std::hash::Hasher;
use std::path::Path;

/// The `format` string of a cache file.
pub const CACHE_FORMAT: &str = "gaitopt-library-cache";
/// Version of the cache layout; bump on any change to [`Library`]'s
/// serialized form or the phase grid.
pub const CACHE_FORMAT_VERSION: u32 = 3;

#[derive(Serialize, Deserialize)]
struct CacheFile {
    format: String,
    format_version: u32,
    gaitopt_version: String,
    /// xxh64 of the build inputs ([`build_key`]).
    key: String,
    /// xxh64 of the serialized library.
    checksum: String,
    library: Library,
}

/// What the cache did.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheStatus {
    /// A valid cache was loaded; nothing was solved.
    Loaded,
    /// No cache file: the library was built and written.
    Built,
    /// The cache was unusable (the reason says why) and the library rebuilt.
    Rebuilt {
        /// Why the cache was not trusted.
        reason: String,
    },
}

/// A library from [`load_or_build_cached`], with what happened to the cache.
#[derive(Debug, Clone)]
pub struct Cached {
    /// The library.
    pub library: Library,
    /// Loaded, built or rebuilt.
    pub status: CacheStatus,
    /// Warnings for the caller to show: why a cache was rebuilt, or that
    /// writing the new cache failed (the library is still good).
    pub warnings: Vec<String>,
}

fn xxh64(bytes: &[u8]) -> String {
    let mut h = twox_hash::XxHash64::with_seed(0);
    h.write(bytes);
    format!("{:016x}", h.finish())
}

/// The hash of a build's inputs: base spec, speeds (in order), stride law,
/// phase grid and cache version.
pub fn build_key(base: &ProblemSpec, speeds: &[f64], stride: &StrideLaw) -> String {
    let v = serde_json::json!({
        "base_spec": base,
        "speeds": speeds,
        "stride_law": stride,
        "phase_intervals": PHASE_INTERVALS,
        "format_version": CACHE_FORMAT_VERSION,
    });
    xxh64(v.to_string().as_bytes())
}

/// Read and verify a cache file against `key`; `Err` says why it is not
/// usable.
pub fn read_cache(path: &Path, key: &str) -> Result<Library, String> {
    read_checked(path, Some(key))
}

/// Read a cache file for display (`gaitopt library show`): every check of
/// [`read_cache`] but the build key, which only the builder knows.
pub fn read_cache_any(path: &Path) -> Result<Library, String> {
    read_checked(path, None)
}

fn read_checked(path: &Path, key: Option<&str>) -> Result<Library, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("unreadable: {e}"))?;
    parse_checked(&text, key)
}

/// [`read_cache_any`] of a cache file's text, read by the caller (which
/// may bound what it reads).
pub fn parse_cache_any(text: &str) -> Result<Library, String> {
    parse_checked(text, None)
}

fn parse_checked(text: &str, key: Option<&str>) -> Result<Library, String> {
    let file: CacheFile =
        serde_json::from_str(text).map_err(|e| format!("not a valid cache file: {e}"))?;
    if file.format != CACHE_FORMAT {
        return Err(format!("format `{}`, not `{CACHE_FORMAT}`", file.format));
    }
    if file.format_version != CACHE_FORMAT_VERSION {
        return Err(format!(
            "format version {}, this gaitopt reads {CACHE_FORMAT_VERSION}",
            file.format_version
        ));
    }
    let ours = env!("CARGO_PKG_VERSION");
    if file.gaitopt_version != ours {
        return Err(format!(
            "written by gaitopt {}, this is {ours}",
            file.gaitopt_version
        ));
    }
    if key.is_some_and(|k| k != file.key) {
        return Err("stale: built from another spec, speed list or stride law".into());
    }
    let payload = serde_json::to_vec(&file.library).map_err(|e| e.to_string())?;
    if xxh64(&payload) != file.checksum {
        return Err("checksum mismatch (the payload was altered)".into());
    }
    file.library.check().map_err(|e| e.to_string())?;
    Ok(file.library)
}

/// Write `library` as a cache file for `key` (to a temporary file, then
/// renamed, so a reader never sees half a cache).
pub fn write_cache(path: &Path, key: &str, library: &Library) -> Result<(), LibraryError> {
    let io = |e: String| LibraryError::Io {
        path: path.display().to_string(),
        message: e,
    };
    let payload = serde_json::to_vec(library).map_err(|e| io(e.to_string()))?;
    let file = CacheFile {
        format: CACHE_FORMAT.into(),
        format_version: CACHE_FORMAT_VERSION,
        gaitopt_version: env!("CARGO_PKG_VERSION").into(),
        key: key.into(),
        checksum: xxh64(&payload),
        library: library.clone(),
    };
    let bytes = serde_json::to_vec(&file).map_err(|e| io(e.to_string()))?;
    crate::journal::write_atomic(path, &bytes).map_err(|e| io(format!("{e:#}")))
}

/// The library for (`base`, `speeds`, `stride`) from the cache at `cache`
/// when it is valid for exactly these inputs, else built with
/// [`Library::build`] and written there. A stale or corrupt cache is rebuilt
/// (status [`CacheStatus::Rebuilt`], with a warning); a failed write is a
/// warning, not an error.
pub fn load_or_build_cached(
    cache: &Path,
    base: &ProblemSpec,
    speeds: &[f64],
    stride: StrideLaw,
    opts: &SearchOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Cached, LibraryError> {
    // bad inputs are errors before the cache is looked at
    Library::specs(base, speeds, stride)?;
    let key = build_key(base, speeds, &stride);
    let mut warnings = Vec::new();
    let status = if cache.exists() {
        match read_cache(cache, &key) {
            Ok(library) => {
                return Ok(Cached {
                    library,
                    status: CacheStatus::Loaded,
                    warnings,
                })
            }
            Err(reason) => {
                warnings.push(format!(
                    "library cache {} not used ({reason}); rebuilding",
                    cache.display()
                ));
                CacheStatus::Rebuilt { reason }
            }
        }
    } else {
        CacheStatus::Built
    };
    let library = Library::build(base, speeds, stride, opts, progress)?;
    if let Err(e) = write_cache(cache, &key, &library) {
        warnings.push(format!("library cache not written: {e}"));
    }
    Ok(Cached {
        library,
        status,
        warnings,
    })
}
