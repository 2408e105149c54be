//! Internal slack reformulation of the user problem (W&B 2006 §3.4):
//!
//! ```text
//!   min  σ_f f(x)   s.t.  c_i(x) = σ_i (g_i(x) − g_l,i) = 0        (equality rows)
//!                         c_i(x,s) = σ_i g_i(x) − s_k = 0         (inequality rows)
//!                         x_l <= x <= x_u,  σ_i g_l,i <= s_k <= σ_i g_u,i
//! ```
//!
//! with gradient-based scale factors σ. Variables with `x_l == x_u` are
//! removed (kept fixed at their value, Ipopt's `fixed_variable_treatment =
//! make_parameter`); their bound multipliers are recovered at the end from the
//! stationarity residual. Internal primal variables are `v = (x_free, s)`.
//! All finite bounds are relaxed by `bound_relax · max(1, |bound|)` (Ipopt's
//! `bound_relax_factor`, 1e-8); the final `x` is projected back.

use std::cell::RefCell;

use crate::problem::Nlp;
use crate::scaling;
use crate::status::SolveError;

/// Bounds at or beyond this magnitude are treated as infinite (Ipopt's
/// `nlp_lower_bound_inf` / `nlp_upper_bound_inf`).
pub(crate) const INF_BOUND: f64 = 1e19;

pub(crate) struct Problem<'a> {
    pub nlp: &'a dyn Nlp,
    pub n_user: usize,
    pub m: usize,
    /// internal x index -> user index
    pub free: Vec<usize>,
    pub nx: usize,
    pub ns: usize,
    pub nv: usize,
    /// slack k -> row
    pub slack_row: Vec<usize>,
    /// row -> slack k (usize::MAX for equality rows)
    pub row_slack: Vec<usize>,
    /// relaxed internal bounds
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub g_l: Vec<f64>,
    pub g_u: Vec<f64>,
    pub obj_scale: f64,
    pub row_scale: Vec<f64>,
    /// user starting point (fixed variables at their value)
    pub x0_user: Vec<f64>,
    /// internal Jacobian structure (user entries on free columns, then slacks)
    pub jac: Vec<(usize, usize)>,
    /// where each internal user-Jacobian entry comes from in the user's values
    jac_src: Runs,
    /// per internal user-Jacobian entry, its row's scale σ_i (row-major
    /// lookups `row_scale[jac[k].0]` at every evaluation cost a gather)
    jac_scale: Vec<f64>,
    pub hess: Vec<(usize, usize)>,
    /// where each internal Hessian entry comes from in the user's values
    hess_src: Runs,
    n_user_jac: usize,
    n_user_hess: usize,
    scratch: RefCell<Scratch>,
}

struct Scratch {
    x: Vec<f64>,
    grad: Vec<f64>,
    g: Vec<f64>,
    jac: Vec<f64>,
    hess: Vec<f64>,
    lam: Vec<f64>,
}

