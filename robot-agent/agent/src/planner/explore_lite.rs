//! explore_lite's frontier rule (m-explore and its ROS 2 port, the explorer most ROS users
//! run), as a baseline: what a user compares FARE with.
//!
//! As its `frontier_search.cpp` does: a breadth-first search over free cells from the robot's
//! cell (4-connected) meets frontier cells — unknown cells with a free 4-neighbour — and grows
//! each frontier from there over frontier cells, 8-connected. A frontier shorter than
//! `min_frontier_size` (0.75 m, the shipped `params.yaml`) is dropped; the others cost
//! `potential_scale · min_distance · res − gain_scale · size · res` (3.0 and 1.0), where
//! `min_distance` is the straight-line distance from the robot to the frontier's nearest cell,
//! `size` its number of cells and `res` the costmap's resolution: the frontier's cells are
//! counted at [`ExploreLite::COSTMAP_RESOLUTION_M`] (a SLAM map's 0.05 m), whatever the
//! planning cell, so 1 m of frontier weighs as much as 6.7 m of distance, as it does on the
//! robot. The goal is the cheapest frontier's centroid not on the blacklist (within 5 costmap
//! cells of a goal given up, in x and y); the robot drives the viewpoint graph to the node
//! nearest that centroid, as Nav2 would drive its own plan.
//!
//! explore_lite replans when Nav2 reports the goal reached and every `1 / planner_frequency`
//! seconds (0.15 Hz shipped), driving to its goal in between. The simulator has no wall
//! clock for that timer, so this replans on arrival and after [`ExploreLite::REPLAN_M`] of
//! driving (6.7 s at 0.5 m/s, an indoor robot's Nav2 speed). A goal is given up (blacklisted,
//! for good, as explore_lite does) when the robot already stands on the node nearest it —
//! where explore_lite would wait `progress_timeout` (30 s) without progress — or when no node
//! is reachable near it. It ends when no frontier is left or all are blacklisted.

use super::{Choice, Planner, towards};
use crate::graph::NodeId;
use crate::world_model::PlanView;
use fare_sim::{CellIndex, Point2};
use std::collections::VecDeque;

/// explore_lite's frontier choice, with its shipped parameters.
#[derive(Debug, Clone, Default)]
pub struct ExploreLite {
    /// Goals given up, metres (never cleared, as in explore_lite).
    blacklist: Vec<Point2>,
    /// The node driven to since the last plan.
    goal: Option<NodeId>,
    /// Distance driven since the last plan, metres, and where the robot stood last.
    since_plan_m: f64,
    last_pos: Option<Point2>,
}

/// One frontier: a connected set of frontier cells.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Frontier {
    /// Mean position of its cells, metres.
    centroid: Point2,
    /// Straight-line distance from the robot to its nearest cell, metres.
    min_distance_m: f64,
    /// Its length, metres (cells × planning cell).
    size_m: f64,
}

impl ExploreLite {
    /// `potential_scale` of the shipped `params.yaml`.
    pub const POTENTIAL_SCALE: f64 = 3.0;
    /// `gain_scale` of the shipped `params.yaml`.
    pub const GAIN_SCALE: f64 = 1.0;
    /// `min_frontier_size` of the shipped `params.yaml`, metres.
    pub const MIN_FRONTIER_SIZE_M: f64 = 0.75;
    /// The resolution explore_lite's costmap counts frontier cells and the blacklist's
    /// tolerance at: a SLAM map's 0.05 m.
    pub const COSTMAP_RESOLUTION_M: f64 = 0.05;
    /// Distance driven between two plans when no goal is reached, metres: the shipped
    /// `planner_frequency` (0.15 Hz) at 0.5 m/s.
    pub const REPLAN_M: f64 = 0.5 / 0.15;
    /// Blacklist tolerance, costmap cells (explore_lite's `goalOnBlacklist`).
    const BLACKLIST_CELLS: f64 = 5.0;

