//! Utility-greedy exploration: head for the node with the most utility per metre of path.

use super::{Choice, PlanView, Planner, towards};

/// Goes to the node maximising utility / path length.
#[derive(Debug, Clone, Copy, Default)]
pub struct GreedyUtility;

impl Planner for GreedyUtility {
    fn name(&self) -> &'static str {
        "greedy"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let score = |u: u32, d: f64| u as f64 / d.max(1e-6);
        let (goal, _, _) = view
            .frontier_nodes()
            .max_by(|a, b| score(a.1, a.2).total_cmp(&score(b.1, b.2)).then(b.0.cmp(&a.0)))?;
        towards(view, goal)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}
