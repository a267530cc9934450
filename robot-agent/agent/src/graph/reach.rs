//! Which viewpoints the robot can reach: its connected component of the viewpoint graph,
//! kept up to date from the edges that changed instead of a traversal of the whole graph.
//!
//! A component does not depend on where in it the robot stands, so between decisions it
//! changes only where edges changed ([`ViewpointGraph::take_edge_changes`]):
//!
//! - an edge removed inside the component may cut it: it does not, exactly when the live
//!   ends of all such edges are still joined to one another (every old path then reroutes
//!   through them). That is checked by a breadth-first search grown from all the ends at
//!   once, whose searches merge where they meet — for a node that moved or a wall that
//!   appeared, within a lattice step or two. A node left without edges is its own component.
//!   When the ends do not all meet within a budget of nodes (a real cut, or a change too
//!   spread out), the component is labelled again from scratch;
//! - an edge added between the component and a node outside it brings in everything
//!   reachable from that node (a traversal of the new part only).
//!
//! The result always equals a traversal from scratch (checked at every decision of whole
//! explorations in the tests).

use super::paths::Stamps;
use super::viewpoint_graph::{EdgeChanges, NodeId, ViewpointGraph};

/// The robot's component of the viewpoint graph.
#[derive(Debug, Clone, Default)]
pub struct Reach {
    marked: Vec<bool>,
    count: usize,
    /// Scratch of the joining search: per node, the index of the end whose search reached
    /// it, valid for the nodes in `reached`.
    ball: Vec<u32>,
    reached: Stamps,
    /// Updates answered incrementally, and those that fell back to a full labelling.
    pub incremental: u64,
    /// See `incremental`.
    pub relabelled: u64,
}

impl Reach {
    /// The component of `source`, by a traversal of it.
    pub fn full(graph: &ViewpointGraph, source: NodeId) -> Self {
        let mut r = Self::default();
        r.relabel(graph, source);
        r
    }

    /// Whether `n` is in the component.
    pub fn contains(&self, n: NodeId) -> bool {
        self.marked.get(n.index()).copied().unwrap_or(false)
    }

    /// Number of nodes in the component.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Brings the component up to date after the edge changes `changes` (everything that
    /// changed in `graph` since the component was last right), with the robot on `source`.
    pub fn update(&mut self, graph: &ViewpointGraph, source: NodeId, changes: &EdgeChanges) {
        let n = graph.nodes().len();
        if self.marked.len() < n {
            self.marked.resize(n, false);
        }
        // A robot put on a node outside the component (hardware relocation), or lost edges
        // were not all logged: start again.
        if changes.overflowed || !self.contains(source) {
            self.relabel(graph, source);
            return;
        }
        // Removed edges inside the component: their live ends must still meet.
        let mut ends: Vec<NodeId> = Vec::new();
        for &(a, b) in &changes.pairs {
            if self.contains(a) && self.contains(b) && !graph.has_edge(a, b) {
                ends.extend([a, b]);
            }
        }
        ends.sort_unstable();
        ends.dedup();
        let mut live = Vec::with_capacity(ends.len());
        for e in ends {
            if graph.node(e).neighbors.is_empty() {
                if e == source {
                    self.relabel(graph, source);
                    return;
                }
                self.marked[e.index()] = false;
                self.count -= 1;
            } else {
                live.push(e);
            }
        }
        let budget = (n / 4).max(1024);
        if live.len() > 1 && !self.all_meet(graph, &live, budget) {
            self.relabel(graph, source);
            return;
        }
        // Added edges leaving the component: take in what lies behind them.
        for &(a, b) in &changes.pairs {
            if self.contains(a) != self.contains(b) && graph.has_edge(a, b) {
                let outside = if self.contains(a) { b } else { a };
                self.flood(graph, outside);
            }
        }
        self.incremental += 1;
    }

    /// Labels the component of `source` from scratch.
    fn relabel(&mut self, graph: &ViewpointGraph, source: NodeId) {
        self.marked.clear();
        self.marked.resize(graph.nodes().len(), false);
        self.count = 0;
        self.flood(graph, source);
        self.relabelled += 1;
    }

    /// Marks every unmarked node reachable from `from` (itself included) over unmarked nodes.
    fn flood(&mut self, graph: &ViewpointGraph, from: NodeId) {
        if self.contains(from) {
            return;
        }
        self.marked[from.index()] = true;
        self.count += 1;
        let mut stack = vec![from.0];
        while let Some(u) = stack.pop() {
            for &(v, _) in &graph.node(NodeId(u)).neighbors {
                if !self.marked[v.index()] {
                    self.marked[v.index()] = true;
                    self.count += 1;
                    stack.push(v.0);
                }
            }
        }
    }

