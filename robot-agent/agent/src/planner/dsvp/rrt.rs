//! A rapidly-exploring random tree over known free space: DSVP's local stage grows one inside
//! its horizon, keeping what is still valid of the previous one (DSVP's `plannerInit` and
//! `pruneTree`).
//!
//! Each sample extends the nearest vertex by at most `step_m` towards it, and the new edge is
//! kept only when every cell it touches is passable on the belief (unknown blocks, as for
//! graph edges). Where samples come from is the caller's (uniform in a box, or biased towards
//! frontier), so a seeded generator gives the same tree for the same belief.

use crate::belief::BeliefGrid;
use crate::graph::edge_check::segment_is_passable;
use fare_sim::Point2;
use rand::Rng;
use std::collections::VecDeque;

/// A vertex of the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// Position, metres, world frame.
    pub pos: Point2,
    /// Index of the parent vertex (`None` for the root).
    pub parent: Option<usize>,
    /// Length of the branch from the root, metres.
    pub cost_m: f64,
}

/// The tree; vertex 0 is the root, and every parent comes before its children.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rrt {
    /// Vertices in the order they were added.
    pub vertices: Vec<Vertex>,
}

/// An axis-aligned box to sample in, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleBox {
    /// Lowest corner.
    pub min: Point2,
    /// Highest corner.
    pub max: Point2,
}

impl SampleBox {
    /// Whether the box has a positive area.
    pub fn is_valid(&self) -> bool {
        self.min.x < self.max.x && self.min.y < self.max.y
    }

    /// Whether `p` lies in the box.
    pub fn contains(&self, p: Point2) -> bool {
        (self.min.x..=self.max.x).contains(&p.x) && (self.min.y..=self.max.y).contains(&p.y)
    }

    /// A uniform sample in the box (which must be valid).
    pub fn sample(&self, rng: &mut impl Rng) -> Point2 {
        Point2::new(
            rng.random_range(self.min.x..self.max.x),
            rng.random_range(self.min.y..self.max.y),
        )
    }
}

impl Rrt {
    /// A tree of just its root.
    pub fn new(root: Point2) -> Self {
        Self { vertices: vec![Vertex { pos: root, parent: None, cost_m: 0.0 }] }
    }

    /// Grows a tree from `root` with `samples` uniform samples in `bounds`, edges at most
    /// `step_m`.
    pub fn grow(
        belief: &BeliefGrid,
        root: Point2,
        bounds: SampleBox,
        samples: usize,
        step_m: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let mut tree = Self::new(root);
        if bounds.is_valid() {
            for _ in 0..samples {
                let q = bounds.sample(rng);
                tree.extend(belief, q, step_m);
            }
        }
        tree
    }

    /// The tree re-rooted at `root` from what is still valid of `previous` (DSVP's
    /// pruning): of its vertices that `keep` accepts, those within `reach_m` of the new root
    /// and in passable line of it join the root, and the rest follow through the old tree's
    /// edges that are still passable on today's belief (breadth first, so parents still come
    /// before children). Vertices cut off that way, and their branches, are dropped.
    pub fn replant(
        belief: &BeliefGrid,
        root: Point2,
        previous: &Rrt,
        keep: impl Fn(Point2) -> bool,
        reach_m: f64,
    ) -> Self {
        let old = &previous.vertices;
        let kept: Vec<bool> = old.iter().map(|v| keep(v.pos)).collect();
        let mut adjacent: Vec<Vec<usize>> = vec![Vec::new(); old.len()];
        for (i, v) in old.iter().enumerate() {
            if let Some(p) = v.parent.filter(|&p| kept[i] && kept[p]) {
                adjacent[i].push(p);
                adjacent[p].push(i);
            }
        }
        let mut tree = Self::new(root);
        let mut slot: Vec<Option<usize>> = vec![None; old.len()];
        let mut queue = VecDeque::new();
        let mut seeds: Vec<(usize, f64)> = (0..old.len())
            .filter(|&i| kept[i])
            .map(|i| (i, old[i].pos.distance(root)))
            .filter(|&(_, d)| d <= reach_m)
            .collect();
        seeds.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        for (i, d) in seeds {
            if d < 1e-6 {
                slot[i] = Some(0);
            } else if segment_is_passable(belief, root, old[i].pos) {
                slot[i] = Some(tree.push(0, old[i].pos));
            } else {
                continue;
            }
            queue.push_back(i);
        }
        while let Some(u) = queue.pop_front() {
            let Some(su) = slot[u] else { continue };
            for &v in &adjacent[u] {
                if slot[v].is_none() && segment_is_passable(belief, old[u].pos, old[v].pos) {
                    slot[v] = Some(tree.push(su, old[v].pos));
                    queue.push_back(v);
                }
            }
        }
        tree
    }

