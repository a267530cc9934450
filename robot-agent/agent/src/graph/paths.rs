//! Shortest paths on the viewpoint graph from the robot's node (Dijkstra, edge length in
//! metres). Nodes it cannot reach are not part of G_t for planning.
//!
//! A decision pays only for the paths it asks for. [`ShortestPaths::compute`] labels the
//! robot's component (a breadth-first pass: which nodes are reachable, and how many) and
//! seeds a Dijkstra search that settles nodes only as queries need them: a distance, a path
//! or the next node [by distance](ShortestPaths::by_distance) settles nodes in order until
//! that one is settled, and keeps them for the next query. A settled node's distance and
//! predecessor are final, so every answer equals that of a search run to the end, at the
//! cost of the nodes nearer than the farthest one asked about (the planners that score
//! frontiers by utility per metre stop once no farther node can win:
//! [`crate::guidance::best_frontier`]).
//!
//! The search state sits behind a [`RefCell`] so that the planners' read-only view can
//! advance it; its queries take the graph the paths were computed on.

use super::reach::Reach;
use super::viewpoint_graph::{EdgeChanges, NodeId, ViewpointGraph};
use ordered_float::OrderedFloat;
use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Which nodes the robot can reach, and the shortest paths from it, settled on demand.
#[derive(Debug, Clone, Default)]
pub struct ShortestPaths {
    source: Option<NodeId>,
    /// The source's component.
    reach: Reach,
    search: RefCell<Search>,
}

/// The Dijkstra search behind [`ShortestPaths`], as far as queries have taken it.
#[derive(Debug, Clone, Default)]
struct Search {
    dist: Vec<f64>,
    prev: Vec<u32>,
    settled: Vec<bool>,
    /// Settled nodes in the order they were settled: ascending (distance, id).
    order: Vec<u32>,
    queue: Frontier,
}

impl Search {
    /// Settles the next node and relaxes its edges; `None` once the queue is empty.
    fn settle_next(&mut self, graph: &ViewpointGraph) -> Option<u32> {
        while let Some((d, u)) = self.queue.pop() {
            let ui = u as usize;
            if self.settled[ui] || d > self.dist[ui] {
                continue;
            }
            self.settled[ui] = true;
            self.order.push(u);
            for &(v, w) in &graph.node(NodeId(u)).neighbors {
                let nd = d + w;
                if nd < self.dist[v.index()] {
                    self.dist[v.index()] = nd;
                    self.prev[v.index()] = u;
                    self.queue.push(nd, v.0);
                }
            }
            return Some(u);
        }
        None
    }

    /// Settles nodes until `target` is settled (or nothing is left to settle).
    fn settle(&mut self, graph: &ViewpointGraph, target: NodeId) -> bool {
        while !self.settled.get(target.index()).copied().unwrap_or(false) {
            if self.settle_next(graph).is_none() {
                return false;
            }
        }
        true
    }
}

/// A Dijkstra queue: pops the nearest node first, the lower id on equal distances, so every
/// run visits nodes in the same order.
#[derive(Debug, Clone, Default)]
struct Frontier(BinaryHeap<Reverse<(OrderedFloat<f64>, u32)>>);

impl Frontier {
    fn push(&mut self, d: f64, node: u32) {
        self.0.push(Reverse((OrderedFloat(d), node)));
    }

    fn pop(&mut self) -> Option<(f64, u32)> {
        self.0.pop().map(|Reverse((OrderedFloat(d), node))| (d, node))
    }
}

/// A set of node indices that empties in constant time, for searches that touch a few nodes
/// of a large graph: a node is in it while its stamp is the current epoch.
#[derive(Debug, Clone, Default)]
pub(crate) struct Stamps {
    stamp: Vec<u32>,
    epoch: u32,
}

impl Stamps {
    /// Empties the set, for a graph of `n` nodes.
    pub(crate) fn clear(&mut self, n: usize) {
        if self.stamp.len() < n {
            self.stamp.resize(n, 0);
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.epoch = 1;
        }
    }

    /// Adds node index `i`.
    pub(crate) fn insert(&mut self, i: usize) {
        self.stamp[i] = self.epoch;
    }

