//! gaitopt: energy-optimal gaits of simple biped models (Srinivasan 2011).
//!
//! The data flows one way: [`spec::ProblemSpec`] → [`transcription`] (a sparse
//! NLP) → [`nlp`] (interior-point solver) → [`solution::Gait`] → front ends;
//! [`transition`] solves the strides between two such gaits the same way.

pub use gaitopt_nlp as nlp;

pub mod cost;
pub mod gait;
pub mod model;
pub mod resimulate;
pub mod search;
pub mod solution;
pub mod spec;
pub mod thread_pool;
pub mod transcription;
pub mod transition;
