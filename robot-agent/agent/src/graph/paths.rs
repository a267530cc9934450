//! Shortest paths on the viewpoint graph from the robot's node (Dijkstra, edge length in
//! metres). Nodes it cannot reach are not part of G_t for planning.

use super::viewpoint_graph::{NodeId, ViewpointGraph};
use ordered_float::OrderedFloat;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// Distances and predecessors from one source node.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ShortestPaths {
    source: Option<NodeId>,
    dist: Vec<f64>,
    prev: Vec<u32>,
}

/// A Dijkstra queue: pops the nearest node first, the lower id on equal distances, so every
/// run visits nodes in the same order.
#[derive(Debug, Default)]
struct Frontier(BinaryHeap<Reverse<(OrderedFloat<f64>, u32)>>);

impl Frontier {
    fn push(&mut self, d: f64, node: u32) {
        self.0.push(Reverse((OrderedFloat(d), node)));
    }

    fn pop(&mut self) -> Option<(f64, u32)> {
        self.0.pop().map(|Reverse((OrderedFloat(d), node))| (d, node))
    }
}

/// Shortest path lengths from `s` to each of `targets` using only nodes for which `allow`
/// holds (`s` is always allowed), metres; `None` where a target cannot be reached that way.
/// Dijkstra, stopped once every target is settled.
pub fn distances_within(
    graph: &ViewpointGraph,
    s: NodeId,
    targets: &[NodeId],
    allow: impl Fn(NodeId) -> bool,
) -> Vec<Option<f64>> {
    let mut dist: HashMap<u32, f64> = HashMap::from([(s.0, 0.0)]);
    let mut left = targets.iter().filter(|t| **t != s).count();
    let mut queue = Frontier::default();
    queue.push(0.0, s.0);
    while left > 0
        && let Some((d, u)) = queue.pop()
    {
        if dist.get(&u).is_some_and(|&best| d > best) {
            continue;
        }
        if u != s.0 && targets.contains(&NodeId(u)) {
            left -= 1;
        }
        for &(v, w) in &graph.node(NodeId(u)).neighbors {
            let nd = d + w;
            if allow(v) && dist.get(&v.0).is_none_or(|&best| nd < best) {
                dist.insert(v.0, nd);
                queue.push(nd, v.0);
            }
        }
    }
    targets.iter().map(|t| dist.get(&t.0).copied()).collect()
}

/// Shortest path length from `s` to `t` using only nodes for which `allow` holds (`s` is
/// always allowed), metres; `None` when `t` cannot be reached that way.
pub fn distance_within(
    graph: &ViewpointGraph,
    s: NodeId,
    t: NodeId,
    allow: impl Fn(NodeId) -> bool,
) -> Option<f64> {
    distances_within(graph, s, &[t], allow)[0]
}

impl ShortestPaths {
    /// Dijkstra from `source` over active nodes.
    pub fn compute(graph: &ViewpointGraph, source: NodeId) -> Self {
        let n = graph.nodes().len();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut queue = Frontier::default();
        dist[source.index()] = 0.0;
        queue.push(0.0, source.0);
        while let Some((d, u)) = queue.pop() {
            if d > dist[u as usize] {
                continue;
            }
            for &(v, w) in &graph.node(NodeId(u)).neighbors {
                let nd = d + w;
                if nd < dist[v.index()] {
                    dist[v.index()] = nd;
                    prev[v.index()] = u;
                    queue.push(nd, v.0);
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
