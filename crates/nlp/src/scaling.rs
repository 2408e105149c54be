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
///
/// O(nnz + m + n): entries are bucketed by row (a stable counting sort) and
/// each row's duplicates summed in a dense per-column accumulator, in their
/// order in `structure` (a sort of all entries was half of the setup of a
/// start). With at most two entries per (row, col), as the gait
/// transcription emits, any summation order gives the same bits.
pub(crate) fn row_scales(
    m: usize,
    n: usize,
    structure: &[(usize, usize)],
    values: &[f64],
    max_gradient: f64,
) -> Vec<f64> {
    // row_start[r]..row_start[r + 1]: the entries of row r, in input order
    let mut row_start = vec![0usize; m + 1];
    for &(r, _) in structure {
        row_start[r + 1] += 1;
    }
    for r in 0..m {
        row_start[r + 1] += row_start[r];
    }
    let mut next = row_start.clone();
    let mut by_row = vec![0usize; structure.len()];
    for (k, &(r, _)) in structure.iter().enumerate() {
        by_row[next[r]] = k;
        next[r] += 1;
    }
    // acc[c] holds row `mark[c]`'s running sum at column c
    let mut acc = vec![0.0f64; n];
    let mut mark = vec![usize::MAX; n];
    let mut touched = Vec::new();
    let mut rowmax = vec![0.0f64; m];
    for r in 0..m {
        touched.clear();
        for &k in &by_row[row_start[r]..row_start[r + 1]] {
            let c = structure[k].1;
            if mark[c] != r {
                mark[c] = r;
                acc[c] = 0.0;
                touched.push(c);
            }
            acc[c] += values[k];
        }
        rowmax[r] = touched.iter().fold(0.0f64, |a, &c| a.max(acc[c].abs()));
    }
    scales_of(&rowmax, max_gradient)
}

/// Ipopt's gradient-based scale of each row from its largest |entry|:
/// `max_gradient / g`, at least 1e-8, where `g` exceeds `max_gradient`.
fn scales_of(rowmax: &[f64], max_gradient: f64) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The sort-based reference the counting version replaced: sum each
    /// (row, col)'s duplicates in sorted order, then take row maxima.
    fn row_scales_sorted(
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
        scales_of(&rowmax, max_gradient)
    }

    /// A fixed pseudo-random pattern (splitmix64) with each (row, col) at
    /// most `max_mult` times and values spanning 1e-3..1e3 of both signs.
    fn pattern(m: usize, n: usize, nnz: usize, max_mult: usize) -> (Vec<(usize, usize)>, Vec<f64>) {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let mut count = std::collections::HashMap::new();
        let (mut st, mut v) = (Vec::new(), Vec::new());
        while st.len() < nnz {
            let rc = ((next() % m as u64) as usize, (next() % n as u64) as usize);
            let e = count.entry(rc).or_insert(0usize);
            if *e == max_mult {
                continue;
            }
            *e += 1;
            st.push(rc);
            let mag = 10f64.powf((next() % 6000) as f64 / 1000.0 - 3.0);
            v.push(if next() % 2 == 0 { mag } else { -mag });
        }
        (st, v)
    }

    #[test]
    fn counting_row_scales_equal_the_sorted_reference_bit_for_bit() {
        // ≤ 2 entries per (row, col), as the gait transcription emits: the
        // summation order cannot matter, the scales must be identical
        let (st, v) = pattern(300, 200, 4000, 2);
        assert!(st
            .iter()
            .any(|e| st.iter().filter(|f| *f == e).count() == 2));
        for mg in [1e-2, 1.0, 100.0] {
            let (a, b) = (
                row_scales(300, 200, &st, &v, mg),
                row_scales_sorted(300, &st, &v, mg),
            );
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "max_gradient {mg}"
            );
            assert!(a.iter().any(|&x| x < 1.0), "the test must scale some row");
        }
        // more duplicates: sums may differ in the last bits by order only
        let (st, v) = pattern(50, 40, 3000, 6);
        let (a, b) = (
            row_scales(50, 40, &st, &v, 1.0),
            row_scales_sorted(50, &st, &v, 1.0),
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * y.abs(), "{x} vs {y}");
        }
        // rows without entries keep scale 1
        assert_eq!(
            row_scales(3, 2, &[(1, 0)], &[1e6], 100.0),
            vec![1.0, 1e-4, 1.0]
        );
    }
}
