//! Tail groups: runs of dense border rows at the end of the elimination
//! order, factorised as one block (see [`TailGroup`]), and the cost model
//! that chooses them.

use super::symbolic::StaticSymbolic;
use super::{set_pivot, Idx, StaticLdl, NONE};

/// Most lanes of a [`TailGroup`]'s blocked pass (one row of the group
/// each); groups of up to 4 rows take 4 ([`lanes_for`]).
const LANES: usize = 8;

/// Lanes of a group of `w` rows.
fn lanes_for(w: usize) -> usize {
    if w <= 4 {
        4
    } else {
        LANES
    }
}

/// Estimated cost of one entry of L in the row loop (load it, its row,
/// y; multiply, subtract, store), in the same units as [`lane_cost`]:
/// about the instructions of each, as the loops are load- and
/// store-bound. Only the ratios decide which rows are grouped.
const ROW_ENTRY_COST: f64 = 6.0;

/// Estimated overhead of one column of a row's reach in the row loop.
const ROW_COLUMN_COST: f64 = 10.0;

/// Columns a group's union needs: below this the row loop's few
/// hundred operations are not worth a group's set-up.
const GROUP_MIN_COLUMNS: usize = 256;

/// A group is formed only if it is estimated to take at most this share
/// of the row loop's cost for its rows.
const GROUP_MAX_COST_RATIO: f64 = 0.9;

/// Estimated cost of one entry of L applied to `lanes` rows, and of one
/// column's rank-1 update of the group's block with `w` rows. Measured on
/// fig. 4a's KKT (x86-64 baseline, two-wide vectors): eight lanes cost
/// little more per entry than four, as the loop waits on loading the
/// entry and its row more than on the arithmetic; with one group of its
/// eight like rows a refactor took 0.86–0.89 of the row loop's time, with
/// two groups of four 0.88–0.96.
fn lane_cost(lanes: usize) -> (f64, impl Fn(usize) -> f64) {
    let l = lanes as f64;
    (6.0 + l, move |w: usize| {
        0.75 * w as f64 * l + 2.0 * w as f64 + 10.0
    })
}

/// Consecutive rows k₁ .. k₁ + w of the trailing dense block whose reaches
/// overlap enough, factorised as one block.
///
/// In the gait KKT matrices these are the borders of a phase (its duration,
/// its foot position, the nodes that close the periodic chain). Each
/// reaches a whole phase: in fig. 4a the last 12 of 8460 rows did half of
/// the factorisation's 630 000 multiply-adds, eight of them over the same
/// ~1200 columns, row after row. Done together, each entry of L below
/// the group is read once and applied to all its rows as one short vector
/// (4 or [`LANES`] wide), and the rows' mutual terms (their Schur
/// complement) are a dense rank-1 update per column. Same arithmetic per
/// entry as the row loop; only the order of the updates to one y differs
/// (columns in increasing order, a topological order of the tree), so L
/// and D agree with QDLDL's to rounding, not bit for bit.
pub(super) struct TailGroup {
    pub(super) k1: usize,
    pub(super) w: usize,
    /// 4 or [`LANES`]: the stride of `slots`, `kmap`'s targets and `gslot`.
    pub(super) lanes: usize,
    /// The union of the rows' reaches below k₁, increasing.
    pub(super) cols: Vec<Idx>,
    /// Column `cols[p]`'s entries of L in rows below k₁ are its first
    /// `lo[p+1] - lo[p]` entries; `loc[lo[p]..lo[p+1]]` are their rows'
    /// positions in `cols`.
    pub(super) lo: Vec<usize>,
    pub(super) loc: Vec<Idx>,
    /// Slot of L(k₁ + j, cols[p]) at `p * lanes + j`, or [`NO_SLOT`].
    pub(super) slots: Vec<Idx>,
    /// K's entries in the group's columns: (slot in `ax`, target); a target
    /// below `cols.len() * lanes` is a place in the blocked y, the others
    /// (less that) in the group's block `S[a * lanes + b]`.
    pub(super) kmap: Vec<(Idx, Idx)>,
    /// Slot of L(k₁ + a, k₁ + b) at `a * lanes + b`, b < a.
    pub(super) gslot: Vec<Idx>,
}

const NO_SLOT: Idx = Idx::MAX;

impl TailGroup {
    /// Heap bytes held.
    pub(super) fn bytes(&self) -> usize {
        8 * self.lo.len()
            + 4 * (self.cols.len() + self.loc.len() + self.slots.len() + self.gslot.len())
            + 8 * self.kmap.len()
    }
}

