//! Primal-dual augmented KKT system (W&B 2006 eq. (13)) on a sparse LDLᵀ
//! ([`crate::linsolve`]).
//!
//! ```text
//!     K = [ W + Σ + δ_w I    Jᵀ    ]   over (x, s | y)
//!         [ J              −δ_c I  ]
//! ```
//!
//! The sparsity pattern (upper triangle, CSC, every diagonal stored) is built
//! once; every Hessian / Jacobian triplet (duplicates included) and every
//! diagonal is mapped to its nonzero slot. Each factorization writes the
//! values, calls `update_values` + `refactor`, and reads the inertia from the
//! number of positive pivots (no dynamic regularisation: the signs of D are
//! the inertia). Inertia correction follows
//! W&B 2006 §3.1, Algorithm IC, except that after a Newton matrix that
//! needed δ_w > 0 the δ_w = 0 trial is skipped and the first trial is
//! κ_w⁻ δ_w^last (while that is ≥ 1e-12): the Hessian of the next iterate
//! is then nearly always still indefinite, and the failed trial cost one
//! refactorisation per iteration.

use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;

use crate::linsolve::{Ldl, LinearSolver, Qdldl, StaticLdl, StaticSymbolic};

/// Algorithm IC constants (W&B 2006 §3.1).
const DELTA_W_0: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS: f64 = 8.0;
const KAPPA_W_PLUS_BAR: f64 = 100.0;
/// Smallest first trial κ_w⁻ δ_w^last that skips the δ_w = 0 trial (see
/// [`KktSystem::factorize`]): below it the shift is negligible and the
/// endgame gets the unperturbed Newton step again.
const DELTA_W_SKIP_FLOOR: f64 = 1e-12;
/// Constant dual regularisation; always > 0 so that rank-deficient Jacobians
/// never give a singular K (refinement is done against K with δ_c = 0).
const DELTA_C: f64 = 1e-8;

/// max |v| and whether every v is finite, in one pass over four independent
/// lanes (a single `f64::max` chain is serial and was a third of the
/// assembly). v·0 is NaN exactly when v is ±∞ or NaN; `>` keeps the old
/// value on NaN, so the maximum is that of the finite entries.
fn max_abs_and_finite(vals: &[f64]) -> (f64, bool) {
    let mut mx = [0.0f64; 4];
    let mut poison = [0.0f64; 4];
    let chunks = vals.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            let a = c[k].abs();
            mx[k] = if a > mx[k] { a } else { mx[k] };
            poison[k] += c[k] * 0.0;
        }
    }
    for (k, v) in rest.iter().enumerate() {
        let a = v.abs();
        mx[k] = if a > mx[k] { a } else { mx[k] };
        poison[k] += v * 0.0;
    }
    let m = mx[0].max(mx[1]).max(mx[2].max(mx[3]));
    let p = poison[0] + poison[1] + poison[2] + poison[3];
    (m, !p.is_nan())
}

pub(crate) struct KktSystem {
    nv: usize,
    dim: usize,
    /// The pattern, shared with the symbolic cache: K's CSC and the slot
    /// of every diagonal, Hessian and Jacobian entry ([`Symbolic::slot_of`]).
    sym: Arc<Symbolic>,
    /// Hessian entries (the slots `dim..dim + n_hess` of `sym.slot_of`).
    n_hess: usize,
    vals: Vec<f64>,
    factor: Box<dyn Ldl>,
    // work vectors for refinement
    b: Vec<f64>,
    r: Vec<f64>,
    d: Vec<f64>,
    xt: Vec<f64>,
    /// `δ_w` used in the current factorization.
    pub delta_w: f64,
    /// `δ_w^last` (W&B Algorithm IC).
    delta_w_last: f64,
    /// Scratch for the primal diagonal values.
    diag_tmp: Vec<f64>,
    /// δ_w currently added to the values loaded into the factorisation.
    loaded_delta_w: f64,
    /// max |K_ij|, for the refinement's relative residual.
    vals_max: f64,
    /// Whether the last Newton factorisation (with a Hessian) needed δ_w > 0.
    last_newton_shifted: bool,
    pub factorizations: usize,
    pub inertia_corrections: usize,
    pub time: Duration,
    pub max_refinement: usize,
}

