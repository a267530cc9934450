//! Guidepost choice: which frontier viewpoint the guidance points to, and the path of
//! guideposts leading there — one definition for the `guided` and `greedy` planners, the
//! loop guard, the DSVP-like relocation, the policy's g_i flags and the training teacher.
//!
//! - [`best_frontier`] is the scoring rule: utility to the strategy's exponent per metre of
//!   path, the specks below its minimum utility left for last, those in the reasoner's target
//!   global node weighted up by `1 + target_bonus`;
//! - [`local_goal`] is that rule with [`GuidepostWeights::FRONTIER`] and no target — local
//!   frontier guidance, the greedy choice;
//! - [`guided_goal`] applies the view's [`Steer`](crate::world_model::Steer): the reasoner's
//!   target and weights while its path is followed, local guidance otherwise. The target is
//!   the first stop of the reasoner's tour over the unexplored global nodes — the robot's own
//!   global node while it has frontier left, else the next one the tour finishes — so the
//!   bonus means "finish here, then go there": the robot still takes the best frontier per
//!   metre, but among near equals the one in the area being finished. A small bonus is what
//!   measured shorter on the tuning seeds (0.25; 0.5 and more walked past rich frontier
//!   again, see `fare_reasoner::strategy::weights`); on the held-out seeds it measures
//!   0.3–3.2 % longer, and re-measured on the tuning seeds with today's code 0.8–4.5 %
//!   longer (README, *Ablation*);
//! - [`guideposts`] is the path to that goal, whose first node is the guidepost waypoint w_t*,
//!   for a planner that uses as much of the reasoner's answer as its [`Follow`] says.

use crate::graph::NodeId;
use crate::world_model::{PlanView, Steer};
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
    let key = frontier_key(w, in_target);
    let key = |&(n, u, d): &(NodeId, u32, f64)| key(n, u, d);

    // Nearest first, so the search can stop once no farther viewpoint can win: none scores
    // more than the largest utility at the distance reached (the score falls with distance),
    // and none can lift the best into a higher class once it is at the minimum or no
    // viewpoint reaches it. Exact: a farther tie would need a bound equal to the best score.
    let u_max = view.utility.max_value();
    let can_reach_min = u_max >= w.min_utility;
    let bounded = exponent >= 0.0;
    let ceiling = f64::from(u_max).powf(exponent);
    // The best so far, with its key.
    let mut best: Option<(NodeId, (bool, f64))> = None;
    for f in view.frontier_by_distance() {
        let k = key(&f);
        if let Some((b, (b_min, b_score))) = best {
            if bounded
                && (b_min || !can_reach_min)
                && ceiling / f.2.max(1e-6) * bonus.max(1.0) < b_score
            {
                break;
            }
            if b_min.cmp(&k.0).then(b_score.total_cmp(&k.1)).then(f.0.cmp(&b)).is_ge() {
                continue;
            }
        }
        best = Some((f.0, k));
    }
    best.map(|(n, _)| n)
}

/// What [`best_frontier`] ranks a frontier viewpoint (node, utility, path metres) by under
/// `w`: whether it has `w.min_utility` (a viewpoint at the minimum beats any below it), then
/// `utility^w.utility_exponent / metres`, times `1 + w.target_bonus` when `in_target`.
pub fn frontier_key<'a>(
    w: &GuidepostWeights,
    in_target: impl Fn(NodeId) -> bool + 'a,
) -> impl Fn(NodeId, u32, f64) -> (bool, f64) + 'a {
    let (exponent, bonus) = (f64::from(w.utility_exponent), 1.0 + f64::from(w.target_bonus));
    let min = w.min_utility;
    move |n, u, d| {
        let score =
            f64::from(u).powf(exponent) / d.max(1e-6) * if in_target(n) { bonus } else { 1.0 };
        (u >= min, score)
    }
}

/// The members of the global node the view's reasoner path targets, while one is followed
/// (sorted).
pub fn target_members<'a>(view: &PlanView<'a>) -> Option<&'a [NodeId]> {
    view.steer.target.zip(view.global).and_then(|(t, g)| g.node(t)).map(|n| &n.members[..])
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
    let members = target_members(view);
    best_frontier(view, &view.steer.weights, |n| {
        members.is_some_and(|m| m.binary_search(&n).is_ok())
    })
}

/// How much of the reasoner's answer a planner's guideposts use (the ablation of `bench`'s
/// `rl`, `fare-nopath` and `fare` planners).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Follow {
    /// Local frontier guidance only: neither the strategy's weights nor the path.
    Local,
    /// The strategy's guidepost weights while a path is followed, not the path's target.
    Weights,
    /// The weights and the path's target: [`guided_goal`].
    Path,
}

impl Follow {
    /// `view` as a planner with this much guidance sees it.
    pub fn apply<'a>(self, view: &PlanView<'a>) -> PlanView<'a> {
        match self {
            Follow::Local => view.local(),
            Follow::Weights => PlanView { steer: Steer { target: None, ..view.steer }, ..*view },
            Follow::Path => *view,
        }
    }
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
        let mut path = view.path_to(goal).unwrap_or_default();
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

