//! A bounding-volume hierarchy over cells' world-space boxes: which cells a ray may cross, in
//! order of entry.

use ihos_mesh::Cell;
use ihos_poly::bernstein::SlopeBound;

use ihos_core::Ray;

use crate::curved::CurvedForms;

#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Leaf: `items[start..start + count]`; inner: children at `start` and `start + 1`.
    start: u32,
    count: u32,
}

/// A BVH over the cells of a dataset (median split on the longest axis, leaves of ≤ 4 cells;
/// a curved cell's box is its hull), with each member cell's [`SlopeBound`] (the exact
/// renderer's exclusion of ray segments) and, for curved members, their [`CurvedForms`].
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    items: Vec<u32>,
    /// By cell index: the slope bound of each member (the default elsewhere).
    slopes: Vec<SlopeBound>,
    /// By cell index: the Bernstein forms of each curved member (`None` elsewhere).
    curved: Vec<Option<CurvedForms>>,
}

fn bounds_of(boxes: &[([f64; 3], [f64; 3])], ids: &[u32]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in ids {
        let (l, h) = boxes[i as usize];
        for a in 0..3 {
            lo[a] = lo[a].min(l[a]);
            hi[a] = hi[a].max(h[a]);
        }
    }
    (lo, hi)
}

impl Bvh {
    /// Builds the hierarchy over all `cells`, in `O(n log n)`.
    pub fn new(cells: &[Cell]) -> Self {
        Self::over(cells, (0..cells.len() as u32).collect())
    }

    /// Builds the hierarchy over the cells `ids` of `cells` (e.g. the active ones).
    pub fn over(cells: &[Cell], ids: Vec<u32>) -> Self {
        let boxes: Vec<([f64; 3], [f64; 3])> = cells
            .iter()
            .map(|c| {
                let [lo, hi] = c.world_bounds();
                (lo, hi)
            })
            .collect();
        let n = ids.len() as u32;
        let mut slopes = vec![SlopeBound::default(); cells.len()];
        let mut curved = vec![None; cells.len()];
        for &i in &ids {
            let cell = &cells[i as usize];
            slopes[i as usize] = cell.poly.bernstein_box().slope_bound();
            curved[i as usize] = cell.curved.as_ref().map(|m| CurvedForms::new(m, cell));
        }
        let mut bvh = Self {
            nodes: Vec::new(),
            items: ids,
            slopes,
            curved,
        };
        if n == 0 {
            return bvh;
        }
        let (lo, hi) = bounds_of(&boxes, &bvh.items);
        bvh.nodes.push(Node {
            lo,
            hi,
            start: 0,
            count: n,
        });
        let mut todo = vec![0usize];
        while let Some(n) = todo.pop() {
            let (start, count) = (bvh.nodes[n].start as usize, bvh.nodes[n].count as usize);
            if count <= 4 {
                continue;
            }
            let (lo, hi) = (bvh.nodes[n].lo, bvh.nodes[n].hi);
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .expect("three axes");
            let centre = |i: &u32| boxes[*i as usize].0[axis] + boxes[*i as usize].1[axis];
            let items = &mut bvh.items[start..start + count];
            items.select_nth_unstable_by(count / 2, |a, b| centre(a).total_cmp(&centre(b)));
            let first = bvh.nodes.len() as u32;
            for (s, c) in [(start, count / 2), (start + count / 2, count - count / 2)] {
                let (lo, hi) = bounds_of(&boxes, &bvh.items[s..s + c]);
                bvh.nodes.push(Node {
                    lo,
                    hi,
                    start: s as u32,
                    count: c as u32,
                });
                todo.push(bvh.nodes.len() - 1);
            }
            bvh.nodes[n].start = first;
            bvh.nodes[n].count = 0; // inner
        }
        bvh
    }

    /// The Bernstein forms of member cell `cell` when it is curved.
    pub fn curved(&self, cell: u32) -> Option<&CurvedForms> {
        self.curved[cell as usize].as_ref()
    }

    /// The slope bound of member cell `cell`.
    pub fn slope(&self, cell: u32) -> &SlopeBound {
        &self.slopes[cell as usize]
    }

    /// The cells whose boxes the ray enters at `t ∈ [0, t_max]`, with their entry `t`, sorted
    /// by entry (front to back).
    pub fn candidates(&self, ray: &Ray, t_max: f64) -> Vec<(f64, u32)> {
        let mut out = Vec::new();
        if self.nodes.is_empty() {
            return out;
        }
        let inv = ray.dir.map(|d| 1.0 / d);
        let slab = |n: &Node| -> Option<f64> {
            let (mut t0, mut t1) = (0.0f64, t_max);
            for (a, inv) in inv.iter().enumerate() {
                let (u, v) = (
                    (n.lo[a] - ray.origin[a]) * inv,
                    (n.hi[a] - ray.origin[a]) * inv,
                );
                let (near, far) = if u <= v { (u, v) } else { (v, u) };
                // NaN (a zero direction on a box face) keeps the current bound.
                t0 = if near > t0 { near } else { t0 };
                t1 = if far < t1 { far } else { t1 };
            }
            (t0 <= t1).then_some(t0)
        };
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let Some(t) = slab(node) else { continue };
            if node.count > 0 {
                let s = node.start as usize;
                out.extend(
                    self.items[s..s + node.count as usize]
                        .iter()
                        .map(|&i| (t, i)),
                );
            } else {
                stack.push(node.start as usize);
                stack.push(node.start as usize + 1);
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }
}
