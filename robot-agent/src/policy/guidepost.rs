//! Guideposts: the viewpoints on the path the guidance points along, flagged g_i = 1 in the
//! policy's input, and the guidepost waypoint w_t* that the deviation reward r_dev measures
//! against.
//!
//! While the reasoner's path is usable (`view.target` is set and the policy follows the
//! reasoner), the path leads to the best frontier viewpoint as the [`guided`] planner scores
//! it, with the path's guidepost weights (the reasoner's strategy). Otherwise it is local frontier
//! guidance: the path to the best utility-per-metre viewpoint (the [`greedy`] choice). Both
//! come from the planners themselves, so training, the `rl` and `fare` planners and the
//! baselines share one definition.
//!
//! [`guided`]: crate::planner::guided
//! [`greedy`]: crate::planner::greedy

use crate::graph::NodeId;
use crate::planner::PlanView;
use crate::planner::guided::guided_goal;
use fare_protocol::GuidepostWeights;

/// The guiding path of one decision.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Guideposts {
    /// Viewpoints after the robot's node up to the goal, in order.
    pub path: Vec<NodeId>,
}

impl Guideposts {
    /// The shortest path from the robot to `goal` (local guidance).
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

/// The guideposts for `view`; the reasoner's target is used only if `follow_reasoner`.
pub fn guideposts(view: &PlanView<'_>, follow_reasoner: bool) -> Guideposts {
    let v = if follow_reasoner {
        *view
    } else {
        PlanView { target: None, weights: GuidepostWeights::FRONTIER, ..*view }
    };
    let Some(goal) = guided_goal(&v) else { return Guideposts::default() };
    Guideposts::towards(view, goal)
}

/// The paper's deviation distance d_t = ‖w_t − w_t*‖ / (4 Δnode √2), in [0, 1] for two
/// neighbours of one node.
pub fn deviation(chosen: fare_sim::Point2, guide: fare_sim::Point2, node_resolution_m: f64) -> f64 {
    chosen.distance(guide) / (4.0 * node_resolution_m * std::f64::consts::SQRT_2)
}

/// The instruction-following reward r_dev = −(e^{d} − 1) / (e − 1): 0 on the guidepost,
/// −1 at d = 1.
pub fn deviation_reward(d: f64) -> f64 {
    -(d.exp() - 1.0) / (std::f64::consts::E - 1.0)
}
