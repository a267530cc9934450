//! The built-in heuristic reasoner, the embedded default when no LLM is configured.
//!
//! It plans the order in which the unexplored global nodes are to be finished — an open tour
//! from the robot's node by path cost ([`crate::tour`]), each leg weighed by the priority the
//! strategy gives the stop it reaches: rich or poor nodes first (`utility`), the periphery of
//! the known graph first (finish corners and edges early rather than leave them for a long
//! backtrack, as the FARE paper observes), dead ends (unexplored leaves of the global graph)
//! first or last (`dead_end`), and a nearly finished node next to the robot before anything
//! else — and returns the shortest path to the tour's first stop ([`plan_tour`]). It commits to
//! its first stop: a tour starting elsewhere must save `switch_margin − 1` times the first leg,
//! so the robot is not sent back and forth as utilities change. The weights come from the
//! configuration file or from the environment's strategy ([`crate::strategy::weights`]).
//!
//! [`plan`] is synchronous and deterministic (the same graph, memory and weights give the same
//! path), so it can also run inline in the robot's own loop.

use crate::tour::{TourCosts, open_tour_from};
use fare_protocol::{GlobalGraphMsg, GuidepostWeights};
use ordered_float::OrderedFloat;
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap, VecDeque};

/// The strategy name paths carry while no description has set a strategy (the default
/// weights).
pub const DEFAULT_STRATEGY: &str = "heuristic-default";

/// Parameters of the tour: a leg costs `path metres + distance`, and stop `v` reached after
/// `T` metres of the tour adds `(priority(v) − 1) × T`, `priority(v) = (u_v/ū)^(utility−1) × (1 + periphery × r/r_max) × (1 + dead_end if a leaf)`
/// (× 2 when `v` is nearly finished and next to the robot), `u_v/ū` the stop's utility over
/// the mean of the stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeuristicWeights {
    /// Exponent of the node's summed utility: above 1 rich nodes come earlier in the tour,
    /// below 1 poor ones (finish what is nearly done); 1 = by path cost alone.
    pub utility: f64,
    /// Fixed cost added to every leg of the tour, metres (larger values make priorities
    /// matter more against nearness).
    pub distance: f64,
    /// Boost for lying far from the centroid of the known graph (0 = none).
    pub periphery: f64,
    /// A tour starting at a new first stop must save `switch_margin − 1` times its first leg
    /// to replace the current first stop (≥ 1).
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

/// Most stops a tour orders: the nearest unexplored nodes by path cost (the robot sends its
/// top-k communities, 16 by default, so a tour normally holds them all; the bound keeps a
/// hostile 1024-node graph from costing more than a few milliseconds).
pub const MAX_TOUR_STOPS: usize = 24;

/// A stop of the tour that has little left to see (at most this share of the mean
/// utility of the stops) and lies in or next to the robot's node is "nearly finished".
const NEARLY_FINISHED_SHARE: f64 = 0.25;
/// The priority of a nearly finished stop is multiplied by this: finish the area the robot is
/// in before leaving it, instead of coming back for its last corner later.
const NEARLY_FINISHED_BOOST: f64 = 2.0;

/// The order in which the unexplored global nodes are to be finished, and the path to the
/// first of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Unexplored global nodes reachable from the robot (the nearest
    /// [`MAX_TOUR_STOPS`]), in the order the tour finishes them (the robot's own node first
    /// when it is unexplored).
    pub tour: Vec<u32>,
    /// The path (global node ids, from the robot's node) to `tour[0]`.
    pub path: Vec<u32>,
}

/// What the tour is planned on: the unexplored stops, their path costs and priorities.
struct Stops {
    /// Global node ids: index 0 is the robot's node, 1.. the unexplored reachable nodes.
    ids: Vec<u32>,
    /// Path cost between stops (symmetric, metres).
    cost: Vec<Vec<f64>>,
    /// How early each stop should come (≥ 0.1; 1 = no preference).
    priority: Vec<f64>,
    /// Fixed cost added to every leg, metres.
    leg: f64,
    /// Shortest paths from the robot's node.
    from_robot: HashMap<u32, (f64, u32)>,
}

