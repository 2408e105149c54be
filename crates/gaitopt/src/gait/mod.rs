//! Gait vocabulary: primary structures and what a solved gait actually is.
pub mod classify;
pub mod structure;

pub use classify::GaitClass;
