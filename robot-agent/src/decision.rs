//! One decision of the fast loop, stage by stage: scans → belief and frontiers → viewpoint
//! graph → utility → shortest paths → global belief graph → guidance → planner. Each stage is timed into [`StageTimings`].

use crate::belief::{BeliefGrid, ChangeSet, FrontierMap};
use crate::communities::GlobalGraphState;
use crate::config::AgentConfig;
use crate::graph::{NodeId, ShortestPaths, Utility, ViewpointGraph};
use crate::guidance::Guidance;
use crate::planner::{Choice, PlanView, Planner};
use fare_protocol::GuidepostWeights;
use fare_sim::{GridSpec, Point2, Scan};
use serde::Serialize;
use std::time::Instant;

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

/// The robot's world model and planner: everything one decision needs.
#[derive(Debug, Clone)]
pub struct Agent {
    /// Free / occupied / unknown cells.
    pub belief: BeliefGrid,
    /// Frontier cells and down-sampled points.
    pub frontiers: FrontierMap,
    /// The viewpoint graph G_t.
    pub graph: ViewpointGraph,
    /// Node utilities.
    pub utility: Utility,
    /// Shortest paths from the robot, as of the last decision.
    pub paths: ShortestPaths,
    /// The global belief graph (communities), refreshed when G_t changed enough.
    pub global: GlobalGraphState,
    /// Whether and how a reasoner path steers the planner.
    pub guidance: Guidance,
    planner: Box<dyn Planner>,
    robot: NodeId,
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
        let mut graph = ViewpointGraph::new(spec, cfg.stride_cells(spec.resolution_m));
        let robot = graph.add_extra_node(start);
        Self {
            belief: BeliefGrid::new(spec),
            frontiers: FrontierMap::new(spec, cfg.frontier_block_cells),
            graph,
            utility: Utility::new(cfg.utility_range_m, cfg.min_utility),
            paths: ShortestPaths::default(),
            global: GlobalGraphState::new(cfg.communities),
            guidance: Guidance::new(cfg.guidance),
            planner,
            robot,
        }
    }

    /// The node the robot stands on.
    pub fn robot(&self) -> NodeId {
        self.robot
    }

    /// The planner's name.
    pub fn planner_name(&self) -> &'static str {
        self.planner.name()
    }

    /// Whether the planner follows the reasoner's path.
    pub fn follows_reasoner(&self) -> bool {
        self.planner.follows_reasoner()
    }

    /// Integrates `scans` (taken since the last decision) and picks the next waypoint.
    pub fn decide(&mut self, scans: &[Scan]) -> Decision {
        self.decide_on(Sensing::Scans(scans))
    }

    /// Integrates what was sensed since the last decision and picks the next waypoint. A map
    /// update that does not fit the belief is logged and ignored (the decision still runs).
    pub fn decide_on(&mut self, sensing: Sensing<'_>) -> Decision {
        let mut t = StageTimings::default();

        let t0 = Instant::now();
        let mut changes = ChangeSet::default();
        match sensing {
            Sensing::Scans(scans) => {
                for scan in scans {
                    self.belief.update_from_scan(scan, &mut changes);
                }
            }
            Sensing::Map(map) => {
                if let Err(e) = self.belief.update_from_map(map, &mut changes) {
                    tracing::warn!("ignored map update: {e}");
                }
            }
        }
        self.frontiers.update(&self.belief, &changes);
        t.mapping_ms = ms_since(t0);

        let t0 = Instant::now();
        let created = self.graph.update(&self.belief, &changes.bbox);
        t.graph_ms = ms_since(t0);

        let t0 = Instant::now();
        self.utility.mark_visited(self.robot);
        self.utility.update(&self.graph, &self.belief, &self.frontiers, &changes.bbox, &created);
        t.utility_ms = ms_since(t0);

        let t0 = Instant::now();
        self.paths = ShortestPaths::compute(&self.graph, self.robot);
        t.paths_ms = ms_since(t0);

        let t0 = Instant::now();
        self.global.update(&self.graph, &self.utility, &self.paths, self.robot);
        t.communities_ms = ms_since(t0);

        let t0 = Instant::now();
        let target = self.guidance.target(self.global.current());
        let weights = match target {
            Some(_) => self.guidance.path_weights(),
            None => GuidepostWeights::FRONTIER,
        };
        t.guidance_ms = ms_since(t0);

        let t0 = Instant::now();
        let view = PlanView {
            graph: &self.graph,
            utility: &self.utility,
            paths: &self.paths,
            robot: self.robot,
            global: self.global.current(),
            target,
            weights,
            belief: &self.belief,
            frontiers: &self.frontiers,
        };
        let choice = self.planner.choose(&view);
        self.guidance.end_decision(target.is_some());
        t.planning_ms = ms_since(t0);

        Decision { choice, timings: t }
    }

    /// Rebuilds the global belief graph now, on the graph and paths of the last decision.
    pub fn refresh_global(&mut self) {
        self.global.refresh(&self.graph, &self.utility, &self.paths, self.robot);
    }

    /// Puts the robot on the viewpoint nearest `pos` (for hardware, where the robot may not
    /// stop exactly on the node it was sent to). Keeps the current node if none is closer.
    pub fn relocate(&mut self, pos: Point2) {
        let cur = self.graph.node(self.robot).pos.distance(pos);
        let best = self
            .graph
            .nodes()
            .iter()
            .enumerate()
            .filter(|(_, n)| n.active)
            .min_by(|a, b| a.1.pos.distance(pos).total_cmp(&b.1.pos.distance(pos)))
            .map(|(i, n)| (NodeId(i as u32), n.pos.distance(pos)));
        if let Some((id, d)) = best
            && d + 1e-9 < cur
        {
            self.arrive(id);
        }
    }

    /// Records that the robot has reached `node`.
    pub fn arrive(&mut self, node: NodeId) {
        self.robot = node;
        self.utility.mark_visited(node);
    }
}
