//! Dense vector kernels of the iteration.

pub(super) fn norm_inf(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |a, v| a.max(v.abs()))
}

pub(super) fn norm_1(x: &[f64]) -> f64 {
    x.iter().map(|v| v.abs()).sum()
}

pub(super) fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// `out = Jᵀ y` for the Jacobian's triplets `jac` with values `vals`.
pub(super) fn jt_mul(jac: &[(usize, usize)], vals: &[f64], y: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for (k, &(r, c)) in jac.iter().enumerate() {
        out[c] += vals[k] * y[r];
    }
}
