//! Micro-benchmark: QDLDL (Clarabel's, as `kkt.rs` drives it) against faer's
//! sparse LDLᵀ (simplicial and supernodal, `Par::Seq`) on KKT matrices dumped
//! by a gaitopt run. Each file: u64 nv, dim, nnz, qdldl positive pivots, then
//! colptr (dim+1), rowval (nnz), QDLDL's AMD perm (dim) as u64, vals (nnz) as
//! f64 — upper-triangular CSC, values as factored (written by the scratch
//! commit e863a73 of branch `ldl`, `GAITOPT_KKT_DUMP=DIR gaitopt solve ...`).
//! It also times the prototype of `linsolve::StaticLdl` (factor only; a copy,
//! as the crate's back ends are private).
//!
//! `cargo run --release -p gaitopt-nlp --example ldl_bench -- FILE...`

// index loops over parallel arrays, as in the crate's kernels
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

struct Dump {
    nv: usize,
    dim: usize,
    qdldl_pos: usize,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    perm: Vec<usize>,
    vals: Vec<f64>,
}

fn load(path: &str) -> Dump {
    let b = std::fs::read(path).unwrap();
    let mut at = 0;
    let mut u = || {
        let v = u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
        at += 8;
        v
    };
    let (nv, dim, nnz, qdldl_pos) = (u(), u(), u(), u());
    let colptr: Vec<usize> = (0..=dim).map(|_| u()).collect();
    let rowval: Vec<usize> = (0..nnz).map(|_| u()).collect();
    let perm: Vec<usize> = (0..dim).map(|_| u()).collect();
    let vals = (0..nnz)
        .map(|_| f64::from_bits(u() as u64))
        .collect::<Vec<_>>();
    Dump {
        nv,
        dim,
        qdldl_pos,
        colptr,
        rowval,
        perm,
        vals,
    }
}

/// P K Pᵀ (perm: new → old) as sorted CSC of the `upper` or lower triangle,
/// with the slot of each source entry.
fn permute(d: &Dump, upper: bool) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let n = d.dim;
    let mut iperm = vec![0; n];
    for (new, &old) in d.perm.iter().enumerate() {
        iperm[old] = new;
    }
    let nnz = d.rowval.len();
    let mut ent = Vec::with_capacity(nnz);
    for j in 0..n {
        for k in d.colptr[j]..d.colptr[j + 1] {
            let (a, b) = (iperm[d.rowval[k]], iperm[j]);
            let (r, c) = if upper == (a <= b) { (a, b) } else { (b, a) };
            ent.push((c, r, k));
        }
    }
    ent.sort_unstable();
    let mut colptr = vec![0; n + 1];
    let mut rowval = Vec::with_capacity(nnz);
    let mut map = vec![0; nnz];
    for (slot, &(c, r, k)) in ent.iter().enumerate() {
        colptr[c + 1] += 1;
        rowval.push(r);
        map[k] = slot;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    (colptr, rowval, map)
}

fn mul_sym(d: &Dump, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; d.dim];
    for j in 0..d.dim {
        for k in d.colptr[j]..d.colptr[j + 1] {
            let i = d.rowval[k];
            y[i] += d.vals[k] * x[j];
            if i != j {
                y[j] += d.vals[k] * x[i];
            }
        }
    }
    y
}

