//! The loop safety net of the planners that follow guidance (`guided`, `rl`, `fare`): when
//! the next move would undo the last one for the second time in a row (A-B-A-B) — as when a
//! reasoner target and a nearer frontier pull in turn — the robot commits to the best local
//! frontier viewpoint (the greedy goal) and follows the shortest path to it until it is
//! reached or has nothing left to see (the idea of CogniPlan's safe mode).

use crate::graph::NodeId;
use crate::guidance::local_goal;
use crate::world_model::PlanView;
use std::collections::VecDeque;

/// Recent positions and the committed escape goal.
#[derive(Debug, Clone, Default)]
pub struct LoopGuard {
    recent: VecDeque<NodeId>,
    escape: Option<NodeId>,
    /// Decisions in which the guard replaced the planner's choice.
    pub overrides: u64,
}

impl LoopGuard {
    /// The committed escape goal, while it is not reached, reachable and still has utility.
    pub fn escape(&mut self, view: &PlanView<'_>) -> Option<NodeId> {
        self.escape = self
            .escape
            .filter(|&g| g != view.robot && view.utility.value(g) > 0 && view.reachable(g));
        self.escape
    }

    /// Checks the move from the robot's node to `next`: when it closes an A-B-A-B loop, commits
    /// to the greedy goal and returns it (the caller heads there instead).
    pub fn check(&mut self, view: &PlanView<'_>, next: NodeId) -> Option<NodeId> {
        let n = self.recent.len();
        let loops = n >= 2 && self.recent[n - 2] == view.robot && self.recent[n - 1] == next;
        if loops && self.escape.is_none() {
            self.escape = local_goal(view);
            if self.escape.is_some() {
                self.overrides += 1;
            }
            return self.escape;
        }
        None
    }

    /// Records that a decision was made at the robot's node.
    pub fn record(&mut self, view: &PlanView<'_>) {
        self.recent.push_back(view.robot);
        if self.recent.len() > 4 {
            self.recent.pop_front();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{explored_episode, plan_view};

    #[test]
    fn a_back_and_forth_commits_to_the_greedy_goal_until_it_is_reached() {
        let x = explored_episode("indoor", 10);
        let view = plan_view(&x);
        let here = view.robot;
        let (b, _) = view.graph.node(here).neighbors[0];
        let mut g = LoopGuard::default();
        // Going back once (B → A → B) is fine; A → B → A → B is a loop.
        assert_eq!(g.check(&view, b), None);
        g.recent.extend([b]);
        assert_eq!(g.check(&view, b), None, "B, A then B is not a loop yet");
        g.recent.clear();
        g.recent.extend([here, b]);
        let want = local_goal(&view);
        assert!(want.is_some());
        assert_eq!(g.check(&view, b), want);
        assert_eq!(g.escape(&view), want, "the escape stays committed");
        assert_eq!(g.overrides, 1);
        // A second check while committed does not re-commit.
        assert_eq!(g.check(&view, b), None);
    }
}
