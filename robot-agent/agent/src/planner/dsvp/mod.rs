//! A DSVP-like dual-stage planner in 2D (after Zhu et al. 2021, "DSVP: Dual-Stage Viewpoint
//! Planner for Rapid Exploration by Dynamic Expansion"), on our viewpoint graph.
//!
//! - **Local stage**: a rapidly-exploring random tree ([`rrt`]) over known free space inside
//!   a square horizon of `horizon_m` (`rrt_samples` new samples per plan, edges of at most
//!   `rrt_step_m`, a seeded generator, so the same seed gives the same run). With
//!   `keep_tree` the previous tree is kept and pruned (DSVP's `plannerInit`/`pruneTree`): its
//!   vertices still inside the horizon and still joined to the new root by passable edges are
//!   re-inserted before new samples are drawn. A share `frontier_bias` of the samples falls
//!   near one of the three frontier points best aligned with the last exploration direction
//!   (DSVP's 25 % towards its local frontiers). Each vertex stands for the nearest reachable
//!   viewpoint with utility (within one lattice step and in line of sight); a viewpoint's gain
//!   is the number of distinct down-sampled frontier points seen from the graph path the
//!   robot would drive there (`path_gain`; or, as before, from the tree branch), per metre of
//!   that path, divided by `ln(e + direction_coeff · DTW)`, DTW being the dynamic-time-warping
//!   distance between that path and a straight line along the last exploration direction
//!   (DSVP's direction term, which divides by `ln(0.2 · DTW)` and so turns negative for small
//!   DTW; the `e +` keeps it ≥ 1). The best viewpoint is the goal.
//! - **Global stage**: when no vertex has gain, the robot relocates. `relocation = "dsvp"`:
//!   DSVP's rule — back through the places the robot has stood, most recent first, to the
//!   first that has a frontier viewpoint within reach (the utility range plus a third,
//!   DSVP's sensor range plus gain range at its proportions), and on to the nearest such
//!   viewpoint. `"greedy"`: the frontier viewpoint with the best utility per metre of path
//!   (a stronger rule than DSVP's, kept as a named variant).
//!
//! Moves always follow the graph's shortest path to the goal, so each waypoint is a neighbour
//! of the robot's node. As in DSVP the goal is kept until reached or out of utility.

pub mod rrt;

use super::visibility::visible_frontier;
use super::{Choice, Planner, keep_goal, towards};
use crate::belief::CellBox;
use crate::graph::NodeId;
use crate::graph::edge_check::segment_is_passable;
use crate::guidance::local_goal;
use crate::world_model::PlanView;
use fare_sim::{CellIndex, Point2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rrt::{Rrt, SampleBox};
use std::collections::{HashMap, HashSet};

/// How the DSVP-like planner relocates when the local tree has no gain left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Relocation {
    /// DSVP's rule: the most recent place stood on that has frontier within reach.
    Dsvp,
    /// The frontier viewpoint with the best utility per metre of path.
    Greedy,
}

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
    /// Keep the previous tree, pruned to what is still valid, between plans.
    pub keep_tree: bool,
    /// Share of samples drawn near the frontier ahead (DSVP: 0.25).
    pub frontier_bias: f64,
    /// Count a goal's gain on the graph path the robot drives (`true`) or on the tree branch.
    pub path_gain: bool,
    /// Weight of the direction-keeping term (0: none; DSVP: 0.2).
    pub direction_coeff: f64,
    /// The global stage's rule.
    pub relocation: Relocation,
}

impl Default for DsvpParams {
    /// The values of the embedded planner TOMLs.
    fn default() -> Self {
        Self {
            horizon_m: 24.0,
            rrt_samples: 200,
            rrt_step_m: 2.0,
            seed: 0,
            keep_tree: true,
            frontier_bias: 0.25,
            path_gain: true,
            direction_coeff: 0.2,
            relocation: Relocation::Dsvp,
        }
    }
}

