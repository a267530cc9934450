//! The learned goal choice: which frontier viewpoint to head for, as a residual on greedy's
//! score trained on the oracle's cost-to-go (the lab's `robot-agent train-goal`).
//!
//! A decision weighs a few [`candidates`]: the guidance's best [`BEST_BY_SCORE`] (greedy's
//! utility per metre under local guidance, the strategy's weights and the path's target
//! otherwise), the [`NEAREST`] nearest frontier viewpoints and the last goal. Each gets
//! [`FEATURES`] numbers read from the belief: the guidance's log-score, path length, utility,
//! the frontier around it, how far it lies out from the frontier's centre, whether it is
//! ahead, how much of a detour its path is, whether it is the last goal. [`GoalWeights`]
//! scores them linearly; with [`GoalWeights::GREEDY`] (1 on the log-score, 0 elsewhere) the
//! choice is the guidance's (greedy's, under local guidance).
//!
//! Why a goal and not a neighbour: the cost-to-go of two neighbouring moves differs by a
//! metre or two, far less than the noise of a heuristic cover-and-tour; two goals differ by
//! tens of metres of route, which the labels can tell apart.

use super::guideposts::{frontier_key, target_members};
use crate::graph::NodeId;
use crate::world_model::PlanView;
use fare_sim::Point2;
use serde::{Deserialize, Serialize};

/// Candidates by greedy's score (utility per metre) a decision weighs…
pub const BEST_BY_SCORE: usize = 6;
/// …and the nearest frontier viewpoints it adds.
pub const NEAREST: usize = 3;
/// Numbers per candidate.
pub const FEATURES: usize = 9;
/// Radius of "the frontier around a candidate", metres.
pub const AROUND_M: f64 = 6.0;

/// A frontier viewpoint a decision weighs.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The viewpoint.
    pub node: NodeId,
    /// Its path length from the robot, metres.
    pub distance_m: f64,
    /// What a linear scorer reads (see [`candidates`]).
    pub features: [f32; FEATURES],
}

/// Linear weights on the candidates' features.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GoalWeights(pub [f32; FEATURES]);

impl GoalWeights {
    /// Greedy's choice among the candidates: its log-score only.
    pub const GREEDY: Self = Self([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);

    /// The score of one candidate.
    pub fn score(&self, c: &Candidate) -> f64 {
        self.0.iter().zip(&c.features).map(|(w, x)| f64::from(w * x)).sum()
    }

    /// The best candidate by [`score`](Self::score); the nearer (then lower id) on a tie.
    pub fn choose(&self, cands: &[Candidate]) -> Option<NodeId> {
        cands
            .iter()
            .max_by(|a, b| {
                self.score(a)
                    .total_cmp(&self.score(b))
                    .then(b.distance_m.total_cmp(&a.distance_m))
                    .then(b.node.cmp(&a.node))
            })
            .map(|c| c.node)
    }

    /// Whether every weight is finite (a model file's check).
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|w| w.is_finite())
    }
}

/// What a goal choice remembers from one decision to the next: where the robot stood and the
/// goal it chose (for the "ahead" and "last goal" features).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GoalMemory {
    previous: Option<Point2>,
    goal: Option<NodeId>,
}

impl GoalMemory {
    /// The last goal while the robot has not reached it.
    pub fn kept(&self, view: &PlanView<'_>) -> Option<NodeId> {
        self.goal.filter(|&g| g != view.robot)
    }

    /// This decision's [`candidates`], with what the last one left.
    pub fn candidates(&self, view: &PlanView<'_>) -> Vec<Candidate> {
        candidates(view, self.previous, self.kept(view))
    }

    /// Remembers where the robot stands in `view` and, when one was chosen, its goal.
    pub fn record(&mut self, view: &PlanView<'_>, goal: Option<NodeId>) {
        self.previous = Some(view.graph.node(view.robot).pos);
        if goal.is_some() {
            self.goal = goal;
        }
    }
}