    /// Extends the vertex nearest `q` by at most `step_m` towards it; whether a vertex was
    /// added (not when `q` sits on a vertex or the edge is not passable).
    pub fn extend(&mut self, belief: &BeliefGrid, q: Point2, step_m: f64) -> bool {
        let (near, d) = self.nearest(q);
        if d < 1e-6 {
            return false;
        }
        let from = self.vertices[near].pos;
        let t = (step_m / d).min(1.0);
        let new = Point2::new(from.x + (q.x - from.x) * t, from.y + (q.y - from.y) * t);
        if !segment_is_passable(belief, from, new) {
            return false;
        }
        self.push(near, new);
        true
    }

    /// The vertex nearest `q` and its distance.
    fn nearest(&self, q: Point2) -> (usize, f64) {
        self.vertices
            .iter()
            .enumerate()
            .map(|(i, v)| (i, v.pos.distance(q)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY))
    }

    /// Adds a vertex under `parent`; its index.
    fn push(&mut self, parent: usize, pos: Point2) -> usize {
        let cost_m = self.vertices[parent].cost_m + self.vertices[parent].pos.distance(pos);
        self.vertices.push(Vertex { pos, parent: Some(parent), cost_m });
        self.vertices.len() - 1
    }

    /// Positions from the root's first child down to vertex `i`, in order.
    pub fn branch(&self, i: usize) -> Vec<Point2> {
        let mut out = Vec::new();
        let mut cur = Some(i);
        while let Some(c) = cur.filter(|&c| c != 0) {
            out.push(self.vertices[c].pos);
            cur = self.vertices[c].parent;
        }
        out.reverse();
        out
    }

    /// Every edge as (parent position, child position).
    pub fn edges(&self) -> impl Iterator<Item = (Point2, Point2)> + '_ {
        self.vertices.iter().filter_map(|v| v.parent.map(|p| (self.vertices[p].pos, v.pos)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::CellState;
    use crate::testutil::explored_episode;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn tree(kind: &str, seed: u64) -> (Rrt, crate::testutil::Explored) {
        let x = explored_episode(kind, 20);
        let a = &x.ep.agent.model;
        let root = a.graph.node(a.robot()).pos;
        let spec = a.belief.spec();
        let (w, h) = spec.extent_m();
        let o = spec.origin;
        let bounds = SampleBox { min: o, max: Point2::new(o.x + w, o.y + h) };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (Rrt::grow(&a.belief, root, bounds, 400, 2.0, &mut rng), x)
    }

    #[test]
    fn edges_never_cross_occupied_or_unknown_cells() {
        for kind in ["indoor", "forest", "warehouse"] {
            let (t, x) = tree(kind, 5);
            let belief = &x.ep.agent.model.belief;
            assert!(t.vertices.len() > 20, "{kind}: the tree grew ({})", t.vertices.len());
            for (a, b) in t.edges() {
                assert!(a.distance(b) <= 2.0 + 1e-9);
                let spec = belief.spec();
                let blocked = fare_sim::grid::first_blocking(spec, a, b, |c| belief.is_free(c));
                assert!(blocked.is_none(), "{kind}: edge {a:?}→{b:?} crosses {blocked:?}");
            }
            // Costs add up along branches.
            for v in &t.vertices[1..] {
                let p = &t.vertices[v.parent.unwrap()];
                assert!((v.cost_m - p.cost_m - p.pos.distance(v.pos)).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn a_replanted_tree_keeps_valid_branches_and_prunes_the_rest() {
        let (t, x) = tree("indoor", 5);
        let belief = &x.ep.agent.model.belief;
        let root = t.vertices[0].pos;
        // Nothing changed: every vertex is kept.
        let same = Rrt::replant(belief, root, &t, |_| true, 2.0);
        assert_eq!(same.vertices.len(), t.vertices.len());
        // Vertices `keep` refuses go, and so do those they were the only link to: with a
        // disc of 6 m kept, everything left is within 6 m and joined by passable edges.
        let near = Rrt::replant(belief, root, &t, |p| p.distance(root) <= 6.0, 2.0);
        assert!(near.vertices.len() > 1 && near.vertices.len() < t.vertices.len());
        for v in &near.vertices {
            assert!(v.pos.distance(root) <= 6.0 + 1e-9);
        }
        for (a, b) in near.edges() {
            assert!(segment_is_passable(belief, a, b));
        }
        // On a belief where the tree's space is now blocked, its branches are pruned.
        let mut blocked = belief.clone();
        let spec = *blocked.spec();
        let c = spec.cell_at(root);
        for dx in -40..=40 {
            for dy in [-2i64, -1, 1, 2] {
                blocked.set(fare_sim::CellIndex::new(c.x + dx, c.y + dy), CellState::Occupied);
            }
        }
        let cut = Rrt::replant(&blocked, root, &t, |_| true, 2.0);
        assert!(cut.vertices.len() < t.vertices.len(), "a wall across the tree cuts branches");
        for (a, b) in cut.edges() {
            assert!(segment_is_passable(&blocked, a, b));
        }
    }

    #[test]
    fn the_same_seed_grows_the_same_tree() {
        let (a, _) = tree("forest", 9);
        let (b, _) = tree("forest", 9);
        let (c, _) = tree("forest", 10);
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
