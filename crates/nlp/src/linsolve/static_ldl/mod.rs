//! QDLDL's up-looking LDLᵀ (Stellato et al., the `qdldl` of OSQP, as ported
//! in Clarabel) with the symbolic work done once per pattern.
//!
//! Row k of L is the solution of `L₀₀ D₀ y = K(0..k, k)`; its nonzeros are
//! the reach of K(0..k, k)'s pattern in the elimination tree, and QDLDL
//! walks the tree for every row of every factorisation (a quarter to a third of its
//! time on the gait KKT matrices). [`StaticSymbolic`] records, per row, the
//! columns of that reach in QDLDL's processing order and the slot of L each
//! new entry goes to; [`StaticLdl::refactor`] then only does the arithmetic,
//! the same operations in the same order as QDLDL, so D, L and every solve
//! agree with it bit for bit, except in the tail groups
//! ([`TailGroup`](tail_group::TailGroup)): runs of dense border rows at the
//! end of the order that are factorised as one block, with the same
//! operations in another order (equal to rounding).
//!
//! `symbolic.rs` holds the pattern-only analysis ([`StaticSymbolic`]),
//! `tail_group.rs` the grouped rows (their choice and their numeric pass),
//! this file the numeric factorisation and the solve.

mod symbolic;
mod tail_group;

use std::sync::Arc;

use super::Ldl;
pub(crate) use symbolic::StaticSymbolic;

/// No entry (an elimination-tree root, a column outside a group).
const NONE: usize = usize::MAX;

/// Row, column and slot indices of the factorisation's inner loops. Half
/// of `usize`: the loops stream `li`, `rc`, `rs` and `ai` once per
/// refactor, and at fig. 4a's size (87 465 entries of L) 8-byte arrays
/// would take 2.7 MB, more than a 2 MB L2 per core.
type Idx = u32;

/// Why a pattern cannot take [`StaticSymbolic`]'s 32-bit indices.
#[derive(Debug, thiserror::Error)]
#[error(
    "the KKT matrix or its factor has {size} rows or entries, more than 32-bit indices address"
)]
pub struct TooLarge {
    /// Rows of K, or entries of K or L: the one that overflowed.
    pub size: usize,
}

/// Record pivot `dk` of row k in D, its inverse and the count of positive
/// pivots; `false` (a zero pivot) stops the factorisation.
fn set_pivot(d: &mut [f64], dinv: &mut [f64], positive: &mut usize, k: usize, dk: f64) -> bool {
    d[k] = dk;
    if dk == 0.0 {
        return false;
    }
    if dk > 0.0 {
        *positive += 1;
    }
    dinv[k] = 1.0 / dk;
    true
}

/// The numeric factorisation on a shared [`StaticSymbolic`].
pub(crate) struct StaticLdl {
    sym: Arc<StaticSymbolic>,
    /// Values of P K Pᵀ, in `sym.ai`'s slots.
    ax: Vec<f64>,
    lx: Vec<f64>,
    d: Vec<f64>,
    dinv: Vec<f64>,
    positive: usize,
    /// Row of L being computed (zero between rows); the permuted
    /// right-hand side in solves.
    y: Vec<f64>,
    /// The blocked y of a tail group (`cols.len() × lanes`, the largest).
    ty: Vec<f64>,
}

impl StaticLdl {
    /// A factorisation of the pattern `sym` with all values 0.
    pub fn new(sym: Arc<StaticSymbolic>) -> StaticLdl {
        let (n, nnz_a, nnz_l) = (sym.n, sym.ai.len(), sym.lp[sym.n]);
        let ny = sym.groups.iter().map(|g| g.cols.len() * g.lanes).max();
        StaticLdl {
            sym,
            ax: vec![0.0; nnz_a],
            lx: vec![0.0; nnz_l],
            d: vec![0.0; n],
            dinv: vec![0.0; n],
            positive: 0,
            y: vec![0.0; n],
            ty: vec![0.0; ny.unwrap_or(0)],
        }
    }
}

impl Ldl for StaticLdl {
    fn update_values(&mut self, idx: &[usize], vals: &[f64]) {
        for (&i, &v) in idx.iter().zip(vals) {
            self.ax[self.sym.a_map[i] as usize] = v;
        }
    }

    fn load(&mut self, vals: &[f64]) {
        for (&j, &v) in self.sym.a_map.iter().zip(vals) {
            self.ax[j as usize] = v;
        }
    }

    fn refactor(&mut self) -> bool {
        let sym = self.sym.clone();
        let s = &*sym;
        self.positive = 0;
        let mut k = 0;
        for g in &s.groups {
            if !self.rows(s, k, g.k1) || !self.group(s, g) {
                return false;
            }
            k = g.k1 + g.w;
        }
        self.rows(s, k, s.n)
    }

    fn positive_inertia(&self) -> usize {
        self.positive
    }

    fn d_finite(&self) -> bool {
        self.d.iter().all(|d| d.is_finite())
    }

    fn solve(&mut self, b: &mut [f64]) {
        let s = &*self.sym;
        let x = &mut self.y;
        for (xk, &old) in x.iter_mut().zip(&s.perm) {
            *xk = b[old];
        }
        // (L + I) z = x
        for i in 0..s.n {
            let xi = x[i];
            for (&l, &r) in self.lx[s.lp[i]..s.lp[i + 1]]
                .iter()
                .zip(&s.li[s.lp[i]..s.lp[i + 1]])
            {
                x[r as usize] -= l * xi;
            }
        }
        // D (L + I)ᵀ x = z, in one backward pass
        for i in (0..s.n).rev() {
            let mut acc = 0.0;
            for (&l, &r) in self.lx[s.lp[i]..s.lp[i + 1]]
                .iter()
                .zip(&s.li[s.lp[i]..s.lp[i + 1]])
            {
                acc += l * x[r as usize];
            }
            x[i] *= self.dinv[i];
            x[i] -= acc;
        }
        for (&xk, &old) in x.iter().zip(&s.perm) {
            b[old] = xk;
        }
        x.fill(0.0);
    }
}

impl StaticLdl {
    /// Rows `k0..k1` of L and D, one at a time (QDLDL's loop); `false` on a
    /// zero pivot.
    fn rows(&mut self, s: &StaticSymbolic, k0: usize, k1: usize) -> bool {
        let (y, lx) = (&mut self.y, &mut self.lx);
        for k in k0..k1 {
            // y = K(0..k, k), D[k] = K(k, k)
            let mut dk = 0.0;
            for (&i, &a) in s.ai[s.ap[k]..s.ap[k + 1]]
                .iter()
                .zip(&self.ax[s.ap[k]..s.ap[k + 1]])
            {
                let i = i as usize;
                if i == k {
                    dk = a;
                } else {
                    y[i] = a;
                }
            }
            // y = (L₀₀ D₀)⁻¹ y over the reach; row k of L = y / D
            for (&c, &slot) in s.rc[s.rp[k]..s.rp[k + 1]]
                .iter()
                .zip(&s.rs[s.rp[k]..s.rp[k + 1]])
            {
                let (c, slot) = (c as usize, slot as usize);
                let yc = y[c];
                let f = s.lp[c];
                for (&l, &i) in lx[f..slot].iter().zip(&s.li[f..slot]) {
                    y[i as usize] -= l * yc;
                }
                let l = yc * self.dinv[c];
                lx[slot] = l;
                dk -= yc * l;
                y[c] = 0.0;
            }
            if !set_pivot(&mut self.d, &mut self.dinv, &mut self.positive, k, dk) {
                return false;
            }
        }
        true
    }
}
