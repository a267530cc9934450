//! A DSVP-like dual-stage planner in 2D (after Zhu et al. 2021, "DSVP: Dual-Stage Viewpoint
//! Planner for Rapid Exploration by Dynamic Expansion"), on our viewpoint graph.
//!
//! - **Local stage**: a rapidly-exploring random tree ([`rrt`]) grows from the robot over
//!   known free space inside a square horizon of `horizon_m` (`rrt_samples` samples, edges of
//!   at most `rrt_step_m`, a seeded generator, so the same seed gives the same run). A
//!   vertex's gain is the number of distinct down-sampled frontier points seen from its branch
//!   (every vertex from the root to it; within the utility range, line of sight over known
//!   free cells). Branches are ranked by gain per metre of branch, and the best one whose end
//!   maps to a viewpoint with utility (the nearest reachable graph node within one lattice
//!   step and in line of sight) gives the goal.
//! - **Global stage**: when no branch has gain left, the robot relocates along the viewpoint
//!   graph (DSVP's graph of earlier viewpoints) to the remaining frontier viewpoint with the
//!   best utility per metre of path.
//!
//! Moves always follow the graph's shortest path to the goal, so each waypoint is a neighbour
//! of the robot's node. The goal is kept until reached or out of utility; then the tree is
//! grown anew.

pub mod rrt;

use super::visibility::visible_frontier;
use super::{Choice, Planner, keep_goal, towards};
use crate::belief::CellBox;
use crate::graph::NodeId;
use crate::graph::edge_check::segment_is_passable;
use crate::guidance::local_goal;
use crate::world_model::PlanView;
use fare_sim::{CellIndex, Point2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rrt::{Rrt, SampleBox};
use std::collections::HashMap;

/// Parameters of [`DsvpLike`] (`[planner.dsvp]` in the planner TOML).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DsvpParams {
    /// Side of the local horizon square centred on the robot, metres.
    pub horizon_m: f64,
    /// Samples drawn each time the tree is grown.
    pub rrt_samples: usize,
    /// Longest tree edge, metres.
    pub rrt_step_m: f64,
    /// Seed of the sampler.
    pub seed: u64,
}

impl Default for DsvpParams {
    /// The values of the embedded planner TOMLs.
    fn default() -> Self {
        Self { horizon_m: 24.0, rrt_samples: 200, rrt_step_m: 2.0, seed: 0 }
    }
}

/// The DSVP-like planner.
#[derive(Debug, Clone)]
pub struct DsvpLike {
    params: DsvpParams,
    rng: ChaCha8Rng,
    /// The goal being followed, until reached or out of utility.
    goal: Option<NodeId>,
}

impl DsvpLike {
    /// A planner with these parameters, its sampler seeded with `params.seed`.
    pub fn new(params: DsvpParams) -> Self {
        Self { params, rng: ChaCha8Rng::seed_from_u64(params.seed), goal: None }
    }

    /// Local stage: the goal of the best branch of a fresh tree, if any branch has gain.
    fn local_goal(&mut self, view: &PlanView<'_>) -> Option<NodeId> {
        let spec = *view.belief.spec();
        let robot = view.graph.node(view.robot).pos;
        let half = self.params.horizon_m / 2.0;
        let (w, h) = spec.extent_m();
        let o = spec.origin;
        let bounds = SampleBox {
            min: Point2::new((robot.x - half).max(o.x), (robot.y - half).max(o.y)),
            max: Point2::new((robot.x + half).min(o.x + w), (robot.y + half).min(o.y + h)),
        };
        let tree = Rrt::grow(
            view.belief,
            robot,
            bounds,
            self.params.rrt_samples,
            self.params.rrt_step_m,
            &mut self.rng,
        );
        // Branch gain: distinct frontier points seen from the root up to each vertex, as a
        // bit set inherited from the parent (parents come first).
        let mut index: HashMap<CellIndex, usize> = HashMap::new();
        let own: Vec<Vec<usize>> = tree
            .vertices
            .iter()
            .map(|v| {
                visible_frontier(view.belief, view.frontiers, v.pos, view.utility.range_m())
                    .map(|c| {
                        let next = index.len();
                        *index.entry(c).or_insert(next)
                    })
                    .collect()
            })
            .collect();
        let words = index.len().div_ceil(64);
        let mut bits: Vec<Vec<u64>> = Vec::with_capacity(tree.vertices.len());
        for (v, seen) in tree.vertices.iter().zip(&own) {
            let mut b = v.parent.map_or_else(|| vec![0; words], |p| bits[p].clone());
            for &e in seen {
                b[e / 64] |= 1 << (e % 64);
            }
            bits.push(b);
        }
        let gain = |i: usize| bits[i].iter().map(|w| w.count_ones()).sum::<u32>();
        let step = self.params.rrt_step_m;
        let mut ranked: Vec<(usize, f64)> = (1..tree.vertices.len())
            .filter(|&i| gain(i) > 0)
            .map(|i| (i, gain(i) as f64 / tree.vertices[i].cost_m.max(step)))
            .collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        ranked.into_iter().find_map(|(i, _)| self.viewpoint_near(view, tree.vertices[i].pos))
    }

    /// The reachable graph node with utility nearest `pos`, within one lattice step and in
    /// line of sight, other than the robot's.
    fn viewpoint_near(&self, view: &PlanView<'_>, pos: Point2) -> Option<NodeId> {
        let spec = view.belief.spec();
        let reach_m = view.graph.stride() as f64 * spec.resolution_m * std::f64::consts::SQRT_2;
        let r = (reach_m / spec.resolution_m).ceil() as i64;
        let c = spec.cell_at(pos);
        let around = CellBox { x0: c.x - r, y0: c.y - r, x1: c.x + r, y1: c.y + r };
        view.graph
            .nodes_in(&around)
            .into_iter()
            .filter(|&n| n != view.robot && view.utility.value(n) > 0 && view.paths.reachable(n))
            .map(|n| (n, view.graph.node(n).pos.distance(pos)))
            .filter(|&(n, d)| {
                d <= reach_m && segment_is_passable(view.belief, pos, view.graph.node(n).pos)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map(|(n, _)| n)
    }
}

impl Planner for DsvpLike {
    fn name(&self) -> &'static str {
        "dsvp"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        if let Some(c) = keep_goal(view, self.goal) {
            return Some(c);
        }
        let goal = match self.local_goal(view) {
            Some(g) => g,
            // Global stage: the frontier viewpoint with the best utility per metre of path.
            None => local_goal(view)?,
        };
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

    #[test]
    fn the_waypoint_is_a_graph_neighbour_heading_for_a_frontier_viewpoint() {
        for kind in ["indoor", "forest", "warehouse"] {
            let x = explored_episode(kind, 25);
            let view = plan_view(&x);
            let mut p = DsvpLike::new(DsvpParams::default());
            let c = p.choose(&view).expect("frontier left");
            let nb = &view.graph.node(view.robot).neighbors;
            assert!(nb.iter().any(|(n, _)| *n == c.waypoint), "{kind}: not a neighbour");
            assert!(view.utility.value(c.goal) > 0, "{kind}: goal without utility");
        }
    }

    #[test]
    fn the_same_seed_makes_the_same_choices() {
        let x = explored_episode("forest", 25);
        let view = plan_view(&x);
        let goals = |seed: u64| -> Vec<Option<NodeId>> {
            let mut p = DsvpLike::new(DsvpParams { seed, ..DsvpParams::default() });
            (0..5).map(|_| p.local_goal(&view)).collect()
        };
        assert_eq!(goals(1), goals(1));
        assert!(goals(1).iter().all(Option::is_some));
    }
}