/// The symbolic part of a KKT system, a function of the Hessian and
/// Jacobian patterns alone: the upper-triangle CSC pattern, where each
/// source entry lands, the AMD ordering and [`StaticLdl`]'s symbolic
/// factorisation. Every start of one gait
/// structure has the same patterns, and building this took about 10 % of a
/// fig. 4d start (AMD 3 %), so it is kept for the next start
/// ([`SYMBOLIC_CACHE_SIZE`] patterns, most recent first).
struct Symbolic {
    nv: usize,
    m: usize,
    hess: Vec<(usize, usize)>,
    jac: Vec<(usize, usize)>,
    colptr: Vec<usize>,
    /// Rows of K's upper triangle, 32-bit: [`KktSystem::mul_k0`] streams
    /// them in every refinement residual.
    rowval: Vec<u32>,
    /// Slot in `rowval` of each source: the dim diagonals, then the
    /// Hessian, then the Jacobian entries.
    slot_of: Vec<usize>,
    /// AMD ordering of the pattern (new → old), the one QDLDL computes
    /// itself (default `amd` control).
    perm: OnceLock<Vec<usize>>,
    static_ldl: OnceLock<Arc<StaticSymbolic>>,
}

/// Patterns kept by [`Symbolic`]'s cache: a search's structures (3 to 6)
/// and the restoration phase's, with room to spare. About 5–6 MB each at
/// 240 intervals with [`StaticLdl`]'s part, so the count alone would let a
/// long-running node keep a few hundred MB after large requests (1000
/// intervals): [`SYMBOLIC_CACHE_BYTES`] bounds the total too.
pub const SYMBOLIC_CACHE_SIZE: usize = 8;

/// Byte budget of [`Symbolic`]'s cache: the oldest patterns are dropped
/// while the kept ones exceed it (the newest is always kept).
pub const SYMBOLIC_CACHE_BYTES: usize = 64 << 20;

static SYMBOLIC: Mutex<Vec<Arc<Symbolic>>> = Mutex::new(Vec::new());

/// The cached symbolic part of exactly these patterns, if any (compared
/// entry by entry: no hash can alias two patterns).
fn symbolic_lookup(
    nv: usize,
    m: usize,
    hess: &[(usize, usize)],
    jac: &[(usize, usize)],
) -> Option<Arc<Symbolic>> {
    let mut cache = SYMBOLIC.lock().unwrap_or_else(|e| e.into_inner());
    let i = cache
        .iter()
        .position(|s| s.nv == nv && s.m == m && s.hess == hess && s.jac == jac)?;
    let s = cache.remove(i);
    cache.insert(0, s.clone());
    Some(s)
}

/// Keep `s` first, unless an equal pattern was kept meanwhile (starts of
/// one structure that began together each built their own), then drop the
/// oldest patterns beyond [`SYMBOLIC_CACHE_SIZE`] or [`SYMBOLIC_CACHE_BYTES`].
fn symbolic_insert(s: Arc<Symbolic>) {
    let mut cache = SYMBOLIC.lock().unwrap_or_else(|e| e.into_inner());
    if cache
        .iter()
        .any(|c| c.nv == s.nv && c.m == s.m && c.hess == s.hess && c.jac == s.jac)
    {
        return;
    }
    cache.insert(0, s);
    cache.truncate(SYMBOLIC_CACHE_SIZE);
    let mut total: usize = cache.iter().map(|c| c.bytes()).sum();
    while cache.len() > 1 && total > SYMBOLIC_CACHE_BYTES {
        total -= cache.pop().map_or(0, |c| c.bytes());
    }
}

