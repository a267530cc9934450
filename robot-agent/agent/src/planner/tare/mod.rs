//! A TARE-like hierarchical planner in 2D (after Cao et al. 2021, "TARE: a hierarchical
//! framework for efficiently exploring complex 3D environments"), on our viewpoint graph.
//!
//! - **Local level**, inside a square horizon of `horizon_m` around the robot: the candidate
//!   viewpoints are the reachable graph nodes there that still have utility; each covers the
//!   down-sampled frontier points it sees (within the utility range, line of sight over known
//!   free cells). A [`set_cover`] picks viewpoints while each adds at least
//!   `min_cover_points` new points (then, when that leaves nothing, point by point), and a
//!   travelling-salesman [`tour`](super::tour) orders them by **path length on the viewpoint
//!   graph** (from the robot, and between viewpoints by a Dijkstra bounded to the horizon;
//!   the detour through the robot's node is the fallback). As in TARE, `cover_samples` covers
//!   are drawn (the first the plain greedy one, the others picking uniformly among the
//!   `cover_top_k` best viewpoints at each step) and the one with the shortest whole tour,
//!   pull to the global tour included, is kept.
//! - **Global level**, outside the horizon ([`global`]): cells of `cell_m` holding frontier
//!   viewpoints, toured from the robot, legs by path length on the viewpoint graph with
//!   `path_costs` (as TARE), else by straight line.
//! - The local tour is pulled to end towards the global tour's first cell (by path length or
//!   straight line, as the global legs), so the robot sweeps what is near in an order that
//!   leads on to the rest; with nothing left locally it heads for that first cell.
//!
//! With `replan_every_decision` (TARE's cadence) the whole plan is recomputed at every
//! decision, and it stays consistent the way TARE's does: the previous local tour's
//! viewpoints that still add enough are reused before the cover is drawn, the new tour is
//! warm-started from the previous order with its first viewpoint kept first (TARE's
//! robot→lookahead edge), and a fresh tour replaces it only when shorter by more than
//! `switch_margin`. Without it (the default; replanning every decision measured worse, see
//! the README), the tour's first viewpoint is followed until reached or exhausted.
//!
//! Deviations from TARE kept on purpose: open tours (TARE's global tour is a closed loop with
//! two boundary points), no covered-cell hysteresis (the bench asks for 99 % coverage), and
//! only the node stood on counts as visited.

pub mod global;
pub mod set_cover;

use super::visibility::visible_frontier;
use super::{Choice, Planner, keep_goal, towards};
use crate::belief::CellBox;
use crate::graph::NodeId;
use crate::graph::paths::distances_within;
use crate::world_model::PlanView;
use fare_reasoner::tour::{TourCosts, improve, insert_cheapest, open_tour};
use fare_sim::{CellIndex, Point2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use set_cover::{CoverRule, set_cover};
use std::collections::HashMap;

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
    /// Global legs and the local tour's pull towards the global tour by path length on the
    /// viewpoint graph (`true`, as TARE), or by straight line.
    pub path_costs: bool,
    /// Replan at every decision, reusing the previous tour's viewpoints and order (`true`,
    /// TARE's cadence), or follow each plan's first viewpoint until reached.
    pub replan_every_decision: bool,
    /// With `replan_every_decision`, the previous tour's first viewpoint stays first unless a
    /// tour starting elsewhere is shorter by more than this fraction (0–1).
    pub switch_margin: f64,
    /// Local covers drawn per plan; the one with the shortest tour is kept (TARE: 10).
    pub cover_samples: usize,
    /// Each randomised cover picks uniformly among this many best viewpoints (TARE: 3).
    pub cover_top_k: usize,
    /// Seed of the cover sampler (the same seed gives the same exploration).
    pub seed: u64,
}

impl Default for TareParams {
    /// The values of the embedded planner TOMLs.
    fn default() -> Self {
        Self {
            horizon_m: 32.0,
            cell_m: 16.0,
            min_cover_points: 8,
            path_costs: false,
            replan_every_decision: false,
            switch_margin: 0.1,
            cover_samples: 10,
            cover_top_k: 3,
            seed: 0,
        }
    }
}

/// The TARE-like planner.
#[derive(Debug, Clone)]
pub struct TareLike {
    params: TareParams,
    rng: ChaCha8Rng,
    /// The tour's current first viewpoint (followed until reached or exhausted unless the
    /// planner replans every decision).
    goal: Option<NodeId>,
    /// The last local tour, in order.
    tour: Vec<NodeId>,
}

impl TareLike {
    /// A planner with these parameters, its cover sampler seeded with `params.seed`.
    pub fn new(params: TareParams) -> Self {
        Self { params, rng: ChaCha8Rng::seed_from_u64(params.seed), goal: None, tour: Vec::new() }
    }
}