/// The [`TailGroup`]s of a pattern: the cut of the trailing dense block
/// (where every pair of rows has an entry of L) into groups and single
/// rows with the least estimated cost ([`lane_cost`] against the row
/// loop's [`ROW_ENTRY_COST`] and [`ROW_COLUMN_COST`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn tail_groups(
    n: usize,
    ap: &[usize],
    ai: &[Idx],
    lp: &[usize],
    li: &[Idx],
    lnz: &[usize],
    rp: &[usize],
    rc: &[Idx],
    rs: &[Idx],
) -> Vec<TailGroup> {
    let mut s0 = n;
    while s0 > 0 && lnz[s0 - 1] == n - s0 {
        s0 -= 1;
    }
    let below = |k: usize, k1: usize| {
        rc[rp[k]..rp[k + 1]]
            .iter()
            .filter(move |&&c| (c as usize) < k1)
    };
    // entries of column c of L below row k1 (rows are increasing)
    let entries_below =
        |c: usize, k1: usize| li[lp[c]..lp[c + 1]].partition_point(|&i| (i as usize) < k1);
    // The best cut of the trailing block into groups and single rows
    // (dynamic programming from the end: best[r] is the largest estimated
    // saving over rows s0 + r..n, first[r] the length of its first piece).
    // For each first row k the candidates k..k + w grow one row at a time,
    // with the row loop's cost, the union and its entries kept as they go.
    let mut best = vec![0.0f64; n + 1 - s0];
    let mut first = vec![1usize; n + 1 - s0];
    let mut in_union = vec![NONE; n];
    for k in (s0..n).rev() {
        let r = k - s0;
        best[r] = best[r + 1];
        let (mut row_cost, mut columns, mut entries) = (0.0, 0usize, 0usize);
        for w in 1..=LANES.min(n - k) {
            let row = k + w - 1;
            // the row loop's inner loop over column c runs to the row's slot
            for (&c, &slot) in rc[rp[row]..rp[row + 1]]
                .iter()
                .zip(&rs[rp[row]..rp[row + 1]])
            {
                let c = c as usize;
                if c < k {
                    row_cost += ROW_COLUMN_COST + ROW_ENTRY_COST * (slot as usize - lp[c]) as f64;
                    if in_union[c] != k {
                        in_union[c] = k;
                        columns += 1;
                        entries += entries_below(c, k);
                    }
                }
            }
            if w < 2 || columns < GROUP_MIN_COLUMNS {
                continue;
            }
            let (entry, column) = lane_cost(lanes_for(w));
            let group_cost = entry * entries as f64 + column(w) * columns as f64;
            let saving = row_cost - group_cost;
            if group_cost <= GROUP_MAX_COST_RATIO * row_cost && saving + best[r + w] > best[r] {
                best[r] = saving + best[r + w];
                first[r] = w;
            }
        }
    }
    let mut groups = Vec::new();
    let mut pos = vec![NONE; n];
    let mut k = s0;
    while k < n {
        let w = first[k - s0];
        if w > 1 {
            let mut cols: Vec<Idx> = (k..k + w).flat_map(|row| below(row, k)).copied().collect();
            cols.sort_unstable();
            cols.dedup();
            if let Some(g) = tail_group(k, w, cols, &mut pos, ap, ai, lp, li, rp, rc, rs) {
                groups.push(g);
            }
        }
        k += w;
    }
    groups
}

