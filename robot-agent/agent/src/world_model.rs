//! The robot's world model — what it knows after the scans so far — and [`PlanView`], the
//! view of it that guidepost choice, every planner and the policy read.
//!
//! Data flows one way: the decision stages update the [`WorldModel`] (steps 2–5), guidance
//! decides how the reasoner's path steers this decision ([`Steer`], step 6), and the planner
//! gets both as one [`PlanView`] (step 7). Nothing here knows about planners, the policy or
//! guidance; they all know this module.

use crate::belief::{BeliefGrid, CellBox, ChangeSet, FrontierMap, MapFollower, MapRefusal};
use crate::communities::{GlobalGraph, GlobalGraphState, GlobalId};
use crate::graph::{NodeId, ShortestPaths, Utility, ViewpointGraph, bridge};
use fare_protocol::GuidepostWeights;
use fare_sim::Point2;

/// Everything the robot knows: the belief and what is derived from it, and where it stands.
#[derive(Debug, Clone)]
pub struct WorldModel {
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
    /// How SLAM grids are followed, once the robot sends them (`None` in the simulator).
    pub follower: Option<MapFollower>,
    /// Each bridge added so far ([`WorldModel::bridge_if_exhausted`]): its aimed frontier
    /// cell and its end node.
    bridge_aims: Vec<(fare_sim::CellIndex, NodeId)>,
    robot: NodeId,
}

/// How the reasoner's path steers one decision: the global node it leads to while guidance
/// allows following it, and the guidepost weights of the reasoner's strategy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steer {
    /// The global node the reasoner's path leads to, while guidance allows following it.
    pub target: Option<GlobalId>,
    /// How guideposts are chosen: the followed path's weights (the reasoner's strategy), the
    /// frontier rule [`GuidepostWeights::FRONTIER`] while no path is followed.
    pub weights: GuidepostWeights,
}

impl Steer {
    /// No reasoner path: local frontier guidance.
    pub const LOCAL: Steer = Steer { target: None, weights: GuidepostWeights::FRONTIER };
}

/// What a planner may look at.
#[derive(Debug, Clone, Copy)]
pub struct PlanView<'a> {
    /// The viewpoint graph.
    pub graph: &'a ViewpointGraph,
    /// Node utilities.
    pub utility: &'a Utility,
    /// Shortest paths from the robot's node.
    pub paths: &'a ShortestPaths,
    /// The node the robot stands on.
    pub robot: NodeId,
    /// The global belief graph, once built.
    pub global: Option<&'a GlobalGraph>,
    /// How the reasoner's path steers this decision.
    pub steer: Steer,
    /// The belief grid (free / occupied / unknown), for planners that check lines of sight
    /// or grow trees in known free space.
    pub belief: &'a BeliefGrid,
    /// Frontier cells and their down-sampled points.
    pub frontiers: &'a FrontierMap,
}

impl WorldModel {
    /// A world model that knows nothing yet, from its empty parts, with the robot on a node
    /// of its own at `start`.
    pub fn new(
        belief: BeliefGrid,
        frontiers: FrontierMap,
        mut graph: ViewpointGraph,
        utility: Utility,
        global: GlobalGraphState,
        start: Point2,
    ) -> Self {
        let robot = graph.add_extra_node(start);
        Self {
            belief,
            frontiers,
            graph,
            utility,
            paths: ShortestPaths::default(),
            global,
            follower: None,
            bridge_aims: Vec::new(),
            robot,
        }
    }

    /// The node the robot stands on.
    pub fn robot(&self) -> NodeId {
        self.robot
    }

