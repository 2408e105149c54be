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
//! agree with it bit for bit.

use std::sync::Arc;

use super::Ldl;

const NONE: usize = usize::MAX;

/// The pattern-only part: the permuted K, the pattern of L and each row's
/// reach. A function of K's pattern and the ordering alone, so it is kept
/// with the KKT pattern's other symbolic data for the next start.
pub(crate) struct StaticSymbolic {
    n: usize,
    /// Fill-reducing order, new → old.
    perm: Vec<usize>,
    /// Upper triangle of P K Pᵀ (CSC; rows within a column in QDLDL's
    /// order, which fixes the order of the arithmetic).
    ap: Vec<usize>,
    ai: Vec<Idx>,
    /// Slot in `ai` of each slot of the caller's K.
    a_map: Vec<usize>,
    /// Strict lower triangle of L (CSC, rows increasing).
    lp: Vec<usize>,
    li: Vec<Idx>,
    /// Row k of L: columns `rc[rp[k]..rp[k+1]]` in processing order, and
    /// the slot of L (`rs`) that entry (k, column) fills.
    rp: Vec<usize>,
    rc: Vec<Idx>,
    rs: Vec<Idx>,
}

/// Row, column and slot indices of the factorisation's inner loops. Half
/// of `usize`: the loops stream `li`, `rc`, `rs` and `ai` once per
/// refactor, and at fig. 4a's size (87 465 entries of L) the 8-byte
/// arrays alone were 2.7 MB, more than this machine's 2 MB L2 per core.
type Idx = u32;

/// Why a pattern cannot take [`StaticSymbolic`]'s 32-bit indices.
#[derive(Debug, thiserror::Error)]
#[error("the KKT factor has {entries} entries, more than 32-bit indices address")]
pub struct TooLarge {
    /// Entries of K or L, whichever overflowed.
    pub entries: usize,
}

impl StaticSymbolic {
    /// Heap bytes held (the vectors' lengths).
    pub fn bytes(&self) -> usize {
        8 * (self.perm.len() + self.ap.len() + self.a_map.len() + self.lp.len() + self.rp.len())
            + 4 * (self.ai.len() + self.li.len() + self.rc.len() + self.rs.len())
    }

    /// `colptr`, `rowval`: K's upper triangle (CSC, diagonal stored);
    /// `perm`: the fill-reducing order (new → old).
    pub fn new(
        colptr: &[usize],
        rowval: &[usize],
        perm: &[usize],
    ) -> Result<StaticSymbolic, TooLarge> {
        let n = colptr.len() - 1;
        if rowval.len() >= Idx::MAX as usize {
            return Err(TooLarge {
                entries: rowval.len(),
            });
        }
        let mut iperm = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            iperm[old] = new;
        }
        // P K Pᵀ as QDLDL's `permute_symmetric` lays it out (Davis, Direct
        // Methods for Sparse Linear Systems, cs_symperm): entries of K's
        // columns in turn, each appended to its new column.
        let mut count = vec![0usize; n + 1];
        for j in 0..n {
            for &i in &rowval[colptr[j]..colptr[j + 1]] {
                count[iperm[i].max(iperm[j]) + 1] += 1;
            }
        }
        for c in 0..n {
            count[c + 1] += count[c];
        }
        let ap = count.clone();
        let mut next = count;
        let mut ai: Vec<Idx> = vec![0; rowval.len()];
        let mut a_map = vec![0; rowval.len()];
        for j in 0..n {
            for (slot, &i) in rowval
                .iter()
                .enumerate()
                .take(colptr[j + 1])
                .skip(colptr[j])
            {
                let (r, c) = (iperm[i], iperm[j]);
                let col = r.max(c);
                ai[next[col]] = r.min(c) as Idx;
                a_map[slot] = next[col];
                next[col] += 1;
            }
        }
        // elimination tree and column counts of L (QDLDL's `_etree`)
        let mut etree = vec![NONE; n];
        let mut lnz = vec![0usize; n];
        let mut work = vec![0usize; n];
        for j in 0..n {
            work[j] = j;
            for &i0 in &ai[ap[j]..ap[j + 1]] {
                let mut i = i0 as usize;
                while work[i] != j {
                    if etree[i] == NONE {
                        etree[i] = j;
                    }
                    lnz[i] += 1;
                    work[i] = j;
                    i = etree[i];
                }
            }
        }
        let mut lp = vec![0; n + 1];
        for i in 0..n {
            lp[i + 1] = lp[i] + lnz[i];
        }
        if lp[n] >= Idx::MAX as usize {
            return Err(TooLarge { entries: lp[n] });
        }
        // each row's reach, in the order QDLDL's `_factor_inner` finds and
        // then processes it (the buffered paths reversed, the list read
        // backwards: a topological order of the tree)
        let mut next_col = lp[..n].to_vec();
        let mut li: Vec<Idx> = vec![0; lp[n]];
        let (mut rp, mut rc, mut rs) = (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
        rp.push(0);
        let mut marked = vec![false; n];
        let (mut path, mut reach): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
        for k in 0..n {
            reach.clear();
            for &b in &ai[ap[k]..ap[k + 1]] {
                let b = b as usize;
                if b == k || marked[b] {
                    continue;
                }
                path.clear();
                let mut i = b;
                while i != NONE && i < k && !marked[i] {
                    marked[i] = true;
                    path.push(i);
                    i = etree[i];
                }
                reach.extend(path.iter().rev());
            }
            for &c in reach.iter().rev() {
                rc.push(c as Idx);
                rs.push(next_col[c] as Idx);
                li[next_col[c]] = k as Idx;
                next_col[c] += 1;
                marked[c] = false;
            }
            rp.push(rc.len());
        }
        Ok(StaticSymbolic {
            n,
            perm: perm.to_vec(),
            ap,
            ai,
            a_map,
            lp,
            li,
            rp,
            rc,
            rs,
        })
    }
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
}

impl StaticLdl {
    /// A factorisation of the pattern `sym` with all values 0.
    pub fn new(sym: Arc<StaticSymbolic>) -> StaticLdl {
        let (n, nnz_a, nnz_l) = (sym.n, sym.ai.len(), sym.lp[sym.n]);
        StaticLdl {
            sym,
            ax: vec![0.0; nnz_a],
            lx: vec![0.0; nnz_l],
            d: vec![0.0; n],
            dinv: vec![0.0; n],
            positive: 0,
            y: vec![0.0; n],
        }
    }
}

impl Ldl for StaticLdl {
    fn update_values(&mut self, idx: &[usize], vals: &[f64]) {
        for (&i, &v) in idx.iter().zip(vals) {
            self.ax[self.sym.a_map[i]] = v;
        }
    }

    fn refactor(&mut self) -> bool {
        let s = &*self.sym;
        let (y, lx) = (&mut self.y, &mut self.lx);
        self.positive = 0;
        for k in 0..s.n {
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
            self.d[k] = dk;
            if dk == 0.0 {
                return false;
            }
            if dk > 0.0 {
                self.positive += 1;
            }
            self.dinv[k] = 1.0 / dk;
        }
        true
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
