//! What a phase diagram draws over its cells: iso-cost-of-transport
//! contours at round levels, and the walk–run boundary between the walking
//! and the running family.

use super::marching::{cell_finite, cell_segments, isolines, Segment};
use super::pieces::{chain, Polyline};
use super::sweep_table::Point;

/// Gait classes of the walking family (vaulting over a stance leg).
pub const WALK_FAMILY: [&str; 1] = ["walk"];
/// Gait classes of the running family (bouncing on a stance leg).
pub const RUN_FAMILY: [&str; 3] = ["run", "pendular_run", "grounded_run"];

/// The interpolated walk–run boundary. Where the four corners of a grid
/// cell all have both a converged walk and a converged run (`walk`, `run`:
/// per grid point the cheapest of each family, NaN where it has none), it is
/// the zero set of `walk − run`: where the linear interpolations of the two
/// costs cross. Elsewhere it is the line between the cells whose winners
/// belong to different families (`family`: −1 where a walk wins, +1 where a
/// run wins, NaN otherwise), i.e. the midpoints between them.
pub fn walk_run_boundary(
    xs: &[f64],
    ys: &[f64],
    walk: &[f64],
    run: &[f64],
    family: &[f64],
) -> Vec<Segment> {
    let ny = ys.len();
    let diff: Vec<f64> = walk.iter().zip(run).map(|(w, r)| w - r).collect();
    let mut out = Vec::new();
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            let z = if cell_finite(&diff, ny, (i, j)) {
                &diff
            } else {
                family
            };
            cell_segments(xs, ys, z, 0.0, (i, j), &mut out);
        }
    }
    out
}

/// −1 for a class of the walking family, +1 for the running family, NaN
/// for any other (or none).
pub fn family_sign(class: Option<&str>) -> f64 {
    match class {
        Some(c) if WALK_FAMILY.contains(&c) => -1.0,
        Some(c) if RUN_FAMILY.contains(&c) => 1.0,
        _ => f64::NAN,
    }
}

/// About `n` round contour levels strictly inside (lo, hi): steps of 1, 2
/// or 5 times a power of ten.
pub fn nice_levels(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || n == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / n as f64;
    let e = raw.log10().floor() as i32;
    let p = 10f64.powi(e);
    // k·step rounded to the step's decimal digits, through an exact power of
    // ten, so labels read 0.15, not 0.15000000000000002
    let tidy = |x: f64| {
        let n = (x / p).round();
        if e < 0 {
            n / 10f64.powi(-e)
        } else {
            n * p
        }
    };
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let mut out = Vec::new();
    let mut k = (lo / step).floor() + 1.0;
    while k * step < hi {
        let v = tidy(k * step);
        if v > lo {
            out.push(v);
        }
        k += 1.0;
    }
    out
}

/// Contour levels for values in (lo, hi): [`nice_levels`] (about 8 evenly
/// spaced round levels), or, when the values span more than a factor 20 (a
/// soft-spring map, where a few costly corners would take every evenly
/// spaced level), the 1-2-5 sequence of each decade inside (lo, hi), so
/// every part of the map gets contours.
pub fn contour_levels(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > 20.0 * lo) {
        return nice_levels(lo, hi, 8);
    }
    let mut out = Vec::new();
    let mut e = lo.log10().floor() as i32;
    while 10f64.powi(e) < hi {
        for m in [1.0, 2.0, 5.0] {
            // m·10^e through an exact power of ten, so labels read 0.002
            let v = if e < 0 {
                m / 10f64.powi(-e)
            } else {
                m * 10f64.powi(e)
            };
            if v > lo && v < hi {
                out.push(v);
            }
        }
        e += 1;
    }
    out
}

/// What a phase diagram draws over its cells, computed once for the SVG
/// and the HTML map alike.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhaseLayers {
    /// Iso-cost-of-transport contours of the winners' COT: (level, its
    /// pieces, [`chain`]ed from the marching-squares segments), at round
    /// levels, levels without a piece left out.
    pub contours: Vec<(f64, Vec<Polyline>)>,
    /// The interpolated walk–run boundary ([`walk_run_boundary`]).
    pub boundary: Vec<Segment>,
}