fn rel_residual(d: &Dump, x: &[f64], b: &[f64]) -> f64 {
    let kx = mul_sym(d, x);
    let r = kx
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let bn = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    r / bn
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

const REPS: usize = 30;

struct Row {
    factor_ms: f64,
    solve_ms: f64,
    pos: usize,
    nnz_l: usize,
    res: f64,
    ok: bool,
    flops: f64,
}

fn bench_qdldl(d: &Dump, b: &[f64]) -> Row {
    let mut init = d.vals.clone();
    for j in 0..d.dim {
        init[d.colptr[j + 1] - 1] = if j < d.nv { 1.0 } else { -1.0 };
    }
    let k = CscMatrix::new(d.dim, d.dim, d.colptr.clone(), d.rowval.clone(), init);
    let mut signs = vec![1i8; d.dim];
    for s in signs.iter_mut().skip(d.nv) {
        *s = -1;
    }
    let mut sb = QDLDLSettingsBuilder::default();
    sb.logical(true)
        .regularize_enable(false)
        .Dsigns(signs)
        .perm(d.perm.clone());
    let mut f = QDLDLFactorisation::new(&k, Some(sb.build().unwrap())).unwrap();
    let idx: Vec<usize> = (0..d.vals.len()).collect();
    f.update_values(&idx, &d.vals);
    let mut ft = Vec::new();
    let mut ok = true;
    for _ in 0..REPS {
        let t = Instant::now();
        ok = f.refactor().is_ok();
        ft.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let mut st = Vec::new();
    let mut x = b.to_vec();
    for _ in 0..REPS {
        x.copy_from_slice(b);
        let t = Instant::now();
        f.solve(&mut x);
        st.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Row {
        factor_ms: median(ft),
        solve_ms: median(st),
        pos: f.positive_inertia(),
        nnz_l: f.L.nnz(),
        res: rel_residual(d, &x, b),
        ok: ok && f.D.iter().all(|v| v.is_finite()),
        flops: flops(&f.L),
    }
}

/// Upper bound on what a static-pattern up-looking LDLᵀ gains over QDLDL:
/// QDLDL's numeric loop with each row's elimination reach (and the slot of
/// each new L entry) computed once instead of at every factorisation. Same
/// operations in the same order, so the same D bit for bit.
struct StaticLdl {
    n: usize,
    ap: Vec<usize>,
    ai: Vec<usize>,
    lp: Vec<usize>,
    li: Vec<usize>,
    rp: Vec<usize>,
    rc: Vec<usize>,
    rs: Vec<usize>,
    lx: Vec<f64>,
    d: Vec<f64>,
    dinv: Vec<f64>,
    y: Vec<f64>,
}

impl StaticLdl {
    /// `ap`, `ai`: P K Pᵀ upper triangle, sorted columns.
    fn new(n: usize, ap: Vec<usize>, ai: Vec<usize>) -> StaticLdl {
        const NONE: usize = usize::MAX;
        let mut etree = vec![NONE; n];
        let mut lnz = vec![0usize; n];
        let mut work = vec![0usize; n];
        for j in 0..n {
            work[j] = j;
            for &i0 in &ai[ap[j]..ap[j + 1]] {
                let mut i = i0;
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
        let mut next = lp[..n].to_vec();
        let mut li = vec![0; lp[n]];
        let (mut rp, mut rc, mut rs) = (vec![0], Vec::new(), Vec::new());
        let mut mark = vec![false; n];
        let mut buf = Vec::new();
        let mut yidx = Vec::new();
        for k in 0..n {
            yidx.clear();
            for &b in &ai[ap[k]..ap[k + 1]] {
                if b == k || mark[b] {
                    continue;
                }
                buf.clear();
                let mut i = b;
                while i != NONE && i < k && !mark[i] {
                    mark[i] = true;
                    buf.push(i);
                    i = etree[i];
                }
                yidx.extend(buf.iter().rev());
            }
            for &c in yidx.iter().rev() {
                rc.push(c);
                rs.push(next[c]);
                li[next[c]] = k;
                next[c] += 1;
                mark[c] = false;
            }
            rp.push(rc.len());
        }
        let nnz = lp[n];
        StaticLdl {
            n,
            ap,
            ai,
            lp,
            li,
            rp,
            rc,
            rs,
            lx: vec![0.0; nnz],
            d: vec![0.0; n],
            dinv: vec![0.0; n],
            y: vec![0.0; n],
        }
    }

    fn factor(&mut self, ax: &[f64]) -> Option<usize> {
        let mut pos = 0;
        for k in 0..self.n {
            let mut dk = 0.0;
            for p in self.ap[k]..self.ap[k + 1] {
                let i = self.ai[p];
                if i == k {
                    dk = ax[p];
                } else {
                    self.y[i] = ax[p];
                }
            }
            for t in self.rp[k]..self.rp[k + 1] {
                let (c, slot) = (self.rc[t], self.rs[t]);
                let yc = self.y[c];
                self.y[c] = 0.0;
                let f = self.lp[c];
                for (&x, &i) in self.lx[f..slot].iter().zip(&self.li[f..slot]) {
                    self.y[i] -= x * yc;
                }
                let l = yc * self.dinv[c];
                self.lx[slot] = l;
                dk -= yc * l;
            }
            if dk == 0.0 {
                return None;
            }
            if dk > 0.0 {
                pos += 1;
            }
            self.d[k] = dk;
            self.dinv[k] = 1.0 / dk;
        }
        Some(pos)
    }
}

/// (factor ms, positive pivots) of [`StaticLdl`].
fn bench_static(d: &Dump) -> (f64, usize) {
    let (colptr, rowval, map) = permute(d, true);
    let mut vals = vec![0.0; d.vals.len()];
    for (k, &v) in d.vals.iter().enumerate() {
        vals[map[k]] = v;
    }
    let mut f = StaticLdl::new(d.dim, colptr, rowval);
    let mut ft = Vec::new();
    let mut pos = 0;
    for _ in 0..REPS {
        let t = Instant::now();
        pos = f.factor(&vals).unwrap_or(usize::MAX);
        ft.push(t.elapsed().as_secs_f64() * 1e3);
    }
    (median(ft), pos)
}

fn bench_faer(d: &Dump, b: &[f64], supernodal: bool) -> Row {
    // simplicial factors the upper triangle as given; supernodal wants the
    // lower one (else faer transposes A on every factorisation)
    let side = if supernodal { Side::Lower } else { Side::Upper };
    let (colptr, rowval, map) = permute(d, !supernodal);
    let mut vals = vec![0.0; d.vals.len()];
    for (k, &v) in d.vals.iter().enumerate() {
        vals[map[k]] = v;
    }
    let sym_a = SymbolicSparseColMatRef::new_checked(d.dim, d.dim, &colptr, None, &rowval);
    // with the identity ordering faer's symbolic analysis reads the pattern
    // as the upper triangle whatever `side` says
    let (ucolptr, urowval, _) = permute(d, true);
    let sym_u = SymbolicSparseColMatRef::new_checked(d.dim, d.dim, &ucolptr, None, &urowval);
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: if supernodal {
            SupernodalThreshold::FORCE_SUPERNODAL
        } else {
            SupernodalThreshold::FORCE_SIMPLICIAL
        },
        ..Default::default()
    };
    let symbolic: SymbolicCholesky<usize> =
        factorize_symbolic_cholesky(sym_u, Side::Upper, SymmetricOrdering::Identity, params)
            .unwrap();
    let par = Par::Seq;
    let req = StackReq::any_of(&[
        symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(1, par),
    ]);
    let mut work = MemBuffer::new(req);
    let mut lvals = vec![0.0; symbolic.len_val()];
    let a = SparseColMatRef::new(sym_a, &vals[..]);
    let reg = LdltRegularization {
        dynamic_regularization_signs: None,
        dynamic_regularization_delta: 0.0,
        dynamic_regularization_epsilon: 0.0,
    };
    let mut ft = Vec::new();
    let mut ok = true;
    for _ in 0..REPS {
        let t = Instant::now();
        ok = symbolic
            .factorize_numeric_ldlt(
                &mut lvals,
                a,
                side,
                reg,
                par,
                MemStack::new(&mut work),
                Default::default(),
            )
            .is_ok();
        ft.push(t.elapsed().as_secs_f64() * 1e3);
    }
    // D, in the permuted order
    let mut dvals = Vec::with_capacity(d.dim);
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            let (cp, ri) = (s.col_ptr(), s.row_idx());
            for j in 0..d.dim {
                assert_eq!(ri[cp[j]], j, "diagonal first in each column");
                dvals.push(lvals[cp[j]]);
            }
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let sizes: Vec<usize> = (0..s.n_supernodes())
                .map(|k| s.supernode_end()[k] - s.supernode_begin()[k])
                .collect();
            eprintln!(
                "  supernodal: {} supernodes, mean {:.2} columns, max {}",
                sizes.len(),
                d.dim as f64 / sizes.len() as f64,
                sizes.iter().max().unwrap()
            );
            let l = faer::sparse::linalg::cholesky::supernodal::SupernodalLdltRef::new(s, &lvals);
            for sn in 0..s.n_supernodes() {
                let m = l.supernode(sn).val();
                for k in 0..m.ncols() {
                    dvals.push(m[(k, k)]);
                }
            }
        }
    }
    let nnz_l = symbolic.len_val();
    let pos = dvals.iter().filter(|&&v| v > 0.0).count();
    let ldlt = LdltRef::new(&symbolic, &lvals);
    let mut st = Vec::new();
    let mut xp = vec![0.0; d.dim];
    for _ in 0..REPS {
        for (k, &old) in d.perm.iter().enumerate() {
            xp[k] = b[old];
        }
        let t = Instant::now();
        ldlt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut xp, d.dim, 1),
            par,
            MemStack::new(&mut work),
        );
        st.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let mut x = vec![0.0; d.dim];
    for (k, &old) in d.perm.iter().enumerate() {
        x[old] = xp[k];
    }
    Row {
        factor_ms: median(ft),
        solve_ms: median(st),
        pos,
        nnz_l,
        res: rel_residual(d, &x, b),
        ok: ok && dvals.iter().all(|v| v.is_finite()),
        flops: 0.0,
    }
}

/// Σ_j c_j², c_j = off-diagonal count of column j of L (QDLDL's L): the
/// multiply-adds of the numeric factorisation, about.
fn flops(l: &CscMatrix<f64>) -> f64 {
    (0..l.n)
        .map(|j| {
            let c = (l.colptr[j + 1] - l.colptr[j]) as f64;
            c * c
        })
        .sum()
}

/// nnz(L) of faer's own AMD ordering (instead of QDLDL's), incl. diagonal.
fn faer_amd_fill(d: &Dump) -> usize {
    let a = SymbolicSparseColMatRef::new_checked(d.dim, d.dim, &d.colptr, None, &d.rowval);
    factorize_symbolic_cholesky(
        a,
        Side::Upper,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        },
    )
    .unwrap()
    .len_val()
}

