//! A TARE-like hierarchical planner in 2D (after Cao et al. 2021, "TARE: a hierarchical
//! framework for efficiently exploring complex 3D environments"), on our viewpoint graph.
//!
//! - **Local level**, inside a square horizon of `horizon_m` around the robot: the candidate
//!   viewpoints are the reachable graph nodes there that still have utility; each covers the
//!   down-sampled frontier points it sees (within the utility range, line of sight over known
//!   free cells). A greedy [`set_cover`] picks viewpoints until every frontier point that any
//!   candidate sees is covered, and a travelling-salesman [`tour`](super::tour) orders them
//!   by **path length on the viewpoint graph** (from the robot, and between viewpoints by a
//!   Dijkstra bounded to the horizon; the detour through the robot's node is the fallback).
//! - **Global level**, outside the horizon: the unexplored space is summarised by coarse grid
//!   cells of `cell_m` that hold frontier viewpoints; each cell is represented by its frontier
//!   viewpoint nearest the robot by path, and a global tour orders the cells (first leg by path
//!   length, legs between cells straight-line).
//! - The local tour is pulled to end towards the global tour's first cell, so the robot sweeps
//!   what is near in an order that leads on to the rest; with nothing left locally it heads for
//!   that first cell.
//!
//! The robot follows the tour's first viewpoint until it is reached or loses its utility, then
//! replans (replanning every edge would let two near-equal tours alternate).

pub mod set_cover;

use super::tour::{TourCosts, open_tour};
use super::visibility::visible_frontier;
use super::{Choice, Planner, keep_goal, towards};
use crate::belief::CellBox;
use crate::graph::NodeId;
use crate::graph::paths::distances_within;
use crate::world_model::PlanView;
use fare_sim::{CellIndex, Point2};
use set_cover::greedy_set_cover;
use std::collections::{BTreeMap, HashMap};

/// Parameters of [`TareLike`] (`[planner.tare]` in the planner TOML).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TareParams {
    /// Side of the local horizon square centred on the robot, metres.
    pub horizon_m: f64,
    /// Side of the coarse global cells that summarise unexplored space, metres.
    pub cell_m: f64,
    /// A viewpoint joins the local cover only if it sees at least this many frontier points
    /// not yet covered (TARE's minimum of new points per viewpoint); when that leaves nothing
    /// to do anywhere, the rest is covered point by point.
    pub min_cover_points: usize,
}

impl Default for TareParams {
    /// The values of the embedded planner TOMLs.
    fn default() -> Self {
        Self { horizon_m: 32.0, cell_m: 16.0, min_cover_points: 8 }
    }
}

/// The TARE-like planner.
#[derive(Debug, Clone, Copy)]
pub struct TareLike {
    params: TareParams,
    /// The tour's current first viewpoint, followed until reached or exhausted.
    goal: Option<NodeId>,
}

impl TareLike {
    /// A planner with these parameters.
    pub fn new(params: TareParams) -> Self {
        Self { params, goal: None }
    }
}

/// The local level's viewpoint selection.
#[derive(Debug, Clone, PartialEq)]
struct LocalCover {
    /// Chosen viewpoints, in the order the set cover picked them.
    viewpoints: Vec<NodeId>,
    /// Frontier points some candidate sees, each with whether a chosen viewpoint sees it.
    points: Vec<(CellIndex, bool)>,
}

/// Whether `p` lies in the square of side `side_m` centred on `c`.
fn in_square(c: Point2, side_m: f64, p: Point2) -> bool {
    (p.x - c.x).abs() <= side_m / 2.0 && (p.y - c.y).abs() <= side_m / 2.0
}

/// Graph path lengths from `from` to each of `targets`, over nodes `allow` accepts (`from`
/// always); `INFINITY` where none exists.
fn graph_distances(
    view: &PlanView<'_>,
    from: NodeId,
    targets: &[NodeId],
    allow: impl Fn(NodeId) -> bool,
) -> Vec<f64> {
    distances_within(view.graph, from, targets, allow)
        .into_iter()
        .map(|d| d.unwrap_or(f64::INFINITY))
        .collect()
}

impl TareLike {
    /// Set cover of the frontier seen from the horizon's candidate viewpoints.
    fn local_cover(&self, view: &PlanView<'_>, min_gain: usize) -> LocalCover {
        let robot = view.graph.node(view.robot).pos;
        let candidates: Vec<(NodeId, f64)> = view
            .frontier_nodes()
            .filter(|f| in_square(robot, self.params.horizon_m, view.graph.node(f.0).pos))
            .map(|f| (f.0, f.2))
            .collect();
        let mut index: HashMap<CellIndex, usize> = HashMap::new();
        let mut points = Vec::new();
        let sets: Vec<Vec<usize>> = candidates
            .iter()
            .map(|&(n, _)| {
                let pos = view.graph.node(n).pos;
                visible_frontier(view.belief, view.frontiers, pos, view.utility.range_m())
                    .map(|c| {
                        *index.entry(c).or_insert_with(|| {
                            points.push((c, false));
                            points.len() - 1
                        })
                    })
                    .collect()
            })
            .collect();
        let picks = greedy_set_cover(&sets, points.len(), min_gain, |i| candidates[i].1);
        for &i in &picks {
            for &e in &sets[i] {
                points[e].1 = true;
            }
        }
        LocalCover { viewpoints: picks.iter().map(|&i| candidates[i].0).collect(), points }
    }

