//! Why a request cannot be solved as asked.

use gaitopt::spec::SpecError;

/// Why a request cannot be solved as asked.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// `options` is not a TOML table.
    #[error("invalid `options`: not a TOML table of ProblemSpec fields: {0}")]
    Options(String),
    /// A typed field cannot be represented (e.g. a seed beyond TOML's i64).
    #[error("invalid `{field}` = {value}: {allowed}")]
    Field {
        /// The request field.
        field: &'static str,
        /// Its value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The merged fields do not form a `ProblemSpec` (unknown model, unknown
    /// key, wrong type, missing speed, …).
    #[error("invalid request: {0}")]
    Spec(String),
    /// A field is out of range.
    #[error("{0}")]
    Invalid(#[from] SpecError),
    /// The request asks for more work than the node allows.
    #[error("`{field}` = {value} is over the node's limit of {limit} (parameter {parameter})")]
    Limit {
        /// The request field (or `structures × starts`).
        field: &'static str,
        /// What was asked.
        value: usize,
        /// The limit.
        limit: usize,
        /// The node parameter that sets the limit.
        parameter: &'static str,
    },
    /// A string field, or the whole request, is longer than allowed.
    #[error("`{field}` is {bytes} bytes long, more than the {limit} allowed ({why})")]
    TooLong {
        /// The request field, or `request` for all strings together.
        field: &'static str,
        /// Its length in bytes.
        bytes: usize,
        /// The limit in bytes.
        limit: usize,
        /// Where the limit comes from.
        why: &'static str,
    },
}
