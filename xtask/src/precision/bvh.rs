//! The oracle's candidate search: a bounding-volume hierarchy in f64 over the primitives'
//! boxes, each grown by a margin, that lists every primitive whose grown box a ray segment
//! meets. The oracle then decides each candidate in double-double, and any primitive within
//! the margin of a ray is among the candidates, so decisions (and their margins below the
//! margin) never depend on the hierarchy. Median split on the longest axis of the centroids'
//! box, four primitives a leaf: simple, and the oracle's time goes to the double-double tests.

use glam::DVec3;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    pub min: DVec3,
    pub max: DVec3,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    fn union(self, o: Bounds) -> Bounds {
        Bounds {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Whether the segment `o + t d`, `0 <= t <= t_max`, meets the box (slabs in f64; a zero
    /// component of `d` tests the origin against that slab).
    fn meets(&self, o: DVec3, inv: DVec3, d: DVec3, t_max: f64) -> bool {
        let (mut lo, mut hi) = (0.0f64, t_max);
        for k in 0..3 {
            if d[k] == 0.0 {
                if o[k] < self.min[k] || o[k] > self.max[k] {
                    return false;
                }
                continue;
            }
            let (a, b) = ((self.min[k] - o[k]) * inv[k], (self.max[k] - o[k]) * inv[k]);
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            lo = lo.max(a);
            hi = hi.min(b);
            if lo > hi {
                return false;
            }
        }
        true
    }
}

enum Node {
    Leaf { first: u32, count: u32 },
    Inner { left: u32, right: u32 },
}

/// The hierarchy over a list of boxes (indices into that list).
pub struct Bvh {
    nodes: Vec<(Bounds, Node)>,
    order: Vec<u32>,
}

const LEAF: usize = 4;

impl Bvh {
    /// The hierarchy over `boxes`, each grown by `margin` on every side.
    pub fn new(boxes: &[Bounds], margin: f64) -> Bvh {
        let grown: Vec<Bounds> = boxes
            .iter()
            .map(|b| Bounds {
                min: b.min - DVec3::splat(margin),
                max: b.max + DVec3::splat(margin),
            })
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::new(),
            order: (0..boxes.len() as u32).collect(),
        };
        if !boxes.is_empty() {
            let mut order = std::mem::take(&mut bvh.order);
            bvh.build(&grown, &mut order, 0);
            bvh.order = order;
        }
        bvh
    }

    fn build(&mut self, boxes: &[Bounds], ids: &mut [u32], first: usize) -> u32 {
        let bounds = ids
            .iter()
            .fold(Bounds::EMPTY, |acc, &i| acc.union(boxes[i as usize]));
        let at = self.nodes.len() as u32;
        if ids.len() <= LEAF {
            self.nodes.push((
                bounds,
                Node::Leaf {
                    first: first as u32,
                    count: ids.len() as u32,
                },
            ));
            return at;
        }
        let centre = |i: u32| (boxes[i as usize].min + boxes[i as usize].max) * 0.5;
        let (lo, hi) = ids.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &i| (lo.min(centre(i)), hi.max(centre(i))),
        );
        let ext = hi - lo;
        let axis = if ext.x >= ext.y && ext.x >= ext.z {
            0
        } else if ext.y >= ext.z {
            1
        } else {
            2
        };
        let mid = ids.len() / 2;
        ids.select_nth_unstable_by(mid, |&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]));
        self.nodes.push((bounds, Node::Inner { left: 0, right: 0 }));
        let (l, r) = ids.split_at_mut(mid);
        let left = self.build(boxes, l, first);
        let right = self.build(boxes, r, first + mid);
        self.nodes[at as usize].1 = Node::Inner { left, right };
        at
    }

    /// Calls `visit` with every primitive whose grown box the segment `o + t d`,
    /// `0 <= t <= t_max`, meets.
    pub fn candidates(&self, o: DVec3, d: DVec3, t_max: f64, mut visit: impl FnMut(u32)) {
        if self.nodes.is_empty() {
            return;
        }
        let inv = d.recip();
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let (b, node) = &self.nodes[n as usize];
            if !b.meets(o, inv, d, t_max) {
                continue;
            }
            match *node {
                Node::Leaf { first, count } => {
                    for &i in &self.order[first as usize..(first + count) as usize] {
                        visit(i);
                    }
                }
                Node::Inner { left, right } => {
                    stack.push(left);
                    stack.push(right);
                }
            }
        }
    }
}
