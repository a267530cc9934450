//! A TARE-like hierarchical planner in 2D (after Cao et al. 2021, "TARE: a hierarchical
//! framework for efficiently exploring complex 3D environments"), on our viewpoint graph.
//!
//! - **Local horizon** (a square of `horizon_m` around the robot): frontier viewpoints are
//!   picked to cover the local frontier — greedily by utility, suppressing viewpoints within
//!   `cover_radius_m` of one already picked (each sees about the same frontier) — and ordered
//!   by a travelling-salesman tour from the robot.
//! - **Global level**: outside the horizon, the unexplored space is summarised by coarse grid
//!   cells of `cell_m` holding frontier viewpoints; a global tour orders them from the robot.
//! - The local tour ends at the first cell of the global tour, so the robot sweeps what is
//!   near in an order that leads on to the rest; with nothing local left it heads for that
//!   cell's best viewpoint.
//!
//! Status: finishes every episode but is not yet a strong baseline — on the medium worlds
//! (seeds 1–3) it travels 10–50 % farther than `nearest`; see the benchmark issue.
//!
//! Tours: nearest-neighbour construction, then 2-opt, on straight-line distances, except the
//! local tour's first leg, which is the path length on the graph. The robot
//! follows the tour's first viewpoint until it is reached or has no utility left, then
//! replans.

use super::{Choice, PlanView, Planner, towards};
use crate::graph::NodeId;
use fare_sim::Point2;
use std::collections::BTreeMap;

/// A frontier viewpoint: node, utility, path length from the robot (metres).
type Frontier = (NodeId, u32, f64);

/// Parameters of [`TareLike`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TareParams {
    /// Side of the local horizon square, metres.
    pub horizon_m: f64,
    /// Viewpoints closer than this to a picked one are not picked, metres.
    pub cover_radius_m: f64,
    /// Side of the global grid cells, metres.
    pub cell_m: f64,
}

impl Default for TareParams {
    fn default() -> Self {
        Self { horizon_m: 20.0, cover_radius_m: 4.0, cell_m: 12.0 }
    }
}

/// The TARE-like planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct TareLike {
    /// Its parameters.
    pub params: TareParams,
    /// The tour's current first viewpoint, followed until reached or exhausted (replanning
    /// every edge would let two near-equal tours alternate).
    goal: Option<NodeId>,
}

/// Length of the open tour `order` over `pts`: `first(i)` is the cost from the start to
/// point `i`, legs between points are straight lines.
fn tour_len(
    first: &dyn Fn(usize) -> f64,
    pts: &[Point2],
    order: &[usize],
    end: Option<Point2>,
) -> f64 {
    let Some(&head) = order.first() else { return 0.0 };
    let mut len = first(head);
    let mut at = pts[head];
    for &i in &order[1..] {
        len += at.distance(pts[i]);
        at = pts[i];
    }
    len + end.map_or(0.0, |e| at.distance(e))
}

/// An open tour from `start` through every point (ending near `end` when given):
/// nearest neighbour, then 2-opt until no reversal shortens it.
pub fn open_tour(start: Point2, pts: &[Point2], end: Option<Point2>) -> Vec<usize> {
    open_tour_with(&|i| start.distance(pts[i]), pts, end)
}

/// [`open_tour`] with the cost of the first leg to each point given by `first` (for
/// example the path length on the graph).
pub fn open_tour_with(
    first: &dyn Fn(usize) -> f64,
    pts: &[Point2],
    end: Option<Point2>,
) -> Vec<usize> {
    let mut left: Vec<usize> = (0..pts.len()).collect();
    let mut order = Vec::with_capacity(pts.len());
    let mut at: Option<Point2> = None;
    while !left.is_empty() {
        let cost = |i: usize| at.map_or_else(|| first(i), |a| a.distance(pts[i]));
        let k =
            (0..left.len()).min_by(|&x, &y| cost(left[x]).total_cmp(&cost(left[y]))).unwrap_or(0);
        let i = left.swap_remove(k);
        at = Some(pts[i]);
        order.push(i);
    }
    let mut best = tour_len(first, pts, &order, end);
    let mut improved = true;
    while improved {
        improved = false;
        for i in 0..order.len() {
            for j in i + 1..order.len() {
                order[i..=j].reverse();
                let l = tour_len(first, pts, &order, end);
                if l + 1e-9 < best {
                    best = l;
                    improved = true;
                } else {
                    order[i..=j].reverse();
                }
            }
        }
    }
    order
}

