//! Where contour labels go: one on every piece long enough to carry it,
//! inside the plot, and never over another label.
//!
//! Greedy, longest piece first: each piece tries points along it (its
//! middle first, then further out) and takes the first whose label box
//! fits on the line. Where contours crowd so that no point along a piece
//! is free, the label moves off the line, beside one of its points, with a
//! leader line back to it. Works in the drawing's own units (pixels), where
//! text has a size.

use super::pieces::{arc_length, point_along};

/// Where along a piece (a fraction of its length) a label is tried, in
/// order: the middle reads best, so first, then alternately further out,
/// every 2.5 % of the length.
fn along() -> impl Iterator<Item = f64> {
    std::iter::once(0.5).chain((1..=19).flat_map(|k| {
        let d = 0.025 * k as f64;
        [0.5 - d, 0.5 + d]
    }))
}

/// Gaps (drawing units) between a piece and a label moved off it, nearest
/// first, and the directions tried (compass points, up and down first:
/// contours crowd side by side more often than above each other).
const GAPS: [f64; 5] = [3.0, 8.0, 15.0, 24.0, 36.0];
const DIRECTIONS: [(f64, f64); 8] = [
    (0.0, -1.0),
    (0.0, 1.0),
    (1.0, -1.0),
    (-1.0, -1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
    (1.0, 0.0),
    (-1.0, 0.0),
];

/// An axis-aligned box: its centre and half sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelBox {
    /// Centre.
    pub at: (f64, f64),
    /// Half the width and half the height.
    pub half: (f64, f64),
}

impl LabelBox {
    fn overlaps(&self, o: &LabelBox, pad: f64) -> bool {
        (self.at.0 - o.at.0).abs() < self.half.0 + o.half.0 + pad
            && (self.at.1 - o.at.1).abs() < self.half.1 + o.half.1 + pad
    }
    fn inside(&self, lo: (f64, f64), hi: (f64, f64)) -> bool {
        self.at.0 - self.half.0 >= lo.0
            && self.at.0 + self.half.0 <= hi.0
            && self.at.1 - self.half.1 >= lo.1
            && self.at.1 + self.half.1 <= hi.1
    }
    /// The point of the box's edge nearest to `p` (outside it): where a
    /// leader line from `p` ends.
    pub fn edge_towards(&self, p: (f64, f64)) -> (f64, f64) {
        (
            p.0.clamp(self.at.0 - self.half.0, self.at.0 + self.half.0),
            p.1.clamp(self.at.1 - self.half.1, self.at.1 + self.half.1),
        )
    }
}

/// A placed label: its box, and the point of its piece it names (the box's
/// centre when the label sits on the line, else where its leader starts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// The label's box.
    pub label: LabelBox,
    /// Its point on the piece.
    pub anchor: (f64, f64),
}

impl Placed {
    /// Whether the label was moved off its piece (and needs a leader).
    pub fn off_line(&self) -> bool {
        self.label.at != self.anchor
    }
}

/// The candidate places of one piece's label, best first: on the line at
/// each point [`along`] it, then beside those points, nearest first.
fn candidates(
    piece: &[(f64, f64)],
    length: f64,
    half: (f64, f64),
) -> impl Iterator<Item = Placed> + '_ {
    let on = along().map(move |f| {
        let p = point_along(piece, f * length);
        Placed {
            label: LabelBox { at: p, half },
            anchor: p,
        }
    });
    let off = GAPS.into_iter().flat_map(move |g| {
        along().flat_map(move |f| {
            let p = point_along(piece, f * length);
            DIRECTIONS.into_iter().map(move |(ux, uy)| Placed {
                label: LabelBox {
                    at: (p.0 + ux * (half.0 + g), p.1 + uy * (half.1 + g)),
                    half,
                },
                anchor: p,
            })
        })
    });
    on.chain(off)
}