    /// The global tour's first cell, as its representative viewpoint (nearest by path).
    fn global_first(&self, view: &PlanView<'_>) -> Option<NodeId> {
        let robot = view.graph.node(view.robot).pos;
        let cell = self.params.cell_m;
        let mut cells: BTreeMap<(i64, i64), (NodeId, f64)> = BTreeMap::new();
        for (n, _, d) in view.frontier_nodes() {
            let p = view.graph.node(n).pos;
            if in_square(robot, self.params.horizon_m, p) {
                continue;
            }
            let key = ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
            let e = cells.entry(key).or_insert((n, d));
            if d < e.1 {
                *e = (n, d);
            }
        }
        let reps: Vec<(NodeId, f64)> = cells.into_values().collect();
        let pos = |i: usize| view.graph.node(reps[i].0).pos;
        let costs = TourCosts::new(
            reps.iter().map(|r| r.1).collect(),
            |i, j| pos(i).distance(pos(j)),
            None,
        );
        open_tour(&costs).first().map(|&i| reps[i].0)
    }

    /// The first viewpoint of the local tour from the robot through `viewpoints`, ending
    /// towards `exit`.
    fn local_first(
        &self,
        view: &PlanView<'_>,
        viewpoints: &[NodeId],
        exit: Option<NodeId>,
    ) -> Option<NodeId> {
        let robot = view.graph.node(view.robot).pos;
        // Paths between viewpoints may leave the horizon a little (a corridor bending out).
        let spec = view.belief.spec();
        let half = ((self.params.horizon_m / 2.0 + view.utility.range_m()) / spec.resolution_m)
            .ceil() as i64;
        let c = spec.cell_at(robot);
        let bounds = CellBox { x0: c.x - half, y0: c.y - half, x1: c.x + half, y1: c.y + half };
        let allow = |n: NodeId| bounds.contains(view.graph.node(n).cell);
        let from_robot: Vec<f64> =
            viewpoints.iter().map(|&v| view.paths.distance(v).unwrap_or(f64::INFINITY)).collect();
        let rows: Vec<Vec<f64>> =
            viewpoints.iter().map(|&v| graph_distances(view, v, viewpoints, allow)).collect();
        let to_end = exit.map(|e| {
            let ep = view.graph.node(e).pos;
            viewpoints.iter().map(|&v| view.graph.node(v).pos.distance(ep)).collect()
        });
        let costs = TourCosts::new(
            from_robot.clone(),
            |i, j| rows[i][j].min(rows[j][i]).min(from_robot[i] + from_robot[j]),
            to_end,
        );
        open_tour(&costs).first().map(|&i| viewpoints[i])
    }
}

impl Planner for TareLike {
    fn name(&self) -> &'static str {
        "tare"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        if let Some(c) = keep_goal(view, self.goal) {
            return Some(c);
        }
        let exit = self.global_first(view);
        let mut cover = self.local_cover(view, self.params.min_cover_points);
        if cover.viewpoints.is_empty() {
            cover = self.local_cover(view, 1);
        }
        let goal = match self.local_first(view, &cover.viewpoints, exit) {
            Some(g) => g,
            None => exit?,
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
    use crate::testutil::{explored_episode, plan_view};

    #[test]
    fn the_local_cover_sees_every_frontier_point_the_horizon_can_see() {
        for (kind, steps) in [("indoor", 30), ("forest", 15), ("warehouse", 45)] {
            let x = explored_episode(kind, steps);
            let view = plan_view(&x);
            let tare = TareLike::new(TareParams::default());
            let cover = tare.local_cover(&view, 1);
            assert!(!cover.viewpoints.is_empty(), "{kind}: something is left to cover");
            assert!(cover.points.iter().all(|p| p.1), "{kind}: uncovered {:?}", cover.points);
            // Independently: every frontier point seen by any reachable frontier node in the
            // horizon is seen by a chosen viewpoint.
            let robot = view.graph.node(view.robot).pos;
            let range = view.utility.range_m();
            let seen_by = |n: NodeId| -> Vec<CellIndex> {
                visible_frontier(view.belief, view.frontiers, view.graph.node(n).pos, range)
                    .collect()
            };
            let chosen: Vec<CellIndex> =
                cover.viewpoints.iter().flat_map(|&v| seen_by(v)).collect();
            for (n, _, _) in view.frontier_nodes() {
                if in_square(robot, tare.params.horizon_m, view.graph.node(n).pos) {
                    assert!(seen_by(n).iter().all(|c| chosen.contains(c)), "{kind}: node {n:?}");
                }
            }
        }
    }

    #[test]
    fn graph_distances_follow_edges_not_straight_lines() {
        let x = explored_episode("indoor", 30);
        let view = plan_view(&x);
        let targets: Vec<NodeId> = view.frontier_nodes().map(|f| f.0).take(10).collect();
        let d = graph_distances(&view, view.robot, &targets, |_| true);
        for (t, dt) in targets.iter().zip(&d) {
            let want = view.paths.distance(*t).unwrap();
            assert!((dt - want).abs() < 1e-9, "{dt} vs Dijkstra's {want}");
            assert!(
                *dt + 1e-9 >= view.graph.node(*t).pos.distance(view.graph.node(view.robot).pos)
            );
        }
        let none = graph_distances(&view, view.robot, &targets, |_| false);
        assert!(none.iter().all(|d| d.is_infinite()));
    }
}
