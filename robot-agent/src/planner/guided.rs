//! The guided planner: follows the reasoner's global path while guidance allows, and falls
//! back to local frontier guidance (the greedy choice: best utility per metre) otherwise.
//!
//! Guided, it scores frontier viewpoints like the greedy planner — utility per metre of path —
//! and multiplies the score of those inside the path's target global node by
//! `1 + TARGET_BONUS`, so the robot heads for the reasoner's target without walking past a
//! rich frontier next to it. It is the `fare` policy's
//! guidepost rule, acting directly.

use super::greedy::GreedyUtility;
use super::loop_guard::LoopGuard;
use super::{Choice, PlanView, Planner, towards};
use crate::graph::NodeId;

/// Extra weight of frontier viewpoints inside the reasoner's target global node.
pub const TARGET_BONUS: f64 = 2.0;

/// The goal the guidance points to: the best frontier viewpoint by utility per metre, those
/// inside the reasoner's target global node (when `view.target` is set) weighted by
/// `1 + TARGET_BONUS`; the greedy goal without a target.
pub fn guided_goal(view: &PlanView<'_>) -> Option<NodeId> {
    if let (Some(target), Some(global)) = (view.target, view.global)
        && let Some(node) = global.node(target)
    {
        let in_target = |n| node.members.binary_search(&n).is_ok();
        let score = |n, u: u32, d: f64| {
            u as f64 / d.max(1e-6) * if in_target(n) { 1.0 + TARGET_BONUS } else { 1.0 }
        };
        let best = view.frontier_nodes().max_by(|a, b| {
            score(a.0, a.1, a.2).total_cmp(&score(b.0, b.1, b.2)).then(b.0.cmp(&a.0))
        });
        if let Some((goal, _, _)) = best {
            return Some(goal);
        }
    }
    GreedyUtility.choose(view).map(|c| c.goal)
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
