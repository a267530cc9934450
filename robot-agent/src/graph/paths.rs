//! Shortest paths on the viewpoint graph from the robot's node (Dijkstra, edge length in
//! metres). Nodes it cannot reach are not part of G_t for planning.

use super::viewpoint_graph::{NodeId, ViewpointGraph};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Distances and predecessors from one source node.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ShortestPaths {
    source: Option<NodeId>,
    dist: Vec<f64>,
    prev: Vec<u32>,
}

#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on distance; ties broken by node id for determinism.
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Shortest path length from `s` to `t` using only nodes for which `allow` holds (`s` is
/// always allowed), metres; `None` when `t` cannot be reached that way.
pub fn distance_within(
    graph: &ViewpointGraph,
    s: NodeId,
    t: NodeId,
    allow: impl Fn(NodeId) -> bool,
) -> Option<f64> {
    let mut dist: std::collections::HashMap<u32, f64> =
        std::collections::HashMap::from([(s.0, 0.0)]);
    let mut heap = BinaryHeap::from([Item(0.0, s.0)]);
    while let Some(Item(d, u)) = heap.pop() {
        if u == t.0 {
            return Some(d);
        }
        if dist.get(&u).is_some_and(|&best| d > best) {
            continue;
        }
        for &(v, w) in &graph.node(NodeId(u)).neighbors {
            let nd = d + w;
            if allow(v) && dist.get(&v.0).is_none_or(|&best| nd < best) {
                dist.insert(v.0, nd);
                heap.push(Item(nd, v.0));
            }
        }
    }
    None
}

impl ShortestPaths {
    /// Dijkstra from `source` over active nodes.
    pub fn compute(graph: &ViewpointGraph, source: NodeId) -> Self {
        let n = graph.nodes().len();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[source.index()] = 0.0;
        heap.push(Item(0.0, source.0));
        while let Some(Item(d, u)) = heap.pop() {
            if d > dist[u as usize] {
                continue;
            }
            for &(v, w) in &graph.node(NodeId(u)).neighbors {
                let nd = d + w;
                if nd < dist[v.index()] {
                    dist[v.index()] = nd;
                    prev[v.index()] = u;
                    heap.push(Item(nd, v.0));
                }
            }
        }
        Self { source: Some(source), dist, prev }
    }

    /// Path length to `target`, metres (`None` when unreachable).
    pub fn distance(&self, target: NodeId) -> Option<f64> {
        self.dist.get(target.index()).copied().filter(|d| d.is_finite())
    }

    /// Whether `target` is reachable.
    pub fn reachable(&self, target: NodeId) -> bool {
        self.distance(target).is_some()
    }

    /// Nodes from the source to `target`, both included (`None` when unreachable).
    pub fn path_to(&self, target: NodeId) -> Option<Vec<NodeId>> {
        self.distance(target)?;
        let mut path = vec![target];
        let mut cur = target;
        while Some(cur) != self.source {
            cur = NodeId(self.prev[cur.index()]);
            path.push(cur);
        }
        path.reverse();
        Some(path)
    }

    /// The first node after the source on the way to `target`.
    pub fn first_hop(&self, target: NodeId) -> Option<NodeId> {
        let path = self.path_to(target)?;
        path.get(1).copied()
    }

    /// Number of reachable nodes (the size of G_t).
    pub fn reachable_count(&self) -> usize {
        self.dist.iter().filter(|d| d.is_finite()).count()
    }
}