/// The iso-COT contours and the walk–run boundary over a slice's cells
/// (`grid[i * ys.len() + j]`, None where a point is missing).
pub fn phase_layers(xs: &[f64], ys: &[f64], grid: &[Option<&Point>]) -> PhaseLayers {
    let cot: Vec<f64> = grid
        .iter()
        .map(|p| p.and_then(|p| p.winner_cot).unwrap_or(f64::NAN))
        .collect();
    let (lo, hi) = cot
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let contours = contour_levels(lo, hi)
        .into_iter()
        .map(|level| (level, chain(&isolines(xs, ys, &cot, level))))
        .filter(|(_, s)| !s.is_empty())
        .collect();
    let walk: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| p.family_cot(&WALK_FAMILY)))
        .collect();
    let run: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| p.family_cot(&RUN_FAMILY)))
        .collect();
    let family: Vec<f64> = grid
        .iter()
        .map(|p| p.map_or(f64::NAN, |p| family_sign(p.winner_class.as_deref())))
        .collect();
    PhaseLayers {
        contours,
        boundary: walk_run_boundary(xs, ys, &walk, &run, &family),
    }
}

#[cfg(test)]
mod tests {
    use super::super::lin;
    use super::*;

    #[test]
    fn walk_run_boundary_lies_where_the_costs_cross() {
        // walk COT = 0.1 + 0.5 x, run COT = 0.3 + 0.2 x − 0.1 y: equal on the
        // line 0.3 x + 0.1 y = 0.2, i.e. x = (2 − y) / 3, inside the grid for
        // every y in [0, 1] (x from 0.667 down to 0.333)
        let xs = lin(0.0, 1.0, 7);
        let ys = lin(0.0, 1.0, 5);
        let walk: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |_| 0.1 + 0.5 * x))
            .collect();
        let run: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |&y| 0.3 + 0.2 * x - 0.1 * y))
            .collect();
        // the winners' families agree with the costs (walk where cheaper)
        let family: Vec<f64> = walk
            .iter()
            .zip(&run)
            .map(|(w, r)| if w < r { -1.0 } else { 1.0 })
            .collect();
        let b = walk_run_boundary(&xs, &ys, &walk, &run, &family);
        // one segment per row of cells the line crosses, at least
        assert!(b.len() >= ys.len() - 1);
        let mut ymin = f64::INFINITY;
        let mut ymax = f64::NEG_INFINITY;
        for s in &b {
            for &(x, y) in s {
                assert!((0.3 * x + 0.1 * y - 0.2).abs() < 1e-12, "({x}, {y})");
                ymin = ymin.min(y);
                ymax = ymax.max(y);
            }
        }
        assert!(ymin.abs() < 1e-12 && (ymax - 1.0).abs() < 1e-12);
        // where a family has no converged gait, the boundary falls back to
        // the midpoints between walk-won and run-won cells: walks win at
        // x ≤ 0.5, runs at x ≥ 0.667, so it lies at x = 7/12
        let none = vec![f64::NAN; run.len()];
        let winners: Vec<f64> = xs
            .iter()
            .flat_map(|&x| ys.iter().map(move |_| if x < 0.6 { -1.0 } else { 1.0 }))
            .collect();
        let b = walk_run_boundary(&xs, &ys, &walk, &none, &winners);
        assert_eq!(b.len(), ys.len() - 1);
        for s in &b {
            for &(x, _) in s {
                assert!((x - 7.0 / 12.0).abs() < 1e-12, "{x}");
            }
        }
        // and with neither costs nor walk/run winners there is none
        let other = vec![f64::NAN; run.len()];
        assert!(walk_run_boundary(&xs, &ys, &walk, &none, &other).is_empty());
    }

    #[test]
    fn levels_are_round_and_inside() {
        let l = nice_levels(0.013, 0.27, 8);
        assert_eq!(l, vec![0.05, 0.1, 0.15, 0.2, 0.25]);
        let l = nice_levels(1.0, 9.0, 4);
        assert_eq!(l, vec![2.0, 4.0, 6.0, 8.0]);
        assert!(nice_levels(1.0, 1.0, 4).is_empty());
        assert!(nice_levels(f64::INFINITY, 1.0, 4).is_empty());
    }

    #[test]
    fn contour_levels_go_logarithmic_over_more_than_a_factor_20() {
        // within a factor 20: the evenly spaced round levels
        assert_eq!(contour_levels(0.02, 0.27), nice_levels(0.02, 0.27, 8));
        // 3e-5 to 0.2: 1-2-5 of every decade in between, exactly written
        let l = contour_levels(3e-5, 0.2);
        assert_eq!(
            l,
            vec![5e-5, 1e-4, 2e-4, 5e-4, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1]
        );
        assert!(l.iter().all(|&v| v > 3e-5 && v < 0.2));
        // a zero or negative lower end has no decades: even levels
        assert_eq!(contour_levels(0.0, 1.0), nice_levels(0.0, 1.0, 8));
    }
}
