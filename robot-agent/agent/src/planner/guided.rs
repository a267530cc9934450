//! The guided planner: follows the reasoner's global path while guidance allows, and falls
//! back to local frontier guidance (the greedy choice: best utility per metre) otherwise.
//!
//! Guided, it scores frontier viewpoints with the
//! [`GuidepostWeights`](fare_protocol::GuidepostWeights) the path carries (the reasoner's
//! strategy, see [`best_frontier`](crate::guidance::best_frontier)): utility to a power per
//! metre of path, the specks below a minimum utility left until nothing bigger remains, and
//! those inside the path's target global node — the first stop of the reasoner's tour, the
//! area to finish now — weighted by `1 + target_bonus`, so the robot finishes that area
//! without walking past a rich frontier next to it. It is the `fare` policy's guidepost rule
//! ([`guided_goal`]), acting directly.

use super::loop_guard::LoopGuard;
use super::{Choice, Planner, towards};
use crate::guidance::guided_goal;
use crate::world_model::PlanView;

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
                let next = view.first_hop(g)?;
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
