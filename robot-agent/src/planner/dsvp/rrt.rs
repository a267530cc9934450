//! A rapidly-exploring random tree over known free space: DSVP's local stage grows one inside
//! its horizon each time it replans.
//!
//! Samples are uniform in a box; each extends the nearest vertex by at most `step_m` towards
//! the sample, and the new edge is kept only when every cell it touches is known free on the
//! belief (unknown blocks, as for graph edges). The random source is passed in, so a seeded
//! generator gives the same tree for the same belief.

use crate::belief::BeliefGrid;
use crate::graph::edge_check::segment_is_passable;
use fare_sim::Point2;
use rand::Rng;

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

impl Rrt {
    /// Grows a tree from `root` with `samples` samples in `bounds`, edges at most `step_m`.
    pub fn grow(
        belief: &BeliefGrid,
        root: Point2,
        bounds: SampleBox,
        samples: usize,
        step_m: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let mut vertices = vec![Vertex { pos: root, parent: None, cost_m: 0.0 }];
        if !(bounds.min.x < bounds.max.x && bounds.min.y < bounds.max.y) {
            return Self { vertices };
        }
        for _ in 0..samples {
            let q = Point2::new(
                rng.random_range(bounds.min.x..bounds.max.x),
                rng.random_range(bounds.min.y..bounds.max.y),
            );
            let (near, d) = vertices
                .iter()
                .enumerate()
                .map(|(i, v)| (i, v.pos.distance(q)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap_or((0, 0.0));
            if d < 1e-6 {
                continue;
            }
            let from = vertices[near].pos;
            let t = (step_m / d).min(1.0);
            let new = Point2::new(from.x + (q.x - from.x) * t, from.y + (q.y - from.y) * t);
            if segment_is_passable(belief, from, new) {
                vertices.push(Vertex {
                    pos: new,
                    parent: Some(near),
                    cost_m: vertices[near].cost_m + from.distance(new),
                });
            }
        }
        Self { vertices }
    }

    /// Every edge as (parent position, child position).
    pub fn edges(&self) -> impl Iterator<Item = (Point2, Point2)> + '_ {
        self.vertices.iter().filter_map(|v| v.parent.map(|p| (self.vertices[p].pos, v.pos)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
                for s in fare_sim::grid::trace_segment(spec, a, b) {
                    assert!(
                        belief.is_free(s.cell),
                        "{kind}: edge {a:?}→{b:?} crosses {:?}",
                        s.cell
                    );
                }
            }
            // Costs add up along branches.
            for v in &t.vertices[1..] {
                let p = &t.vertices[v.parent.unwrap()];
                assert!((v.cost_m - p.cost_m - p.pos.distance(v.pos)).abs() < 1e-9);
            }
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