/// One [`TailGroup`] of rows `k1..k1 + w` over `cols`, or `None` if the
/// rows' pattern does not allow it (a missing entry in the group's block).
#[allow(clippy::too_many_arguments)]
fn tail_group(
    k1: usize,
    w: usize,
    cols: Vec<Idx>,
    pos: &mut [usize],
    ap: &[usize],
    ai: &[Idx],
    lp: &[usize],
    li: &[Idx],
    rp: &[usize],
    rc: &[Idx],
    rs: &[Idx],
) -> Option<TailGroup> {
    for (p, &c) in cols.iter().enumerate() {
        pos[c as usize] = p;
    }
    let lanes = lanes_for(w);
    let ny = cols.len() * lanes;
    let build = || {
        let (mut lo, mut loc) = (vec![0], Vec::new());
        for &c in &cols {
            let c = c as usize;
            for &i in li[lp[c]..lp[c + 1]]
                .iter()
                .take_while(|&&i| (i as usize) < k1)
            {
                // an entry of L below a reached column is itself reached
                let q = pos[i as usize];
                if q == NONE {
                    return None;
                }
                loc.push(q as Idx);
            }
            lo.push(loc.len());
        }
        let mut slots = vec![NO_SLOT; ny];
        let mut gslot = vec![NO_SLOT; lanes * lanes];
        for j in 0..w {
            for (&c, &slot) in rc[rp[k1 + j]..rp[k1 + j + 1]]
                .iter()
                .zip(&rs[rp[k1 + j]..rp[k1 + j + 1]])
            {
                let c = c as usize;
                if c < k1 {
                    slots[pos[c] * lanes + j] = slot;
                } else {
                    gslot[j * lanes + (c - k1)] = slot;
                }
            }
            if (0..j).any(|b| gslot[j * lanes + b] == NO_SLOT) {
                return None;
            }
        }
        let mut kmap = Vec::new();
        for j in 0..w {
            let k = k1 + j;
            for (slot, &i) in ai.iter().enumerate().take(ap[k + 1]).skip(ap[k]) {
                let i = i as usize;
                let t = if i < k1 {
                    if pos[i] == NONE {
                        return None;
                    }
                    pos[i] * lanes + j
                } else {
                    ny + (i - k1) * lanes + j
                };
                // a target past 32 bits leaves these rows to the row loop
                kmap.push((slot as Idx, Idx::try_from(t).ok()?));
            }
        }
        Some(TailGroup {
            k1,
            w,
            lanes,
            cols: Vec::new(),
            lo,
            loc,
            slots,
            kmap,
            gslot,
        })
    };
    let g = build();
    for &c in &cols {
        pos[c as usize] = NONE;
    }
    g.map(|g| TailGroup { cols, ..g })
}

impl StaticLdl {
    /// The rows of `g` as one block; `false` on a zero pivot.
    pub(super) fn group(&mut self, s: &StaticSymbolic, g: &TailGroup) -> bool {
        if g.lanes == 4 {
            self.group_lanes::<4>(s, g)
        } else {
            self.group_lanes::<LANES>(s, g)
        }
    }

