//! A centred interval tree over per-cell value ranges: "which cells' ranges contain the
//! isovalue" in `O(log n + k)`, the paper's early cell culling.

/// A static interval tree over `[lo, hi]` ranges, answering stabbing queries.
#[derive(Clone, Debug, Default)]
pub struct IntervalTree {
    nodes: Vec<Node>,
    /// `(lo, id)` of every node's intervals, sorted by `lo` ascending (per node, a contiguous
    /// run), the bound inline so a scan touches one array.
    by_lo: Vec<(f64, u32)>,
    /// `(hi, id)` of the same runs, sorted by `hi` descending.
    by_hi: Vec<(f64, u32)>,
    ranges: Vec<[f64; 2]>,
}

#[derive(Clone, Debug)]
struct Node {
    center: f64,
    /// The node's run in `by_lo` / `by_hi`.
    start: u32,
    len: u32,
    left: Option<u32>,
    right: Option<u32>,
}

impl IntervalTree {
    /// Builds the tree over `ranges` (interval `i` is `ranges[i]`), in `O(n log n)`. A range
    /// with `lo > hi` or a NaN bound contains no value: it is kept (ids stay those of
    /// `ranges`) but never reported.
    ///
    /// # Panics
    /// With more than `u32::MAX` ranges (more cells than any dataset in memory can hold).
    pub fn new(ranges: &[[f64; 2]]) -> Self {
        let ids: Vec<u32> = (0..u32::try_from(ranges.len()).expect("at most u32::MAX ranges"))
            .filter(|&i| {
                let [lo, hi] = ranges[i as usize];
                lo <= hi
            })
            .collect();
        let mut tree = Self {
            ranges: ranges.to_vec(),
            ..Self::default()
        };
        tree.build(ids);
        tree
    }

    fn build(&mut self, ids: Vec<u32>) -> Option<u32> {
        if ids.is_empty() {
            return None;
        }
        // The median endpoint splits the intervals in balanced halves.
        let mut ends: Vec<f64> = ids.iter().flat_map(|&i| self.ranges[i as usize]).collect();
        let mid = ends.len() / 2;
        let center = *ends.select_nth_unstable_by(mid, f64::total_cmp).1;
        let (mut here, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
        for i in ids {
            let [lo, hi] = self.ranges[i as usize];
            if hi < center {
                left.push(i);
            } else if lo > center {
                right.push(i);
            } else {
                here.push(i);
            }
        }
        let node = self.nodes.len();
        let start = self.by_lo.len() as u32;
        let mut lo: Vec<(f64, u32)> = here
            .iter()
            .map(|&i| (self.ranges[i as usize][0], i))
            .collect();
        lo.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.by_lo.extend(lo);
        let mut hi: Vec<(f64, u32)> = here
            .iter()
            .map(|&i| (self.ranges[i as usize][1], i))
            .collect();
        hi.sort_by(|a, b| b.0.total_cmp(&a.0));
        self.by_hi.extend(hi);
        self.nodes.push(Node {
            center,
            start,
            len: here.len() as u32,
            left: None,
            right: None,
        });
        let l = self.build(left);
        let r = self.build(right);
        self.nodes[node].left = l;
        self.nodes[node].right = r;
        Some(node as u32)
    }

    /// The number of intervals.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether there are no intervals.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Calls `f` with the id of every interval containing `x` (`lo ≤ x ≤ hi`), in
    /// `O(log n + k)`. A NaN `x` lies in no interval.
    pub fn stab(&self, x: f64, mut f: impl FnMut(usize)) {
        let mut at = if self.nodes.is_empty() || x.is_nan() {
            None
        } else {
            Some(0)
        };
        while let Some(n) = at {
            let node = &self.nodes[n as usize];
            let run = node.start as usize..(node.start + node.len) as usize;
            if x < node.center {
                for &(lo, i) in &self.by_lo[run] {
                    if lo > x {
                        break;
                    }
                    f(i as usize);
                }
                at = node.left;
            } else {
                for &(hi, i) in &self.by_hi[run] {
                    if hi < x {
                        break;
                    }
                    f(i as usize);
                }
                at = if x > node.center { node.right } else { None };
            }
        }
    }

    /// The ids of the intervals containing `x`, ascending.
    pub fn query(&self, x: f64) -> Vec<usize> {
        let mut out = Vec::new();
        self.stab(x, |i| out.push(i));
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_testkit::Rng;

    #[test]
    fn queries_equal_brute_force() {
        let mut rng = Rng::new(0x17);
        for n in [0, 1, 2, 7, 100, 2000] {
            let ranges: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    if i % 10 == 0 {
                        let x = rng.uniform(-1.0, 1.0);
                        [x, x] // degenerate intervals (constant cells)
                    } else {
                        let a = rng.uniform(-1.0, 1.0);
                        [a, a + rng.uniform(0.0, 0.3)]
                    }
                })
                .collect();
            let tree = IntervalTree::new(&ranges);
            let mut probes: Vec<f64> = (0..200).map(|_| rng.uniform(-1.5, 1.5)).collect();
            probes.extend(ranges.iter().take(50).flatten()); // exactly on endpoints
            for x in probes {
                let brute: Vec<usize> = (0..n)
                    .filter(|&i| ranges[i][0] <= x && x <= ranges[i][1])
                    .collect();
                assert_eq!(tree.query(x), brute, "n={n} x={x}");
            }
        }
    }

    #[test]
    fn nan_and_inverted_ranges_and_nan_queries_report_nothing() {
        let ranges = [
            [0.0, 1.0],
            [f64::NAN, 1.0],
            [2.0, 1.0],
            [0.5, f64::NAN],
            [0.2, 0.8],
        ];
        let tree = IntervalTree::new(&ranges);
        assert_eq!(tree.len(), 5);
        assert_eq!(tree.query(0.6), vec![0, 4]);
        assert_eq!(tree.query(1.5), Vec::<usize>::new());
        assert!(tree.query(f64::NAN).is_empty());
    }
}
