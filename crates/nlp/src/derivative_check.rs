//! Central finite-difference check of user derivatives (for testing
//! transcriptions).

use std::collections::HashMap;

use crate::problem::Nlp;

/// Result of [`check_derivatives`]. Relative errors are
/// `|analytic − fd| / max(1, |fd|)`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DerivativeCheck {
    /// Max abs error of `∇f`.
    pub gradient_max_abs_error: f64,
    /// Max relative error of `∇f`.
    pub gradient_max_rel_error: f64,
    /// Index of the worst gradient entry.
    pub gradient_worst: usize,
    /// Max abs error of the Jacobian (entries summed per `(row, col)`).
    pub jacobian_max_abs_error: f64,
    /// Max relative error of the Jacobian.
    pub jacobian_max_rel_error: f64,
    /// `(row, col)` of the worst Jacobian entry.
    pub jacobian_worst: (usize, usize),
    /// Entries whose finite difference is nonzero (`|fd| > 1e-6·max(1, ‖column‖∞)`)
    /// but that are missing from `jacobian_structure`.
    pub jacobian_missing: Vec<(usize, usize)>,
    /// Max abs error of the Lagrangian Hessian (σ = 1, fixed pseudo-random λ).
    pub hessian_max_abs_error: f64,
    /// Max relative error of the Hessian.
    pub hessian_max_rel_error: f64,
    /// `(row, col)` (row >= col) of the worst Hessian entry.
    pub hessian_worst: (usize, usize),
    /// Lower-triangle entries with nonzero finite difference missing from
    /// `hessian_structure`.
    pub hessian_missing: Vec<(usize, usize)>,
}

impl DerivativeCheck {
    /// `true` when all relative errors are `<= rel_tol` and no structural
    /// entry is missing.
    pub fn passes(&self, rel_tol: f64) -> bool {
        self.gradient_max_rel_error <= rel_tol
            && self.jacobian_max_rel_error <= rel_tol
            && self.hessian_max_rel_error <= rel_tol
            && self.jacobian_missing.is_empty()
            && self.hessian_missing.is_empty()
    }
}

fn update(
    abs: &mut f64,
    rel: &mut f64,
    worst: &mut (usize, usize),
    a: f64,
    fd: f64,
    at: (usize, usize),
) {
    let e = (a - fd).abs();
    let r = e / fd.abs().max(1.0);
    if e > *abs || e.is_nan() {
        *abs = e;
    }
    if r > *rel || r.is_nan() {
        *rel = r;
        *worst = at;
    }
}

