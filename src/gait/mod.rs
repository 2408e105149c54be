//! Gait structure vocabulary.
pub mod structure;