impl Symbolic {
    fn build(nv: usize, m: usize, hess: &[(usize, usize)], jac: &[(usize, usize)]) -> Symbolic {
        let dim = nv + m;
        // Sources: 0..dim diagonals, then Hessian, then Jacobian triplets, each
        // mapped to an upper-triangle (row, col). Bucket by column (counting
        // sort), then sort each column by row and merge duplicates.
        let nsrc = dim + hess.len() + jac.len();
        let upper = |src: usize| -> (usize, usize) {
            if src < dim {
                (src, src)
            } else if src < dim + hess.len() {
                // lower (r, c), r >= c  ->  upper (row c, col r)
                let (r, c) = hess[src - dim];
                (c, r)
            } else {
                // J at (nv + r, c)  ->  upper (row c, col nv + r)
                let (r, c) = jac[src - dim - hess.len()];
                (c, nv + r)
            }
        };
        let mut count = vec![0usize; dim + 1];
        for src in 0..nsrc {
            count[upper(src).1 + 1] += 1;
        }
        for c in 0..dim {
            count[c + 1] += count[c];
        }
        let mut bucket = vec![(0usize, 0usize); nsrc];
        let mut fill = count.clone();
        for src in 0..nsrc {
            let (r, c) = upper(src);
            bucket[fill[c]] = (r, src);
            fill[c] += 1;
        }
        let mut slot_of = vec![0usize; nsrc];
        let mut colptr = vec![0usize; dim + 1];
        let mut rowval: Vec<u32> = Vec::with_capacity(nsrc);
        for c in 0..dim {
            let col = &mut bucket[count[c]..count[c + 1]];
            col.sort_unstable();
            let mut last = usize::MAX;
            for &(r, src) in col.iter() {
                if r != last {
                    rowval.push(r as u32);
                    last = r;
                }
                slot_of[src] = rowval.len() - 1;
            }
            colptr[c + 1] = rowval.len();
        }
        Symbolic {
            nv,
            m,
            hess: hess.to_vec(),
            jac: jac.to_vec(),
            colptr,
            rowval,
            slot_of,
            perm: OnceLock::new(),
            static_ldl: OnceLock::new(),
        }
    }

    /// `rowval` as `usize`, for the once-per-pattern consumers (AMD, the
    /// symbolic factorisations).
    fn rowval_usize(&self) -> Vec<usize> {
        self.rowval.iter().map(|&r| r as usize).collect()
    }

    fn perm(&self) -> Result<&[usize], String> {
        if let Some(p) = self.perm.get() {
            return Ok(p);
        }
        let n = self.colptr.len() - 1;
        let (p, _, _) = amd::order(
            n,
            &self.colptr,
            &self.rowval_usize(),
            &amd::Control::default(),
        )
        .map_err(|e| format!("AMD ordering failed: {e:?}"))?;
        Ok(self.perm.get_or_init(|| p))
    }

    /// Heap bytes held (the vectors' lengths; what the cache budget counts).
    fn bytes(&self) -> usize {
        16 * (self.hess.len() + self.jac.len())
            + 8 * (self.colptr.len() + self.slot_of.len())
            + 4 * self.rowval.len()
            + 8 * self.perm.get().map_or(0, |p| p.len())
            + self.static_ldl.get().map_or(0, |s| s.bytes())
    }

    fn static_ldl(&self) -> Result<Arc<StaticSymbolic>, String> {
        if let Some(s) = self.static_ldl.get() {
            return Ok(s.clone());
        }
        let s = Arc::new(
            StaticSymbolic::new(&self.colptr, &self.rowval_usize(), self.perm()?)
                .map_err(|e| e.to_string())?,
        );
        Ok(self.static_ldl.get_or_init(|| s).clone())
    }
}

