//! The pattern-only part of [`super::StaticLdl`]: the permutation of K,
//! its elimination tree, the pattern of L and each row's reach, computed
//! once per pattern.

use super::tail_group::{tail_groups, TailGroup};
use super::{Idx, TooLarge, NONE};

/// The pattern-only part: the permuted K, the pattern of L and each row's
/// reach. A function of K's pattern and the ordering alone, so it is kept
/// with the KKT pattern's other symbolic data for the next start.
pub(crate) struct StaticSymbolic {
    pub(super) n: usize,
    /// Fill-reducing order, new → old.
    pub(super) perm: Vec<usize>,
    /// Upper triangle of P K Pᵀ (CSC; rows within a column in QDLDL's
    /// order, which fixes the order of the arithmetic).
    pub(super) ap: Vec<usize>,
    pub(super) ai: Vec<Idx>,
    /// Slot in `ai` of each slot of the caller's K.
    pub(super) a_map: Vec<Idx>,
    /// Strict lower triangle of L (CSC, rows increasing).
    pub(super) lp: Vec<usize>,
    pub(super) li: Vec<Idx>,
    /// Row k of L: columns `rc[rp[k]..rp[k+1]]` in processing order, and
    /// the slot of L (`rs`) that entry (k, column) fills.
    pub(super) rp: Vec<usize>,
    pub(super) rc: Vec<Idx>,
    pub(super) rs: Vec<Idx>,
    /// Runs of rows at the end of the order factorised together
    /// ([`TailGroup`]), by first row.
    pub(super) groups: Vec<TailGroup>,
}

impl StaticSymbolic {
    /// Heap bytes held (the vectors' lengths).
    pub fn bytes(&self) -> usize {
        8 * (self.perm.len() + self.ap.len() + self.lp.len() + self.rp.len())
            + 4 * (self.ai.len() + self.a_map.len() + self.li.len() + self.rc.len() + self.rs.len())
            + self.groups.iter().map(TailGroup::bytes).sum::<usize>()
    }

    /// `colptr`, `rowval`: K's upper triangle (CSC, diagonal stored);
    /// `perm`: the fill-reducing order (new → old).
    pub fn new(
        colptr: &[usize],
        rowval: &[usize],
        perm: &[usize],
    ) -> Result<StaticSymbolic, TooLarge> {
        let n = colptr.len() - 1;
        if rowval.len().max(n) >= Idx::MAX as usize {
            return Err(TooLarge {
                size: rowval.len().max(n),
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
        let mut a_map: Vec<Idx> = vec![0; rowval.len()];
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
                a_map[slot] = next[col] as Idx;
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
            return Err(TooLarge { size: lp[n] });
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
        let groups = tail_groups(n, &ap, &ai, &lp, &li, &lnz, &rp, &rc, &rs);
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
            groups,
        })
    }
}