impl Stops {
    fn new(g: &GlobalGraphMsg, w: &HeuristicWeights) -> Option<Self> {
        let from_robot = shortest_paths(g, g.robot_node);
        // The nearest unexplored nodes by path cost (ties by id), at most MAX_TOUR_STOPS.
        let mut near: Vec<(f64, u32)> = g
            .nodes
            .iter()
            .filter(|n| !n.explored && n.id != g.robot_node)
            .filter_map(|n| from_robot.get(&n.id).map(|d| (d.0, n.id)))
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.truncate(MAX_TOUR_STOPS);
        let mut ids = vec![g.robot_node];
        ids.extend(near.iter().map(|&(_, id)| id));
        let robot_unexplored = g.nodes.iter().any(|n| n.id == g.robot_node && !n.explored);
        if ids.len() == 1 && !robot_unexplored {
            return None;
        }
        let node: HashMap<u32, &fare_protocol::GraphNode> =
            g.nodes.iter().map(|n| (n.id, n)).collect();
        let n = g.nodes.len() as f64;
        let (cx, cy) = g.nodes.iter().fold((0.0, 0.0), |(x, y), v| (x + v.x / n, y + v.y / n));
        let radius =
            |v: &fare_protocol::GraphNode| ((v.x - cx).powi(2) + (v.y - cy).powi(2)).sqrt();
        let rmax = g.nodes.iter().map(radius).fold(1e-9, f64::max);
        let mut degree: HashMap<u32, usize> = HashMap::new();
        for e in &g.edges {
            *degree.entry(e.a).or_default() += 1;
            *degree.entry(e.b).or_default() += 1;
        }
        let near_robot: BTreeSet<u32> = g
            .edges
            .iter()
            .filter_map(|e| match (e.a == g.robot_node, e.b == g.robot_node) {
                (true, _) => Some(e.b),
                (_, true) => Some(e.a),
                _ => None,
            })
            .chain([g.robot_node])
            .collect();
        let unexplored: Vec<f64> = g
            .nodes
            .iter()
            .filter(|v| !v.explored && from_robot.contains_key(&v.id))
            .map(|v| f64::from(v.utility.max(1)))
            .collect();
        let mean_utility = unexplored.iter().sum::<f64>() / unexplored.len().max(1) as f64;
        let dead_end = 1.0 + w.dead_end.max(-0.9);
        let priority = ids
            .iter()
            .map(|id| {
                let v = node[id];
                let u = f64::from(v.utility.max(1)) / mean_utility;
                let leaf = v.id != g.robot_node && degree.get(&v.id).copied().unwrap_or(0) <= 1;
                let nearly_finished = u <= NEARLY_FINISHED_SHARE && near_robot.contains(&v.id);
                // utility > 1 puts rich stops early, < 1 the poor ones (finishing first).
                let p = u.powf(w.utility - 1.0).clamp(0.25, 4.0)
                    * (1.0 + w.periphery * radius(v) / rmax)
                    * if leaf { dead_end } else { 1.0 }
                    * if nearly_finished { NEARLY_FINISHED_BOOST } else { 1.0 };
                p.max(0.1)
            })
            .collect();
        let cost = ids
            .iter()
            .map(|&a| {
                let d = if a == g.robot_node { from_robot.clone() } else { shortest_paths(g, a) };
                ids.iter().map(|b| d.get(b).map_or(f64::INFINITY, |x| x.0)).collect()
            })
            .collect();
        Some(Self { ids, cost, priority, leg: w.distance.max(0.0), from_robot })
    }

    /// The tour's cost model over the stops after the robot's node (point `p` is stop
    /// `p + 1`): a leg is its path metres plus the fixed leg cost, and a stop of priority `p`
    /// reached after `T` of walking adds `(p − 1) × T` (earlier is better for `p > 1`, later
    /// for `p < 1`).
    fn costs(&self) -> TourCosts {
        let n = self.ids.len().saturating_sub(1);
        TourCosts::new(
            (1..=n).map(|s| self.cost[0][s] + self.leg).collect(),
            |a, b| self.cost[a + 1][b + 1] + self.leg,
            None,
        )
        .with_lateness((1..=n).map(|s| self.priority[s] - 1.0).collect())
    }

    /// The tour's stop indices (from the robot's node, index 0) with `first` forced first.
    fn tour(&self, first: Option<usize>) -> Vec<usize> {
        let first = first.and_then(|f| f.checked_sub(1));
        open_tour_from(&self.costs(), first).into_iter().map(|p| p + 1).collect()
    }