impl KktSystem {
    /// `hess`: internal lower-triangle triplets (row >= col) over `nv`
    /// primal variables; `jac`: `(row < m, col < nv)`.
    pub fn new(
        nv: usize,
        m: usize,
        hess: &[(usize, usize)],
        jac: &[(usize, usize)],
        max_refinement: usize,
        solver: LinearSolver,
    ) -> Result<Self, String> {
        let t0 = Instant::now();
        let dim = nv + m;
        if dim >= u32::MAX as usize {
            return Err(format!(
                "the KKT system has {dim} rows, more than 32-bit indices address"
            ));
        }
        let cached = symbolic_lookup(nv, m, hess, jac);
        let sym = match &cached {
            Some(s) => s.clone(),
            None => Arc::new(Symbolic::build(nv, m, hess, jac)),
        };
        let slot_of = &sym.slot_of;
        let nnz = sym.rowval.len();
        let vals = vec![0.0; nnz];
        let factor: Box<dyn Ldl> = match solver {
            LinearSolver::Qdldl => {
                let mut init = vals.clone();
                for i in 0..dim {
                    init[slot_of[i]] = if i < nv { 1.0 } else { -1.0 };
                }
                let kmat = CscMatrix::new(dim, dim, sym.colptr.clone(), sym.rowval_usize(), init);
                Box::new(Qdldl::new(&kmat, nv, sym.perm()?)?)
            }
            LinearSolver::StaticLdl => Box::new(StaticLdl::new(sym.static_ldl()?)),
        };
        if cached.is_none() {
            symbolic_insert(sym.clone());
        }
        Ok(KktSystem {
            nv,
            dim,
            n_hess: hess.len(),
            sym,
            vals,
            factor,
            b: vec![0.0; dim],
            r: vec![0.0; dim],
            d: vec![0.0; dim],
            xt: vec![0.0; dim],
            delta_w: 0.0,
            delta_w_last: 0.0,
            loaded_delta_w: 0.0,
            vals_max: 0.0,
            diag_tmp: vec![0.0; nv],
            last_newton_shifted: false,
            factorizations: 0,
            inertia_corrections: 0,
            time: t0.elapsed(),
            max_refinement,
        })
    }

    /// Write K's values for `δ_w = 0` and load them into the factorisation.
    fn assemble(&mut self, hess: Option<&[f64]>, diag: &[f64], jac: &[f64]) -> bool {
        self.vals.fill(0.0);
        let (diag_slot, rest) = self.sym.slot_of.split_at(self.dim);
        let (hess_slot, jac_slot) = rest.split_at(self.n_hess);
        debug_assert!(
            hess.is_none_or(|h| h.len() == hess_slot.len()) && jac.len() == jac_slot.len()
        );
        if let Some(h) = hess {
            for (&slot, &hv) in hess_slot.iter().zip(h) {
                self.vals[slot] += hv;
            }
        }
        for (&slot, &jv) in jac_slot.iter().zip(jac) {
            self.vals[slot] += jv;
        }
        for i in 0..self.nv {
            self.vals[diag_slot[i]] += diag[i];
        }
        for &slot in &diag_slot[self.nv..] {
            self.vals[slot] -= DELTA_C;
        }
        let (vals_max, finite) = max_abs_and_finite(&self.vals);
        if !finite {
            return false;
        }
        self.factor.load(&self.vals);
        self.loaded_delta_w = 0.0;
        self.vals_max = vals_max;
        true
    }

    /// Factorise K + δ_w I (primal block) and test its inertia. Only the
    /// primal diagonal changes between trials, so retries shift it in place.
    fn try_factor(&mut self, delta_w: f64) -> bool {
        if delta_w != self.loaded_delta_w {
            let shift = delta_w - self.loaded_delta_w;
            for i in 0..self.nv {
                self.vals[self.sym.slot_of[i]] += shift;
            }
            for (t, &k) in self.diag_tmp.iter_mut().zip(&self.sym.slot_of[..self.nv]) {
                *t = self.vals[k];
            }
            self.factor
                .update_values(&self.sym.slot_of[..self.nv], &self.diag_tmp);
            self.loaded_delta_w = delta_w;
        }
        self.factorizations += 1;
        self.factor.refactor()
            && self.factor.positive_inertia() == self.nv
            && self.factor.d_finite()
    }

    /// Factorize with inertia correction (W&B 2006 §3.1, Algorithm IC).
    /// `diag` is Σ (length nv). Returns `false` if `δ_w` would exceed `δ_w^max`.
    pub fn factorize(&mut self, hess: Option<&[f64]>, diag: &[f64], jac: &[f64]) -> bool {
        let t0 = Instant::now();
        let ok = self.factorize_inner(hess, diag, jac);
        self.time += t0.elapsed();
        ok
    }