/// Compare the analytic gradient, Jacobian and Lagrangian Hessian of `nlp` at
/// `x` with central differences of step `step` (e.g. `1e-6`). The Hessian is
/// checked for `σ = 1` and `λ_i = 0.7 + 0.5·sin(1.3 i + 0.4)`, by differencing
/// `σ∇f + Jᵀλ`. Cost: `4n + 2` function/gradient/Jacobian evaluations.
pub fn check_derivatives<P: Nlp + ?Sized>(nlp: &P, x: &[f64], step: f64) -> DerivativeCheck {
    let n = nlp.num_variables();
    let m = nlp.num_constraints();
    if x.len() != n {
        // Wrong-length point: report total failure instead of panicking.
        return DerivativeCheck {
            gradient_max_abs_error: f64::INFINITY,
            gradient_max_rel_error: f64::INFINITY,
            gradient_worst: 0,
            jacobian_max_abs_error: f64::INFINITY,
            jacobian_max_rel_error: f64::INFINITY,
            jacobian_worst: (0, 0),
            jacobian_missing: Vec::new(),
            hessian_max_abs_error: f64::INFINITY,
            hessian_max_rel_error: f64::INFINITY,
            hessian_worst: (0, 0),
            hessian_missing: Vec::new(),
        };
    }
    let mut xp = x.to_vec();
    let h = step;
    // gradient
    let mut grad = vec![0.0; n];
    nlp.gradient(x, &mut grad);
    let (mut g_abs, mut g_rel, mut g_worst) = (0.0, 0.0, (0, 0));
    // jacobian (summed duplicates), per column
    let js = nlp.jacobian_structure();
    let mut jv = vec![0.0; js.len()];
    nlp.jacobian_values(x, &mut jv);
    let mut jcols: Vec<HashMap<usize, f64>> = vec![HashMap::new(); n];
    for (k, &(r, c)) in js.iter().enumerate() {
        if r < m && c < n {
            *jcols[c].entry(r).or_insert(0.0) += jv[k];
        }
    }
    let (mut j_abs, mut j_rel, mut j_worst) = (0.0, 0.0, (0, 0));
    let mut j_missing = Vec::new();
    // Hessian (full symmetric, summed)
    let lambda: Vec<f64> = (0..m)
        .map(|i| 0.7 + 0.5 * (1.3 * i as f64 + 0.4).sin())
        .collect();
    let hs = nlp.hessian_structure();
    let mut hv = vec![0.0; hs.len()];
    nlp.hessian_values(x, 1.0, &lambda, &mut hv);
    let mut hcols: Vec<HashMap<usize, f64>> = vec![HashMap::new(); n];
    for (k, &(r, c)) in hs.iter().enumerate() {
        if r < n && c < n {
            *hcols[c].entry(r).or_insert(0.0) += hv[k];
            if r != c {
                *hcols[r].entry(c).or_insert(0.0) += hv[k];
            }
        }
    }
    let (mut h_abs, mut h_rel, mut h_worst) = (0.0, 0.0, (0, 0));
    let mut h_missing = Vec::new();

    let mut gp = vec![0.0; m];
    let mut gm = vec![0.0; m];
    let mut jvp = vec![0.0; js.len()];
    let mut lag_p = vec![0.0; n];
    let mut lag_m = vec![0.0; n];
    let lag_grad = |xx: &[f64], out: &mut [f64], jbuf: &mut [f64]| {
        nlp.gradient(xx, out);
        nlp.jacobian_values(xx, jbuf);
        for (k, &(r, c)) in js.iter().enumerate() {
            if r < m && c < n {
                out[c] += jbuf[k] * lambda[r];
            }
        }
    };
    for j in 0..n {
        let x0 = x[j];
        xp[j] = x0 + h;
        let fp = nlp.objective(&xp);
        nlp.constraints(&xp, &mut gp);
        lag_grad(&xp, &mut lag_p, &mut jvp);
        xp[j] = x0 - h;
        let fm = nlp.objective(&xp);
        nlp.constraints(&xp, &mut gm);
        lag_grad(&xp, &mut lag_m, &mut jvp);
        xp[j] = x0;
        let fd = (fp - fm) / (2.0 * h);
        update(&mut g_abs, &mut g_rel, &mut g_worst, grad[j], fd, (j, 0));
        // Jacobian column j
        let jscale = (0..m).fold(1.0f64, |a, i| a.max(((gp[i] - gm[i]) / (2.0 * h)).abs()));
        for i in 0..m {
            let fdij = (gp[i] - gm[i]) / (2.0 * h);
            match jcols[j].get(&i) {
                Some(&a) => update(&mut j_abs, &mut j_rel, &mut j_worst, a, fdij, (i, j)),
                None => {
                    if fdij.abs() > 1e-6 * jscale || fdij.is_nan() {
                        j_missing.push((i, j));
                        update(&mut j_abs, &mut j_rel, &mut j_worst, 0.0, fdij, (i, j));
                    }
                }
            }
        }
        // Hessian column j (rows i >= j checked; symmetric)
        let hscale = (0..n).fold(1.0f64, |a, i| {
            a.max(((lag_p[i] - lag_m[i]) / (2.0 * h)).abs())
        });
        for i in j..n {
            let fdij = (lag_p[i] - lag_m[i]) / (2.0 * h);
            match hcols[j].get(&i) {
                Some(&a) => update(&mut h_abs, &mut h_rel, &mut h_worst, a, fdij, (i, j)),
                None => {
                    if fdij.abs() > 1e-6 * hscale || fdij.is_nan() {
                        h_missing.push((i, j));
                        update(&mut h_abs, &mut h_rel, &mut h_worst, 0.0, fdij, (i, j));
                    }
                }
            }
        }
    }
    DerivativeCheck {
        gradient_max_abs_error: g_abs,
        gradient_max_rel_error: g_rel,
        gradient_worst: g_worst.0,
        jacobian_max_abs_error: j_abs,
        jacobian_max_rel_error: j_rel,
        jacobian_worst: j_worst,
        jacobian_missing: j_missing,
        hessian_max_abs_error: h_abs,
        hessian_max_rel_error: h_rel,
        hessian_worst: h_worst,
        hessian_missing: h_missing,
    }
}
