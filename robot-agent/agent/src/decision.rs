//! One decision of the fast loop, stage by stage: scans → belief and frontiers → viewpoint
//! graph → utility → shortest paths → global belief graph ([`WorldModel`]) → guidance
//! ([`Guidance`]) → planner. Each stage is timed into [`StageTimings`].
//!
//! The time passed in (`now`, see [`crate::clock`]) is the only clock a decision reads; the
//! stage timings are measured on the wall clock for reports and decide nothing.

use crate::belief::{BeliefGrid, CellBox, ChangeSet, FrontierMap, MapFollower};
use crate::communities::GlobalGraphState;
use crate::config::AgentConfig;
use crate::graph::{NodeId, Utility, ViewpointGraph};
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

    /// An agent for a robot whose SLAM grid `first` is its first map: the belief is anchored
    /// at the grid's origin, pooled to `cfg.map_cell_m` (the grid's own resolution when
    /// coarser) and follows the grids that come after ([`MapFollower`]).
    pub fn for_map(
        first: &fare_protocol::MapUpdateMsg,
        start: Point2,
        cfg: &AgentConfig,
        planner: Box<dyn Planner>,
    ) -> Self {
        let cell_m = cfg.map_cell_m.max(first.resolution_m);
        let stride = i64::from(cfg.stride_cells(cell_m));
        let block = i64::from(cfg.frontier_block_cells);
        let follower = MapFollower::for_belief(first.resolution_m, stride, block, cell_m);
        let spec = follower.initial_spec(first, cell_m);
        let mut agent = Self::new(spec, start, cfg, planner);
        agent.model.follower = Some(follower);
        agent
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
    /// `now` on the robot's clock. A SLAM grid is followed as it grows and changes
    /// ([`WorldModel::follow_map`]); one it refuses is logged and ignored (the decision still
    /// runs).
    pub fn decide_on(&mut self, sensing: Sensing<'_>, now: Duration) -> Decision {
        let mut t = StageTimings::default();
        let m = &mut self.model;

        let t0 = Instant::now();
        let mut changes = ChangeSet::default();
        let mut recount_all = false;
        match sensing {
            Sensing::Scans(scans) => {
                for scan in scans {
                    m.belief.update_from_scan(scan, &mut changes);
                }
            }
            Sensing::Map(map) => match m.follow_map(map, &mut changes) {
                Ok(grew) => recount_all = grew,
                Err(e) => tracing::warn!("ignored map update: {}", error_line(&e)),
            },
        }
        m.frontiers.update(&m.belief, &changes);
        t.mapping_ms = ms_since(t0);

        let t0 = Instant::now();
        let created = m.graph.update(&m.belief, &changes.bbox);
        t.graph_ms = ms_since(t0);

        let t0 = Instant::now();
        let robot = m.robot();
        m.utility.mark_visited(robot);
        let recount = if recount_all { CellBox::covering(m.belief.spec()) } else { changes.bbox };
        m.utility.update(&m.graph, &m.belief, &m.frontiers, &recount, &created);
        t.utility_ms = ms_since(t0);

        let t0 = Instant::now();
        m.recompute_paths();
        m.drop_stale_promises();
        let paths = &m.paths;
        // Only a sweeping decision can have nothing left worth a visit.
        if m.utility.sweep_if_exhausted(&m.graph, |id| paths.reachable(id)) {
            m.bridge_if_exhausted();
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ConfigBase;
    use crate::planner::PlannerKind;
    use fare_protocol::{Header, MapUpdateMsg, Point};

    /// A 0.05 m SLAM grid of a room with a wall at x = 3 m (a door at 1–2 m in y), showing
    /// only the pixels within `[x0, x1) × [y0, y1)` (metres) of the world.
    fn slam(x0: f64, y0: f64, x1: f64, y1: f64) -> MapUpdateMsg {
        let px = |m: f64| (m / 0.05).round() as i64;
        let (w, h) = (px(x1 - x0), px(y1 - y0));
        let cells = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x + px(x0), y + px(y0))))
            .map(|(x, y)| {
                let wall = x == px(3.0) && !(px(1.0)..px(2.0)).contains(&y);
                let rim = x == px(-20.0) || y == px(-20.0) || x == px(24.95) || y == px(5.95);
                if wall || rim { 100 } else { 0 }
            })
            .collect();
        MapUpdateMsg {
            header: Header::new("r", 1, 0),
            resolution_m: 0.05,
            origin: Point::new(x0, y0),
            width: w as u32,
            height: h as u32,
            cells,
        }
    }

    fn edges_by_position(a: &Agent) -> Vec<(i64, i64, i64, i64)> {
        let g = &a.model.graph;
        let key = |p: Point2| ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
        let mut out: Vec<_> = g
            .edges()
            .map(|(x, y, _)| {
                let (p, q) = (key(g.node(x).pos), key(g.node(y).pos));
                let (p, q) = if p <= q { (p, q) } else { (q, p) };
                (p.0, p.1, q.0, q.1)
            })
            .collect();
        out.sort_unstable();
        out
    }

    #[test]
    fn a_grown_belief_has_the_graph_a_fresh_one_would_build() {
        let cfg = AgentConfig::load(ConfigBase::Map, None).unwrap();
        let planner = || PlannerKind::Greedy.build().unwrap();
        let start = Point2::new(0.5, 0.5);
        // The grid grows towards −x and −y past the belief's margin, then towards +x (the belief
        // keeps 16 m of margin).
        let grids =
            [slam(0.0, 0.0, 2.5, 2.0), slam(-20.0, -20.0, 2.5, 2.0), slam(-20.0, -20.0, 25.0, 6.0)];
        let mut grown = Agent::for_map(&grids[0], start, &cfg, planner());
        for g in &grids {
            grown.decide_on(Sensing::Map(g), Duration::ZERO);
        }
        let c = grown.model.follower.as_ref().unwrap().counters();
        assert_eq!((c.updates, c.growths), (3, 2), "{c:?}");
        // A fresh agent on the grown geometry, anchored the same way, sent the last grid only.
        let mut fresh = Agent::new(*grown.model.belief.spec(), start, &cfg, planner());
        let mut f = grown.model.follower.clone().unwrap();
        f.forget_last();
        fresh.model.follower = Some(f);
        fresh.decide_on(Sensing::Map(&grids[2]), Duration::ZERO);
        assert_eq!(grown.model.belief.cells(), fresh.model.belief.cells());
        assert_eq!(grown.model.frontiers.cell_count(), fresh.model.frontiers.cell_count());
        assert_eq!(edges_by_position(&grown), edges_by_position(&fresh));
        assert!(grown.model.graph.edge_count() > 100);
    }
}