    fn factorize_inner(&mut self, hess: Option<&[f64]>, diag: &[f64], jac: &[f64]) -> bool {
        let ok = self.factorize_ic(hess, diag, jac);
        if hess.is_some() {
            self.last_newton_shifted = ok && self.delta_w > 0.0;
        }
        ok
    }

    fn factorize_ic(&mut self, hess: Option<&[f64]>, diag: &[f64], jac: &[f64]) -> bool {
        if !self.assemble(hess, diag, jac) {
            return false;
        }
        let first_shift = (KAPPA_W_MINUS * self.delta_w_last).max(DELTA_W_MIN);
        // IC-1: δ_w = 0 (δ_c fixed > 0, see DELTA_C). When the previous
        // Newton matrix needed a shift, the Hessian is most likely still
        // indefinite there: go straight to IC-2's first trial
        // κ_w⁻ δ_w^last (fig. 4a refactored 1.5–2× per iteration, one
        // failed δ_w = 0 trial in nearly every iteration).
        let skip_zero = hess.is_some()
            && self.last_newton_shifted
            && self.delta_w_last > 0.0
            && first_shift >= DELTA_W_SKIP_FLOOR;
        if !skip_zero && self.try_factor(0.0) {
            self.delta_w = 0.0;
            return true;
        }
        // IC-2
        let mut dw = if self.delta_w_last == 0.0 {
            DELTA_W_0
        } else {
            first_shift
        };
        loop {
            self.inertia_corrections += 1;
            // IC-3
            if self.try_factor(dw) {
                self.delta_w_last = dw;
                self.delta_w = dw;
                return true;
            }
            // IC-4
            dw *= if self.delta_w_last == 0.0 {
                KAPPA_W_PLUS_BAR
            } else {
                KAPPA_W_PLUS
            };
            if dw > DELTA_W_MAX {
                return false;
            }
        }
    }

    /// `out = K₀ x` with K₀ = K without the δ_c block (δ_w kept). Every
    /// column's rows are sorted and its diagonal is stored, so in the upper
    /// triangle the diagonal is the column's last entry: the off-diagonal
    /// loop needs no test.
    fn mul_k0(
        colptr: &[usize],
        rowval: &[u32],
        vals: &[f64],
        nv: usize,
        x: &[f64],
        out: &mut [f64],
    ) {
        out.fill(0.0);
        for j in 0..x.len() {
            let xj = x[j];
            let (first, diag) = (colptr[j], colptr[j + 1] - 1);
            debug_assert_eq!(rowval[diag] as usize, j);
            let mut acc = 0.0;
            for (&i, &a) in rowval[first..diag].iter().zip(&vals[first..diag]) {
                let i = i as usize;
                out[i] += a * xj;
                acc += a * x[i];
            }
            // the diagonal last, as the rows are ordered
            out[j] += acc + vals[diag] * xj;
        }
        for i in nv..x.len() {
            out[i] += DELTA_C * x[i];
        }
    }

    fn residual(&mut self, x: &[f64]) -> f64 {
        Self::mul_k0(
            &self.sym.colptr,
            &self.sym.rowval,
            &self.vals,
            self.nv,
            x,
            &mut self.r,
        );
        let mut nrm: f64 = 0.0;
        for i in 0..self.dim {
            self.r[i] = self.b[i] - self.r[i];
            nrm = nrm.max(self.r[i].abs());
        }
        nrm
    }

    /// Solve `K sol = rhs` in place with one back-solve and no refinement
    /// (residuals about 1e-7 relative): for the adaptive μ's trial
    /// directions, which only choose μ.
    pub fn solve_unrefined(&mut self, rhs: &mut [f64]) {
        let t0 = Instant::now();
        self.factor.solve(rhs);
        self.time += t0.elapsed();
    }

