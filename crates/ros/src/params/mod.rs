//! The node's parameters, declared once in `table.rs`, from which the
//! struct, the defaults, the start-up range checks, the `get_parameters`
//! values and the docs (`config/gaitopt_node.yaml`, the README's tables)
//! are generated.
//!
//! - `table`: the declaration; `declare`: the macro it uses and the
//!   descriptors ([`ParamInfo`], [`Section`], [`ParamType`]); `range`: the
//!   ranges ([`IntRange`], [`NumRange`]);
//! - `resolve`: params files and `-p` overrides → [`NodeParams`];
//! - `check`: the start-up checks and warnings;
//! - `derived`: what the parameters mean to the rest of the node;
//! - `ros`: the parameters as (read-only) ROS parameters;
//! - `docs`: the generated reference.

mod check;
mod declare;
mod derived;
mod docs;
mod range;
mod resolve;
mod ros;
mod table;

pub use check::{cores, max_solve_threads};
pub use declare::{NoRange, ParamInfo, ParamType, Section};
pub use docs::{
    markdown_reference, markdown_table, params_yaml, update_markdown_blocks, MARKDOWN_BEGIN,
    MARKDOWN_END,
};
pub use range::{IntRange, NumRange, Range};
pub use resolve::{
    key_matches_node, params_from_yaml, ParamError, MAX_PARAMS_FILE_BYTES, MAX_PARAMS_FILE_DEPTH,
};
pub use ros::{parameter_values, refuse_parameter_change};
pub use table::{
    NodeParams, MAX_CONCURRENT_SOLVES, MAX_INTERVALS, MAX_JOBS, MAX_LIBRARY_BYTES,
    MAX_LIBRARY_STEPS, MAX_RATE_HZ, MAX_REPLY_MATCH_TIMEOUT_S, MAX_REQUEST_BYTES, MAX_STARTS,
    MAX_STRIDES, MAX_THREADS, MAX_TIME_LIMIT_S, MIN_RATE_HZ, MIN_TIME_LIMIT_S, PARAMETERS,
    PARAMETER_NAMES,
};