/// The candidates of a decision with their features; `previous` is where the robot stood one
/// decision ago (for "ahead"), `None` at the first; `kept` the goal of the last decision,
/// added when it is still a reachable frontier viewpoint (and flagged). Empty when no
/// frontier viewpoint is reachable.
pub fn candidates(
    view: &PlanView<'_>,
    previous: Option<Point2>,
    kept: Option<NodeId>,
) -> Vec<Candidate> {
    let reachable: Vec<(NodeId, u32, f64)> = view.frontier_by_distance().collect();
    if reachable.is_empty() {
        return Vec::new();
    }
    // The guidance's own ranking (greedy's utility per metre under local guidance).
    let members = target_members(view);
    let key =
        frontier_key(&view.steer.weights, |n| members.is_some_and(|m| m.binary_search(&n).is_ok()));
    let keys: Vec<(bool, f64)> = reachable.iter().map(|&(n, u, d)| key(n, u, d)).collect();
    let mut by_score: Vec<usize> = (0..reachable.len()).collect();
    by_score.sort_by(|&a, &b| {
        keys[b].0.cmp(&keys[a].0).then(keys[b].1.total_cmp(&keys[a].1)).then(a.cmp(&b))
    });
    let mut picked: Vec<usize> = Vec::new();
    for k in by_score.into_iter().take(BEST_BY_SCORE).chain(0..NEAREST.min(reachable.len())) {
        if !picked.contains(&k) {
            picked.push(k);
        }
    }
    if let Some(k) = kept.and_then(|g| reachable.iter().position(|f| f.0 == g))
        && !picked.contains(&k)
    {
        picked.push(k);
    }
    // Every frontier viewpoint of the map (reachable or not) with its utility: the frontier
    // the features describe.
    let frontier: Vec<(Point2, f64)> = view
        .graph
        .nodes()
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            let u = view.utility.value(NodeId(i as u32));
            (u > 0).then_some((n.pos, f64::from(u)))
        })
        .collect();
    let total: f64 = frontier.iter().map(|f| f.1).sum::<f64>().max(1.0);
    let centre = frontier
        .iter()
        .fold(Point2::new(0.0, 0.0), |c, (p, u)| Point2::new(c.x + p.x * u, c.y + p.y * u));
    let centre = Point2::new(centre.x / total, centre.y / total);
    let robot = view.graph.node(view.robot).pos;
    let heading =
        previous.map(|p| (robot.x - p.x, robot.y - p.y)).filter(|h| h.0.hypot(h.1) > 1e-6);
    picked
        .into_iter()
        .map(|k| {
            let (node, u, d) = reachable[k];
            let pos = view.graph.node(node).pos;
            let around: f64 =
                frontier.iter().filter(|(p, _)| p.distance(pos) <= AROUND_M).map(|f| f.1).sum();
            let (dx, dy) = (pos.x - robot.x, pos.y - robot.y);
            let ahead = heading.map_or(0.0, |(hx, hy)| {
                let n = dx.hypot(dy) * hx.hypot(hy);
                if n > 1e-9 { (dx * hx + dy * hy) / n } else { 0.0 }
            });
            let u = f64::from(u);
            let features = [
                (keys[k].1 * d / d.max(0.5)).max(1e-9).ln() as f32,
                (d / 10.0) as f32,
                u.ln() as f32,
                (around / 100.0) as f32,
                ((pos.distance(centre) - robot.distance(centre)) / 10.0) as f32,
                ahead as f32,
                (d / robot.distance(pos).max(0.5) - 1.0) as f32,
                (around / total) as f32,
                f32::from(u8::from(Some(node) == kept)),
            ];
            Candidate { node, distance_m: d, features }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::local_goal;
    use crate::testutil::{explored_episode, plan_view};

    #[test]
    fn greedy_weights_choose_greedy_s_goal() {
        for (world, steps) in [("indoor", 10), ("forest", 25), ("warehouse", 40)] {
            let x = explored_episode(world, steps);
            let view = plan_view(&x);
            let cands = candidates(&view, None, None);
            assert!(cands.len() >= 2 && cands.len() <= BEST_BY_SCORE + NEAREST, "{world}");
            assert!(cands.iter().all(|c| c.features.iter().all(|f| f.is_finite())));
            assert_eq!(GoalWeights::GREEDY.choose(&cands), local_goal(&view), "{world}");
        }
    }

    #[test]
    fn other_weights_can_choose_another_goal() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let cands = candidates(&view, None, None);
        let nearest = GoalWeights([0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).choose(&cands);
        let first = view.frontier_by_distance().next().map(|f| f.0);
        assert_eq!(nearest, first);
    }
}