    fn group_lanes<const W: usize>(&mut self, s: &StaticSymbolic, g: &TailGroup) -> bool {
        debug_assert_eq!(g.lanes, W);
        let ny = g.cols.len() * W;
        let (ty, lx) = (&mut self.ty[..ny], &mut self.lx);
        ty.fill(0.0);
        // the group's block: S[a·W + b] holds row k₁+b's y at row k₁+a
        // (a < b) and its pivot (a = b)
        let mut sb = [0.0f64; LANES * LANES];
        for &(slot, t) in &g.kmap {
            let (v, t) = (self.ax[slot as usize], t as usize);
            if t < ny {
                ty[t] = v;
            } else {
                sb[t - ny] = v;
            }
        }
        for (p, &c) in g.cols.iter().enumerate() {
            let c = c as usize;
            let yc: [f64; W] = ty[p * W..(p + 1) * W].try_into().expect("lanes-wide");
            let dinv = self.dinv[c];
            let lc = yc.map(|v| v * dinv);
            for (j, &slot) in g.slots[p * W..p * W + g.w].iter().enumerate() {
                if slot != NO_SLOT {
                    lx[slot as usize] = lc[j];
                }
            }
            let f = s.lp[c];
            for (&l, &q) in lx[f..].iter().zip(&g.loc[g.lo[p]..g.lo[p + 1]]) {
                let q = q as usize * W;
                let row: &mut [f64; W] = (&mut ty[q..q + W]).try_into().expect("lanes-wide");
                for (r, &v) in row.iter_mut().zip(&yc) {
                    *r -= l * v;
                }
            }
            // the rows' mutual terms: S -= L(group, c) y(group, c)ᵀ
            for (a, &la) in lc.iter().enumerate().take(g.w) {
                for (r, &v) in sb[a * W..(a + 1) * W].iter_mut().zip(&yc) {
                    *r -= la * v;
                }
            }
        }
        // the block itself, row by row over the group's own columns
        for j in 0..g.w {
            let k = g.k1 + j;
            let mut dk = sb[j * W + j];
            let mut y = [0.0f64; W];
            for (a, ya) in y.iter_mut().enumerate().take(j) {
                *ya = sb[a * W + j];
            }
            for a in 0..j {
                let ya = y[a];
                for b in a + 1..j {
                    y[b] -= lx[g.gslot[b * W + a] as usize] * ya;
                }
                let l = ya * self.dinv[g.k1 + a];
                lx[g.gslot[j * W + a] as usize] = l;
                dk -= ya * l;
            }
            if !set_pivot(&mut self.d, &mut self.dinv, &mut self.positive, k, dk) {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::linsolve::Ldl;

    /// Upper-triangle CSC (rows sorted, diagonal stored) of a bordered
    /// indefinite matrix: a chain of `n_band` variables (diagonal −2 on
    /// every third, 3 elsewhere, off-diagonal 0.5) and `n_border` dense
    /// rows at the end, each coupled to nearly every chain variable from
    /// `first` on (a phase duration's row in a gait KKT matrix), with
    /// pivots ±5. Returns (colptr, rowval, values).
    fn bordered(
        n_band: usize,
        n_border: usize,
        first: usize,
    ) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let n = n_band + n_border;
        let (mut colptr, mut rowval, mut vals) = (vec![0], Vec::new(), Vec::new());
        for j in 0..n {
            if j < n_band {
                if j > 0 {
                    rowval.push(j - 1);
                    vals.push(0.5);
                }
                rowval.push(j);
                vals.push(if j % 3 == 0 { -2.0 } else { 3.0 });
            } else {
                let b = j - n_band;
                for i in (first..n_band).filter(|i| i % 7 != b) {
                    rowval.push(i);
                    vals.push(0.02 * ((i * (b + 3)) % 5) as f64 - 0.04);
                }
                for i in n_band..j {
                    rowval.push(i);
                    vals.push(0.1);
                }
                rowval.push(j);
                vals.push(if b.is_multiple_of(2) { 5.0 } else { -5.0 });
            }
            colptr.push(rowval.len());
        }
        (colptr, rowval, vals)
    }

    fn factor(sym: Arc<StaticSymbolic>, vals: &[f64]) -> StaticLdl {
        let mut f = StaticLdl::new(sym);
        f.load(vals);
        assert!(f.refactor());
        f
    }

    #[test]
    fn a_tail_group_factorises_like_the_row_loop() {
        // four border rows take the 4-lane pass, six the 8-lane one
        for (n_border, lanes) in [(4, 4), (6, LANES)] {
            tail_group_against_row_loop(n_border, lanes);
        }
    }

    fn tail_group_against_row_loop(n_border: usize, lanes: usize) {
        let n_band = 1500;
        let (colptr, rowval, vals) = bordered(n_band, n_border, 900);
        let n = n_band + n_border;
        let perm: Vec<usize> = (0..n).collect();
        let grouped = StaticSymbolic::new(&colptr, &rowval, &perm).unwrap();
        // the border rows reach columns 900.. of the chain (≥ 256) and
        // nearly coincide: one group of all of them
        assert_eq!(grouped.groups.len(), 1, "{n_border} border rows");
        let g = &grouped.groups[0];
        assert_eq!((g.k1, g.w, g.lanes), (n_band, n_border, lanes));
        let mut rows = StaticSymbolic::new(&colptr, &rowval, &perm).unwrap();
        rows.groups.clear();
        let (g, r) = (
            factor(Arc::new(grouped), &vals),
            factor(Arc::new(rows), &vals),
        );
        // the same arithmetic per entry, the updates to one row in another
        // order: equal to rounding, and the same inertia exactly
        assert_eq!(g.positive_inertia(), r.positive_inertia());
        let close = |a: &[f64], b: &[f64]| {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13 * scale)
        };
        assert!(close(&g.d, &r.d), "{n_border} border rows");
        assert!(close(&g.lx, &r.lx), "{n_border} border rows");
        // and it solves K x = b: ‖b − K x‖∞ at rounding level
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
        let mut x = b.clone();
        let mut g = g;
        g.solve(&mut x);
        let mut kx = vec![0.0; n];
        for j in 0..n {
            for (&i, &a) in rowval[colptr[j]..colptr[j + 1]]
                .iter()
                .zip(&vals[colptr[j]..colptr[j + 1]])
            {
                kx[i] += a * x[j];
                if i != j {
                    kx[j] += a * x[i];
                }
            }
        }
        let res = b
            .iter()
            .zip(&kx)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(res <= 1e-11, "{n_border} border rows: residual {res}");
    }

    #[test]
    fn rows_of_short_reach_are_not_grouped() {
        // border rows coupled from column 1400 reach 100 chain columns, too
        // few to pay for a group; the row loop does them
        let (colptr, rowval, _) = bordered(1500, 6, 1400);
        let perm: Vec<usize> = (0..1506).collect();
        assert!(StaticSymbolic::new(&colptr, &rowval, &perm)
            .unwrap()
            .groups
            .is_empty());
    }
}
