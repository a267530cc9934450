//! Guidepost choice: which frontier viewpoint the guidance points to, and the path of
//! guideposts leading there — one definition for the `guided` and `greedy` planners, the
//! loop guard, the DSVP-like relocation, the policy's g_i flags and the training teacher.
//!
//! - [`best_frontier`] is the scoring rule: utility to the strategy's exponent per metre of
//!   path, the specks below its minimum utility left for last, those in the reasoner's target
//!   global node weighted up;
//! - [`local_goal`] is that rule with [`GuidepostWeights::FRONTIER`] and no target — local
//!   frontier guidance, the greedy choice;
//! - [`guided_goal`] applies the view's [`Steer`](crate::world_model::Steer): the reasoner's
//!   target and weights while its path is followed, local guidance otherwise;
//! - [`guideposts`] is the path to that goal, whose first node is the guidepost waypoint w_t*.

use crate::graph::NodeId;
use crate::world_model::PlanView;
use fare_protocol::GuidepostWeights;

/// The frontier viewpoint with the best `utility^w.utility_exponent / path metres`, the
/// score of those `in_target` multiplied by `1 + w.target_bonus`, among the viewpoints with
/// at least `w.min_utility` (all of them when none has that much); lowest id on a tie.
/// `None` when no frontier viewpoint is reachable.
pub fn best_frontier(
    view: &PlanView<'_>,
    w: &GuidepostWeights,
    in_target: impl Fn(NodeId) -> bool,
) -> Option<NodeId> {
    let (exponent, bonus) = (f64::from(w.utility_exponent), 1.0 + f64::from(w.target_bonus));
    let score = |n: NodeId, u: u32, d: f64| {
        f64::from(u).powf(exponent) / d.max(1e-6) * if in_target(n) { bonus } else { 1.0 }
    };
    // One pass: a viewpoint at the minimum beats any below it, then the better score wins.
    let key = |&(n, u, d): &(NodeId, u32, f64)| (u >= w.min_utility, score(n, u, d));
    view.frontier_nodes()
        .max_by(|a, b| {
            let ((qa, sa), (qb, sb)) = (key(a), key(b));
            qa.cmp(&qb).then(sa.total_cmp(&sb)).then(b.0.cmp(&a.0))
        })
        .map(|(n, _, _)| n)
}

/// Local frontier guidance: the frontier viewpoint with the best utility per metre of path
/// (the greedy planner's goal).
pub fn local_goal(view: &PlanView<'_>) -> Option<NodeId> {
    best_frontier(view, &GuidepostWeights::FRONTIER, |_| false)
}

/// The goal the guidance points to: [`best_frontier`] with the view's steering weights, those
/// inside the reasoner's target global node (while one is followed) weighted up; the greedy
/// goal without a path (the weights are then the frontier rule).
pub fn guided_goal(view: &PlanView<'_>) -> Option<NodeId> {
    let members =
        view.steer.target.zip(view.global).and_then(|(t, g)| g.node(t)).map(|n| &n.members);
    best_frontier(view, &view.steer.weights, |n| {
        members.is_some_and(|m| m.binary_search(&n).is_ok())
    })
}

/// The guiding path of one decision.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Guideposts {
    /// Viewpoints after the robot's node up to the goal, in order.
    pub path: Vec<NodeId>,
}

impl Guideposts {
    /// The shortest path from the robot to `goal`.
    pub fn towards(view: &PlanView<'_>, goal: NodeId) -> Self {
        let mut path = view.paths.path_to(goal).unwrap_or_default();
        if path.first() == Some(&view.robot) {
            path.remove(0);
        }
        Self { path }
    }

    /// The guidepost waypoint w_t*: the next viewpoint on the path.
    pub fn next(&self) -> Option<NodeId> {
        self.path.first().copied()
    }
}

/// The guideposts for `view`: toward [`guided_goal`] when `follow_reasoner`, toward the
/// local goal otherwise (the reasoner's steering is then ignored).
pub fn guideposts(view: &PlanView<'_>, follow_reasoner: bool) -> Guideposts {
    let v = if follow_reasoner { *view } else { view.local() };
    let Some(goal) = guided_goal(&v) else { return Guideposts::default() };
    Guideposts::towards(view, goal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{explored_episode, plan_view};

    fn score(u: u32, d: f64, exponent: f64) -> f64 {
        f64::from(u).powf(exponent) / d.max(1e-6)
    }

    #[test]
    fn the_frontier_rule_is_the_best_utility_per_metre() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let goal = local_goal(&view).unwrap();
        let (_, u, d) = view.frontier_nodes().find(|n| n.0 == goal).unwrap();
        assert!(view.frontier_nodes().all(|(_, v, e)| score(v, e, 1.0) <= score(u, d, 1.0)));
        assert_eq!(guided_goal(&view), Some(goal), "no path: the local goal");
        assert_eq!(guideposts(&view, true).path.last(), Some(&goal));
        assert_eq!(guideposts(&view, true).next(), view.paths.first_hop(goal));
    }

    #[test]
    fn specks_wait_while_anything_bigger_is_left() {
        let x = explored_episode("forest", 12);
        let view = plan_view(&x);
        let utilities: Vec<u32> = view.frontier_nodes().map(|n| n.1).collect();
        let (lo, hi) = (*utilities.iter().min().unwrap(), *utilities.iter().max().unwrap());
        assert!(lo < hi, "the fixture needs frontier viewpoints of different utility");
        // A minimum above every utility but the largest leaves only the largest ones.
        let w = GuidepostWeights { min_utility: hi, ..GuidepostWeights::FRONTIER };
        let goal = best_frontier(&view, &w, |_| false).unwrap();
        assert_eq!(x.ep.agent.model.utility.value(goal), hi);
        // A minimum nobody reaches waits for nothing: the frontier rule's choice.
        let w = GuidepostWeights { min_utility: hi + 1, ..GuidepostWeights::FRONTIER };
        assert_eq!(best_frontier(&view, &w, |_| false), local_goal(&view));
    }

    #[test]
    fn the_exponent_and_the_target_bonus_reweigh_the_choice() {
        let x = explored_episode("forest", 12);
        let view = plan_view(&x);
        let w = GuidepostWeights { utility_exponent: 2.0, ..GuidepostWeights::FRONTIER };
        let goal = best_frontier(&view, &w, |_| false).unwrap();
        let (_, u, d) = view.frontier_nodes().find(|n| n.0 == goal).unwrap();
        assert!(view.frontier_nodes().all(|(_, v, e)| score(v, e, 2.0) <= score(u, d, 2.0)));
        // A large enough bonus makes any frontier viewpoint win.
        let frontier: Vec<NodeId> = view.frontier_nodes().map(|n| n.0).collect();
        let pick = *frontier.last().unwrap();
        let w = GuidepostWeights { target_bonus: GuidepostWeights::MAX_TARGET_BONUS, ..w };
        let best_plain = local_goal(&view).unwrap();
        let with_bonus = best_frontier(&view, &GuidepostWeights::FRONTIER, |n| n == pick);
        // Without exponent the bonus is 1 + 0 = no change.
        assert_eq!(with_bonus, Some(best_plain));
        let boosted = best_frontier(&view, &w, |n| n == pick).unwrap();
        let (_, pu, pd) = view.frontier_nodes().find(|n| n.0 == pick).unwrap();
        let others_best = view
            .frontier_nodes()
            .filter(|n| n.0 != pick)
            .map(|(_, v, e)| score(v, e, 2.0))
            .fold(0.0, f64::max);
        assert_eq!(boosted == pick, score(pu, pd, 2.0) * 11.0 >= others_best);
    }
}