    /// The view planners read, steered by `steer`.
    pub fn view(&self, steer: Steer) -> PlanView<'_> {
        PlanView {
            graph: &self.graph,
            utility: &self.utility,
            paths: &self.paths,
            robot: self.robot,
            global: self.global.current(),
            steer,
            belief: &self.belief,
            frontiers: &self.frontiers,
        }
    }

    /// Records that the robot has reached `node`.
    pub fn arrive(&mut self, node: NodeId) {
        self.robot = node;
        self.graph.pin(Some(node));
        self.utility.mark_visited(node);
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

    /// Integrates a SLAM grid ([`MapFollower`]; one anchored at this belief's origin is made
    /// for the first grid if none was given): when the grid reaches past the belief, the model
    /// first moves onto a larger geometry ([`WorldModel::regrid`]). Returns whether it did, so
    /// every node's utility is recounted.
    ///
    /// # Errors
    /// A grid the follower refuses; nothing changes.
    pub fn follow_map(
        &mut self,
        map: &fare_protocol::MapUpdateMsg,
        changes: &mut ChangeSet,
    ) -> Result<bool, MapRefusal> {
        let (stride, block, cell_m) =
            (self.graph.stride(), self.frontiers.block(), self.belief.spec().resolution_m);
        let f = self.follower.get_or_insert_with(|| {
            MapFollower::for_belief(map.resolution_m, stride, block, cell_m)
        });
        let grown = match f.grown_spec(map, self.belief.spec()) {
            Ok(g) => g,
            Err(e) => {
                f.refused(&e);
                return Err(e);
            }
        };
        if let Some(g) = grown {
            self.regrid(g.spec, g.shift);
        }
        let f = self.follower.as_mut().expect("made above");
        f.integrate(map, &mut self.belief, changes)?;
        Ok(grown.is_some())
    }

    /// Moves the belief, frontiers and graph onto the larger geometry `spec` whose cell
    /// (x + shift.0, y + shift.1) is the old cell (x, y); node ids, positions, utilities and
    /// the robot's node stay.
    pub fn regrid(&mut self, spec: fare_sim::GridSpec, shift: (i64, i64)) {
        self.belief = self.belief.regridded(spec, shift);
        self.frontiers = self.frontiers.rebuilt(&self.belief);
        self.graph.regrid(spec, shift);
        for (aim, _) in &mut self.bridge_aims {
            *aim = fare_sim::CellIndex::new(aim.x + shift.0, aim.y + shift.1);
        }
        if let Some(f) = &mut self.follower {
            f.grew();
        }
        tracing::debug!(width = spec.width, height = spec.height, "belief grew");
    }

    /// Shortest paths from the robot's node on the graph as it is now (its component updated
    /// from the edges that changed since the last time).
    pub fn recompute_paths(&mut self) {
        let changes = self.graph.take_edge_changes();
        self.paths.recompute(&self.graph, self.robot, &changes);
        self.global.note_changes(&changes);
    }

    /// Rebuilds the global belief graph now, on the graph and paths of the last decision.
    pub fn refresh_global(&mut self) {
        self.global.refresh(&self.graph, &self.utility, &self.paths, self.robot);
    }

    /// Bridges added so far ([`WorldModel::bridge_if_exhausted`]).
    pub fn bridges(&self) -> u64 {
        self.bridge_aims.len() as u64
    }

    /// Takes back the promise of every bridge end whose frontier cell is no longer frontier
    /// (cleared on the way): before the sweep, so that a stale promise neither counts as worth
    /// a visit nor keeps the small views from counting.
    pub fn drop_stale_promises(&mut self) {
        for &(aim, end) in &self.bridge_aims {
            if !self.frontiers.is_frontier_cell(aim) {
                self.utility.unpromise(end);
            }
        }
    }

    /// When no reachable viewpoint is worth a visit (after the last decision's paths and
    /// sweep), adds a [`bridge`] to the nearest cell the body can walk to that sees a frontier
    /// cell — keeping off viewpoints given up, not ending where the robot stood, not aiming
    /// again at a frontier cell an earlier bridge's end was stood on without clearing — and
    /// recomputes utility, paths and the sweep. Returns whether it added a bridge.
    pub fn bridge_if_exhausted(&mut self) -> bool {
        if self.utility.any_worth(&self.graph, |id| self.paths.reachable(id)) {
            return false;
        }
        let from = self.graph.node(self.robot).cell;
        let cells_of =
            |keep: &dyn Fn(NodeId) -> bool| -> std::collections::HashSet<fare_sim::CellIndex> {
                (0..self.graph.nodes().len() as u32)
                    .map(NodeId)
                    .filter(|&id| keep(id))
                    .map(|id| self.graph.node(id).cell)
                    .collect()
            };
        let closed = cells_of(&|id| self.graph.is_closed(id));
        let stood = cells_of(&|id| self.utility.is_visited(id));
        let spent: std::collections::HashSet<fare_sim::CellIndex> = self
            .bridge_aims
            .iter()
            .filter(|(_, end)| self.utility.is_visited(*end))
            .map(|(aim, _)| *aim)
            .collect();
        let avoid = bridge::Avoid {
            blocked: &|c| closed.contains(&c),
            stood: &|c| stood.contains(&c),
            spent: &|c| spent.contains(&c),
        };
        let max_leg = 2 * self.graph.stride() - 1;
        let Some(b) = bridge::find(&self.belief, &self.frontiers, from, max_leg, &avoid) else {
            return false;
        };
        let ends = b.ends;
        let mut bbox = CellBox::EMPTY;
        bbox.include(from);
        let mut ids = Vec::with_capacity(ends.len());
        for c in ends {
            bbox.include(c);
            let at = CellBox { x0: c.x, y0: c.y, x1: c.x, y1: c.y };
            let existing =
                self.graph.nodes_in(&at).into_iter().find(|&id| !self.graph.is_closed(id));
            ids.push(
                existing.unwrap_or_else(|| self.graph.add_extra_node(self.belief.spec().center(c))),
            );
        }
        self.graph.update(&self.belief, &bbox);
        self.utility.update(&self.graph, &self.belief, &self.frontiers, &CellBox::EMPTY, &ids);
        if let Some(&end) = ids.last() {
            self.utility.promise(end);
            self.bridge_aims.push((b.aim, end));
        }
        self.recompute_paths();
        let paths = &self.paths;
        self.utility.sweep_if_exhausted(&self.graph, |id| paths.reachable(id));
        tracing::debug!(legs = ids.len(), "bridged to a frontier the lattice missed");
        true
    }
}