impl<'a> Problem<'a> {
    /// Validate the user problem and build the reformulation.
    pub fn new(
        nlp: &'a dyn Nlp,
        max_gradient: Option<f64>,
        bound_relax: f64,
    ) -> Result<Self, SolveError> {
        let n = nlp.num_variables();
        let m = nlp.num_constraints();
        if n == 0 {
            return Err(SolveError::NoVariables);
        }
        let UserBounds { x_l, x_u, g_l, g_u } = UserBounds::of(nlp, n, m)?;
        let (user_jac, user_hess) = user_patterns(nlp, n, m)?;
        let mut x0 = vec![0.0; n];
        nlp.initial_point(&mut x0);
        if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFiniteInitialPoint { index: i });
        }
        let mut free = Vec::with_capacity(n);
        let mut user_to_free = vec![usize::MAX; n];
        for i in 0..n {
            if x_l[i] == x_u[i] {
                x0[i] = x_l[i];
            } else {
                user_to_free[i] = free.len();
                free.push(i);
            }
        }
        let nx = free.len();
        let mut slack_row = Vec::new();
        let mut row_slack = vec![usize::MAX; m];
        for i in 0..m {
            if g_l[i] != g_u[i] {
                row_slack[i] = slack_row.len();
                slack_row.push(i);
            }
        }
        let ns = slack_row.len();
        let nv = nx + ns;

        // Scaling at the starting point clipped into the bounds.
        let mut xs = x0.clone();
        for i in 0..n {
            xs[i] = xs[i].clamp(x_l[i], x_u[i]);
        }
        let (obj_scale, row_scale) = match max_gradient {
            Some(mg) => scales(nlp, &xs, &user_jac, m, mg)?,
            None => (1.0, vec![1.0; m]),
        };

        let relax = |b: f64, sign: f64| {
            if b.is_finite() {
                b + sign * bound_relax * b.abs().max(1.0)
            } else {
                b
            }
        };
        let mut lo = Vec::with_capacity(nv);
        let mut hi = Vec::with_capacity(nv);
        for &i in &free {
            lo.push(relax(x_l[i], -1.0));
            hi.push(relax(x_u[i], 1.0));
        }
        for &r in &slack_row {
            lo.push(relax(g_l[r] * row_scale[r], -1.0));
            hi.push(relax(g_u[r] * row_scale[r], 1.0));
        }

        let (n_user_jac, n_user_hess) = (user_jac.len(), user_hess.len());
        let (jac, jac_src) = internal_jacobian(user_jac, &user_to_free, &slack_row, nx);
        let (hess, hess_src) = internal_hessian(user_hess, &user_to_free);
        let jac_scale: Vec<f64> = jac[..jac_src.len()]
            .iter()
            .map(|&(r, _)| row_scale[r])
            .collect();
        let (jac_src, hess_src) = (Runs::new(&jac_src), Runs::new(&hess_src));
        let scratch = Scratch {
            x: x0.clone(),
            grad: vec![0.0; n],
            g: vec![0.0; m],
            jac: vec![0.0; n_user_jac],
            // unused when the user's Hessian values are the internal ones
            hess: if hess_src.is_identity(n_user_hess) {
                Vec::new()
            } else {
                vec![0.0; n_user_hess]
            },
            lam: vec![0.0; m],
        };
        Ok(Problem {
            nlp,
            n_user: n,
            m,
            free,
            nx,
            ns,
            nv,
            slack_row,
            row_slack,
            lo,
            hi,
            g_l,
            g_u,
            obj_scale,
            row_scale,
            x0_user: x0,
            n_user_jac,
            n_user_hess,
            jac,
            jac_src,
            jac_scale,
            hess,
            hess_src,
            scratch: RefCell::new(scratch),
        })
    }

    /// Internal `v` (length nv) -> user `x` (length n).
    pub fn user_x(&self, v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.x0_user);
        for (k, &i) in self.free.iter().enumerate() {
            out[i] = v[k];
        }
    }

    fn load_x(&self, sc: &mut Scratch, v: &[f64]) {
        for (k, &i) in self.free.iter().enumerate() {
            sc.x[i] = v[k];
        }
    }

    pub fn eval_f(&self, v: &[f64]) -> f64 {
        let mut sc = self.scratch.borrow_mut();
        self.load_x(&mut sc, v);
        self.obj_scale * self.nlp.objective(&sc.x)
    }

    pub fn eval_grad(&self, v: &[f64], out: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.load_x(sc, v);
        self.nlp.gradient(&sc.x, &mut sc.grad);
        for (k, &i) in self.free.iter().enumerate() {
            out[k] = self.obj_scale * sc.grad[i];
        }
        for o in out[self.nx..].iter_mut() {
            *o = 0.0;
        }
    }

    pub fn eval_c(&self, v: &[f64], out: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.load_x(sc, v);
        self.nlp.constraints(&sc.x, &mut sc.g);
        for i in 0..self.m {
            let k = self.row_slack[i];
            out[i] = if k == usize::MAX {
                self.row_scale[i] * (sc.g[i] - self.g_l[i])
            } else {
                self.row_scale[i] * sc.g[i] - v[self.nx + k]
            };
        }
    }

    pub fn eval_jac(&self, v: &[f64], out: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.load_x(sc, v);
        if self.n_user_jac > 0 {
            self.nlp.jacobian_values(&sc.x, &mut sc.jac);
        }
        let nu = self.jac_scale.len();
        for &(dst, src, len) in &self.jac_src.0 {
            let (o, u) = (&mut out[dst..dst + len], &sc.jac[src..src + len]);
            for ((o, &s), &u) in o.iter_mut().zip(&self.jac_scale[dst..dst + len]).zip(u) {
                *o = s * u;
            }
        }
        for o in out[nu..].iter_mut() {
            *o = -1.0;
        }
    }

    /// Values of `∇²(σ σ_f f + Σ y_i c_i)` on [`Problem::hess`].
    pub fn eval_hess(&self, v: &[f64], sigma: f64, y: &[f64], out: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let sc = &mut *guard;
        self.load_x(sc, v);
        for i in 0..self.m {
            sc.lam[i] = y[i] * self.row_scale[i];
        }
        if self.hess_src.is_identity(self.n_user_hess) {
            // no entry dropped: the user writes the internal values directly
            if self.n_user_hess > 0 {
                let out = &mut out[..self.n_user_hess];
                self.nlp
                    .hessian_values(&sc.x, sigma * self.obj_scale, &sc.lam, out);
            }
            return;
        }
        self.nlp
            .hessian_values(&sc.x, sigma * self.obj_scale, &sc.lam, &mut sc.hess);
        for &(dst, src, len) in &self.hess_src.0 {
            out[dst..dst + len].copy_from_slice(&sc.hess[src..src + len]);
        }
    }
}