    /// Whether node index `i` is in the set.
    pub(crate) fn contains(&self, i: usize) -> bool {
        self.stamp[i] == self.epoch
    }
}

/// Reusable buffers for searches restricted to some nodes ([`RestrictedSearch::distances`]):
/// a distance counts where its node is stamped (`Stamps`) in this search, so a search costs
/// the nodes it reaches, not the size of the graph.
#[derive(Debug, Clone, Default)]
pub struct RestrictedSearch {
    dist: Vec<f64>,
    known: Stamps,
    queue: Frontier,
}

impl RestrictedSearch {
    /// Shortest path lengths from `s` to each of `targets` using only nodes for which `allow`
    /// holds (`s` is always allowed), metres; `None` where a target cannot be reached that
    /// way. Dijkstra, stopped once every target is settled.
    pub fn distances(
        &mut self,
        graph: &ViewpointGraph,
        s: NodeId,
        targets: &[NodeId],
        allow: impl Fn(NodeId) -> bool,
    ) -> Vec<Option<f64>> {
        let n = graph.nodes().len();
        if self.dist.len() < n {
            self.dist.resize(n, f64::INFINITY);
        }
        self.known.clear(n);
        let (dist, known) = (&mut self.dist, &mut self.known);
        dist[s.index()] = 0.0;
        known.insert(s.index());
        let mut left = targets.iter().filter(|t| **t != s).count();
        self.queue.0.clear();
        self.queue.push(0.0, s.0);
        while left > 0
            && let Some((d, u)) = self.queue.pop()
        {
            if d > dist[u as usize] {
                continue;
            }
            if u != s.0 && targets.contains(&NodeId(u)) {
                left -= 1;
            }
            for &(v, w) in &graph.node(NodeId(u)).neighbors {
                let nd = d + w;
                let vi = v.index();
                if allow(v) && (!known.contains(vi) || nd < dist[vi]) {
                    dist[vi] = nd;
                    known.insert(vi);
                    self.queue.push(nd, v.0);
                }
            }
        }
        targets.iter().map(|t| known.contains(t.index()).then(|| dist[t.index()])).collect()
    }
}