/// One label per piece: `pieces[n]` is a polyline in drawing units and
/// `sizes[n]` its label's (width, height); the plot spans `lo`..`hi`.
/// Each piece's label, or None where the piece is shorter than its label
/// or no place on or beside it leaves the label inside the plot and clear
/// of the others by `pad`.
pub fn place_labels(
    pieces: &[Vec<(f64, f64)>],
    sizes: &[(f64, f64)],
    (lo, hi): ((f64, f64), (f64, f64)),
    pad: f64,
) -> Vec<Option<Placed>> {
    let lengths: Vec<f64> = pieces.iter().map(|p| arc_length(p)).collect();
    let mut order: Vec<usize> = (0..pieces.len()).collect();
    order.sort_by(|&a, &b| lengths[b].total_cmp(&lengths[a]));
    let mut placed: Vec<LabelBox> = Vec::new();
    let mut out = vec![None; pieces.len()];
    for n in order {
        if lengths[n] < sizes[n].0 {
            continue;
        }
        let half = (sizes[n].0 / 2.0, sizes[n].1 / 2.0);
        let fits = candidates(&pieces[n], lengths[n], half)
            .find(|c| c.label.inside(lo, hi) && placed.iter().all(|o| !c.label.overlaps(o, pad)));
        if let Some(c) = fits {
            out[n] = Some(c);
            placed.push(c.label);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(labels: &[Option<Placed>]) -> Vec<LabelBox> {
        labels.iter().flatten().map(|p| p.label).collect()
    }

    #[test]
    fn crowded_parallel_lines_each_get_a_label_and_none_overlap() {
        // 12 horizontal lines 8 px apart, labels 13 px tall: at their
        // middles neighbours would overprint, so they stagger
        let pieces: Vec<Vec<(f64, f64)>> = (0..12)
            .map(|k| {
                vec![
                    (10.0, 20.0 + 8.0 * k as f64),
                    (610.0, 20.0 + 8.0 * k as f64),
                ]
            })
            .collect();
        let size = (34.0, 13.0);
        let got = place_labels(&pieces, &[size; 12], ((0.0, 0.0), (620.0, 140.0)), 2.0);
        assert!(got.iter().all(Option::is_some), "{got:?}");
        let b = boxes(&got);
        for (i, a) in b.iter().enumerate() {
            assert!(b[i + 1..].iter().all(|o| !a.overlaps(o, 2.0)), "{a:?}");
        }
        // each label sits on its own line: room enough to stagger them
        for (p, at) in pieces.iter().zip(&got) {
            let at = at.unwrap();
            assert!(!at.off_line() && at.anchor.1 == p[0].1, "{at:?}");
        }
    }

    #[test]
    fn a_piece_shorter_than_its_label_gets_none_one_at_the_edge_a_label_inside() {
        let pieces = vec![
            vec![(100.0, 100.0), (120.0, 100.0)], // 20 px: shorter than 34
            vec![(0.0, 3.0), (300.0, 3.0)],       // on the plot's top edge
            vec![(50.0, 60.0), (300.0, 60.0)],
        ];
        let size = (34.0, 13.0);
        let got = place_labels(&pieces, &[size; 3], ((0.0, 0.0), (400.0, 200.0)), 2.0);
        assert_eq!(got[0], None);
        // on the top edge: no room on the line, so beside it, inside
        let edge = got[1].expect("a label beside the edge piece");
        assert!(edge.off_line() && edge.label.inside((0.0, 0.0), (400.0, 200.0)));
        assert_eq!(edge.anchor.1, 3.0);
        assert_eq!(got[2].map(|p| p.label.at), Some((175.0, 60.0)));
    }

    #[test]
    fn where_lines_crowd_a_label_moves_beside_its_piece_with_a_leader() {
        // 10 short lines 3 px apart, 40 px long, labels 34 × 13: no two can
        // sit on their lines, so all but the first move off them
        let pieces: Vec<Vec<(f64, f64)>> = (0..10)
            .map(|k| {
                vec![
                    (200.0, 200.0 + 3.0 * k as f64),
                    (240.0, 200.0 + 3.0 * k as f64),
                ]
            })
            .collect();
        let size = (34.0, 13.0);
        let got = place_labels(&pieces, &[size; 10], ((0.0, 0.0), (600.0, 400.0)), 2.0);
        assert!(got.iter().all(Option::is_some), "{got:?}");
        let b = boxes(&got);
        for (i, a) in b.iter().enumerate() {
            assert!(b[i + 1..].iter().all(|o| !a.overlaps(o, 2.0)), "{a:?}");
        }
        assert!(got.iter().flatten().filter(|p| p.off_line()).count() >= 8);
        for (p, at) in pieces.iter().zip(&got) {
            let at = at.unwrap();
            // the anchor is on its own line, and the box does not cover it
            assert_eq!(at.anchor.1, p[0].1);
            assert!(at.anchor.0 >= 200.0 && at.anchor.0 <= 240.0);
            if at.off_line() {
                let e = at.label.edge_towards(at.anchor);
                assert!(
                    e != at.anchor
                        && (e.0 - at.anchor.0).hypot(e.1 - at.anchor.1)
                            <= 36.0 * 2f64.sqrt() + 1e-9,
                    "{at:?}"
                );
            }
        }
    }
}
