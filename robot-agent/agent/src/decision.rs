//! One decision of the fast loop, stage by stage: scans → belief and frontiers → viewpoint
//! graph → utility → shortest paths → global belief graph ([`WorldModel`]) → guidance
//! ([`Guidance`]) → planner. Each stage is timed into [`StageTimings`].
//!
//! The time passed in (`now`, see [`crate::clock`]) is the only clock a decision reads; the
//! stage timings are measured on the wall clock for reports and decide nothing.

use crate::belief::{BeliefGrid, ChangeSet, FrontierMap};
use crate::communities::GlobalGraphState;
use crate::config::AgentConfig;
use crate::graph::{NodeId, ShortestPaths, Utility, ViewpointGraph};
use crate::guidance::Guidance;
use crate::planner::{Choice, Planner};
use crate::world_model::WorldModel;
use fare_protocol::error::error_line;
use fare_sim::{GridSpec, Point2, Scan};
use serde::Serialize;
use std::time::{Duration, Instant};

/// Time spent in each stage of one decision, milliseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StageTimings {
    /// Scan integration and frontier update.
    pub mapping_ms: f64,
    /// Viewpoint graph update.
    pub graph_ms: f64,
    /// Utility update.
    pub utility_ms: f64,
    /// Shortest paths from the robot.
    pub paths_ms: f64,
    /// Global belief graph (a full community refresh, or just its values).
    pub communities_ms: f64,
    /// Guidance: which path, if any, steers this decision.
    pub guidance_ms: f64,
    /// The planner's choice.
    pub planning_ms: f64,
}

impl StageTimings {
    /// Whole decision, milliseconds.
    pub fn total_ms(&self) -> f64 {
        self.mapping_ms
            + self.graph_ms
            + self.utility_ms
            + self.paths_ms
            + self.communities_ms
            + self.guidance_ms
            + self.planning_ms
    }
}

/// What the robot sensed since the last decision.
#[derive(Debug, Clone, Copy)]
pub enum Sensing<'a> {
    /// LiDAR scans (the simulator).
    Scans(&'a [Scan]),
    /// A whole occupancy map from SLAM (hardware, through the Zenoh robot adapter).
    Map(&'a fare_protocol::MapUpdateMsg),
}

/// The outcome of one decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// Where to go, or `None` when no reachable node has utility.
    pub choice: Option<Choice>,
    /// Time per stage.
    pub timings: StageTimings,
}

/// The robot's mind: its world model, its guidance and its planner — everything one decision
/// needs.
#[derive(Debug, Clone)]
pub struct Agent {
    /// What the robot knows.
    pub model: WorldModel,
    /// Whether and how a reasoner path steers the planner.
    pub guidance: Guidance,
    planner: Box<dyn Planner>,
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Agent {
    /// An agent that knows nothing yet, standing at `start` on a map of geometry `spec`.
    pub fn new(
        spec: GridSpec,
        start: Point2,
        cfg: &AgentConfig,
        planner: Box<dyn Planner>,
    ) -> Self {
        let model = WorldModel::new(
            BeliefGrid::new(spec).with_body(&cfg.sim.body),
            FrontierMap::new(spec, cfg.frontier_block_cells),
            ViewpointGraph::new(spec, cfg.stride_cells(spec.resolution_m)),
            Utility::new(cfg.utility_range_m, cfg.min_utility),
            GlobalGraphState::new(cfg.communities),
            start,
        );
        Self { model, guidance: Guidance::new(cfg.guidance), planner }
    }

    /// The node the robot stands on.
    pub fn robot(&self) -> NodeId {
        self.model.robot()
    }

    /// The planner's name.
    pub fn planner_name(&self) -> &'static str {
        self.planner.name()
    }

    /// Whether the planner follows the reasoner's path.
    pub fn follows_reasoner(&self) -> bool {
        self.planner.follows_reasoner()
    }

    /// Integrates `scans` (taken since the last decision) and picks the next waypoint, at
    /// `now` on the robot's clock.
    pub fn decide(&mut self, scans: &[Scan], now: Duration) -> Decision {
        self.decide_on(Sensing::Scans(scans), now)
    }

    /// Integrates what was sensed since the last decision and picks the next waypoint, at
    /// `now` on the robot's clock. A map update that does not fit the belief is logged and
    /// ignored (the decision still runs).
    pub fn decide_on(&mut self, sensing: Sensing<'_>, now: Duration) -> Decision {
        let mut t = StageTimings::default();
        let m = &mut self.model;

        let t0 = Instant::now();
        let mut changes = ChangeSet::default();
        match sensing {
            Sensing::Scans(scans) => {
                for scan in scans {
                    m.belief.update_from_scan(scan, &mut changes);
                }
            }
            Sensing::Map(map) => {
                if let Err(e) = m.belief.update_from_map(map, &mut changes) {
                    tracing::warn!("ignored map update: {}", error_line(&e));
                }
            }
        }
        m.frontiers.update(&m.belief, &changes);
        t.mapping_ms = ms_since(t0);

        let t0 = Instant::now();
        let created = m.graph.update(&m.belief, &changes.bbox);
        t.graph_ms = ms_since(t0);

        let t0 = Instant::now();
        let robot = m.robot();
        m.utility.mark_visited(robot);
        m.utility.update(&m.graph, &m.belief, &m.frontiers, &changes.bbox, &created);
        t.utility_ms = ms_since(t0);

        let t0 = Instant::now();
        m.paths = ShortestPaths::compute(&m.graph, robot);
        let paths = &m.paths;
        m.utility.sweep_if_exhausted(&m.graph, |id| paths.reachable(id));
        t.paths_ms = ms_since(t0);

        let t0 = Instant::now();
        m.global.update(&m.graph, &m.utility, &m.paths, robot);
        t.communities_ms = ms_since(t0);

        let t0 = Instant::now();
        let steer = self.guidance.steer(m.global.current(), now);
        t.guidance_ms = ms_since(t0);

        let t0 = Instant::now();
        let choice = self.planner.choose(&m.view(steer));
        self.guidance.end_decision(steer.target.is_some());
        t.planning_ms = ms_since(t0);

        Decision { choice, timings: t }
    }

    /// Rebuilds the global belief graph now, on the graph and paths of the last decision.
    pub fn refresh_global(&mut self) {
        self.model.refresh_global();
    }

    /// Puts the robot on the viewpoint nearest `pos` (for hardware, where the robot may not
    /// stop exactly on the node it was sent to). Keeps the current node if none is closer.
    pub fn relocate(&mut self, pos: Point2) {
        self.model.relocate(pos);
    }

    /// Records that the robot has reached `node`.
    pub fn arrive(&mut self, node: NodeId) {
        self.model.arrive(node);
    }
}
