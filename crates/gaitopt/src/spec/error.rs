//! Why a spec cannot be used: a field out of range, or a file that cannot
//! be read or parsed.

/// A field of the spec that failed validation, or a spec that failed to load.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// A field is out of its allowed range or not a number.
    #[error("invalid `{field}` = {value}: {allowed}")]
    Invalid {
        /// The field's name as in TOML.
        field: &'static str,
        /// The offending value, printed.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A field name that no spec has.
    #[error("unknown field `{field}`, expected one of: {}", known_fields())]
    Unknown {
        /// The name given.
        field: String,
    },
    /// The config file could not be read.
    #[error("cannot read config `{path}`: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The config text is larger than [`MAX_SPEC_BYTES`].
    #[error(
        "config `{path}`: larger than {limit} bytes (1 MiB); a problem spec is a small TOML file"
    )]
    TooLarge {
        /// The path given.
        path: String,
        /// The cap in bytes.
        limit: usize,
    },
    /// The config file is not valid TOML for a problem spec.
    #[error("config `{path}`: {message}")]
    Parse {
        /// The path given.
        path: String,
        /// The TOML parser's message (names the key and line).
        message: String,
    },
}

/// `Ok` when `value` is finite and in (lo, hi] (`lo_open`) or [lo, hi].
pub(super) fn check_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<(), SpecError> {
    let ok = value.is_finite() && (if lo_open { value > lo } else { value >= lo }) && value <= hi;
    if ok {
        Ok(())
    } else {
        let open = if lo_open { "(" } else { "[" };
        Err(SpecError::Invalid {
            field,
            value: format!("{value}"),
            allowed: format!("must be a finite number in {open}{lo}, {hi}]"),
        })
    }
}

/// `Err(SpecError::Invalid)` naming `field`, its `value` and what is allowed.
pub(super) fn invalid<T>(
    field: &'static str,
    value: impl ToString,
    allowed: impl Into<String>,
) -> Result<T, SpecError> {
    Err(SpecError::Invalid {
        field,
        value: value.to_string(),
        allowed: allowed.into(),
    })
}

/// The names a spec field can be set by, for messages.
fn known_fields() -> String {
    let mut v: Vec<&str> = super::wire::FlatSpec::FIELDS.to_vec();
    v.extend(super::wire::MODEL_FIELDS);
    v.join(", ")
}