/// The guideposts for `view`: toward [`guided_goal`] of the view as `follow` sees it (with
/// [`Follow::Local`] the local goal: the reasoner's steering is then ignored).
pub fn guideposts(view: &PlanView<'_>, follow: Follow) -> Guideposts {
    let Some(goal) = guided_goal(&follow.apply(view)) else { return Guideposts::default() };
    Guideposts::towards(view, goal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::ShortestPaths;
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
        assert_eq!(guideposts(&view, Follow::Path).path.last(), Some(&goal));
        assert_eq!(guideposts(&view, Follow::Path).next(), view.first_hop(goal));
    }

    /// `best_frontier` by its definition: the best key over every frontier viewpoint.
    fn exhaustive(
        view: &PlanView<'_>,
        w: &GuidepostWeights,
        in_target: impl Fn(NodeId) -> bool,
    ) -> Option<NodeId> {
        let (e, bonus) = (f64::from(w.utility_exponent), 1.0 + f64::from(w.target_bonus));
        let key = |&(n, u, d): &(NodeId, u32, f64)| {
            let s = f64::from(u).powf(e) / d.max(1e-6) * if in_target(n) { bonus } else { 1.0 };
            (u >= w.min_utility, s)
        };
        view.frontier_nodes()
            .max_by(|a, b| {
                let ((qa, sa), (qb, sb)) = (key(a), key(b));
                qa.cmp(&qb).then(sa.total_cmp(&sb)).then(b.0.cmp(&a.0))
            })
            .map(|f| f.0)
    }

    #[test]
    fn the_nearest_first_search_stops_early_on_the_exhaustive_choice() {
        let mut stopped_early = 0;
        for (kind, steps) in [("indoor", 10), ("forest", 12), ("warehouse", 25), ("indoor", 40)] {
            let x = explored_episode(kind, steps);
            let m = &x.ep.agent.model;
            let base = plan_view(&x);
            let hi = m.utility.max_value();
            let weights = [
                GuidepostWeights::FRONTIER,
                GuidepostWeights { utility_exponent: 2.0, ..GuidepostWeights::FRONTIER },
                GuidepostWeights {
                    utility_exponent: 0.5,
                    min_utility: hi / 2,
                    ..GuidepostWeights::FRONTIER
                },
                GuidepostWeights { min_utility: hi + 1, ..GuidepostWeights::FRONTIER },
                GuidepostWeights {
                    target_bonus: GuidepostWeights::MAX_TARGET_BONUS,
                    ..GuidepostWeights::FRONTIER
                },
            ];
            let far: Vec<NodeId> =
                base.frontier_nodes().map(|f| f.0).filter(|n| n.0 % 3 == 0).collect();
            for w in &weights {
                let in_target = |n: NodeId| far.binary_search(&n).is_ok();
                let fresh = ShortestPaths::compute(&m.graph, m.robot());
                let view = PlanView { paths: &fresh, ..base };
                let got = best_frontier(&view, w, in_target);
                let settled = fresh.settled_count();
                assert_eq!(got, exhaustive(&view, w, in_target), "{kind} {steps}: {w:?}");
                if settled < fresh.reachable_count() {
                    stopped_early += 1;
                }
            }
        }
        assert!(
            stopped_early >= 5,
            "the bound should stop the search early ({stopped_early} of 20)"
        );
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

    #[test]
    fn only_the_path_planners_follow_the_target() {
        let mut x = explored_episode("indoor", 30);
        x.ep.agent.model.refresh_global();
        let view = plan_view(&x);
        let g = view.global.expect("a global graph after a refresh");
        // The target: the global node of the best frontier viewpoint outside the global node
        // of the one the plain rule picks.
        let plain = local_goal(&view).unwrap();
        let home = g.node_of(plain).map(|n| n.id);
        let target = view
            .frontier_nodes()
            .filter_map(|(n, u, d)| Some((g.node_of(n)?.id, score(u, d, 1.0))))
            .filter(|(t, _)| Some(*t) != home && !g.node(*t).unwrap().explored)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("the fixture needs a second unexplored global node with frontier")
            .0;
        let w = GuidepostWeights {
            target_bonus: GuidepostWeights::MAX_TARGET_BONUS,
            ..GuidepostWeights::FRONTIER
        };
        let steered = PlanView { steer: Steer { target: Some(target), weights: w }, ..view };
        let members = &g.node(target).unwrap().members;
        // With the path (guided, fare, fare-nostrategy): a frontier viewpoint of the target,
        // the best there by the rule, as the bonus is large.
        let goal = guided_goal(&steered).unwrap();
        assert!(members.binary_search(&goal).is_ok(), "{goal:?} outside the target");
        let in_target = |n: NodeId| members.binary_search(&n).is_ok();
        assert_eq!(Some(goal), best_frontier(&view, &w, in_target));
        // Without it (fare-nopath, rl): the target is ignored, the plain rule's choice.
        assert_eq!(guided_goal(&Follow::Weights.apply(&steered)), Some(plain));
        assert_eq!(guideposts(&steered, Follow::Local).path.last(), Some(&plain));
        assert_eq!(guideposts(&steered, Follow::Path).path.last(), Some(&goal));
        assert_eq!(Follow::Weights.apply(&steered).steer.weights, w, "the weights stay");
    }
}
