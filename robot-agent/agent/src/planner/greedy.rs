//! Utility-greedy exploration: head for the node with the most utility per metre of path —
//! local frontier guidance ([`local_goal`]) acting directly.

use super::{Choice, Planner, towards};
use crate::guidance::local_goal;
use crate::world_model::PlanView;

/// Goes to the node maximising utility / path length.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreedyUtility;

impl Planner for GreedyUtility {
    fn name(&self) -> &'static str {
        "greedy"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        towards(view, local_goal(view)?)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{explored_episode, plan_view};

    #[test]
    fn greedy_heads_for_the_local_goal_along_the_shortest_path() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let goal = local_goal(&view).unwrap();
        let c = GreedyUtility.choose(&view).unwrap();
        assert_eq!((c.goal, Some(c.waypoint)), (goal, view.first_hop(goal)));
    }
}
