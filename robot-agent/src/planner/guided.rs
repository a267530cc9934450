//! The guided planner: follows the reasoner's global path while guidance allows, and falls
//! back to local frontier guidance (the greedy choice: best utility per metre) otherwise.
//!
//! Guided, it scores frontier viewpoints with the [`GuidepostWeights`](fare_protocol::GuidepostWeights) the path carries (the
//! reasoner's strategy, see [`best_frontier`]): utility to a power per metre of path, the
//! specks below a minimum utility left until nothing bigger remains, and those inside the
//! path's target global node weighted by `1 + target_bonus`, so the robot heads for the
//! reasoner's target without walking past a rich frontier next to it. It is the `fare`
//! policy's guidepost rule, acting directly.

use super::greedy::best_frontier;
use super::loop_guard::LoopGuard;
use super::{Choice, PlanView, Planner, towards};
use crate::graph::NodeId;

/// The goal the guidance points to: [`best_frontier`] with `view.weights`, those inside the
/// reasoner's target global node (when `view.target` is set) weighted up; the greedy goal
/// without a path (`view.weights` is then the frontier rule).
pub fn guided_goal(view: &PlanView<'_>) -> Option<NodeId> {
    let members = view.target.zip(view.global).and_then(|(t, g)| g.node(t)).map(|n| &n.members);
    best_frontier(view, &view.weights, |n| members.is_some_and(|m| m.binary_search(&n).is_ok()))
}

/// Follows guideposts, falls back to the greedy frontier choice; a [`LoopGuard`] breaks
/// oscillations.
#[derive(Debug, Clone, Default)]
pub struct GuidedPlanner {
    guard: LoopGuard,
}

impl Planner for GuidedPlanner {
    fn name(&self) -> &'static str {
        "guided"
    }

    fn follows_reasoner(&self) -> bool {
        true
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let goal = match self.guard.escape(view) {
            Some(g) => g,
            None => {
                let g = guided_goal(view)?;
                let next = view.paths.first_hop(g)?;
                self.guard.check(view, next).unwrap_or(g)
            }
        };
        self.guard.record(view);
        towards(view, goal)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}
