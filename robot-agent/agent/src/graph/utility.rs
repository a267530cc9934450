//! Node utility u_i (paper eq. 3): the number of down-sampled frontier points within the
//! utility range whose line of sight from the node crosses only known free cells.
//!
//! A node's count depends only on cells within the range of it, so after an update only nodes
//! within range (plus one cell, for frontier status) of the changed box are recounted; the
//! result equals a full recount ([`Utility::brute_force_raw`], checked in the tests).
//! As in the reference planners, counts at or below `min_utility` and nodes the robot has
//! already stood on are worth nothing — while some reachable node still sees more. Once none
//! does, the small counts count ([`Utility::sweep_if_exhausted`]): from the robot's side a
//! door that pools to one cell shows one or two frontier points, just like a wall cell no beam
//! has hit yet, so rather than stop beside a room it has not seen, the robot visits what is
//! left, smallest views last; once no reachable node sees a frontier point, the world model
//! may still add a [bridge](super::bridge) whose end is [promised](Utility::promise) a visit.

use super::edge_check::segment_is_free;
use super::viewpoint_graph::{NodeId, ViewpointGraph};
use crate::belief::{BeliefGrid, CellBox, FrontierMap};

/// Utility of every node.
#[derive(Debug, Clone, PartialEq)]
pub struct Utility {
    range_m: f64,
    min_utility: u32,
    raw: Vec<u32>,
    visited: Vec<bool>,
    /// Nodes worth at least 1 until visited ([`Utility::promise`]).
    promised: Vec<bool>,
    sweeping: bool,
}

impl Utility {
    /// Empty utilities: `range_m` is the utility range, counts ≤ `min_utility` count as 0.
    pub fn new(range_m: f64, min_utility: u32) -> Self {
        Self {
            range_m,
            min_utility,
            raw: Vec::new(),
            visited: Vec::new(),
            promised: Vec::new(),
            sweeping: false,
        }
    }

    /// Utility range, metres.
    pub fn range_m(&self) -> f64 {
        self.range_m
    }

    /// The utility a planner sees: 0 for visited nodes and for counts ≤ `min_utility` (unless
    /// [sweeping](Self::sweep_if_exhausted)); at least 1 for a [promised](Self::promise) node
    /// not yet visited.
    pub fn value(&self, id: NodeId) -> u32 {
        let raw = self.raw(id);
        let floor = if self.sweeping { 0 } else { self.min_utility };
        let i = id.index();
        if self.visited.get(i).copied().unwrap_or(false) {
            0
        } else if self.promised.get(i).copied().unwrap_or(false) {
            raw.max(1)
        } else if raw <= floor {
            0
        } else {
            raw
        }
    }

    /// Makes `id` worth a visit (at least 1) until the robot stands on it, whatever it sees
    /// from there: the end of a [bridge](super::bridge), placed to see a frontier cell the
    /// down-sampled points may not show.
    pub fn promise(&mut self, id: NodeId) {
        self.grow(id.index() + 1);
        self.promised[id.index()] = true;
    }

    /// Takes a [promise](Self::promise) back (its frontier cell was cleared).
    pub fn unpromise(&mut self, id: NodeId) {
        if let Some(p) = self.promised.get_mut(id.index()) {
            *p = false;
        }
    }

    /// An upper bound of every node's [`value`](Self::value): the largest count, at least 1
    /// while a node is promised.
    pub fn max_value(&self) -> u32 {
        let raw = self.raw.iter().copied().max().unwrap_or(0);
        if self.promised.iter().any(|&p| p) { raw.max(1) } else { raw }
    }

    /// Whether some active, unvisited node for which `reachable` holds is worth a visit now.
    pub fn any_worth(&self, graph: &ViewpointGraph, reachable: impl Fn(NodeId) -> bool) -> bool {
        (0..graph.nodes().len()).any(|i| {
            let id = NodeId(i as u32);
            graph.nodes()[i].active && self.value(id) > 0 && reachable(id)
        })
    }

    /// Decides, for this decision, whether counts ≤ `min_utility` count: they do exactly when
    /// no unvisited node for which `reachable` holds is worth a visit by the usual rule (more
    /// than `min_utility` points, or a promise).
    /// Returns whether it is sweeping.
    pub fn sweep_if_exhausted(
        &mut self,
        graph: &ViewpointGraph,
        reachable: impl Fn(NodeId) -> bool,
    ) -> bool {
        self.sweeping = false;
        self.sweeping = !self.any_worth(graph, reachable);
        self.sweeping
    }

    /// Whether small counts count in this decision (see [`sweep_if_exhausted`](Self::sweep_if_exhausted)).
    pub fn is_sweeping(&self) -> bool {
        self.sweeping
    }

    /// The plain count of observable frontier points (eq. 3).
    pub fn raw(&self, id: NodeId) -> u32 {
        self.raw.get(id.index()).copied().unwrap_or(0)
    }

    /// Marks a node as stood on.
    pub fn mark_visited(&mut self, id: NodeId) {
        self.grow(id.index() + 1);
        self.visited[id.index()] = true;
    }

    /// Whether the robot has stood on the node.
    pub fn is_visited(&self, id: NodeId) -> bool {
        self.visited.get(id.index()).copied().unwrap_or(false)
    }

    fn grow(&mut self, n: usize) {
        if self.raw.len() < n {
            self.raw.resize(n, 0);
            self.visited.resize(n, false);
            self.promised.resize(n, false);
        }
    }

    /// Recounts every node that the change in `changed` (cells) can affect, and `extra` nodes
    /// (for example those just created).
    pub fn update(
        &mut self,
        graph: &ViewpointGraph,
        belief: &BeliefGrid,
        frontiers: &FrontierMap,
        changed: &CellBox,
        extra: &[NodeId],
    ) {
        self.grow(graph.nodes().len());
        let reach = (self.range_m / belief.spec().resolution_m).ceil() as i64 + 1;
        let mut ids = graph.nodes_in(&changed.expanded(reach));
        ids.extend_from_slice(extra);
        ids.sort_unstable();
        ids.dedup();
        for id in ids {
            self.raw[id.index()] = count(graph, belief, frontiers, id, self.range_m);
        }
    }

    /// A full recount of every node, for checking the incremental update.
    pub fn brute_force_raw(
        graph: &ViewpointGraph,
        belief: &BeliefGrid,
        frontiers: &FrontierMap,
        range_m: f64,
    ) -> Vec<u32> {
        (0..graph.nodes().len())
            .map(|i| count(graph, belief, frontiers, NodeId(i as u32), range_m))
            .collect()
    }
}

/// Frontier points within `range_m` of node `id` in line of sight.
fn count(
    graph: &ViewpointGraph,
    belief: &BeliefGrid,
    frontiers: &FrontierMap,
    id: NodeId,
    range_m: f64,
) -> u32 {
    let node = graph.node(id);
    if !node.active {
        return 0;
    }
    let spec = belief.spec();
    let radius = (range_m / spec.resolution_m).ceil() as i64 + 1;
    frontiers
        .points_near(node.cell, radius)
        .filter(|&f| {
            let p = spec.center(f);
            spec.distance_m(p, node.pos) <= range_m && segment_is_free(belief, node.pos, p)
        })
        .count() as u32
}
