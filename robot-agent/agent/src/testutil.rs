//! Test fixtures: a real partly explored world model to plan on.

use crate::config::AgentConfig;
use crate::episode::Episode;
use crate::graph::ShortestPaths;
use crate::planner::PlannerKind;
use crate::world_model::{PlanView, Steer};
use fare_sim::generate::{WorldKind, WorldSize, generate};

/// An episode on the small seed-1 world of `kind` after `steps` greedy decisions, with
/// shortest paths from where the robot now stands.
pub struct Explored {
    /// The episode.
    pub ep: Episode,
}

/// See [`Explored`].
pub fn explored_episode(kind: &str, steps: usize) -> Explored {
    let kind: WorldKind = kind.parse().unwrap();
    let cfg = AgentConfig::embedded(kind.into()).unwrap();
    let world = generate(kind, WorldSize::Small, 1).unwrap();
    let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
    for _ in 0..steps {
        assert!(ep.step().unwrap().is_none(), "the fixture must stop before the episode ends");
    }
    // The last decision's paths start where the robot was; plan from where it is now.
    let m = &mut ep.agent.model;
    m.paths = ShortestPaths::compute(&m.graph, m.robot());
    Explored { ep }
}

/// The planner's view of an [`Explored`] state, with local guidance.
pub fn plan_view(x: &Explored) -> PlanView<'_> {
    x.ep.agent.model.view(Steer::LOCAL)
}
