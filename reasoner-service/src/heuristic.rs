//! The built-in heuristic reasoner, the embedded default when no LLM is configured.
//!
//! It orders the unexplored global nodes by a strategy-conditioned score — utility gained per
//! metre of path (`utility` sharpens or flattens the utility term, `distance` adds a fixed
//! detour cost), boosted towards the periphery of the known graph (finish corners and edges
//! early rather than leave them for a long backtrack, as the FARE paper observes) — and
//! returns the shortest path to the best one. Dead ends (unexplored leaves of the global graph)
//! are cleared first or left for last as `dead_end` says. It commits to its target: a new one
//! must score `switch_margin` times better, so the robot is not sent back and forth as
//! utilities change. The weights come from the configuration file or from the environment's
//! strategy ([`crate::strategy::weights`]).
//!
//! [`plan`] is synchronous and deterministic (the same graph, memory and weights give the same
//! path), so it can also run inline in the robot's own loop.

use fare_protocol::{GlobalGraphMsg, GuidepostWeights};
use ordered_float::OrderedFloat;
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap, VecDeque};

/// The strategy name paths carry while no description has set a strategy (the default
/// weights).
pub const DEFAULT_STRATEGY: &str = "heuristic-default";

/// Parameters of the score
/// `utility^u / (cost + distance) × (1 + periphery × r/r_max) × (1 + dead_end if a leaf)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeuristicWeights {
    /// Exponent of the node's summed utility (1 = gain per metre; 0 = nearest first).
    pub utility: f64,
    /// Fixed cost added to every path, metres (larger values favour utility over nearness).
    pub distance: f64,
    /// Boost for lying far from the centroid of the known graph (0 = none).
    pub periphery: f64,
    /// A new target must score this many times the current one to replace it (≥ 1).
    pub switch_margin: f64,
    /// Boost (> 0: clear dead ends while near) or penalty (< 0, down to −0.9: leave them for
    /// last) for an unexplored node with a single edge; 0 = no difference.
    pub dead_end: f64,
    /// How the robot turns the path into guideposts (not used by [`plan`]; sent with every
    /// path so the strategy reaches the robot's local choice too).
    pub guideposts: GuidepostWeights,
}

impl Default for HeuristicWeights {
    fn default() -> Self {
        Self {
            utility: 1.0,
            distance: 4.0,
            periphery: 0.0,
            switch_margin: 1.5,
            dead_end: 0.0,
            guideposts: GuidepostWeights::default(),
        }
    }
}

impl HeuristicWeights {
    /// The weights as a JSON object (for `characterize` and logs).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "utility": self.utility,
            "distance": self.distance,
            "periphery": self.periphery,
            "switch_margin": self.switch_margin,
            "dead_end": self.dead_end,
            "guideposts": self.guideposts,
        })
    }
}

/// What the reasoner remembers of one robot's episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Memory {
    /// Global nodes the robot has been in.
    pub visited: BTreeSet<u32>,
    /// The last paths sent, newest last (at most [`Memory::KEEP`]).
    pub recent_paths: VecDeque<Vec<u32>>,
}

impl Memory {
    /// Paths remembered.
    pub const KEEP: usize = 4;

    /// Records a graph (where the robot is) and the path answered.
    pub fn record(&mut self, robot_node: u32, path: &[u32]) {
        self.visited.insert(robot_node);
        self.recent_paths.push_back(path.to_vec());
        while self.recent_paths.len() > Self::KEEP {
            self.recent_paths.pop_front();
        }
    }

    /// The target of the last path sent.
    pub fn current_target(&self) -> Option<u32> {
        self.recent_paths.back().and_then(|p| p.last().copied())
    }
}

/// Dijkstra over the global graph from `source`: (distance, predecessor) per node id.
pub fn shortest_paths(g: &GlobalGraphMsg, source: u32) -> HashMap<u32, (f64, u32)> {
    let mut adj: HashMap<u32, Vec<(u32, f64)>> = HashMap::new();
    for e in &g.edges {
        adj.entry(e.a).or_default().push((e.b, e.cost_m));
        adj.entry(e.b).or_default().push((e.a, e.cost_m));
    }
    let mut best: HashMap<u32, (f64, u32)> = HashMap::from([(source, (0.0, source))]);
    // A min-heap on (distance, node id): ties go to the lower id, so the order is fixed.
    let mut heap = BinaryHeap::from([Reverse((OrderedFloat(0.0), source))]);
    while let Some(Reverse((OrderedFloat(d), u))) = heap.pop() {
        if best.get(&u).is_some_and(|b| d > b.0) {
            continue;
        }
        for &(v, w) in adj.get(&u).map(Vec::as_slice).unwrap_or(&[]) {
            let nd = d + w;
            if best.get(&v).is_none_or(|b| nd < b.0) {
                best.insert(v, (nd, u));
                heap.push(Reverse((OrderedFloat(nd), v)));
            }
        }
    }
    best
}