    /// Whether all of `ends` lie in one component of `graph`: one breadth-first search from
    /// all of them at once, the searches of two ends merged (union–find) where they touch;
    /// `false` as well when more than `budget` nodes were reached first.
    fn all_meet(&mut self, graph: &ViewpointGraph, ends: &[NodeId], budget: usize) -> bool {
        let n = graph.nodes().len();
        if self.ball.len() < n {
            self.ball.resize(n, 0);
        }
        self.reached.clear(n);
        let mut parent: Vec<u32> = (0..ends.len() as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        let mut apart = ends.len();
        let mut queue = std::collections::VecDeque::with_capacity(ends.len() * 8);
        for (i, &e) in ends.iter().enumerate() {
            self.reached.insert(e.index());
            self.ball[e.index()] = i as u32;
            queue.push_back(e.0);
        }
        let mut count = ends.len();
        while let Some(u) = queue.pop_front() {
            let bu = self.ball[u as usize];
            for &(v, _) in &graph.node(NodeId(u)).neighbors {
                let vi = v.index();
                if !self.reached.contains(vi) {
                    self.reached.insert(vi);
                    self.ball[vi] = bu;
                    queue.push_back(v.0);
                    count += 1;
                    if count > budget {
                        return false;
                    }
                } else {
                    let (ra, rb) = (find(&mut parent, bu), find(&mut parent, self.ball[vi]));
                    if ra != rb {
                        parent[ra as usize] = rb;
                        apart -= 1;
                        if apart == 1 {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::AgentConfig;
    use crate::episode::Episode;
    use crate::planner::PlannerKind;
    use fare_sim::generate::{WorldKind, WorldSize, generate};

    fn members(r: &Reach, n: usize) -> Vec<u32> {
        (0..n as u32).filter(|&i| r.contains(NodeId(i))).collect()
    }

    #[test]
    fn the_kept_component_is_the_one_a_traversal_finds_at_every_decision() {
        let (mut incremental, mut relabelled) = (0, 0);
        for kind in [WorldKind::Indoor, WorldKind::Forest, WorldKind::Warehouse] {
            let cfg = AgentConfig::embedded(kind.into()).unwrap();
            let world = generate(kind, WorldSize::Small, 3).unwrap();
            let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
            for step in 0..400 {
                if ep.step().unwrap().is_some() {
                    break;
                }
                let m = &mut ep.agent.model;
                let n = m.graph.nodes().len();
                let full = Reach::full(&m.graph, m.robot());
                assert_eq!(
                    members(m.paths.reach(), n),
                    members(&full, n),
                    "{kind:?}, decision {step}"
                );
                assert_eq!(m.paths.reachable_count(), full.count());
                // Goals given up now and then: nodes lose all their edges at once, cutting
                // off what hung on them.
                if step % 7 == 3 {
                    let far = (0..n as u32)
                        .map(NodeId)
                        .filter(|&id| id != m.robot() && m.paths.reachable(id))
                        .nth(step % 13);
                    if let Some(id) = far {
                        m.graph.close(id);
                    }
                }
            }
            incremental += ep.agent.model.paths.reach().incremental;
            relabelled += ep.agent.model.paths.reach().relabelled;
        }
        assert!(
            incremental > 200 && incremental > 10 * relabelled,
            "most updates are answered from the changes ({incremental}, {relabelled} labelled again)"
        );
    }

    #[test]
    fn a_cut_found_by_the_joining_search_falls_back_to_a_full_labelling() {
        let cfg = AgentConfig::embedded(WorldKind::Indoor.into()).unwrap();
        let world = generate(WorldKind::Indoor, WorldSize::Small, 1).unwrap();
        let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
        for _ in 0..30 {
            assert!(ep.step().unwrap().is_none());
        }
        let m = &mut ep.agent.model;
        m.recompute_paths();
        let before = m.paths.reach().relabelled;
        // Close every neighbour of one node: it is cut off with its edges gone.
        let robot = m.robot();
        let lonely = (0..m.graph.nodes().len() as u32)
            .map(NodeId)
            .find(|&id| {
                id != robot
                    && m.paths.reachable(id)
                    && m.graph.node(id).neighbors.iter().all(|e| e.0 != robot)
            })
            .unwrap();
        let nbrs: Vec<NodeId> = m.graph.node(lonely).neighbors.iter().map(|e| e.0).collect();
        for b in &nbrs {
            m.graph.close(*b);
        }
        m.recompute_paths();
        let n = m.graph.nodes().len();
        assert!(!m.paths.reachable(lonely));
        assert_eq!(members(m.paths.reach(), n), members(&Reach::full(&m.graph, robot), n));
        assert!(m.paths.reach().relabelled > before, "a cut is labelled again");
    }
}
