//! Test fixtures for planners: a real partly explored world model to plan on.

use super::{PlanView, PlannerKind};
use crate::config::{AgentConfig, ConfigBase};
use crate::episode::Episode;
use crate::graph::ShortestPaths;
use fare_sim::generate::{WorldKind, WorldSize, generate};

/// An episode on the small seed-1 world of `kind` after `steps` greedy decisions, with
/// shortest paths from where the robot now stands.
pub struct Explored {
    /// The episode.
    pub ep: Episode,
    /// Shortest paths from the robot's current node.
    pub paths: ShortestPaths,
}

/// See [`Explored`].
pub fn explored_episode(kind: &str, steps: usize) -> Explored {
    let kind: WorldKind = kind.parse().unwrap();
    let base = match kind {
        WorldKind::Indoor => ConfigBase::Indoor,
        WorldKind::Forest => ConfigBase::Forest,
        WorldKind::Warehouse => ConfigBase::Warehouse,
    };
    let cfg = AgentConfig::embedded(base).unwrap();
    let world = generate(kind, WorldSize::Small, 1).unwrap();
    let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
    for _ in 0..steps {
        assert!(ep.step().unwrap().is_none(), "the fixture must stop before the episode ends");
    }
    let paths = ShortestPaths::compute(&ep.agent.graph, ep.agent.robot());
    Explored { ep, paths }
}

/// The planner's view of an [`Explored`] state.
pub fn plan_view(x: &Explored) -> PlanView<'_> {
    let a = &x.ep.agent;
    PlanView {
        graph: &a.graph,
        utility: &a.utility,
        paths: &x.paths,
        robot: a.robot(),
        global: a.global.current(),
        target: None,
        weights: fare_protocol::GuidepostWeights::FRONTIER,
        belief: &a.belief,
        frontiers: &a.frontiers,
    }
}
