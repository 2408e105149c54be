//! Marching squares: the level sets of a field sampled on a rectilinear
//! grid, as line segments.

/// A line segment between two points of the plane.
pub type Segment = [(f64, f64); 2];

/// Marching squares: the segments of the level set `z = level` of a field
/// sampled at the grid points `(xs[i], ys[j])`, `z[i * ys.len() + j]`. Each
/// crossing is interpolated linearly along its cell edge; cells with a NaN
/// corner are skipped (a point with no value leaves a hole, not a false
/// line). A saddle cell is resolved by the mean of its corners.
pub fn isolines(xs: &[f64], ys: &[f64], z: &[f64], level: f64) -> Vec<Segment> {
    let ny = ys.len();
    assert_eq!(
        z.len(),
        xs.len() * ny,
        "z must hold one value per grid point"
    );
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            cell_segments(xs, ys, z, level, (i, j), &mut out);
        }
    }
    out
}

/// The corners of cell (i, j), counter-clockwise from (i, j).
fn corners((i, j): (usize, usize)) -> [(usize, usize); 4] {
    [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
}

/// Whether all four corners of cell (i, j) have a finite value.
pub(super) fn cell_finite(z: &[f64], ny: usize, cell: (usize, usize)) -> bool {
    corners(cell)
        .iter()
        .all(|&(a, b)| z[a * ny + b].is_finite())
}

/// Marching squares in one cell: its 0, 1 or 2 segments of `z = level`.
pub(super) fn cell_segments(
    xs: &[f64],
    ys: &[f64],
    z: &[f64],
    level: f64,
    cell: (usize, usize),
    out: &mut Vec<Segment>,
) {
    let ny = ys.len();
    let c = corners(cell);
    let v: Vec<f64> = c.iter().map(|&(a, b)| z[a * ny + b]).collect();
    if v.iter().any(|x| !x.is_finite()) {
        return;
    }
    let above: Vec<bool> = v.iter().map(|&x| x >= level).collect();
    // the crossing on edge k (corner k to corner k + 1), if any
    let cross = |k: usize| -> Option<(f64, f64)> {
        let m = (k + 1) % 4;
        if above[k] == above[m] {
            return None;
        }
        // from the edge's lower grid index, so the two cells sharing an edge
        // compute its crossing bit for bit alike
        let (a, b) = if c[k] < c[m] { (k, m) } else { (m, k) };
        let t = (level - v[a]) / (v[b] - v[a]);
        let (p, q) = ((xs[c[a].0], ys[c[a].1]), (xs[c[b].0], ys[c[b].1]));
        Some((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)))
    };
    let e: Vec<Option<(f64, f64)>> = (0..4).map(cross).collect();
    let hits: Vec<(f64, f64)> = e.iter().flatten().copied().collect();
    match hits.len() {
        2 => out.push([hits[0], hits[1]]),
        4 => {
            // saddle: corners 0 and 2 on one side, 1 and 3 on the other
            let centre = v.iter().sum::<f64>() / 4.0 >= level;
            let [Some(e0), Some(e1), Some(e2), Some(e3)] = [e[0], e[1], e[2], e[3]] else {
                return;
            };
            if centre == above[0] {
                // corners 0 and 2 connect through the centre: cut off 1 and 3
                out.push([e0, e1]);
                out.push([e2, e3]);
            } else {
                out.push([e3, e0]);
                out.push([e1, e2]);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::super::lin;
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn circle_contour_of_x2_plus_y2() {
        // f = x² + y² on [-1, 1]², level 0.501 (no grid point on it): the
        // circle r = √0.501. Linear interpolation of x² along an edge of
        // length h errs by at most h²/4, so every crossing has
        // |f − 0.501| ≤ h²/4.
        let n = 41;
        let (xs, ys) = (lin(-1.0, 1.0, n), lin(-1.0, 1.0, n));
        let h = 2.0 / (n - 1) as f64;
        let z: Vec<f64> = xs
            .iter()
            .flat_map(|x| ys.iter().map(move |y| x * x + y * y))
            .collect();
        let segs = isolines(&xs, &ys, &z, 0.501);
        assert!(!segs.is_empty());
        let mut sectors = [false; 36];
        let mut ends: HashMap<(u64, u64), usize> = HashMap::new();
        for s in &segs {
            for &(x, y) in s {
                assert!(
                    (x * x + y * y - 0.501).abs() <= h * h / 4.0 + 1e-12,
                    "({x}, {y})"
                );
                let a = y.atan2(x).to_degrees() + 180.0;
                sectors[((a / 10.0) as usize).min(35)] = true;
                *ends.entry((x.to_bits(), y.to_bits())).or_default() += 1;
            }
        }
        // the whole circle, and closed: every endpoint shared by two segments
        assert!(sectors.iter().all(|&s| s), "{sectors:?}");
        assert!(ends.values().all(|&c| c == 2), "open contour");
        // no contour below the minimum or above the maximum
        assert!(isolines(&xs, &ys, &z, -0.1).is_empty());
        assert!(isolines(&xs, &ys, &z, 2.5).is_empty());
    }

    #[test]
    fn linear_field_is_contoured_exactly_on_a_nonuniform_grid() {
        let xs = vec![0.1, 0.2, 0.5, 0.6, 1.3, 2.0];
        let ys = vec![0.3, 0.35, 0.9, 1.7];
        let f = |x: f64, y: f64| 2.0 * x - 3.0 * y;
        let z: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| f(x, y)))
            .collect();
        let segs = isolines(&xs, &ys, &z, -1.0);
        assert!(!segs.is_empty());
        for s in &segs {
            for &(x, y) in s {
                assert!((f(x, y) + 1.0).abs() < 1e-12);
            }
        }
        // a NaN corner removes its cells' segments, not the rest
        let mut z2 = z.clone();
        z2[2 * ys.len() + 1] = f64::NAN;
        let s2 = isolines(&xs, &ys, &z2, -1.0);
        assert!(s2.len() < segs.len() && !s2.is_empty());
    }

    #[test]
    fn saddle_cells_give_two_segments() {
        let xs = vec![0.0, 1.0];
        let ys = vec![0.0, 1.0];
        // corners (0,0)=1, (0,1)=0, (1,0)=0, (1,1)=1; level 0.4, centre 0.5 above
        let z = vec![1.0, 0.0, 0.0, 1.0];
        let s = isolines(&xs, &ys, &z, 0.4);
        assert_eq!(s.len(), 2);
        // the above corners (0,0) and (1,1) connect through the centre, so
        // each segment cuts off one below corner: (1,0) or (0,1)
        for seg in &s {
            let near_10 = seg.iter().all(|p| p.0 > 0.5 && p.1 < 0.5);
            let near_01 = seg.iter().all(|p| p.0 < 0.5 && p.1 > 0.5);
            assert!(near_10 || near_01, "{seg:?}");
        }
    }
}
