//! Gradient-based NLP scaling at the starting point (Ipopt's
//! `nlp_scaling_method = gradient-based`).

/// Objective scale `min(1, max_gradient / ‖∇f(x0)‖∞)`.
pub(crate) fn objective_scale(grad: &[f64], max_gradient: f64) -> f64 {
    let g = grad.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if g > max_gradient {
        (max_gradient / g).max(1e-8)
    } else {
        1.0
    }
}

/// Row scales `min(1, max_gradient / ‖∇g_i(x0)‖∞)`; duplicate Jacobian
/// entries are summed before taking norms.
pub(crate) fn row_scales(
    m: usize,
    structure: &[(usize, usize)],
    values: &[f64],
    max_gradient: f64,
) -> Vec<f64> {
    let mut summed: Vec<((usize, usize), f64)> = structure
        .iter()
        .zip(values)
        .map(|(&rc, &v)| (rc, v))
        .collect();
    summed.sort_unstable_by_key(|a| a.0);
    let mut rowmax = vec![0.0f64; m];
    let mut k = 0;
    while k < summed.len() {
        let key = summed[k].0;
        let mut s = 0.0;
        while k < summed.len() && summed[k].0 == key {
            s += summed[k].1;
            k += 1;
        }
        rowmax[key.0] = rowmax[key.0].max(s.abs());
    }
    rowmax
        .iter()
        .map(|&g| {
            if g > max_gradient {
                (max_gradient / g).max(1e-8)
            } else {
                1.0
            }
        })
        .collect()
}
