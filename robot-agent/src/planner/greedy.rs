//! Utility-greedy exploration: head for the node with the most utility per metre of path.
//!
//! [`best_frontier`] is the scoring rule itself, with the [`GuidepostWeights`] a reasoner's
//! strategy may set; the greedy planner is that rule with [`GuidepostWeights::FRONTIER`].

use super::{Choice, PlanView, Planner, towards};
use crate::graph::NodeId;
use fare_protocol::GuidepostWeights;

/// Goes to the node maximising utility / path length.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreedyUtility;

impl Planner for GreedyUtility {
    fn name(&self) -> &'static str {
        "greedy"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        towards(view, best_frontier(view, &GuidepostWeights::FRONTIER, |_| false)?)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::testutil::{explored_episode, plan_view};

    fn score(u: u32, d: f64, exponent: f64) -> f64 {
        f64::from(u).powf(exponent) / d.max(1e-6)
    }

    #[test]
    fn the_frontier_rule_is_the_greedy_choice() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let goal = best_frontier(&view, &GuidepostWeights::FRONTIER, |_| false).unwrap();
        let (_, u, d) = view.frontier_nodes().find(|n| n.0 == goal).unwrap();
        assert!(view.frontier_nodes().all(|(_, v, e)| score(v, e, 1.0) <= score(u, d, 1.0)));
        assert_eq!(GreedyUtility.choose(&view).map(|c| c.goal), Some(goal));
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
        assert_eq!(x.ep.agent.utility.value(goal), hi);
        // A minimum nobody reaches waits for nothing: the frontier rule's choice.
        let w = GuidepostWeights { min_utility: hi + 1, ..GuidepostWeights::FRONTIER };
        assert_eq!(
            best_frontier(&view, &w, |_| false),
            best_frontier(&view, &GuidepostWeights::FRONTIER, |_| false)
        );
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
        let best_plain = best_frontier(&view, &GuidepostWeights::FRONTIER, |_| false).unwrap();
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