/// The local level's candidates: viewpoints in the horizon and the frontier points they see.
#[derive(Debug, Clone, PartialEq)]
struct LocalCandidates {
    /// Candidate viewpoints with their path length from the robot.
    nodes: Vec<(NodeId, f64)>,
    /// For each candidate, the indices of the frontier points it sees.
    sets: Vec<Vec<usize>>,
    /// Frontier points some candidate sees.
    points: Vec<CellIndex>,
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
    /// Candidate viewpoints of the horizon and what each sees.
    fn candidates(&self, view: &PlanView<'_>) -> LocalCandidates {
        let centre = view.graph.node(view.robot).pos;
        let nodes: Vec<(NodeId, f64)> = view
            .frontier_nodes()
            .filter(|f| in_square(centre, self.params.horizon_m, view.graph.node(f.0).pos))
            .map(|f| (f.0, f.2))
            .collect();
        let mut index: HashMap<CellIndex, usize> = HashMap::new();
        let mut points = Vec::new();
        let sets = nodes
            .iter()
            .map(|&(n, _)| {
                let pos = view.graph.node(n).pos;
                visible_frontier(view.belief, view.frontiers, pos, view.utility.range_m())
                    .map(|c| {
                        *index.entry(c).or_insert_with(|| {
                            points.push(c);
                            points.len() - 1
                        })
                    })
                    .collect()
            })
            .collect();
        LocalCandidates { nodes, sets, points }
    }

    /// One cover of `c` by `rule`, reusing `reuse` first, falling back to point by point when
    /// the minimum leaves nothing; candidate indices in pick order.
    fn cover(&mut self, c: &LocalCandidates, rule: CoverRule, reuse: &[usize]) -> Vec<usize> {
        let tie = |i: usize| c.nodes[i].1;
        let picks = set_cover(&c.sets, c.points.len(), rule, reuse, tie, &mut self.rng);
        if picks.is_empty() && rule.min_gain > 1 {
            set_cover(
                &c.sets,
                c.points.len(),
                CoverRule { min_gain: 1, ..rule },
                reuse,
                tie,
                &mut self.rng,
            )
        } else {
            picks
        }
    }

    /// The global tour's first cell, as its representative viewpoint.
    fn global_first(&self, view: &PlanView<'_>) -> Option<NodeId> {
        let centre = view.graph.node(view.robot).pos;
        let reps =
            global::cell_representatives(view, centre, self.params.horizon_m, self.params.cell_m);
        global::global_tour(view, &reps, self.params.path_costs).first().map(|&i| reps[i].0)
    }

