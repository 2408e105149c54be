//! Sparse LDLᵀ back ends of the KKT system ([`crate::kkt`]): one interface,
//! two implementations chosen by [`crate::Options::linear_solver`].
//!
//! Both factor `P K Pᵀ = L D Lᵀ` (P the AMD ordering of K's pattern) by the
//! up-looking QDLDL algorithm without pivoting, which exists for the
//! quasi-definite K that the δ_c block and the inertia correction's δ_w
//! make. [`StaticLdl`] computes each row's elimination reach once per
//! sparsity pattern instead of at every factorisation and does the same
//! floating-point operations in the same order, so the factors and
//! solutions agree bit for bit, except in its tail groups (dense border
//! rows factorised as one block, the same operations in another order,
//! equal to rounding).

mod qdldl;
mod static_ldl;

pub(crate) use qdldl::Qdldl;
pub(crate) use static_ldl::{StaticLdl, StaticSymbolic};

/// The numeric part of an LDLᵀ factorisation of one fixed pattern: the
/// upper-triangle CSC of K it was built on, values addressed by their slot
/// in that CSC's `rowval`.
pub(crate) trait Ldl: Send {
    /// Set K's values at the slots `idx` (in the caller's CSC) to `vals`.
    fn update_values(&mut self, idx: &[usize], vals: &[f64]);
    /// Set all of K's values (`vals[i]` at the caller's slot i).
    fn load(&mut self, vals: &[f64]);
    /// Factorise the current values; `false` on a zero pivot.
    fn refactor(&mut self) -> bool;
    /// Number of positive entries of D of the last factorisation.
    fn positive_inertia(&self) -> usize;
    /// Whether every entry of D of the last factorisation is finite.
    fn d_finite(&self) -> bool;
    /// Solve `K x = b` in place with the last factorisation.
    fn solve(&mut self, b: &mut [f64]);
}

/// Which sparse LDLᵀ factors the KKT systems ([`crate::Options::linear_solver`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LinearSolver {
    /// QDLDL's up-looking algorithm with each row's elimination reach and
    /// the place of every entry of L computed once per sparsity pattern
    /// (kept with the pattern for the next start), and the dense border rows
    /// at the end of the order factorised in groups: the same factors as
    /// [`LinearSolver::Qdldl`], bit for bit outside the groups and to
    /// rounding in them, 1.3–1.5× faster numeric factorisations on the gait
    /// KKT matrices (crates/nlp/README.md).
    StaticLdl,
    /// Clarabel's QDLDL, which walks the elimination tree for every row of
    /// every factorisation.
    Qdldl,
}
