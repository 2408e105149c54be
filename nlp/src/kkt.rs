//! Primal-dual augmented KKT system (W&B 2006 eq. (13)) on Clarabel's QDLDL.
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
//! number of positive pivots (`Dsigns` = +1 for primal rows, −1 for dual rows,
//! QDLDL's dynamic regularisation disabled). Inertia correction follows
//! W&B 2006 §3.1, Algorithm IC.

use std::time::{Duration, Instant};

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};

/// Algorithm IC constants (W&B 2006 §3.1).
const DELTA_W_0: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS: f64 = 8.0;
const KAPPA_W_PLUS_BAR: f64 = 100.0;
/// Constant dual regularisation; always > 0 so that rank-deficient Jacobians
/// never give a singular K (refinement is done against K with δ_c = 0).
const DELTA_C: f64 = 1e-8;

pub(crate) struct KktSystem {
    nv: usize,
    dim: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    vals: Vec<f64>,
    hess_slot: Vec<usize>,
    jac_slot: Vec<usize>,
    diag_slot: Vec<usize>,
    all_idx: Vec<usize>,
    factor: QDLDLFactorisation<f64>,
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
    pub factorizations: usize,
    pub inertia_corrections: usize,
    pub time: Duration,
    pub max_refinement: usize,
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
    ) -> Result<Self, String> {
        let t0 = Instant::now();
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
        let mut rowval = Vec::with_capacity(nsrc);
        for c in 0..dim {
            let col = &mut bucket[count[c]..count[c + 1]];
            col.sort_unstable();
            let mut last = usize::MAX;
            for &(r, src) in col.iter() {
                if r != last {
                    rowval.push(r);
                    last = r;
                }
                slot_of[src] = rowval.len() - 1;
            }
            colptr[c + 1] = rowval.len();
        }
        let nnz = rowval.len();
        let vals = vec![0.0; nnz];
        let mut init = vals.clone();
        for i in 0..dim {
            init[slot_of[i]] = if i < nv { 1.0 } else { -1.0 };
        }
        let kmat = CscMatrix::new(dim, dim, colptr.clone(), rowval.clone(), init);
        let mut signs = vec![1i8; dim];
        for s in signs.iter_mut().skip(nv) {
            *s = -1;
        }
        let settings = QDLDLSettingsBuilder::default()
            .logical(true)
            .regularize_enable(false)
            .Dsigns(signs)
            .build()
            .map_err(|e| e.to_string())?;
        let factor = QDLDLFactorisation::new(&kmat, Some(settings)).map_err(|e| e.to_string())?;
        Ok(KktSystem {
            nv,
            dim,
            colptr,
            rowval,
            vals,
            hess_slot: slot_of[dim..dim + hess.len()].to_vec(),
            jac_slot: slot_of[dim + hess.len()..].to_vec(),
            diag_slot: slot_of[..dim].to_vec(),
            all_idx: (0..nnz).collect(),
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
            factorizations: 0,
            inertia_corrections: 0,
            time: t0.elapsed(),
            max_refinement,
        })
    }

    /// Write K's values for `δ_w = 0` and load them into the factorisation.
    fn assemble(&mut self, hess: Option<&[f64]>, diag: &[f64], jac: &[f64]) -> bool {
        self.vals.iter_mut().for_each(|v| *v = 0.0);
        if let Some(h) = hess {
            for (k, &hv) in h.iter().enumerate() {
                self.vals[self.hess_slot[k]] += hv;
            }
        }
        for (k, &jv) in jac.iter().enumerate() {
            self.vals[self.jac_slot[k]] += jv;
        }
        for i in 0..self.nv {
            self.vals[self.diag_slot[i]] += diag[i];
        }
        for i in self.nv..self.dim {
            self.vals[self.diag_slot[i]] -= DELTA_C;
        }
        if self.vals.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.factor.update_values(&self.all_idx, &self.vals);
        self.loaded_delta_w = 0.0;
        self.vals_max = self.vals.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        true
    }

    /// Factorise K + δ_w I (primal block) and test its inertia. Only the
    /// primal diagonal changes between trials, so retries shift it in place.
    fn try_factor(&mut self, delta_w: f64) -> bool {
        if delta_w != self.loaded_delta_w {
            let shift = delta_w - self.loaded_delta_w;
            for i in 0..self.nv {
                self.vals[self.diag_slot[i]] += shift;
            }
            for (t, &k) in self.diag_tmp.iter_mut().zip(&self.diag_slot[..self.nv]) {
                *t = self.vals[k];
            }
            self.factor
                .update_values(&self.diag_slot[..self.nv], &self.diag_tmp);
            self.loaded_delta_w = delta_w;
        }
        self.factorizations += 1;
        match self.factor.refactor() {
            Ok(()) => {
                self.factor.positive_inertia() == self.nv
                    && self.factor.D.iter().all(|d| d.is_finite())
            }
            Err(_) => false,
        }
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
        if !self.assemble(hess, diag, jac) {
            return false;
        }
        // IC-1: δ_w = 0 (δ_c fixed > 0, see DELTA_C).
        if self.try_factor(0.0) {
            self.delta_w = 0.0;
            return true;
        }
        // IC-2
        let mut dw = if self.delta_w_last == 0.0 {
            DELTA_W_0
        } else {
            (KAPPA_W_MINUS * self.delta_w_last).max(DELTA_W_MIN)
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

    /// `out = K₀ x` with K₀ = K without the δ_c block (δ_w kept).
    fn mul_k0(
        colptr: &[usize],
        rowval: &[usize],
        vals: &[f64],
        nv: usize,
        x: &[f64],
        out: &mut [f64],
    ) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..x.len() {
            let xj = x[j];
            let mut acc = 0.0;
            for p in colptr[j]..colptr[j + 1] {
                let i = rowval[p];
                let a = vals[p];
                if i != j {
                    out[i] += a * xj;
                    acc += a * x[i];
                } else {
                    acc += a * xj;
                }
            }
            out[j] += acc;
        }
        for i in nv..x.len() {
            out[i] += DELTA_C * x[i];
        }
    }

    fn residual(&mut self, x: &[f64]) -> f64 {
        Self::mul_k0(
            &self.colptr,
            &self.rowval,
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

    /// Solve `K sol = rhs` in place with iterative refinement against K₀.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        let t0 = Instant::now();
        self.b.copy_from_slice(rhs);
        self.factor.solve(rhs);
        if self.max_refinement > 0 {
            let bnorm = self.b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            // Ipopt's residual ratio ‖r‖ / (‖b‖ + ‖K‖‖x‖); stop below 1e-10
            // after at least one refinement step.
            let ratio = |res: f64, x: &[f64], kmax: f64| {
                let xn = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                res / (bnorm + kmax * xn).max(f64::MIN_POSITIVE)
            };
            let kmax = self.vals_max;
            let mut res = self.residual(rhs);
            for step in 0..self.max_refinement {
                if res == 0.0 || !res.is_finite() || (step > 0 && ratio(res, rhs, kmax) <= 1e-10) {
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