fn main() {
    println!("| matrix | nv | dim | nnz(K) | nnz(L) qdldl / faer-simpl / faer-super | QDLDL f+s ms | faer simpl f+s ms | faer super f+s ms | pos pivots q/s/S (ok) | rel residual q/s/S |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for path in std::env::args().skip(1) {
        let d = load(&path);
        // rhs = K·(1, -1, 2, …): a known solution
        let xs: Vec<f64> = (0..d.dim).map(|i| ((i % 7) as f64) - 3.0).collect();
        let b = mul_sym(&d, &xs);
        let q = bench_qdldl(&d, &b);
        assert_eq!(q.pos, d.qdldl_pos, "QDLDL reproduces the dumped inertia");
        let s = bench_faer(&d, &b, false);
        let sn = bench_faer(&d, &b, true);
        eprintln!(
            "  qdldl: {:.2} M multiply-adds, {:.2} GFlop/s",
            q.flops / 1e6,
            2.0 * q.flops / 1e6 / q.factor_ms
        );
        let (st_ms, st_pos) = bench_static(&d);
        eprintln!(
            "  static-pattern QDLDL loop: factor {st_ms:.2} ms ({:.2}x QDLDL), {st_pos} positive pivots",
            q.factor_ms / st_ms
        );
        eprintln!("  faer AMD nnz(L) incl. diagonal: {}", faer_amd_fill(&d));
        let name = std::path::Path::new(&path)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        let f = |r: &Row| format!("{:.2} + {:.2}", r.factor_ms, r.solve_ms);
        println!(
            "| {name} | {} | {} | {} | {} / {} / {} | {} | {} | {} | {}/{}/{} ({}{}{}) | {:.1e}/{:.1e}/{:.1e} |",
            d.nv,
            d.dim,
            d.vals.len(),
            q.nnz_l,
            s.nnz_l,
            sn.nnz_l,
            f(&q),
            f(&s),
            f(&sn),
            q.pos,
            s.pos,
            sn.pos,
            q.ok as u8,
            s.ok as u8,
            sn.ok as u8,
            q.res,
            s.res,
            sn.res
        );
    }
}