/// Reach of DSVP's relocation test, as a multiple of the utility range: DSVP looks for
/// frontier within its sensor range plus its gain range (15 + 5 m), and our utility range is
/// 0.8 of the sensor range, so range + range/3 ≈ 1.67 × the utility range.
const RELOCATION_REACH: f64 = 5.0 / 3.0;

/// The DSVP-like planner.
#[derive(Debug, Clone)]
pub struct DsvpLike {
    params: DsvpParams,
    rng: ChaCha8Rng,
    /// The goal being followed, until reached or out of utility.
    goal: Option<NodeId>,
    /// The tree of the last plan (kept for the next when `keep_tree`).
    tree: Rrt,
    /// Unit vector of the last exploration direction (robot to goal at the last plan).
    direction: Option<Point2>,
    /// The nodes the robot has stood on, in order (DSVP's global graph of past vertices).
    history: Vec<NodeId>,
}

impl DsvpLike {
    /// A planner with these parameters, its sampler seeded with `params.seed`.
    pub fn new(params: DsvpParams) -> Self {
        Self {
            params,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            goal: None,
            tree: Rrt::default(),
            direction: None,
            history: Vec::new(),
        }
    }

    /// The horizon square around the robot, clipped to the map.
    fn horizon(&self, view: &PlanView<'_>) -> SampleBox {
        let spec = view.belief.spec();
        let robot = view.graph.node(view.robot).pos;
        let half = self.params.horizon_m / 2.0;
        let (w, h) = spec.extent_m();
        let o = spec.origin;
        SampleBox {
            min: Point2::new((robot.x - half).max(o.x), (robot.y - half).max(o.y)),
            max: Point2::new((robot.x + half).min(o.x + w), (robot.y + half).min(o.y + h)),
        }
    }

    /// The tree for this plan: the previous one replanted at the robot (with `keep_tree`) or
    /// a bare root, grown by `rrt_samples` samples.
    fn grow_tree(&mut self, view: &PlanView<'_>) -> Rrt {
        let robot = view.graph.node(view.robot).pos;
        let bounds = self.horizon(view);
        let step = self.params.rrt_step_m;
        let mut tree = if self.params.keep_tree {
            Rrt::replant(view.belief, robot, &self.tree, |p| bounds.contains(p), 2.0 * step)
        } else {
            Rrt::new(robot)
        };
        if !bounds.is_valid() {
            return tree;
        }
        let targets = self.frontier_targets(view, &bounds);
        let spread = view.utility.range_m() / 2.0;
        for _ in 0..self.params.rrt_samples {
            let biased = !targets.is_empty() && self.rng.random_bool(self.params.frontier_bias);
            let q = if biased {
                let t = targets[self.rng.random_range(0..targets.len())];
                let a = self.rng.random_range(0.0..std::f64::consts::TAU);
                let r = spread * self.rng.random_range(0.0f64..1.0).sqrt();
                Point2::new(t.x + r * a.cos(), t.y + r * a.sin())
            } else {
                bounds.sample(&mut self.rng)
            };
            tree.extend(view.belief, q, step);
        }
        tree
    }