    /// The local tour: the best of the drawn covers, ordered from the robot towards `exit`.
    fn local_tour(&mut self, view: &PlanView<'_>, exit: Option<NodeId>) -> Vec<NodeId> {
        let c = self.candidates(view);
        let position: HashMap<NodeId, usize> =
            c.nodes.iter().enumerate().map(|(i, n)| (n.0, i)).collect();
        let momentum = self.params.replan_every_decision;
        let previous: Vec<usize> = if momentum {
            self.tour.iter().filter_map(|n| position.get(n).copied()).collect()
        } else {
            Vec::new()
        };
        let mut covers: Vec<Vec<usize>> = Vec::new();
        for s in 0..self.params.cover_samples.max(1) {
            let top_k = if s == 0 { 1 } else { self.params.cover_top_k };
            let rule = CoverRule { min_gain: self.params.min_cover_points, top_k };
            let mut picks = self.cover(&c, rule, &previous);
            picks.sort_unstable();
            if !covers.contains(&picks) {
                covers.push(picks);
            }
        }
        // Path lengths among every viewpoint any cover uses, computed once.
        let mut union: Vec<usize> = covers.iter().flatten().copied().collect();
        union.sort_unstable();
        union.dedup();
        let vps: Vec<NodeId> = union.iter().map(|&i| c.nodes[i].0).collect();
        let slot: HashMap<usize, usize> = union.iter().enumerate().map(|(k, &i)| (i, k)).collect();
        let legs = self.leg_rows(view, &vps);
        let to_exit: Option<Vec<f64>> = exit.map(|e| {
            if self.params.path_costs {
                graph_distances(view, e, &vps, |_| true)
            } else {
                let ep = view.graph.node(e).pos;
                vps.iter().map(|&v| view.graph.node(v).pos.distance(ep)).collect()
            }
        });
        // Continuity (TARE's robot→lookahead edge and reuse, in 2D): the kept tour follows the
        // previous order, its first viewpoint first while a cover still holds it; a fresh tour
        // replaces it only when shorter by more than `switch_margin`.
        let first = previous.first().copied();
        let mut fresh: Option<(f64, Vec<NodeId>)> = None;
        let mut kept: Option<(f64, Vec<NodeId>)> = None;
        let better = |best: &Option<(f64, Vec<NodeId>)>, l: f64| {
            best.as_ref().is_none_or(|b| l + 1e-9 < b.0)
        };
        for cover in &covers {
            let k: Vec<usize> = cover.iter().map(|i| slot[i]).collect();
            let from_robot: Vec<f64> = k.iter().map(|&a| c.nodes[union[a]].1).collect();
            let to_end: Option<Vec<f64>> =
                to_exit.as_ref().map(|e| k.iter().map(|&a| e[a]).collect());
            let costs = TourCosts::new(from_robot.clone(), |i, j| legs[k[i]][k[j]], to_end.clone());
            let nodes = |order: &[usize]| order.iter().map(|&i| vps[k[i]]).collect::<Vec<_>>();
            let order = open_tour(&costs);
            let length = costs.length(&order);
            if better(&fresh, length) {
                fresh = Some((length, nodes(&order)));
            }
            if !momentum {
                continue;
            }
            let before: Vec<usize> =
                previous.iter().filter_map(|p| cover.iter().position(|q| q == p)).collect();
            let order = match first.and_then(|f| cover.iter().position(|&q| q == f)) {
                Some(k0) => {
                    let start: Vec<f64> = (0..k.len())
                        .map(|i| if i == k0 { from_robot[i] } else { f64::INFINITY })
                        .collect();
                    let forced = TourCosts::new(start, |i, j| legs[k[i]][k[j]], to_end);
                    improve(&forced, insert_cheapest(&forced, &before))
                }
                None => improve(&costs, insert_cheapest(&costs, &before)),
            };
            let length = costs.length(&order);
            if better(&kept, length) {
                kept = Some((length, nodes(&order)));
            }
        }
        match (fresh, kept) {
            (Some(f), Some(k)) if f.0 >= (1.0 - self.params.switch_margin) * k.0 => k.1,
            (f, _) => f.map(|b| b.1).unwrap_or_default(),
        }
    }

    /// Symmetric path lengths between `vps`: Dijkstra bounded to the horizon plus the utility
    /// range (paths may leave the horizon a little, a corridor bending out), or the detour
    /// through the robot's node, whichever is shorter.
    fn leg_rows(&self, view: &PlanView<'_>, vps: &[NodeId]) -> Vec<Vec<f64>> {
        let robot = view.graph.node(view.robot).pos;
        let spec = view.belief.spec();
        let half = ((self.params.horizon_m / 2.0 + view.utility.range_m()) / spec.resolution_m)
            .ceil() as i64;
        let c = spec.cell_at(robot);
        let bounds = CellBox { x0: c.x - half, y0: c.y - half, x1: c.x + half, y1: c.y + half };
        let allow = |n: NodeId| bounds.contains(view.graph.node(n).cell);
        let from_robot: Vec<f64> =
            vps.iter().map(|&v| view.distance(v).unwrap_or(f64::INFINITY)).collect();
        let rows: Vec<Vec<f64>> =
            vps.iter().map(|&v| graph_distances(view, v, vps, allow)).collect();
        (0..vps.len())
            .map(|i| {
                (0..vps.len())
                    .map(|j| rows[i][j].min(rows[j][i]).min(from_robot[i] + from_robot[j]))
                    .collect()
            })
            .collect()
    }
}

impl Planner for TareLike {
    fn name(&self) -> &'static str {
        "tare"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        if !self.params.replan_every_decision
            && let Some(c) = keep_goal(view, self.goal)
        {
            return Some(c);
        }
        let exit = self.global_first(view);
        self.tour = self.local_tour(view, exit);
        let goal = self.tour.first().copied().or(exit)?;
        self.goal = Some(goal);
        towards(view, goal)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{explored_episode, plan_view};

    fn faithful() -> TareParams {
        TareParams {
            path_costs: true,
            replan_every_decision: true,
            cover_samples: 10,
            ..TareParams::default()
        }
    }

