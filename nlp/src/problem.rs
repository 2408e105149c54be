//! The problem interface the solver sees, in the style of IPOPT's TNLP.
//!
//! ```text
//!     minimise    f(x)
//!     subject to  g_l <= g(x) <= g_u
//!                 x_l <= x    <= x_u
//! ```
//!
//! Bounds may be infinite (`f64::INFINITY` / `f64::NEG_INFINITY`); a row with
//! `g_l == g_u` is an equality. Sparsity patterns are fixed for the lifetime of
//! the problem: the solver asks for them once per solve and then only asks for
//! values, in the same order.

/// A nonlinear program with exact first and second derivatives.
///
/// Sparse structures are lists of `(row, col)` index pairs. **Duplicate entries
/// are allowed and are summed**, which lets a transcription emit overlapping
/// per-element blocks without merging them itself.
pub trait Nlp {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;

    /// Number of constraints `m` (rows of `g`).
    fn num_constraints(&self) -> usize;

    /// Fill variable bounds (`x_l`, `x_u`, length `n`) and constraint bounds
    /// (`g_l`, `g_u`, length `m`). Use infinities for absent bounds.
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]);

    /// Fill the starting point (length `n`). It need not be feasible nor
    /// inside the bounds; the solver moves it inside.
    fn initial_point(&self, x: &mut [f64]);

    /// Objective value `f(x)`.
    fn objective(&self, x: &[f64]) -> f64;

    /// Dense objective gradient `∇f(x)` (length `n`).
    fn gradient(&self, x: &[f64], grad: &mut [f64]);

    /// Constraint values `g(x)` (length `m`).
    fn constraints(&self, x: &[f64], g: &mut [f64]);

    /// Sparsity of the constraint Jacobian `∂g/∂x`: `(row < m, col < n)`.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;

    /// Jacobian values, one per entry of [`Nlp::jacobian_structure`], same order.
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]);

    /// Sparsity of the Lagrangian Hessian, **lower triangle only**:
    /// entries `(row, col)` with `row >= col`.
    fn hessian_structure(&self) -> Vec<(usize, usize)>;

    /// Values of `∇²(σ f(x) + Σ_i λ_i g_i(x))`, one per entry of
    /// [`Nlp::hessian_structure`], same order. `obj_factor` is σ.
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]);
}