impl<'a> PlanView<'a> {
    /// Reachable nodes other than the robot's with positive utility, as (node, utility,
    /// path length in metres), in node order. Settles the paths to all of them; planners that
    /// can stop early read [`PlanView::frontier_by_distance`].
    pub fn frontier_nodes(&self) -> impl Iterator<Item = (NodeId, u32, f64)> + '_ {
        (0..self.graph.nodes().len() as u32).map(NodeId).filter(|&n| n != self.robot).filter_map(
            |n| {
                let u = self.utility.value(n);
                if u == 0 {
                    return None;
                }
                self.distance(n).map(|d| (n, u, d))
            },
        )
    }

    /// The same nodes as [`PlanView::frontier_nodes`], nearest first (ties by id): paths are
    /// settled only as far as the iteration goes.
    pub fn frontier_by_distance(&self) -> impl Iterator<Item = (NodeId, u32, f64)> + 'a {
        let (robot, utility) = (self.robot, self.utility);
        self.paths.by_distance(self.graph).filter_map(move |(n, d)| {
            let u = utility.value(n);
            (n != robot && u > 0).then_some((n, u, d))
        })
    }

    /// Reachable nodes with their path lengths, nearest first (ties by id), the robot's first.
    pub fn by_distance(&self) -> impl Iterator<Item = (NodeId, f64)> + 'a {
        self.paths.by_distance(self.graph)
    }

    /// Path length from the robot to `n`, metres (`None` when unreachable).
    pub fn distance(&self, n: NodeId) -> Option<f64> {
        self.paths.distance(self.graph, n)
    }

    /// Whether the robot can reach `n`.
    pub fn reachable(&self, n: NodeId) -> bool {
        self.paths.reachable(n)
    }

    /// Nodes from the robot's to `n`, both included (`None` when unreachable).
    pub fn path_to(&self, n: NodeId) -> Option<Vec<NodeId>> {
        self.paths.path_to(self.graph, n)
    }

    /// The first node after the robot's on the shortest path to `n`.
    pub fn first_hop(&self, n: NodeId) -> Option<NodeId> {
        self.paths.first_hop(self.graph, n)
    }

    /// The same view with local frontier guidance ([`Steer::LOCAL`]).
    pub fn local(&self) -> Self {
        Self { steer: Steer::LOCAL, ..*self }
    }
}