/// The path (global node ids, from the robot's node) to the best unexplored node, or `None`
/// when no unexplored node is reachable.
pub fn plan(g: &GlobalGraphMsg, memory: &Memory, w: &HeuristicWeights) -> Option<Vec<u32>> {
    let dist = shortest_paths(g, g.robot_node);
    let candidates: Vec<_> =
        g.nodes.iter().filter(|n| !n.explored && dist.contains_key(&n.id)).collect();
    if candidates.is_empty() {
        return None;
    }
    let n = g.nodes.len() as f64;
    let (cx, cy) = g.nodes.iter().fold((0.0, 0.0), |(x, y), v| (x + v.x / n, y + v.y / n));
    let radius = |v: &fare_protocol::GraphNode| ((v.x - cx).powi(2) + (v.y - cy).powi(2)).sqrt();
    let rmax = g.nodes.iter().map(radius).fold(1e-9, f64::max);
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for e in &g.edges {
        *degree.entry(e.a).or_default() += 1;
        *degree.entry(e.b).or_default() += 1;
    }
    let dead_end = 1.0 + w.dead_end.max(-0.9);
    let score = |v: &fare_protocol::GraphNode| {
        let leaf = v.id != g.robot_node && degree.get(&v.id).copied().unwrap_or(0) <= 1;
        (v.utility.max(1) as f64).powf(w.utility) / (dist[&v.id].0 + w.distance.max(1e-3))
            * (1.0 + w.periphery * radius(v) / rmax)
            * if leaf { dead_end } else { 1.0 }
    };
    let mut best =
        *candidates.iter().max_by(|a, b| score(a).total_cmp(&score(b)).then(b.id.cmp(&a.id)))?;
    // Stay with the current target unless the new best is clearly better.
    if let Some(cur) = memory.current_target().and_then(|t| candidates.iter().find(|v| v.id == t))
        && score(best) < score(cur) * w.switch_margin.max(1.0)
    {
        best = *cur;
    }
    let mut path = vec![best.id];
    let mut cur = best.id;
    while cur != g.robot_node {
        cur = dist[&cur].1;
        path.push(cur);
    }
    path.reverse();
    Some(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::{GraphEdge, GraphNode, Header};

    /// A line a – b – c – d with the robot at a; b is explored.
    fn line(utilities: [u32; 4]) -> GlobalGraphMsg {
        let node = |id: u32, u: u32| GraphNode {
            id,
            x: id as f64 * 10.0,
            y: 0.0,
            utility: u,
            explored: u == 0,
            members: 5,
        };
        GlobalGraphMsg {
            header: Header::new("r", 1, 0),
            robot_node: 0,
            nodes: (0..4).map(|i| node(i, utilities[i as usize])).collect(),
            edges: (0..3).map(|i| GraphEdge { a: i, b: i + 1, cost_m: 10.0 }).collect(),
        }
    }

    #[test]
    fn path_runs_from_the_robot_to_an_unexplored_node() {
        let g = line([0, 0, 5, 5]);
        let p = plan(&g, &Memory::default(), &HeuristicWeights::default()).unwrap();
        assert_eq!(p, vec![0, 1, 2]);
        assert!(
            plan(&line([0, 0, 0, 0]), &Memory::default(), &HeuristicWeights::default()).is_none()
        );
    }

    #[test]
    fn utility_can_outweigh_distance() {
        // d has far more to see; with gain per metre it wins over the nearer c.
        let g = line([0, 0, 3, 90]);
        assert_eq!(
            plan(&g, &Memory::default(), &HeuristicWeights::default()).unwrap().last(),
            Some(&3)
        );
        let nearest = HeuristicWeights { utility: 0.0, ..HeuristicWeights::default() };
        assert_eq!(plan(&g, &Memory::default(), &nearest).unwrap().last(), Some(&2));
    }

    #[test]
    fn the_current_target_is_kept_unless_clearly_beaten() {
        let mut m = Memory::default();
        m.record(0, &[0, 1, 2, 3]);
        // c scores a little better than d, but not by the switch margin.
        let g = line([0, 0, 10, 14]);
        assert_eq!(plan(&g, &m, &HeuristicWeights::default()).unwrap().last(), Some(&3));
        let g = line([0, 0, 60, 14]);
        assert_eq!(plan(&g, &m, &HeuristicWeights::default()).unwrap().last(), Some(&2));
    }
}