/// The user's bounds, with Ipopt's infinity convention applied.
struct UserBounds {
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
}

impl UserBounds {
    /// Read and validate the bounds of `nlp` (`n` variables, `m` rows).
    fn of(nlp: &dyn Nlp, n: usize, m: usize) -> Result<UserBounds, SolveError> {
        let mut x_l = vec![f64::NEG_INFINITY; n];
        let mut x_u = vec![f64::INFINITY; n];
        let mut g_l = vec![f64::NEG_INFINITY; m];
        let mut g_u = vec![f64::INFINITY; m];
        nlp.bounds(&mut x_l, &mut x_u, &mut g_l, &mut g_u);
        // Ipopt convention: |bound| >= 1e19 means "no bound".
        for b in x_l.iter_mut().chain(g_l.iter_mut()) {
            if *b <= -INF_BOUND {
                *b = f64::NEG_INFINITY;
            }
        }
        for b in x_u.iter_mut().chain(g_u.iter_mut()) {
            if *b >= INF_BOUND {
                *b = f64::INFINITY;
            }
        }
        let bad = |l: f64, u: f64| {
            l.is_nan() || u.is_nan() || l > u || l == f64::INFINITY || u == f64::NEG_INFINITY
        };
        for i in 0..n {
            let (l, u) = (x_l[i], x_u[i]);
            if bad(l, u) {
                return Err(SolveError::InvalidVariableBounds {
                    index: i,
                    lower: l,
                    upper: u,
                });
            }
        }
        for i in 0..m {
            let (l, u) = (g_l[i], g_u[i]);
            if bad(l, u) {
                return Err(SolveError::InvalidConstraintBounds {
                    index: i,
                    lower: l,
                    upper: u,
                });
            }
        }
        Ok(UserBounds { x_l, x_u, g_l, g_u })
    }
}

/// The user's Jacobian and Hessian patterns, validated: indices in range,
/// the Hessian in the lower triangle.
type Patterns = (Vec<(usize, usize)>, Vec<(usize, usize)>);

fn user_patterns(nlp: &dyn Nlp, n: usize, m: usize) -> Result<Patterns, SolveError> {
    let user_jac = nlp.jacobian_structure();
    for (k, &(r, c)) in user_jac.iter().enumerate() {
        if r >= m || c >= n {
            return Err(SolveError::JacobianIndexOutOfRange {
                index: k,
                row: r,
                col: c,
                m,
                n,
            });
        }
    }
    let user_hess = nlp.hessian_structure();
    for (k, &(r, c)) in user_hess.iter().enumerate() {
        if r >= n || c >= n {
            return Err(SolveError::HessianIndexOutOfRange {
                index: k,
                row: r,
                col: c,
                n,
            });
        }
        if r < c {
            return Err(SolveError::HessianUpperTriangle {
                index: k,
                row: r,
                col: c,
            });
        }
    }
    Ok((user_jac, user_hess))
}

