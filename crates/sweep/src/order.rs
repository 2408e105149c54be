//! Traversal order: snake (boustrophedon) over the grid, so consecutive
//! points are neighbours (differ by one step along one axis); shards and
//! parallel chunks are contiguous blocks of it.

use super::SweepError;

/// Multi-indices of a grid of `shape` in snake order: the first axis is the
/// slowest; each faster axis runs forwards or backwards by the parity of the
/// slower indices' position, so every step moves one cell along one axis.
pub fn snake(shape: &[usize]) -> Vec<Vec<usize>> {
    if shape.is_empty() || shape.contains(&0) {
        return Vec::new();
    }
    let mut out: Vec<Vec<usize>> = vec![Vec::new()];
    for &n in shape {
        let mut next = Vec::with_capacity(out.len() * n);
        for (k, prefix) in out.iter().enumerate() {
            for j in 0..n {
                let i = if k % 2 == 0 { j } else { n - 1 - j };
                let mut p = prefix.clone();
                p.push(i);
                next.push(p);
            }
        }
        out = next;
    }
    out
}

/// Shard `i` of `n` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard, in [0, count).
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N` (0 ≤ I < N).
    pub fn parse(s: &str) -> Result<Shard, SweepError> {
        let bad = |m: String| SweepError::Grid {
            field: "shard".into(),
            message: m,
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("`{s}`: expected I/N, e.g. 0/4")))?;
        let i: usize = i
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{s}`: I is not a non-negative integer")))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{s}`: N is not a positive integer")))?;
        Shard::new(i, n).map_err(|m| bad(format!("`{s}`: {m}")))
    }

    /// Check 0 ≤ index < count.
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("N must be at least 1".into());
        }
        if index >= count {
            return Err(format!("I = {index} must be below N = {count} (0-based)"));
        }
        Ok(Shard { index, count })
    }

    /// The positions [lo, hi) of this shard's contiguous block of `n` points.
    pub fn range(&self, n: usize) -> std::ops::Range<usize> {
        (self.index * n / self.count)..((self.index + 1) * n / self.count)
    }

    /// The positions of this shard when `n` points are cut into continuation
    /// blocks of `block` points ([`blocks`]): whole blocks only, so every
    /// point has the same neighbour chain, and so the same result, as in a
    /// single-process run. With more shards than blocks some shards are
    /// empty.
    pub fn block_range(&self, n: usize, block: usize) -> std::ops::Range<usize> {
        let b = block.max(1);
        let r = self.range(n.div_ceil(b));
        (r.start * b).min(n)..(r.end * b).min(n)
    }
}

/// Split `n` consecutive points into contiguous chunks for `threads` workers:
/// about four chunks per worker for balance, at least one point each.
pub fn chunks(n: usize, threads: usize) -> Vec<std::ops::Range<usize>> {
    if n == 0 {
        return Vec::new();
    }
    let k = (4 * threads.max(1)).min(n);
    (0..k).map(|c| (c * n / k)..((c + 1) * n / k)).collect()
}

/// Cut the positions `range` of the traversal order into blocks fixed on
/// the global order: [kB, (k+1)B) ∩ range. Unlike [`chunks`], the cut does
/// not depend on the thread count, so continuation (which warm-starts each
/// point from the previous one of its block) gives the same result on any
/// machine and on resume.
pub fn blocks(range: std::ops::Range<usize>, block: usize) -> Vec<std::ops::Range<usize>> {
    let b = block.max(1);
    let mut out = Vec::new();
    let mut lo = range.start;
    while lo < range.end {
        let hi = ((lo / b + 1) * b).min(range.end);
        out.push(lo..hi);
        lo = hi;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_take_whole_blocks_and_cover_every_point_once() {
        for (n, block, count) in [
            (12, 3, 4),
            (12, 20, 4),
            (100, 20, 3),
            (7, 1, 7),
            (45, 10, 4),
        ] {
            let mut next = 0;
            for i in 0..count {
                let r = Shard::new(i, count).unwrap().block_range(n, block);
                assert_eq!(r.start, next, "contiguous");
                assert!(
                    r.start.is_multiple_of(block) || r.is_empty(),
                    "starts a block"
                );
                next = r.end;
            }
            assert_eq!(next, n, "covers all {n} points");
        }
        // block 1 (no continuation) is the plain contiguous partition
        let s = Shard::new(2, 4).unwrap();
        assert_eq!(s.block_range(13, 1), s.range(13));
    }

    #[test]
    fn snake_steps_are_neighbours_and_cover_the_grid() {
        for shape in [vec![3, 2], vec![4], vec![2, 3, 4]] {
            let o = snake(&shape);
            assert_eq!(o.len(), shape.iter().product::<usize>());
            let mut seen = std::collections::HashSet::new();
            for p in &o {
                assert!(seen.insert(p.clone()));
            }
            for w in o.windows(2) {
                let d: usize = w[0].iter().zip(&w[1]).map(|(a, b)| a.abs_diff(*b)).sum();
                assert_eq!(d, 1, "{:?} -> {:?}", w[0], w[1]);
            }
        }
    }

    #[test]
    fn shards_partition() {
        assert!(Shard::parse("5/4").is_err());
        assert!(Shard::parse("0/0").is_err());
        let n = 11;
        let mut all = Vec::new();
        for i in 0..4 {
            all.extend(Shard::new(i, 4).unwrap().range(n));
        }
        assert_eq!(all, (0..n).collect::<Vec<_>>());
        let c: Vec<usize> = chunks(10, 2).into_iter().flatten().collect();
        assert_eq!(c, (0..10).collect::<Vec<_>>());
        // blocks are aligned to multiples of the block length, whatever the range
        assert_eq!(blocks(3..11, 4), vec![3..4, 4..8, 8..11]);
        assert_eq!(blocks(0..8, 4), vec![0..4, 4..8]);
        assert_eq!(blocks(5..5, 4), Vec::<std::ops::Range<usize>>::new());
    }
}
