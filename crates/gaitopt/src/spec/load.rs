//! Reading a spec from TOML text or a file, with bounded size and short
//! error messages.

use super::{ProblemSpec, SpecError};
use std::io::Read;
use std::path::Path;

/// Largest accepted problem-spec text (a config file or a TOML string), in
/// bytes: 1 MiB. A spec is a few hundred bytes; the cap keeps `--config
/// /dev/zero` (or a huge request) from being read without limit.
pub const MAX_SPEC_BYTES: usize = 1 << 20;

/// A parser message with every line clipped to 160 characters and at most
/// 20 lines (its excerpt quotes the input line, which may be huge).
pub(super) fn short_message(m: &str) -> String {
    let mut out: Vec<String> = m
        .trim()
        .lines()
        .take(20)
        .map(|l| {
            if l.chars().count() > 160 {
                let head: String = l.chars().take(160).collect();
                format!("{head}…")
            } else {
                l.to_string()
            }
        })
        .collect();
    if m.trim().lines().count() > 20 {
        out.push("…".into());
    }
    out.join("\n")
}

impl ProblemSpec {
    /// Parse a spec from TOML text (at most [`MAX_SPEC_BYTES`]). `origin`
    /// names the source in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, SpecError> {
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooLarge {
                path: origin.to_string(),
                limit: MAX_SPEC_BYTES,
            });
        }
        toml::from_str(text).map_err(|e| SpecError::Parse {
            path: origin.to_string(),
            message: short_message(&e.to_string()),
        })
    }

    /// Read and parse a TOML file (not yet validated). At most
    /// [`MAX_SPEC_BYTES`] are read, whatever the file is (`/dev/zero` too).
    pub fn from_toml_file(path: &Path) -> Result<Self, SpecError> {
        let shown = path.display().to_string();
        let io = |e| SpecError::Io {
            path: shown.clone(),
            source: e,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut bytes = Vec::new();
        file.take(MAX_SPEC_BYTES as u64 + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooLarge {
                path: shown,
                limit: MAX_SPEC_BYTES,
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| SpecError::Parse {
            path: shown.clone(),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_toml_str(&text, &shown)
    }
}