    /// Solve `K sol = rhs` in place with iterative refinement against K₀.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        let t0 = Instant::now();
        self.b.copy_from_slice(rhs);
        self.factor.solve(rhs);
        if self.max_refinement > 0 {
            let bnorm = self.b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            // Ipopt's residual ratio ‖r‖ / (‖b‖ + ‖K‖‖x‖); stop below 1e-10.
            // Unlike Ipopt's default (min_refinement_steps = 1), no step is
            // forced: the ratio is taken against K₀ (δ_c removed), so a
            // solution already below it meets the same accuracy that a
            // refinement step would be asked for. That held for 57 % of the
            // fig. 4a solves and over 90 % of fig. 7a's and fig. 14's, and
            // each skipped step saves a back-solve and a K₀ product.
            let ratio = |res: f64, x: &[f64], kmax: f64| {
                let xn = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                res / (bnorm + kmax * xn).max(f64::MIN_POSITIVE)
            };
            let kmax = self.vals_max;
            let mut res = self.residual(rhs);
            for _ in 0..self.max_refinement {
                if res == 0.0 || !res.is_finite() || ratio(res, rhs, kmax) <= 1e-10 {
                    break;
                }
                self.d.copy_from_slice(&self.r);
                self.factor.solve(&mut self.d);
                for i in 0..self.dim {
                    self.xt[i] = rhs[i] + self.d[i];
                }
                let xt = std::mem::take(&mut self.xt);
                let new_res = self.residual(&xt);
                self.xt = xt;
                if new_res.is_finite() && new_res < res {
                    rhs.copy_from_slice(&self.xt);
                    let improved_enough = new_res < 0.5 * res;
                    res = new_res;
                    if !improved_enough {
                        break;
                    }
                } else {
                    break;
                }
            }
        }
        self.time += t0.elapsed();
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::{max_abs_and_finite, symbolic_lookup, KktSystem};
    use crate::LinearSolver;

    #[test]
    fn a_second_system_of_one_pattern_reuses_its_symbolic_part_and_solves_alike() {
        // a 3-variable, 2-row system whose pattern no other test builds:
        // H = diag(2, 3, 4) + H[2][0] = 1, J = [[1, 1, 0], [0, 1, 1]]
        let hess = [(0, 0), (1, 1), (2, 2), (2, 0)];
        let jac = [(0, 0), (0, 1), (1, 1), (1, 2)];
        let (h, j, diag) = ([2.0, 3.0, 4.0, 1.0], [1.0, 1.0, 1.0, 1.0], [0.5; 3]);
        let solve = |solver| {
            let mut k = KktSystem::new(3, 2, &hess, &jac, 3, solver).unwrap();
            assert!(k.factorize(Some(&h), &diag, &j));
            let mut x = vec![1.0, -2.0, 0.5, 3.0, -1.0];
            k.solve(&mut x);
            x
        };
        let first = solve(LinearSolver::StaticLdl);
        let kept = symbolic_lookup(3, 2, &hess, &jac).expect("the pattern is kept");
        assert!(kept.perm.get().is_some() && kept.static_ldl.get().is_some());
        for solver in [LinearSolver::StaticLdl, LinearSolver::Qdldl] {
            // the same ordering (and StaticLdl's reach), so the very same
            // factorisation and solution
            assert_eq!(first, solve(solver), "{solver:?}");
            let again = symbolic_lookup(3, 2, &hess, &jac).unwrap();
            assert!(Arc::ptr_eq(&kept, &again), "{solver:?}: built anew");
        }
        // another pattern is not mistaken for it
        assert!(symbolic_lookup(3, 2, &hess[..3], &jac).is_none());
    }

    type Triplets = (Vec<(usize, usize)>, Vec<f64>);