    /// explore_lite's cost of `f` (lower is better).
    fn cost(f: &Frontier) -> f64 {
        let res = Self::COSTMAP_RESOLUTION_M;
        let size_cells = f.size_m / res;
        Self::POTENTIAL_SCALE * f.min_distance_m * res - Self::GAIN_SCALE * size_cells * res
    }

    fn on_blacklist(&self, p: Point2) -> bool {
        let tol = Self::BLACKLIST_CELLS * Self::COSTMAP_RESOLUTION_M;
        self.blacklist.iter().any(|b| (b.x - p.x).abs() < tol && (b.y - p.y).abs() < tol)
    }
}

/// The frontiers reachable through free cells from the robot's cell, in the order the search
/// meets them.
fn frontiers(view: &PlanView<'_>) -> Vec<Frontier> {
    let belief = view.belief;
    let spec = *belief.spec();
    let robot = view.graph.node(view.robot);
    let Some(start) = spec.index(robot.cell).filter(|_| belief.is_free(robot.cell)) else {
        return Vec::new();
    };
    const N4: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];
    let is_frontier_cell = |c: CellIndex| {
        belief.is_unknown(c)
            && N4.iter().any(|&(dx, dy)| belief.is_free(CellIndex::new(c.x + dx, c.y + dy)))
    };
    let mut seen = vec![false; spec.len()];
    let mut claimed = vec![false; spec.len()];
    seen[start] = true;
    let mut queue = VecDeque::from([robot.cell]);
    let mut out = Vec::new();
    while let Some(c) = queue.pop_front() {
        for (dx, dy) in N4 {
            let n = CellIndex::new(c.x + dx, c.y + dy);
            let Some(i) = spec.index(n) else { continue };
            if belief.is_free(n) {
                if !seen[i] {
                    seen[i] = true;
                    queue.push_back(n);
                }
            } else if !claimed[i] && is_frontier_cell(n) {
                out.push(grow(view, n, &mut claimed, &is_frontier_cell, robot.pos));
            }
        }
    }
    out
}

/// The frontier that holds `first`: every frontier cell 8-connected to it, claimed.
fn grow(
    view: &PlanView<'_>,
    first: CellIndex,
    claimed: &mut [bool],
    is_frontier_cell: &impl Fn(CellIndex) -> bool,
    robot: Point2,
) -> Frontier {
    let spec = view.belief.spec();
    let mut queue = VecDeque::from([first]);
    if let Some(i) = spec.index(first) {
        claimed[i] = true;
    }
    let (mut sx, mut sy, mut n, mut min_d) = (0.0, 0.0, 0usize, f64::INFINITY);
    while let Some(c) = queue.pop_front() {
        let p = spec.center(c);
        (sx, sy, n) = (sx + p.x, sy + p.y, n + 1);
        min_d = min_d.min(p.distance(robot));
        for dy in -1..=1 {
            for dx in -1..=1 {
                let m = CellIndex::new(c.x + dx, c.y + dy);
                if let Some(i) = spec.index(m)
                    && !claimed[i]
                    && is_frontier_cell(m)
                {
                    claimed[i] = true;
                    queue.push_back(m);
                }
            }
        }
    }
    let k = n.max(1) as f64;
    Frontier {
        centroid: Point2::new(sx / k, sy / k),
        min_distance_m: min_d,
        size_m: n as f64 * spec.resolution_m,
    }
}

/// The reachable node nearest `p` (straight line), the lower id on a tie.
fn node_near(view: &PlanView<'_>, p: Point2) -> Option<NodeId> {
    let nodes = view.graph.nodes();
    (0..nodes.len() as u32)
        .map(NodeId)
        .filter(|&id| nodes[id.index()].active && view.reachable(id))
        .min_by(|&a, &b| {
            let d = |id: NodeId| nodes[id.index()].pos.distance(p);
            d(a).total_cmp(&d(b)).then(a.cmp(&b))
        })
}