impl Planner for TareLike {
    fn name(&self) -> &'static str {
        "tare"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let p = self.params;
        let robot = view.graph.node(view.robot).pos;
        let half = p.horizon_m / 2.0;
        let frontier: Vec<Frontier> = view.frontier_nodes().collect();
        if frontier.is_empty() {
            return None;
        }
        if let Some(g) = self.goal
            && frontier.iter().any(|f| f.0 == g)
            && let Some(c) = towards(view, g)
        {
            return Some(c);
        }
        let pos = |n: NodeId| view.graph.node(n).pos;
        let local =
            |n: NodeId| (pos(n).x - robot.x).abs() <= half && (pos(n).y - robot.y).abs() <= half;

        // Global level: cells of frontier viewpoints outside the horizon.
        let mut cells: BTreeMap<(i64, i64), Vec<Frontier>> = BTreeMap::new();
        for &f in frontier.iter().filter(|f| !local(f.0)) {
            let c = pos(f.0);
            cells
                .entry(((c.x / p.cell_m).floor() as i64, (c.y / p.cell_m).floor() as i64))
                .or_default()
                .push(f);
        }
        let cell_list: Vec<&Vec<Frontier>> = cells.values().collect();
        let centroid = |v: &[Frontier]| {
            let w: f64 = v.iter().map(|f| f.1 as f64).sum();
            let (x, y) = v.iter().fold((0.0, 0.0), |(x, y), f| {
                (x + pos(f.0).x * f.1 as f64, y + pos(f.0).y * f.1 as f64)
            });
            Point2::new(x / w, y / w)
        };
        let cell_pts: Vec<Point2> = cell_list.iter().map(|v| centroid(v)).collect();
        let global = open_tour(robot, &cell_pts, None);
        let exit = global.first().map(|&i| cell_pts[i]);

        // Local level: cover the local frontier, then tour it towards the global exit.
        let mut candidates: Vec<Frontier> =
            frontier.iter().copied().filter(|f| local(f.0)).collect();
        candidates.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        let mut picked: Vec<Frontier> = Vec::new();
        for c in candidates {
            if picked.iter().all(|q| pos(q.0).distance(pos(c.0)) >= p.cover_radius_m) {
                picked.push(c);
            }
        }
        let goal = if picked.is_empty() {
            // Nothing local: the best viewpoint of the first global cell.
            let cell = cell_list[*global.first()?];
            cell.iter()
                .max_by(|a, b| {
                    (a.1 as f64 / a.2).total_cmp(&(b.1 as f64 / b.2)).then(b.0.cmp(&a.0))
                })?
                .0
        } else {
            let pts: Vec<Point2> = picked.iter().map(|f| pos(f.0)).collect();
            let order = open_tour_with(&|i| picked[i].2, &pts, exit);
            picked[order[0]].0
        };
        self.goal = Some(goal);
        towards(view, goal)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_opt_untangles_a_crossed_tour() {
        let pts = [
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 1.0),
            Point2::new(2.0, 0.0),
            Point2::new(1.0, 1.0),
        ];
        let order = open_tour(Point2::new(0.0, 0.0), &pts, None);
        let o = Point2::new(0.0, 0.0);
        let len = tour_len(&|i| o.distance(pts[i]), &pts, &order, None);
        assert!((len - 4.0).abs() < 1e-9, "{order:?} has length {len}");
    }

    #[test]
    fn the_end_point_pulls_the_tour() {
        let pts = [Point2::new(-1.0, 0.0), Point2::new(1.0, 0.0)];
        assert_eq!(
            open_tour(Point2::new(0.0, 0.0), &pts, Some(Point2::new(10.0, 0.0))),
            vec![0, 1]
        );
        assert_eq!(
            open_tour(Point2::new(0.0, 0.0), &pts, Some(Point2::new(-10.0, 0.0))),
            vec![1, 0]
        );
    }
}