    /// A KKT system over nv = 30 primal variables and m = 12 constraints:
    /// H banded (off-diagonals 0.4 and 0.2) with diagonal −1 on every third
    /// variable and 1.5 elsewhere (indefinite: negative curvature along
    /// those variables), Σ = `sigma` I, J three entries a row.
    /// Returns (H pattern, H values), (J pattern, J values), Σ.
    fn indefinite_system(sigma: f64) -> (Triplets, Triplets, Vec<f64>) {
        let (nv, m) = (30, 12);
        let (mut hp, mut hv) = (Vec::new(), Vec::new());
        for i in 0..nv {
            hp.push((i, i));
            hv.push(if i % 3 == 0 { -1.0 } else { 1.5 });
            if i >= 1 {
                hp.push((i, i - 1));
                hv.push(0.4);
            }
            if i >= 3 {
                hp.push((i, i - 3));
                hv.push(0.2);
            }
        }
        let (mut jp, mut jv) = (Vec::new(), Vec::new());
        for r in 0..m {
            for (c, v) in [
                (2 * r, 1.0 + 0.1 * r as f64),
                (2 * r + 1, -0.7),
                ((2 * r + 5) % nv, 0.3),
            ] {
                jp.push((r, c));
                jv.push(v);
            }
        }
        ((hp, hv), (jp, jv), vec![sigma; nv])
    }

    #[test]
    fn both_linear_solvers_agree_bit_for_bit_on_indefinite_and_shifted_systems() {
        // Σ = 3: W + Σ is diagonally dominant (2 > 0.4 + 0.4 + 0.2 + 0.2)
        // although H has negative curvature, so δ_w = 0. Σ = 0.01: W + Σ
        // has 10 negative diagonal entries, and the reduced Hessian on J's
        // 18-dimensional null space is indefinite: the inertia correction
        // has to shift (asserted below, not derived from the count).
        for (sigma, shifted) in [(3.0, false), (0.01, true)] {
            let ((hp, hv), (jp, jv), diag) = indefinite_system(sigma);
            let run = |solver| {
                let mut k = KktSystem::new(30, 12, &hp, &jp, 3, solver).unwrap();
                assert!(k.factorize(Some(&hv), &diag, &jv));
                assert_eq!(k.factor.positive_inertia(), 30, "{solver:?}");
                let rhs: Vec<f64> = (0..42).map(|i| (i % 5) as f64 - 2.0).collect();
                let mut x = rhs.clone();
                k.solve(&mut x);
                // ‖b − K₀ x‖∞ relative to ‖b‖ + ‖K‖‖x‖: refinement against
                // K₀ (the δ_c block off) brings it to rounding level
                let mut kx = vec![0.0; 42];
                KktSystem::mul_k0(&k.sym.colptr, &k.sym.rowval, &k.vals, 30, &x, &mut kx);
                let inf = |v: &[f64]| v.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                let r: Vec<f64> = rhs.iter().zip(&kx).map(|(b, a)| b - a).collect();
                let scale = inf(&rhs) + k.vals_max * inf(&x);
                assert!(inf(&r) <= 1e-12 * scale, "{solver:?}: {}", inf(&r) / scale);
                (k.delta_w, k.factorizations, x)
            };
            let s = run(LinearSolver::StaticLdl);
            let q = run(LinearSolver::Qdldl);
            assert_eq!(s.0 > 0.0, shifted, "σ = {sigma}: δ_w = {}", s.0);
            // same operations in the same order: identical trials, shifts
            // and solutions, not merely close ones
            assert_eq!(s.0, q.0, "σ = {sigma}");
            assert_eq!(s.1, q.1, "σ = {sigma}");
            assert_eq!(s.2, q.2, "σ = {sigma}");
        }
    }

    #[test]
    fn max_abs_and_finite_sees_every_lane_and_every_non_finite_value() {
        // lengths 1..=9 put the largest entry and the bad one in every lane
        // and in the remainder
        for n in 1..=9 {
            for at in 0..n {
                let mut v: Vec<f64> = (0..n).map(|i| 0.5 - i as f64 * 0.01).collect();
                v[at] = -7.25;
                assert_eq!(max_abs_and_finite(&v), (7.25, true), "n {n}, at {at}");
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut w = v.clone();
                    w[at] = bad;
                    assert!(!max_abs_and_finite(&w).1, "n {n}, at {at}: {bad}");
                }
            }
        }
        assert_eq!(max_abs_and_finite(&[]), (0.0, true));
    }
}