impl ExploreLite {
    /// A new plan: the node nearest the cheapest frontier's centroid not on the blacklist;
    /// frontiers the robot cannot get nearer to go on it.
    fn plan(&mut self, view: &PlanView<'_>) -> Option<NodeId> {
        let mut fs: Vec<Frontier> =
            frontiers(view).into_iter().filter(|f| f.size_m >= Self::MIN_FRONTIER_SIZE_M).collect();
        // Cheapest first; ties keep the search order (explore_lite's std::sort leaves them in
        // no set order).
        fs.sort_by(|a, b| Self::cost(a).total_cmp(&Self::cost(b)));
        for f in fs {
            if self.on_blacklist(f.centroid) {
                continue;
            }
            match node_near(view, f.centroid) {
                Some(goal) if goal != view.robot => return Some(goal),
                // Standing as near as the graph gets, or nothing reachable: no progress.
                _ => self.blacklist.push(f.centroid),
            }
        }
        None
    }
}

impl Planner for ExploreLite {
    fn name(&self) -> &'static str {
        "explore-lite"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let pos = view.graph.node(view.robot).pos;
        self.since_plan_m += self.last_pos.map_or(0.0, |p| p.distance(pos));
        self.last_pos = Some(pos);
        if let Some(g) = self.goal
            && g != view.robot
            && self.since_plan_m < Self::REPLAN_M
            && let Some(c) = towards(view, g)
        {
            return Some(c);
        }
        self.since_plan_m = 0.0;
        self.goal = self.plan(view);
        self.goal.and_then(|g| towards(view, g))
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{explored_episode, plan_view};

    #[test]
    fn cost_weighs_a_metre_of_frontier_as_6_7_metres_of_distance() {
        let f =
            |d: f64, s: f64| Frontier { centroid: Point2::default(), min_distance_m: d, size_m: s };
        // 3.0 · 0.05 · d − 1.0 · (s / 0.05) · 0.05 = 0.15 d − s.
        assert!((ExploreLite::cost(&f(10.0, 2.0)) - (1.5 - 2.0)).abs() < 1e-12);
        let tie = 1.0 / (ExploreLite::POTENTIAL_SCALE * ExploreLite::COSTMAP_RESOLUTION_M);
        assert!((ExploreLite::cost(&f(tie, 1.0))).abs() < 1e-12, "{tie}");
    }

    #[test]
    fn it_heads_for_the_cheapest_frontier_and_blacklists_what_it_cannot_approach() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let fs = frontiers(&view);
        assert!(!fs.is_empty());
        for f in &fs {
            assert!(f.size_m > 0.0 && f.min_distance_m.is_finite(), "{f:?}");
        }
        let mut p = ExploreLite::default();
        let c = p.choose(&view).expect("a goal");
        assert_eq!(Some(c.waypoint), view.first_hop(c.goal));
        // Until it arrives or has driven REPLAN_M, it keeps that goal.
        assert_eq!(p.choose(&view), Some(c));
        let mut ranked: Vec<&Frontier> =
            fs.iter().filter(|f| f.size_m >= ExploreLite::MIN_FRONTIER_SIZE_M).collect();
        ranked.sort_by(|a, b| ExploreLite::cost(a).total_cmp(&ExploreLite::cost(b)));
        let goal_of = |f: &&Frontier| node_near(&view, f.centroid).filter(|&g| g != view.robot);
        let best = *ranked.iter().find(|f| goal_of(f).is_some()).unwrap();
        assert_eq!(Some(c.goal), goal_of(&best));
        // With that frontier on the blacklist, the next one's goal comes (or none is left).
        let mut q = ExploreLite { blacklist: vec![best.centroid], ..ExploreLite::default() };
        let next = ranked.iter().filter(|f| !q.on_blacklist(f.centroid)).find_map(goal_of);
        assert_eq!(q.choose(&view).map(|c| c.goal), next);
        assert!(q.on_blacklist(Point2::new(best.centroid.x + 0.2, best.centroid.y - 0.2)));
        assert!(!q.on_blacklist(Point2::new(best.centroid.x + 0.3, best.centroid.y)));
    }
}
