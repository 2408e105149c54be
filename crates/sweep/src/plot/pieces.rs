//! Contour pieces: the segments of one level set chained into polylines,
//! one per connected piece (closed when it ends where it starts), so each
//! piece can be drawn as one path and carry its own label.

use super::marching::Segment;
use std::collections::HashMap;

/// A connected piece of a level set: its points in order along it.
pub type Polyline = Vec<(f64, f64)>;

/// Bit-exact key of a point: marching squares computes a crossing shared by
/// two cells bit for bit alike ([`super::marching`]), so equal bits mean
/// the same crossing.
fn key(p: (f64, f64)) -> (u64, u64) {
    (p.0.to_bits(), p.1.to_bits())
}

/// The segments of one level chained into maximal polylines: two segments
/// join where they share an endpoint. Every segment appears in exactly one
/// piece; a closed piece repeats its first point at its end.
pub fn chain(segs: &[Segment]) -> Vec<Polyline> {
    // endpoint → the segments ending there (at most two on a grid)
    let mut at: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
    for (n, s) in segs.iter().enumerate() {
        for &p in s {
            at.entry(key(p)).or_default().push(n);
        }
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = vec![segs[start][0], segs[start][1]];
        extend(&mut line, segs, &at, &mut used);
        line.reverse();
        extend(&mut line, segs, &at, &mut used);
        out.push(line);
    }
    out
}

/// Appends to `line` the unused segments that continue it from its last
/// point, one after another, until none does.
fn extend(
    line: &mut Polyline,
    segs: &[Segment],
    at: &HashMap<(u64, u64), Vec<usize>>,
    used: &mut [bool],
) {
    loop {
        let end = key(*line.last().expect("a piece has two points or more"));
        let Some(&n) = at[&end].iter().find(|&&n| !used[n]) else {
            return;
        };
        used[n] = true;
        let s = segs[n];
        line.push(if key(s[0]) == end { s[1] } else { s[0] });
    }
}

/// Length of a polyline, in its own units.
pub fn arc_length(line: &[(f64, f64)]) -> f64 {
    line.windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .sum()
}

/// The point at arc length `s` along a polyline (clamped to its ends).
pub fn point_along(line: &[(f64, f64)], s: f64) -> (f64, f64) {
    let mut left = s.max(0.0);
    for w in line.windows(2) {
        let d = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        if d > 0.0 && left <= d {
            let t = left / d;
            return (
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            );
        }
        left -= d;
    }
    *line.last().expect("a polyline has a point")
}

#[cfg(test)]
mod tests {
    use super::super::lin;
    use super::super::marching::isolines;
    use super::*;

    fn field(xs: &[f64], ys: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        xs.iter()
            .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect()
    }

    #[test]
    fn two_hills_give_two_closed_pieces_and_keep_every_segment() {
        // two Gaussian bumps at x = ±0.5: the level 0.5 is two circles
        let (xs, ys) = (lin(-1.2, 1.2, 49), lin(-0.8, 0.8, 33));
        let g = |x: f64, y: f64, c: f64| (-((x - c).powi(2) + y * y) / 0.05).exp();
        let z = field(&xs, &ys, |x, y| g(x, y, 0.5) + g(x, y, -0.5));
        let segs = isolines(&xs, &ys, &z, 0.5);
        let pieces = chain(&segs);
        assert_eq!(pieces.len(), 2, "{} pieces", pieces.len());
        for p in &pieces {
            assert_eq!(key(p[0]), key(*p.last().unwrap()), "not closed");
            // each circle lies on one side of x = 0
            assert!(p.iter().all(|q| q.0 > 0.0) || p.iter().all(|q| q.0 < 0.0));
        }
        // every segment in exactly one piece: n points close n − 1 segments
        let n: usize = pieces.iter().map(|p| p.len() - 1).sum();
        assert_eq!(n, segs.len());
        // the circle's radius: g = 0.5 at r² = 0.05 ln 2
        let r = (0.05 * 2f64.ln()).sqrt();
        let len = arc_length(&pieces[0]);
        assert!(
            (len - 2.0 * std::f64::consts::PI * r).abs() < 0.02 * len,
            "{len}"
        );
    }

    #[test]
    fn an_open_line_across_the_grid_is_one_piece_from_edge_to_edge() {
        let (xs, ys) = (lin(0.0, 1.0, 11), lin(0.0, 1.0, 7));
        let z = field(&xs, &ys, |x, y| x + 0.3 * y);
        let pieces = chain(&isolines(&xs, &ys, &z, 0.55));
        assert_eq!(pieces.len(), 1);
        let p = &pieces[0];
        let ys_at: Vec<f64> = [p[0].1, p.last().unwrap().1].to_vec();
        assert!(ys_at.contains(&0.0) && ys_at.contains(&1.0), "{ys_at:?}");
        // half-way along it lies on the line, at y = 0.5
        let mid = point_along(p, arc_length(p) / 2.0);
        assert!((mid.0 + 0.3 * mid.1 - 0.55).abs() < 1e-12 && (mid.1 - 0.5).abs() < 1e-9);
    }
}