    fn cost(&self, order: &[usize]) -> f64 {
        let points: Vec<usize> = order.iter().map(|s| s - 1).collect();
        self.costs().length(&points)
    }
}

/// The tour over the unexplored global nodes and the path to its first stop, or `None` when
/// no unexplored node is reachable.
///
/// The tour is an open tour from the robot's node over the unexplored nodes by path cost, a
/// stop of priority `p` reached after `T` metres adding `(p − 1) × T` (see
/// [`HeuristicWeights`]):
/// `utility` above 1 moves rich nodes earlier and below 1 poor ones, `periphery` moves nodes
/// far from the centroid of the known graph earlier, `dead_end` moves unexplored leaves
/// earlier (> 0) or later (< 0), and a nearly finished node in or next to the robot's node
/// comes early so that the area is finished before the robot leaves it. When the robot's own
/// node is unexplored the path is just that node: finish here first. The robot commits to the
/// first stop of its last path: a tour starting elsewhere must save more than
/// `switch_margin − 1` times the leg to its own first stop.
pub fn plan_tour(g: &GlobalGraphMsg, memory: &Memory, w: &HeuristicWeights) -> Option<Plan> {
    let stops = Stops::new(g, w)?;
    let robot_unexplored = g.nodes.iter().any(|n| n.id == g.robot_node && !n.explored);
    let mut order = stops.tour(None);
    if let Some(cur) = memory.current_target().and_then(|t| stops.ids.iter().position(|&i| i == t))
        && cur > 0
        && order.first() != Some(&cur)
    {
        let kept = stops.tour(Some(cur));
        let saving = stops.cost(&kept) - stops.cost(&order);
        let first_leg = order.first().map_or(0.0, |&f| stops.cost[0][f] + stops.leg);
        if saving <= (w.switch_margin.max(1.0) - 1.0) * first_leg {
            order = kept;
        }
    }
    let mut tour: Vec<u32> = order.iter().map(|&i| stops.ids[i]).collect();
    if robot_unexplored {
        tour.insert(0, g.robot_node);
    }
    let target = *tour.first()?;
    let mut path = vec![target];
    let mut cur = target;
    while cur != g.robot_node {
        cur = stops.from_robot[&cur].1;
        path.push(cur);
    }
    path.reverse();
    Some(Plan { tour, path })
}

