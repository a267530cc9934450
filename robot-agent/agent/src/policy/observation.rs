//! What the policy sees: the local informative graph around the robot, as fixed-size arrays.
//!
//! The local graph holds the robot's node (always index 0) and the nodes nearest to it by path
//! length, at most [`MAX_NODES`]. Each node has [`FEATURES`] features: position relative to
//! the robot and divided by the window half-size, utility normalised, the guidepost flag
//! g_i (on the path the guidance points along), the visited flag and the path length from the
//! robot (also divided by the window). Attention is masked to graph edges (paper eq. 12):
//! `adjacency_mask[i][j]` is `true` (masked out) unless `j` is `i` or one of its neighbours.
//! The action slots are the robot's neighbours, at most [`MAX_SLOTS`], nearest first.

use crate::graph::NodeId;
use crate::world_model::PlanView;
use std::collections::HashMap;

/// Nodes in the local graph (padded to this size).
pub const MAX_NODES: usize = 64;
/// Neighbour slots of the pointer (the 5 × 5 lattice neighbourhood has 24).
pub const MAX_SLOTS: usize = 24;
/// Features per node.
pub const FEATURES: usize = 6;
/// Utility is divided by this (a node sees at most ≈ π·6.4² / 0.8² ≈ 200 frontier points;
/// typical values are 3–60).
pub const UTILITY_SCALE: f32 = 50.0;

/// The policy's input for one decision.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// `MAX_NODES × FEATURES` node features, row-major; padding rows are zero.
    pub features: Vec<f32>,
    /// `MAX_NODES × MAX_NODES`, `true` = node i may not attend to node j.
    pub adjacency_mask: Vec<bool>,
    /// Local index of each action slot (0 for padding).
    pub slots: Vec<i64>,
    /// `true` for padding slots (never chosen).
    pub slot_mask: Vec<bool>,
    /// Viewpoint node behind each real slot.
    pub slot_nodes: Vec<NodeId>,
    /// Viewpoint node behind each local index in use (index 0 is the robot's node).
    pub local_nodes: Vec<NodeId>,
    /// Local indices in use (the rest is padding).
    pub node_count: usize,
}

impl Observation {
    /// Real (choosable) slots.
    pub fn slot_count(&self) -> usize {
        self.slot_nodes.len()
    }

    /// The slot of viewpoint `node`, if it is one of the robot's neighbours.
    pub fn slot_of(&self, node: NodeId) -> Option<usize> {
        self.slot_nodes.iter().position(|&n| n == node)
    }
}

/// Builds the observation for `view` with guideposts on `guideposts` (viewpoint nodes on the
/// guiding path), windowed at `window_m` metres. `None` when the robot has no neighbour.
pub fn observe(view: &PlanView<'_>, guideposts: &[NodeId], window_m: f64) -> Option<Observation> {
    let robot = view.robot;
    let here = view.graph.node(robot).pos;
    let mut neighbours: Vec<(NodeId, f64)> = view.graph.node(robot).neighbors.clone();
    if neighbours.is_empty() {
        return None;
    }
    neighbours.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    neighbours.truncate(MAX_SLOTS);

    // The nearest nodes by path length, robot first; neighbours are always included.
    // The loop below reads at most MAX_NODES − 1 entries of `near` (each either fills a place
    // or is one of the neighbours already in): the search settles only those.
    let near: Vec<(f64, NodeId)> = view
        .by_distance()
        .filter(|&(n, _)| n != robot)
        .take(MAX_NODES - 1)
        .map(|(n, d)| (d, n))
        .collect();
    let mut local: Vec<NodeId> = vec![robot];
    local.extend(neighbours.iter().map(|&(n, _)| n));
    for &(_, n) in &near {
        if local.len() >= MAX_NODES {
            break;
        }
        if !neighbours.iter().any(|&(m, _)| m == n) {
            local.push(n);
        }
    }
    let slot: HashMap<NodeId, usize> = local.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    let index_of = |n: NodeId| slot.get(&n).copied();

    let w = window_m.max(1e-6) as f32;
    let mut features = vec![0f32; MAX_NODES * FEATURES];
    for (i, &n) in local.iter().enumerate() {
        let node = view.graph.node(n);
        let f = &mut features[i * FEATURES..(i + 1) * FEATURES];
        f[0] = ((node.pos.x - here.x) as f32 / w).clamp(-2.0, 2.0);
        f[1] = ((node.pos.y - here.y) as f32 / w).clamp(-2.0, 2.0);
        f[2] = (view.utility.value(n) as f32 / UTILITY_SCALE).min(4.0);
        f[3] = if guideposts.contains(&n) { 1.0 } else { 0.0 };
        f[4] = if view.utility.is_visited(n) { 1.0 } else { 0.0 };
        f[5] = (view.distance(n).unwrap_or(0.0) as f32 / w).min(4.0);
    }
    let mut adjacency_mask = vec![true; MAX_NODES * MAX_NODES];
    for i in 0..MAX_NODES {
        adjacency_mask[i * MAX_NODES + i] = false;
    }
    for (i, &n) in local.iter().enumerate() {
        for &(m, _) in &view.graph.node(n).neighbors {
            if let Some(j) = index_of(m) {
                adjacency_mask[i * MAX_NODES + j] = false;
            }
        }
    }
    let mut slots = vec![0i64; MAX_SLOTS];
    let mut slot_mask = vec![true; MAX_SLOTS];
    for (k, &(n, _)) in neighbours.iter().enumerate() {
        slots[k] = index_of(n).unwrap_or(0) as i64;
        slot_mask[k] = false;
    }
    Some(Observation {
        features,
        adjacency_mask,
        slots,
        slot_mask,
        slot_nodes: neighbours.iter().map(|&(n, _)| n).collect(),
        node_count: local.len(),
        local_nodes: local,
    })
}
