//! Sparse-entry sinks shared by every constraint family: the same traversal
//! records the sparsity pattern once and writes values in the same order at
//! every evaluation, so pattern and values can never disagree.

// Index loops mirror the block formulas.
#![allow(clippy::needless_range_loop)]

/// Run `f` with this thread's reusable buffer `key`, cleared: the
/// derivative passes run at every iteration and line-search trial, and
/// their per-node scratch (hundreds of kB) would otherwise be allocated,
/// page-faulted and freed each time. A nested use of the same key gets a
/// fresh buffer (`take` leaves an empty one behind), never a panic.
pub fn with_buffer<T, R>(
    key: &'static std::thread::LocalKey<std::cell::Cell<Vec<T>>>,
    f: impl FnOnce(&mut Vec<T>) -> R,
) -> R {
    let mut buf = key.take();
    buf.clear();
    let r = f(&mut buf);
    key.set(buf);
    r
}

/// A sink for sparse entries: records the pattern, or writes values in order.
pub enum Emit<'a> {
    /// Record (row, col) pairs.
    Pattern(&'a mut Vec<(usize, usize)>),
    /// Write values in pattern order (the index is the next slot).
    Values(&'a mut [f64], usize),
}

impl Emit<'_> {
    /// Record one Jacobian or Hessian entry: its position when the pattern
    /// is built, its value when the values are.
    #[inline]
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        match self {
            Emit::Pattern(p) => p.push((row, col)),
            Emit::Values(v, k) => {
                v[*k] = value;
                *k += 1;
            }
        }
    }
    /// Hessian entry: stored in the lower triangle.
    #[inline]
    pub fn push_sym(&mut self, i: usize, j: usize, value: f64) {
        if i >= j {
            self.push(i, j, value)
        } else {
            self.push(j, i, value)
        }
    }
    /// The lower triangle of a local symmetric block `h` over global indices
    /// `g` (entries with `usize::MAX` are absent). Two locals may share one
    /// global (then their cross term lands on the diagonal twice).
    pub fn push_block<const N: usize>(&mut self, g: &[usize; N], h: &[[f64; N]; N]) {
        for a in 0..N {
            if g[a] == usize::MAX {
                continue;
            }
            for b in 0..=a {
                if g[b] == usize::MAX {
                    continue;
                }
                let v = if a != b && g[a] == g[b] {
                    2.0 * h[a][b]
                } else {
                    h[a][b]
                };
                self.push_sym(g[a], g[b], v);
            }
        }
    }
}

/// Constraint rows being evaluated: values, Jacobian entries, or both.
pub struct Rows<'a> {
    g: Option<&'a mut [f64]>,
    jac: Option<Emit<'a>>,
}

impl<'a> Rows<'a> {
    /// A sink for values `g` and/or Jacobian entries `jac`.
    pub fn new(g: Option<&'a mut [f64]>, jac: Option<Emit<'a>>) -> Self {
        Rows { g, jac }
    }
    /// Whether Jacobian entries are wanted (else derivative work can be skipped).
    #[inline]
    pub fn wants_jacobian(&self) -> bool {
        self.jac.is_some()
    }
    /// Set the value of `row`.
    #[inline]
    pub fn set(&mut self, row: usize, value: f64) {
        if let Some(g) = self.g.as_deref_mut() {
            g[row] = value;
        }
    }
    /// Add the Jacobian entry ∂g_row/∂x_col.
    #[inline]
    pub fn jac(&mut self, row: usize, col: usize, value: f64) {
        if let Some(e) = self.jac.as_mut() {
            e.push(row, col, value);
        }
    }
}