    /// Up to three frontier points in the horizon best aligned with the last exploration
    /// direction (the nearest three before there is one).
    fn frontier_targets(&self, view: &PlanView<'_>, bounds: &SampleBox) -> Vec<Point2> {
        if self.params.frontier_bias <= 0.0 {
            return Vec::new();
        }
        let spec = *view.belief.spec();
        let robot = view.graph.node(view.robot).pos;
        let radius = (self.params.horizon_m / spec.resolution_m).ceil() as i64;
        let mut pts: Vec<(f64, Point2)> = view
            .frontiers
            .points_near(spec.cell_at(robot), radius)
            .map(|c| spec.center(c))
            .filter(|&p| bounds.contains(p))
            .map(|p| {
                let d = p.distance(robot).max(1e-9);
                let key = match self.direction {
                    // Larger cosine first.
                    Some(u) => -((p.x - robot.x) * u.x + (p.y - robot.y) * u.y) / d,
                    None => d,
                };
                (key, p)
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.into_iter().take(3).map(|p| p.1).collect()
    }

    /// Local stage: the best goal the tree offers, if any has gain.
    fn local_goal(&mut self, view: &PlanView<'_>) -> Option<NodeId> {
        let tree = self.grow_tree(view);
        let robot = view.graph.node(view.robot).pos;
        let step = self.params.rrt_step_m;
        let range = view.utility.range_m();
        let mut index: HashMap<CellIndex, usize> = HashMap::new();
        let mut seen_from = |pos: Point2| -> Vec<usize> {
            visible_frontier(view.belief, view.frontiers, pos, range)
                .map(|c| {
                    let next = index.len();
                    *index.entry(c).or_insert(next)
                })
                .collect()
        };
        let mut best: Option<(f64, usize, NodeId)> = None;
        let mut consider = |score: f64, i: usize, n: NodeId| {
            if score > 0.0 && best.is_none_or(|b| score > b.0) {
                best = Some((score, i, n));
            }
        };
        if self.params.path_gain {
            // What the robot sees on the way: the nodes of the path it would drive.
            let mut node_sets: HashMap<NodeId, Vec<usize>> = HashMap::new();
            let mut tried: HashSet<NodeId> = HashSet::new();
            for (i, v) in tree.vertices.iter().enumerate().skip(1) {
                let Some(goal) = self.viewpoint_near(view, v.pos) else { continue };
                let (Some(path), Some(d)) = (view.path_to(goal), view.distance(goal)) else {
                    continue;
                };
                if !tried.insert(goal) {
                    continue;
                }
                let mut seen: HashSet<usize> = HashSet::new();
                for &n in path.iter().filter(|&&n| n != view.robot) {
                    let set =
                        node_sets.entry(n).or_insert_with(|| seen_from(view.graph.node(n).pos));
                    seen.extend(set.iter().copied());
                }
                let pts: Vec<Point2> = path.iter().map(|&n| view.graph.node(n).pos).collect();
                let score = seen.len() as f64 / d.max(step) / self.direction_term(robot, &pts);
                consider(score, i, goal);
            }
        } else {
            // Distinct frontier points seen from the root up to each vertex, as a bit set
            // inherited from the parent (parents come first).
            let own: Vec<Vec<usize>> = tree.vertices.iter().map(|v| seen_from(v.pos)).collect();
            let words = index.len().div_ceil(64);
            let mut bits: Vec<Vec<u64>> = Vec::with_capacity(tree.vertices.len());
            for (v, seen) in tree.vertices.iter().zip(&own) {
                let mut b = v.parent.map_or_else(|| vec![0; words], |p| bits[p].clone());
                for &e in seen {
                    b[e / 64] |= 1 << (e % 64);
                }
                bits.push(b);
            }
            let mut ranked: Vec<(usize, f64)> = (1..tree.vertices.len())
                .map(|i| {
                    let gain = bits[i].iter().map(|w| w.count_ones()).sum::<u32>();
                    let branch = tree.branch(i);
                    let score = f64::from(gain)
                        / tree.vertices[i].cost_m.max(step)
                        / self.direction_term(robot, &branch);
                    (i, score)
                })
                .filter(|&(_, s)| s > 0.0)
                .collect();
            ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            if let Some((i, g, s)) = ranked.into_iter().find_map(|(i, s)| {
                self.viewpoint_near(view, tree.vertices[i].pos).map(|g| (i, g, s))
            }) {
                consider(s, i, g);
            }
        }
        self.tree = tree;
        best.map(|b| b.2)
    }

    /// DSVP's direction term for a path (points after the robot, in order): `ln(e + k · DTW)`
    /// against the straight line along the last exploration direction; 1 without one.
    fn direction_term(&self, robot: Point2, path: &[Point2]) -> f64 {
        match self.direction {
            Some(u) if self.params.direction_coeff > 0.0 && !path.is_empty() => {
                let mut s = 0.0;
                let mut prev = robot;
                let line: Vec<Point2> = path
                    .iter()
                    .map(|&p| {
                        s += prev.distance(p);
                        prev = p;
                        Point2::new(robot.x + u.x * s, robot.y + u.y * s)
                    })
                    .collect();
                (std::f64::consts::E + self.params.direction_coeff * dtw(path, &line)).ln()
            }
            _ => 1.0,
        }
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
            .filter(|&n| n != view.robot && view.utility.value(n) > 0 && view.reachable(n))
            .map(|n| (n, view.graph.node(n).pos.distance(pos)))
            .filter(|&(n, d)| {
                d <= reach_m && segment_is_passable(view.belief, pos, view.graph.node(n).pos)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map(|(n, _)| n)
    }

    /// Global stage by DSVP's rule: from the most recent place stood on backwards, the first
    /// with a frontier viewpoint within `reach` metres, and the nearest such viewpoint to it.
    fn recent_frontier(&self, view: &PlanView<'_>, reach: f64) -> Option<NodeId> {
        let frontier: Vec<(NodeId, Point2)> =
            view.frontier_nodes().map(|(n, _, _)| (n, view.graph.node(n).pos)).collect();
        let mut checked: HashSet<NodeId> = HashSet::new();
        self.history.iter().rev().filter(|&&h| checked.insert(h)).find_map(|&h| {
            let at = view.graph.node(h).pos;
            frontier
                .iter()
                .map(|&(n, p)| (n, p.distance(at)))
                .filter(|&(_, d)| d <= reach)
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .map(|(n, _)| n)
        })
    }
}

/// Dynamic-time-warping distance between two point sequences (sum of matched distances).
fn dtw(a: &[Point2], b: &[Point2]) -> f64 {
    let m = b.len();
    let mut prev = vec![f64::INFINITY; m + 1];
    prev[0] = 0.0;
    for &p in a {
        let mut cur = vec![f64::INFINITY; m + 1];
        for (j, &q) in b.iter().enumerate() {
            cur[j + 1] = p.distance(q) + prev[j].min(prev[j + 1]).min(cur[j]);
        }
        prev = cur;
    }
    prev[m]
}

impl Planner for DsvpLike {
    fn name(&self) -> &'static str {
        "dsvp"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        if self.history.last() != Some(&view.robot) {
            self.history.push(view.robot);
        }
        if let Some(c) = keep_goal(view, self.goal) {
            return Some(c);
        }
        let goal = match self.local_goal(view) {
            Some(g) => g,
            None => match self.params.relocation {
                Relocation::Dsvp => {
                    let reach = RELOCATION_REACH * view.utility.range_m();
                    self.recent_frontier(view, reach).or_else(|| local_goal(view))?
                }
                Relocation::Greedy => local_goal(view)?,
            },
        };
        let (robot, g) = (view.graph.node(view.robot).pos, view.graph.node(goal).pos);
        let d = robot.distance(g);
        if d > 1e-9 {
            self.direction = Some(Point2::new((g.x - robot.x) / d, (g.y - robot.y) / d));
        }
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
            let mut p = DsvpLike::new(faithful());
            let c = p.choose(&view).expect("frontier left");
            let nb = &view.graph.node(view.robot).neighbors;
            assert!(nb.iter().any(|(n, _)| *n == c.waypoint), "{kind}: not a neighbour");
            assert!(view.utility.value(c.goal) > 0, "{kind}: goal without utility");
        }
    }

    fn faithful() -> DsvpParams {
        DsvpParams {
            keep_tree: true,
            frontier_bias: 0.25,
            path_gain: true,
            direction_coeff: 0.2,
            relocation: Relocation::Dsvp,
            ..DsvpParams::default()
        }
    }

    #[test]
    fn the_kept_tree_survives_between_plans() {
        let x = explored_episode("indoor", 25);
        let view = plan_view(&x);
        let mut p = DsvpLike::new(faithful());
        assert!(p.local_goal(&view).is_some());
        let first = p.tree.clone();
        assert!(first.vertices.len() > 20);
        p.local_goal(&view);
        // Same belief, same root: every earlier vertex is still there, plus new samples.
        for v in &first.vertices {
            assert!(p.tree.vertices.iter().any(|w| w.pos == v.pos), "lost {:?}", v.pos);
        }
        assert!(p.tree.vertices.len() > first.vertices.len());
        // A fresh tree each time keeps nothing of the last one beyond its root.
        let mut q = DsvpLike::new(DsvpParams { keep_tree: false, ..faithful() });
        q.local_goal(&view);
        let before = q.tree.clone();
        q.local_goal(&view);
        let kept = before.vertices[1..]
            .iter()
            .filter(|v| q.tree.vertices.iter().any(|w| w.pos == v.pos))
            .count();
        assert_eq!(kept, 0);
    }

    #[test]
    fn relocation_returns_to_the_most_recent_place_that_sees_frontier() {
        let x = explored_episode("indoor", 40);
        let view = plan_view(&x);
        let p = DsvpLike::new(faithful());
        let frontier: Vec<NodeId> = view.frontier_nodes().map(|f| f.0).collect();
        let pos = |n: NodeId| view.graph.node(n).pos;
        // Two frontier viewpoints, and a place stood on that is no frontier viewpoint (the
        // nearest is a lattice step away, beyond a reach of 0.5 m).
        let (a, b) = (frontier[0], frontier[frontier.len() - 1]);
        assert_ne!(a, b);
        let blind = view.robot;
        assert!(frontier.iter().all(|&f| pos(f).distance(pos(blind)) > 0.5));
        let with = |history: Vec<NodeId>| DsvpLike { history, ..p.clone() };
        assert_eq!(with(vec![a, b, blind]).recent_frontier(&view, 0.5), Some(b));
        assert_eq!(with(vec![b, a, blind, blind]).recent_frontier(&view, 0.5), Some(a));
        assert_eq!(with(vec![blind]).recent_frontier(&view, 0.5), None);
        // With DSVP's reach the place itself sees frontier: the nearest viewpoint is taken.
        let reach = RELOCATION_REACH * view.utility.range_m();
        let nearest = frontier
            .iter()
            .map(|&f| (f, pos(f).distance(pos(blind))))
            .filter(|&(_, d)| d <= reach)
            .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
            .map(|f| f.0);
        assert!(nearest.is_some());
        assert_eq!(with(vec![a, blind]).recent_frontier(&view, reach), nearest);
    }

    #[test]
    fn the_direction_term_favours_paths_straight_ahead() {
        let mut p = DsvpLike::new(faithful());
        let o = Point2::new(0.0, 0.0);
        let ahead: Vec<Point2> = (1..6).map(|i| Point2::new(f64::from(i), 0.0)).collect();
        let back: Vec<Point2> = (1..6).map(|i| Point2::new(-f64::from(i), 0.0)).collect();
        assert_eq!(p.direction_term(o, &ahead), 1.0, "no direction yet");
        p.direction = Some(Point2::new(1.0, 0.0));
        assert!((p.direction_term(o, &ahead) - 1.0).abs() < 1e-9);
        assert!(p.direction_term(o, &back) > 1.5);
        assert!((dtw(&ahead, &ahead)).abs() < 1e-12);
        assert!((dtw(&ahead, &back) - 30.0).abs() < 1e-9);
    }

    #[test]
    fn the_same_seed_makes_the_same_choices() {
        let x = explored_episode("forest", 25);
        let view = plan_view(&x);
        let goals = |seed: u64| -> Vec<Option<NodeId>> {
            let mut p = DsvpLike::new(DsvpParams { seed, ..faithful() });
            (0..5).map(|_| p.local_goal(&view)).collect()
        };
        assert_eq!(goals(1), goals(1));
        assert!(goals(1).iter().all(Option::is_some));
    }
}