/// The path (global node ids, from the robot's node) to the first stop of the tour
/// ([`plan_tour`]), or `None` when no unexplored node is reachable.
pub fn plan(g: &GlobalGraphMsg, memory: &Memory, w: &HeuristicWeights) -> Option<Vec<u32>> {
    plan_tour(g, memory, w).map(|p| p.path)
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

    /// The robot at 0 in the middle; `nodes` as (id, x, y, utility) with an edge of their
    /// distance from 0, plus `edges` between them.
    fn star(nodes: &[(u32, f64, f64, u32)], edges: &[(u32, u32)]) -> GlobalGraphMsg {
        let mut all =
            vec![GraphNode { id: 0, x: 0.0, y: 0.0, utility: 0, explored: true, members: 5 }];
        all.extend(nodes.iter().map(|&(id, x, y, u)| GraphNode {
            id,
            x,
            y,
            utility: u,
            explored: u == 0,
            members: 5,
        }));
        let at = |id: u32| all.iter().find(|n| n.id == id).map(|n| (n.x, n.y)).unwrap();
        let edge = |a: u32, b: u32| {
            let ((ax, ay), (bx, by)) = (at(a), at(b));
            GraphEdge { a, b, cost_m: ((ax - bx).powi(2) + (ay - by).powi(2)).sqrt() }
        };
        let mut es: Vec<GraphEdge> = nodes.iter().map(|n| edge(0, n.0)).collect();
        es.extend(edges.iter().map(|&(a, b)| edge(a, b)));
        GlobalGraphMsg { header: Header::new("r", 1, 0), robot_node: 0, nodes: all, edges: es }
    }

    #[test]
    fn the_tour_finishes_the_near_side_before_the_far_side() {
        // 1 at −10 m, 2 and 3 at +12 m and +24 m (a chain): nearest first would go to 1, back
        // through 0 to 2 and on to 3, which is also the cheapest tour here.
        let g = star(&[(1, -10.0, 0.0, 8), (2, 12.0, 0.0, 8), (3, 24.0, 0.0, 8)], &[(2, 3)]);
        let p = plan_tour(&g, &Memory::default(), &HeuristicWeights::default()).unwrap();
        assert_eq!(p.tour, vec![1, 2, 3]);
        assert_eq!(p.path, vec![0, 1]);
        // With 1 at −30 m it is cheaper to leave it for last than to walk it first.
        let g = star(&[(1, -30.0, 0.0, 8), (2, 12.0, 0.0, 8), (3, 24.0, 0.0, 8)], &[(2, 3)]);
        let p = plan_tour(&g, &Memory::default(), &HeuristicWeights::default()).unwrap();
        assert_eq!(p.tour, vec![2, 3, 1]);
    }

    #[test]
    fn a_dead_end_first_strategy_visits_the_leaf_first() {
        // 1: a leaf 30 m off; 2 and 3 at 10 m and 20 m on a loop with the robot's node.
        let g = star(&[(1, 0.0, 30.0, 8), (2, 10.0, 0.0, 8), (3, 20.0, 0.0, 8)], &[(2, 3)]);
        let neutral = HeuristicWeights::default();
        assert_eq!(plan_tour(&g, &Memory::default(), &neutral).unwrap().tour.last(), Some(&1));
        let clear = HeuristicWeights { dead_end: 1.0, ..neutral };
        let p = plan_tour(&g, &Memory::default(), &clear).unwrap();
        assert_eq!((p.tour[0], p.path.as_slice()), (1, &[0, 1][..]));
        let leave = HeuristicWeights { dead_end: -0.5, ..neutral };
        assert_eq!(plan_tour(&g, &Memory::default(), &leave).unwrap().tour.last(), Some(&1));
    }

    #[test]
    fn a_nearly_finished_node_next_to_the_robot_is_completed_before_leaving() {
        // 1 next to the robot has 1 point left of a mean of 34; 2 and 3, on the other side,
        // are rich: going there first and coming back for 1 would be the shorter walk.
        let with = |u1: u32| {
            star(&[(1, -25.0, 0.0, u1), (2, 10.0, 0.0, 40), (3, 20.0, 0.0, 60)], &[(2, 3)])
        };
        let w = HeuristicWeights::default();
        assert_eq!(plan_tour(&with(1), &Memory::default(), &w).unwrap().tour[0], 1);
        // With as much left as the others, 1 is no longer nearly finished: it waits.
        assert_eq!(plan_tour(&with(40), &Memory::default(), &w).unwrap().tour.last(), Some(&1));
    }

    #[test]
    fn the_robots_own_unexplored_node_comes_first() {
        let mut g = line([5, 0, 5, 5]);
        g.nodes[0].explored = false;
        let p = plan_tour(&g, &Memory::default(), &HeuristicWeights::default()).unwrap();
        assert_eq!((p.tour.as_slice(), p.path.as_slice()), (&[0, 2, 3][..], &[0][..]));
    }

    #[test]
    fn tours_are_deterministic() {
        let g = star(
            &[(1, -10.0, 5.0, 8), (2, 12.0, 0.0, 9), (3, 24.0, 3.0, 2), (4, 3.0, -20.0, 30)],
            &[(2, 3), (1, 4)],
        );
        let w = HeuristicWeights { periphery: 0.9, dead_end: 0.3, ..HeuristicWeights::default() };
        let first = plan_tour(&g, &Memory::default(), &w).unwrap();
        for _ in 0..5 {
            assert_eq!(plan_tour(&g, &Memory::default(), &w).unwrap(), first);
        }
        assert_eq!(first.tour.len(), 4);
    }

    #[test]
    fn the_current_first_stop_is_kept_unless_clearly_beaten() {
        // 1 at 10 m one side, 2 on the other: the tour starts at 1, but a robot already on its
        // way to 2 keeps going while that costs little more.
        let g = |x2: f64| star(&[(1, -10.0, 0.0, 8), (2, x2, 0.0, 8)], &[]);
        let mut m = Memory::default();
        m.record(0, &[0, 2]);
        let w = HeuristicWeights::default();
        assert_eq!(plan_tour(&g(12.0), &Memory::default(), &w).unwrap().tour[0], 1);
        assert_eq!(plan(&g(12.0), &m, &w).unwrap(), vec![0, 2]);
        // 2 at 30 m: starting there wastes 20 m more than the first leg's margin allows.
        assert_eq!(plan(&g(30.0), &m, &w).unwrap(), vec![0, 1]);
    }
}
