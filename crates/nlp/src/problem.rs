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

    /// Fill starting multipliers: constraint multipliers `lambda` (length
    /// `m`) and bound multipliers `z_l`, `z_u` (length `n`, ≥ 0), in the
    /// sign convention of [`crate::Report`] (`∇f + Jᵀλ − z_l + z_u = 0`).
    /// Return `true` if filled. Read only with
    /// [`crate::Options::warm_start_init_point`]; the default fills nothing
    /// and returns `false` (the solver then estimates λ by least squares and
    /// starts z at 1). See [`WarmStarted`].
    fn initial_multipliers(&self, _lambda: &mut [f64], _z_l: &mut [f64], _z_u: &mut [f64]) -> bool {
        false
    }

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

/// A problem started warm: `inner` with the multipliers of a previous solve
/// (e.g. a neighbouring problem of a continuation) as its starting duals,
/// read by the solver when [`crate::Options::warm_start_init_point`] is set
/// (Ipopt's `warm_start_init_point`). Every other method is `inner`'s.
///
/// The multipliers are in the sign convention of [`crate::Report`]:
/// `∇f + Jᵀλ − z_l + z_u = 0` at a KKT point, `z_l, z_u ≥ 0`.
pub struct WarmStarted<'a, P: Nlp + ?Sized> {
    /// The problem.
    pub inner: &'a P,
    /// Constraint multipliers λ (length `m`).
    pub lambda: &'a [f64],
    /// Lower-bound multipliers z_l (length `n`).
    pub z_l: &'a [f64],
    /// Upper-bound multipliers z_u (length `n`).
    pub z_u: &'a [f64],
}

impl<P: Nlp + ?Sized> Nlp for WarmStarted<'_, P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        self.inner.bounds(x_l, x_u, g_l, g_u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x)
    }
    fn initial_multipliers(&self, lambda: &mut [f64], z_l: &mut [f64], z_u: &mut [f64]) -> bool {
        if self.lambda.len() != lambda.len()
            || self.z_l.len() != z_l.len()
            || self.z_u.len() != z_u.len()
        {
            return false;
        }
        lambda.copy_from_slice(self.lambda);
        z_l.copy_from_slice(self.z_l);
        z_u.copy_from_slice(self.z_u);
        true
    }
    fn objective(&self, x: &[f64]) -> f64 {
        self.inner.objective(x)
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) {
        self.inner.gradient(x, grad)
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        self.inner.constraints(x, g)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        self.inner.jacobian_values(x, values)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], values: &mut [f64]) {
        self.inner.hessian_values(x, obj_factor, lambda, values)
    }
}