/// The objective and row scale factors for gradients of at most
/// `max_gradient` at `xs`.
fn scales(
    nlp: &dyn Nlp,
    xs: &[f64],
    user_jac: &[(usize, usize)],
    m: usize,
    max_gradient: f64,
) -> Result<(f64, Vec<f64>), SolveError> {
    let n = xs.len();
    let mut grad = vec![0.0; n];
    nlp.gradient(xs, &mut grad);
    if grad.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFiniteAtStart { what: "gradient" });
    }
    let mut jv = vec![0.0; user_jac.len()];
    nlp.jacobian_values(xs, &mut jv);
    if jv.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFiniteAtStart { what: "jacobian" });
    }
    Ok((
        scaling::objective_scale(&grad, max_gradient),
        scaling::row_scales(m, n, user_jac, &jv, max_gradient),
    ))
}

/// The internal Jacobian pattern, in the user pattern's memory (entries on
/// free columns move down in place, k' <= k; the slack columns follow), and
/// the user entry each internal one comes from.
fn internal_jacobian(
    mut jac: Vec<(usize, usize)>,
    user_to_free: &[usize],
    slack_row: &[usize],
    nx: usize,
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut src = Vec::with_capacity(jac.len());
    for k in 0..jac.len() {
        let (r, c) = jac[k];
        let f = user_to_free[c];
        if f != usize::MAX {
            jac[src.len()] = (r, f);
            src.push(k);
        }
    }
    jac.truncate(src.len());
    jac.extend(slack_row.iter().enumerate().map(|(k, &r)| (r, nx + k)));
    (jac, src)
}

/// The internal Hessian pattern (entries between free variables), in place
/// as [`internal_jacobian`], and the user entry each comes from.
fn internal_hessian(
    mut hess: Vec<(usize, usize)>,
    user_to_free: &[usize],
) -> (Vec<(usize, usize)>, Vec<usize>) {
    let mut src = Vec::with_capacity(hess.len());
    for k in 0..hess.len() {
        let (r, c) = hess[k];
        let (fr, fc) = (user_to_free[r], user_to_free[c]);
        if fr != usize::MAX && fc != usize::MAX {
            hess[src.len()] = (fr, fc);
            src.push(k);
        }
    }
    hess.truncate(src.len());
    (hess, src)
}

/// An increasing index map `dst k -> src[k]` as maximal runs of consecutive
/// sources `(dst, src, len)`: entries dropped for fixed variables are few, so
/// the values move in a handful of block copies instead of one gather per
/// entry at every evaluation.
struct Runs(Vec<(usize, usize, usize)>);

impl Runs {
    fn new(src: &[usize]) -> Self {
        let mut runs = Vec::new();
        let mut k = 0;
        while k < src.len() {
            let (d, s) = (k, src[k]);
            k += 1;
            while k < src.len() && src[k] == s + (k - d) {
                k += 1;
            }
            runs.push((d, s, k - d));
        }
        Runs(runs)
    }

    /// Whether the map is `k -> k` for all `n` user entries.
    fn is_identity(&self, n: usize) -> bool {
        match self.0.as_slice() {
            [] => n == 0,
            [(0, 0, len)] => *len == n,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Runs;

    #[test]
    fn runs_cover_an_increasing_map_exactly() {
        // entries 2 and 5 of 8 dropped (on a fixed variable)
        let src = [0, 1, 3, 4, 6, 7];
        let r = Runs::new(&src);
        assert_eq!(r.0, vec![(0, 0, 2), (2, 3, 2), (4, 6, 2)]);
        assert!(!r.is_identity(8));
        let mut rebuilt = vec![usize::MAX; src.len()];
        for &(d, s, len) in &r.0 {
            for i in 0..len {
                rebuilt[d + i] = s + i;
            }
        }
        assert_eq!(rebuilt, src);
        assert!(Runs::new(&[0, 1, 2]).is_identity(3));
        // a prefix of the user entries is not all of them
        assert!(!Runs::new(&[0, 1, 2]).is_identity(4));
        assert!(Runs::new(&[]).is_identity(0));
        assert!(!Runs::new(&[]).is_identity(1));
    }
}