    #[test]
    fn the_local_cover_sees_every_frontier_point_the_horizon_can_see() {
        for (kind, steps) in [("indoor", 30), ("forest", 15), ("warehouse", 45)] {
            let x = explored_episode(kind, steps);
            let view = plan_view(&x);
            let mut tare = TareLike::new(TareParams::default());
            let c = tare.candidates(&view);
            let picks = tare.cover(&c, CoverRule { min_gain: 1, top_k: 3 }, &[]);
            assert!(!picks.is_empty(), "{kind}: something is left to cover");
            let mut covered = vec![false; c.points.len()];
            picks.iter().flat_map(|&i| &c.sets[i]).for_each(|&e| covered[e] = true);
            assert!(covered.iter().all(|&b| b), "{kind}: a point is left uncovered");
            // Independently: every frontier point seen by any reachable frontier node in the
            // horizon is seen by a chosen viewpoint.
            let centre = view.graph.node(view.robot).pos;
            let range = view.utility.range_m();
            let seen_by = |n: NodeId| -> Vec<CellIndex> {
                visible_frontier(view.belief, view.frontiers, view.graph.node(n).pos, range)
                    .collect()
            };
            let chosen: Vec<CellIndex> =
                picks.iter().flat_map(|&i| seen_by(c.nodes[i].0)).collect();
            for (n, _, _) in view.frontier_nodes() {
                if in_square(centre, tare.params.horizon_m, view.graph.node(n).pos) {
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
            let want = view.distance(*t).unwrap();
            assert!((dt - want).abs() < 1e-9, "{dt} vs Dijkstra's {want}");
            assert!(
                *dt + 1e-9 >= view.graph.node(*t).pos.distance(view.graph.node(view.robot).pos)
            );
        }
        let none = graph_distances(&view, view.robot, &targets, |_| false);
        assert!(none.iter().all(|d| d.is_infinite()));
    }

    #[test]
    fn global_legs_are_path_lengths_around_walls() {
        let mut walled = 0;
        for (kind, steps) in [("indoor", 60), ("warehouse", 60), ("indoor", 120)] {
            let x = explored_episode(kind, steps);
            let view = plan_view(&x);
            let centre = view.graph.node(view.robot).pos;
            let reps = global::cell_representatives(&view, centre, 8.0, 6.4);
            assert!(reps.len() >= 3, "{kind}: cells to tour ({})", reps.len());
            let nodes: Vec<NodeId> = reps.iter().map(|r| r.0).collect();
            let path = global::global_legs(&view, &nodes, true);
            let straight = global::global_legs(&view, &nodes, false);
            let pos = |n: NodeId| view.graph.node(n).pos;
            for (i, &a) in nodes.iter().enumerate() {
                let from_a = crate::graph::ShortestPaths::compute(view.graph, a);
                for (j, &b) in nodes.iter().enumerate() {
                    assert!((straight[i][j] - pos(a).distance(pos(b))).abs() < 1e-9);
                    let want = from_a.distance(view.graph, b).unwrap_or(f64::INFINITY);
                    assert!(
                        (path[i][j] - want).abs() < 1e-6,
                        "{a:?}→{b:?}: {} vs {want}",
                        path[i][j]
                    );
                    if path[i][j] > 1.3 * straight[i][j] + 1.0 {
                        walled += 1;
                    }
                }
            }
        }
        assert!(walled > 0, "some pair of cells has a wall between them");
    }

    #[test]
    fn replanning_keeps_the_previous_tour_when_nothing_changed() {
        for kind in ["indoor", "warehouse"] {
            let x = explored_episode(kind, 30);
            let view = plan_view(&x);
            let mut tare = TareLike::new(faithful());
            let first = tare.choose(&view).expect("frontier left");
            let tour = tare.tour.clone();
            assert!(tour.len() >= 2, "{kind}: a tour worth keeping ({tour:?})");
            // The sampler has moved on, so fresh covers differ; the reused viewpoints and the
            // warm-started order keep the plan.
            for _ in 0..3 {
                assert_eq!(tare.choose(&view), Some(first), "{kind}");
                assert_eq!(tare.tour, tour, "{kind}");
            }
            // Without momentum a fresh planner's randomised covers may pick another plan, but
            // the same seed always gives the same one.
            let mut a = TareLike::new(TareParams { replan_every_decision: false, ..faithful() });
            let mut b = a.clone();
            assert_eq!(a.choose(&view), b.choose(&view));
            assert_eq!(a.tour, b.tour);
        }
    }

    #[test]
    fn the_waypoint_is_a_graph_neighbour_heading_for_a_tour_viewpoint() {
        for kind in ["indoor", "forest", "warehouse"] {
            let x = explored_episode(kind, 25);
            let view = plan_view(&x);
            let mut tare = TareLike::new(faithful());
            let c = tare.choose(&view).expect("frontier left");
            let nb = &view.graph.node(view.robot).neighbors;
            assert!(nb.iter().any(|(n, _)| *n == c.waypoint), "{kind}: not a neighbour");
            assert_eq!(tare.tour.first(), Some(&c.goal), "{kind}");
            assert!(view.utility.value(c.goal) > 0, "{kind}: goal without utility");
        }
    }
}