/// Shortest path lengths from `s` to each of `targets` using only nodes for which `allow`
/// holds (`s` is always allowed), metres; `None` where a target cannot be reached that way.
/// Dijkstra, stopped once every target is settled ([`RestrictedSearch`] with fresh buffers).
pub fn distances_within(
    graph: &ViewpointGraph,
    s: NodeId,
    targets: &[NodeId],
    allow: impl Fn(NodeId) -> bool,
) -> Vec<Option<f64>> {
    RestrictedSearch::default().distances(graph, s, targets, allow)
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
    /// The paths from `source`: its component labelled now, distances settled on demand.
    pub fn compute(graph: &ViewpointGraph, source: NodeId) -> Self {
        let mut p = Self { reach: Reach::full(graph, source), ..Self::default() };
        p.restart(graph, source);
        p
    }

    /// The paths from `source` after `graph` changed by `changes` since these paths were
    /// made: the component is updated from the changes ([`Reach::update`]), the search starts
    /// again (its buffers kept). Equal to [`ShortestPaths::compute`].
    pub fn recompute(&mut self, graph: &ViewpointGraph, source: NodeId, changes: &EdgeChanges) {
        if self.source.is_none() {
            self.reach = Reach::full(graph, source);
        } else {
            self.reach.update(graph, source, changes);
        }
        self.restart(graph, source);
    }

    /// The component's bookkeeping: updates answered from the changes, full labellings.
    pub fn reach(&self) -> &Reach {
        &self.reach
    }

    fn restart(&mut self, graph: &ViewpointGraph, source: NodeId) {
        let n = graph.nodes().len();
        let s = self.search.get_mut();
        s.dist.clear();
        s.dist.resize(n, f64::INFINITY);
        s.prev.clear();
        s.prev.resize(n, u32::MAX);
        s.settled.clear();
        s.settled.resize(n, false);
        s.order.clear();
        s.queue.0.clear();
        s.dist[source.index()] = 0.0;
        s.queue.push(0.0, source.0);
        self.source = Some(source);
    }

    /// Whether `target` is reachable.
    pub fn reachable(&self, target: NodeId) -> bool {
        self.reach.contains(target)
    }

    /// Number of reachable nodes (the size of G_t).
    pub fn reachable_count(&self) -> usize {
        self.reach.count()
    }

    /// Path length to `target` on `graph` (the graph the paths were computed on), metres;
    /// `None` when unreachable.
    pub fn distance(&self, graph: &ViewpointGraph, target: NodeId) -> Option<f64> {
        if !self.reachable(target) {
            return None;
        }
        debug_assert_eq!(graph.nodes().len(), self.search.borrow().dist.len(), "another graph");
        let mut s = self.search.borrow_mut();
        s.settle(graph, target).then(|| s.dist[target.index()])
    }

    /// Nodes from the source to `target`, both included (`None` when unreachable).
    pub fn path_to(&self, graph: &ViewpointGraph, target: NodeId) -> Option<Vec<NodeId>> {
        self.distance(graph, target)?;
        let s = self.search.borrow();
        let mut path = vec![target];
        let mut cur = target;
        while Some(cur) != self.source {
            cur = NodeId(s.prev[cur.index()]);
            path.push(cur);
        }
        path.reverse();
        Some(path)
    }

    /// The first node after the source on the way to `target`.
    pub fn first_hop(&self, graph: &ViewpointGraph, target: NodeId) -> Option<NodeId> {
        let path = self.path_to(graph, target)?;
        path.get(1).copied()
    }

    /// The reachable nodes with their path lengths, nearest first (ties by id), the source
    /// first: settled as the iteration goes.
    pub fn by_distance<'a>(
        &'a self,
        graph: &'a ViewpointGraph,
    ) -> impl Iterator<Item = (NodeId, f64)> + 'a {
        debug_assert!(
            self.source.is_none() || graph.nodes().len() == self.search.borrow().dist.len(),
            "another graph"
        );
        let mut i = 0;
        std::iter::from_fn(move || {
            let mut s = self.search.borrow_mut();
            let u = match s.order.get(i) {
                Some(&u) => u,
                None => s.settle_next(graph)?,
            };
            i += 1;
            Some((NodeId(u), s.dist[u as usize]))
        })
    }

    /// Number of nodes settled so far (what the queries of this decision cost).
    pub fn settled_count(&self) -> usize {
        self.search.borrow().order.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::explored_episode;

    #[test]
    fn settling_on_demand_gives_the_whole_search_answers_in_any_query_order() {
        for (kind, steps) in [("indoor", 30), ("forest", 20)] {
            let x = explored_episode(kind, steps);
            let (g, robot) = (&x.ep.agent.model.graph, x.ep.agent.model.robot());
            let ids: Vec<NodeId> = (0..g.nodes().len() as u32).map(NodeId).collect();
            // One query at a time, farthest-looking (highest id) first, against a search per
            // target from scratch.
            let paths = ShortestPaths::compute(g, robot);
            for &t in ids.iter().rev() {
                assert_eq!(paths.distance(g, t), distance_within(g, robot, t, |_| true), "{t:?}");
                assert_eq!(paths.reachable(t), paths.distance(g, t).is_some());
            }
            // Nearest first: every reachable node once, ascending (distance, id), the robot first.
            let fresh = ShortestPaths::compute(g, robot);
            let order: Vec<(NodeId, f64)> = fresh.by_distance(g).collect();
            assert_eq!(order.len(), fresh.reachable_count());
            assert_eq!(order[0], (robot, 0.0));
            assert!(order.windows(2).all(|w| (w[0].1, w[0].0) < (w[1].1, w[1].0)));
            for &(n, d) in &order {
                assert_eq!(paths.distance(g, n), Some(d));
                let path = fresh.path_to(g, n).unwrap();
                let len: f64 = path
                    .windows(2)
                    .map(|e| g.node(e[0]).neighbors.iter().find(|x| x.0 == e[1]).unwrap().1)
                    .sum();
                assert!((len - d).abs() < 1e-9, "{n:?}: path of {len} m for a distance of {d} m");
            }
            // Half-way queries leave the rest unsettled.
            let part = ShortestPaths::compute(g, robot);
            let mid = order[order.len() / 2].0;
            part.distance(g, mid);
            assert!(part.settled_count() <= order.len() / 2 + 1);
        }
    }
}
