//! Nearest-frontier exploration (Yamauchi 1997): head for the closest node, by path length,
//! that still has utility.

use super::{Choice, Planner, towards};
use crate::world_model::PlanView;

/// Goes to the nearest frontier node.
#[derive(Debug, Clone, Copy, Default)]
pub struct NearestFrontier;

impl Planner for NearestFrontier {
    fn name(&self) -> &'static str {
        "nearest"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        // Nearest first, ties by id: the first one is the goal.
        let (goal, _, _) = view.frontier_by_distance().next()?;
        towards(view, goal)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}
