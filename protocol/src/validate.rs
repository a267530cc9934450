//! Semantic rules: what a well-formed message must also satisfy to be accepted.
//!
//! [`Message::validate`](crate::Message::validate) applies the rules of one message on its own;
//! [`encode`](crate::encode) and [`decode`](crate::decode) call it, so no message that breaks
//! one is sent or received. [`check_path_against_graph`] adds the rules that tie a
//! [`GlobalPathMsg`] to the [`GlobalGraphMsg`] it answers: together they guarantee that no
//! path the robot cannot follow ever reaches it.
//!
//! The limits are chosen so that every message that passes its rules also fits its kind's
//! [`MAX_BYTES`](crate::Message::MAX_BYTES).

use std::collections::{HashMap, HashSet};

use thiserror::Error;

use crate::messages::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, GuidepostWeights, MapUpdateMsg, Point, PoseMsg,
    ReasonerStatusMsg, StatusMsg, WaypointMsg,
};

/// Most nodes in a [`GlobalGraphMsg`].
pub const MAX_GRAPH_NODES: usize = 1024;
/// Most edges in a [`GlobalGraphMsg`].
pub const MAX_GRAPH_EDGES: usize = 8192;
/// Most nodes (and waypoints) in a [`GlobalPathMsg`].
pub const MAX_PATH_NODES: usize = 256;
/// Longest [`GlobalPathMsg::strategy`], in bytes of UTF-8.
pub const MAX_STRATEGY_BYTES: usize = 8192;
/// Longest [`EnvironmentMsg::description`], in bytes of UTF-8.
pub const MAX_DESCRIPTION_BYTES: usize = 8192;
/// Most cells in a [`MapUpdateMsg`] (e.g. 4000 × 2000, 400 m × 200 m at 0.1 m).
pub const MAX_MAP_CELLS: usize = 8_000_000;
/// Most reasons in a [`ReasonerStatusMsg::rejected`].
pub const MAX_REJECT_REASONS: usize = 32;
/// Longest reason in a [`ReasonerStatusMsg::rejected`], in bytes.
pub const MAX_REASON_BYTES: usize = 64;
/// Longest [`ReasonerStatusMsg::strategy`], in bytes.
pub const MAX_STATUS_STRATEGY_BYTES: usize = 256;
/// Largest distance, per coordinate in metres, between a path waypoint and its node's position.
pub const WAYPOINT_TOLERANCE_M: f64 = 1e-6;

/// A broken semantic rule, saying where and what was wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ValidationError {
    /// A coordinate, cost, angle or coverage is NaN or infinite.
    #[error("{field} is {value}, not a finite number")]
    NonFinite {
        /// Which field, e.g. `nodes[3].x`.
        field: String,
        /// The value found.
        value: f64,
    },
    /// An edge has a negative cost.
    #[error("edges[{edge}] has negative cost {cost_m} m")]
    NegativeCost {
        /// Index of the edge in `edges`.
        edge: usize,
        /// The cost found, metres.
        cost_m: f64,
    },
    /// A latency in a reasoner status is negative.
    #[error("{field} is {value} ms, below zero")]
    NegativeLatency {
        /// Which field, e.g. `latency_ms_p95`.
        field: &'static str,
        /// The value found, milliseconds.
        value: f64,
    },
    /// Two graph nodes share an id.
    #[error("node id {id} appears more than once")]
    DuplicateNodeId {
        /// The repeated id.
        id: u32,
    },
    /// An edge names a node that is not in the graph.
    #[error("edges[{edge}] references node {id}, which is not in the graph")]
    UnknownEdgeNode {
        /// Index of the edge in `edges`.
        edge: usize,
        /// The missing node id.
        id: u32,
    },
    /// An edge joins a node to itself.
    #[error("edges[{edge}] is a self-loop on node {id}")]
    SelfLoop {
        /// Index of the edge in `edges`.
        edge: usize,
        /// The node at both ends.
        id: u32,
    },
    /// The graph's `robot_node` is not one of its nodes.
    #[error("robot_node {id} is not in the graph")]
    UnknownRobotNode {
        /// The missing node id.
        id: u32,
    },
    /// A list is longer than its limit (graph nodes or edges, path nodes, map cells).
    #[error("{what}: {count} exceed the limit of {max}")]
    TooMany {
        /// What was counted, e.g. `graph nodes`.
        what: &'static str,
        /// How many there are.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A text field is longer than its limit, in bytes of UTF-8.
    #[error("{field} is {len} bytes long, over the limit of {max}")]
    TextTooLong {
        /// Which field, e.g. `description`.
        field: &'static str,
        /// Its length, bytes.
        len: usize,
        /// The limit, bytes.
        max: usize,
    },
    /// A path has no node.
    #[error("path has no node")]
    EmptyPath,
    /// A path's waypoints are not one per node.
    #[error("path has {nodes} nodes but {waypoints} waypoints")]
    WaypointCountMismatch {
        /// `nodes.len()`.
        nodes: usize,
        /// `waypoints.len()`.
        waypoints: usize,
    },
    /// A status's coverage is outside 0–1.
    #[error("coverage {value} is outside 0-1")]
    CoverageOutOfRange {
        /// The coverage found.
        value: f64,
    },
    /// A map's resolution is not a positive finite number of metres.
    #[error("map resolution {value} m is not positive and finite")]
    BadResolution {
        /// The resolution found, metres.
        value: f64,
    },
    /// A map's cell count is not `width * height`.
    #[error("map of {width} x {height} has {cells} cells")]
    CellCountMismatch {
        /// `cells.len()`.
        cells: usize,
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
    },
    /// A map cell is outside -1..=100.
    #[error("cells[{index}] is {value}, outside -1..=100")]
    CellOutOfRange {
        /// Index of the cell in `cells`.
        index: usize,
        /// The value found.
        value: i8,
    },
    /// A path is for another robot than the graph it is checked against.
    #[error("path is for robot {path:?} but the graph is robot {graph:?}'s")]
    RobotMismatch {
        /// The path's robot id.
        path: String,
        /// The graph's robot id.
        graph: String,
    },
    /// A path answers another graph than the one it is checked against.
    #[error("path answers graph seq {got}, the graph has seq {want}")]
    StaleGraphSeq {
        /// The path's `graph_seq`.
        got: u64,
        /// The graph's `header.seq`.
        want: u64,
    },
    /// A path names a node that is not in the graph.
    #[error("path nodes[{index}] is {id}, which is not in the graph")]
    UnknownPathNode {
        /// Position in the path.
        index: usize,
        /// The missing node id.
        id: u32,
    },
    /// A path does not start where the robot is.
    #[error("path starts at node {first}, the robot is at node {robot_node}")]
    PathNotFromRobotNode {
        /// The path's first node.
        first: u32,
        /// The graph's `robot_node`.
        robot_node: u32,
    },
    /// Two consecutive path nodes are not joined by a graph edge.
    #[error("path nodes[{index}] = {from} and nodes[{}] = {to} are not joined by an edge", index + 1)]
    NotAdjacent {
        /// Position in the path of the first of the two.
        index: usize,
        /// The first node.
        from: u32,
        /// The next node.
        to: u32,
    },
    /// A path's target is a node with nothing left to explore.
    #[error("path ends at node {id}, which is already explored")]
    TargetExplored {
        /// The target node.
        id: u32,
    },
    /// A guidepost weight is outside its range (or not finite).
    #[error("guideposts.{field} is {value}, outside {min}-{max}")]
    WeightOutOfRange {
        /// The weight.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Smallest allowed.
        min: f64,
        /// Largest allowed.
        max: f64,
    },
    /// A waypoint is not at its node's position.
    #[error("waypoints[{index}] is {off_m} m from node {id}'s position")]
    WaypointMismatch {
        /// Position in the path.
        index: usize,
        /// The node it should be the position of.
        id: u32,
        /// Largest per-coordinate difference, metres.
        off_m: f64,
    },
}

fn finite(field: impl FnOnce() -> String, value: f64) -> Result<(), ValidationError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ValidationError::NonFinite { field: field(), value })
    }
}

fn at_most(what: &'static str, count: usize, max: usize) -> Result<(), ValidationError> {
    if count <= max { Ok(()) } else { Err(ValidationError::TooMany { what, count, max }) }
}

fn text(field: &'static str, s: &str, max: usize) -> Result<(), ValidationError> {
    let len = s.len();
    if len <= max { Ok(()) } else { Err(ValidationError::TextTooLong { field, len, max }) }
}

fn point(field: &str, p: &Point) -> Result<(), ValidationError> {
    finite(|| format!("{field}.x"), p.x)?;
    finite(|| format!("{field}.y"), p.y)
}

pub(crate) fn graph(g: &GlobalGraphMsg) -> Result<(), ValidationError> {
    at_most("graph nodes", g.nodes.len(), MAX_GRAPH_NODES)?;
    at_most("graph edges", g.edges.len(), MAX_GRAPH_EDGES)?;
    let mut ids = HashSet::with_capacity(g.nodes.len());
    for (i, n) in g.nodes.iter().enumerate() {
        finite(|| format!("nodes[{i}].x"), n.x)?;
        finite(|| format!("nodes[{i}].y"), n.y)?;
        if !ids.insert(n.id) {
            return Err(ValidationError::DuplicateNodeId { id: n.id });
        }
    }
    for (edge, e) in g.edges.iter().enumerate() {
        finite(|| format!("edges[{edge}].cost_m"), e.cost_m)?;
        if e.cost_m < 0.0 {
            return Err(ValidationError::NegativeCost { edge, cost_m: e.cost_m });
        }
        for id in [e.a, e.b] {
            if !ids.contains(&id) {
                return Err(ValidationError::UnknownEdgeNode { edge, id });
            }
        }
        if e.a == e.b {
            return Err(ValidationError::SelfLoop { edge, id: e.a });
        }
    }
    if !ids.contains(&g.robot_node) {
        return Err(ValidationError::UnknownRobotNode { id: g.robot_node });
    }
    Ok(())
}

pub(crate) fn path(p: &GlobalPathMsg) -> Result<(), ValidationError> {
    if p.nodes.is_empty() {
        return Err(ValidationError::EmptyPath);
    }
    at_most("path nodes", p.nodes.len(), MAX_PATH_NODES)?;
    if p.waypoints.len() != p.nodes.len() {
        return Err(ValidationError::WaypointCountMismatch {
            nodes: p.nodes.len(),
            waypoints: p.waypoints.len(),
        });
    }
    for (i, w) in p.waypoints.iter().enumerate() {
        point(&format!("waypoints[{i}]"), w)?;
    }
    text("strategy", &p.strategy, MAX_STRATEGY_BYTES)?;
    guideposts(&p.guideposts)
}

pub(crate) fn guideposts(w: &GuidepostWeights) -> Result<(), ValidationError> {
    let within = |field, value: f64, max: f64| {
        // NaN fails both comparisons, so it is rejected too.
        if (0.0..=max).contains(&value) {
            Ok(())
        } else {
            Err(ValidationError::WeightOutOfRange { field, value, min: 0.0, max })
        }
    };
    within(
        "utility_exponent",
        w.utility_exponent.into(),
        GuidepostWeights::MAX_UTILITY_EXPONENT.into(),
    )?;
    within("min_utility", w.min_utility.into(), GuidepostWeights::MAX_MIN_UTILITY.into())?;
    within("target_bonus", w.target_bonus.into(), GuidepostWeights::MAX_TARGET_BONUS.into())
}

pub(crate) fn env(e: &EnvironmentMsg) -> Result<(), ValidationError> {
    text("description", &e.description, MAX_DESCRIPTION_BYTES)
}

pub(crate) fn status(s: &StatusMsg) -> Result<(), ValidationError> {
    if let Some(value) = s.coverage {
        finite(|| "coverage".into(), value)?;
        if !(0.0..=1.0).contains(&value) {
            return Err(ValidationError::CoverageOutOfRange { value });
        }
    }
    point("pose", &s.pose)
}

pub(crate) fn reasoner_status(s: &ReasonerStatusMsg) -> Result<(), ValidationError> {
    for (field, v) in [
        ("latency_ms_p50", s.latency_ms_p50),
        ("latency_ms_p95", s.latency_ms_p95),
        ("latency_ms_max", s.latency_ms_max),
    ] {
        finite(|| field.into(), v)?;
        if v < 0.0 {
            return Err(ValidationError::NegativeLatency { field, value: v });
        }
    }
    at_most("reject reasons", s.rejected.len(), MAX_REJECT_REASONS)?;
    for r in &s.rejected {
        text("rejected.reason", &r.reason, MAX_REASON_BYTES)?;
    }
    text("strategy", &s.strategy, MAX_STATUS_STRATEGY_BYTES)
}

pub(crate) fn map(m: &MapUpdateMsg) -> Result<(), ValidationError> {
    if !(m.resolution_m.is_finite() && m.resolution_m > 0.0) {
        return Err(ValidationError::BadResolution { value: m.resolution_m });
    }
    point("origin", &m.origin)?;
    at_most("map cells", m.cells.len(), MAX_MAP_CELLS)?;
    if u64::from(m.width) * u64::from(m.height) != m.cells.len() as u64 {
        return Err(ValidationError::CellCountMismatch {
            cells: m.cells.len(),
            width: m.width,
            height: m.height,
        });
    }
    match m.cells.iter().position(|c| !(-1..=100).contains(c)) {
        Some(index) => Err(ValidationError::CellOutOfRange { index, value: m.cells[index] }),
        None => Ok(()),
    }
}

pub(crate) fn pose(p: &PoseMsg) -> Result<(), ValidationError> {
    finite(|| "x".into(), p.x)?;
    finite(|| "y".into(), p.y)?;
    finite(|| "yaw".into(), p.yaw)
}

pub(crate) fn waypoint(w: &WaypointMsg) -> Result<(), ValidationError> {
    finite(|| "x".into(), w.x)?;
    finite(|| "y".into(), w.y)
}

/// Checks that `path` is one the robot can follow on `graph`, the graph it answers.
///
/// Both messages must pass their own rules; then the path must be for the graph's robot, answer
/// this graph (`graph_seq == graph.header.seq`), name only the graph's nodes, start at its
/// `robot_node`, step only along its edges (edges are undirected), end at an unexplored node,
/// and give each node's position as its waypoint (within [`WAYPOINT_TOLERANCE_M`]).
///
/// # Errors
/// The first rule broken, as a [`ValidationError`].
pub fn check_path_against_graph(
    path: &GlobalPathMsg,
    graph: &GlobalGraphMsg,
) -> Result<(), ValidationError> {
    self::graph(graph)?;
    self::path(path)?;
    if path.header.robot_id != graph.header.robot_id {
        return Err(ValidationError::RobotMismatch {
            path: path.header.robot_id.clone(),
            graph: graph.header.robot_id.clone(),
        });
    }
    if path.graph_seq != graph.header.seq {
        return Err(ValidationError::StaleGraphSeq { got: path.graph_seq, want: graph.header.seq });
    }
    let nodes: HashMap<u32, _> = graph.nodes.iter().map(|n| (n.id, n)).collect();
    let mut steps = Vec::with_capacity(path.nodes.len());
    for (index, (&id, w)) in path.nodes.iter().zip(&path.waypoints).enumerate() {
        let node = nodes.get(&id).ok_or(ValidationError::UnknownPathNode { index, id })?;
        let off_m = (w.x - node.x).abs().max((w.y - node.y).abs());
        if off_m.is_nan() || off_m > WAYPOINT_TOLERANCE_M {
            return Err(ValidationError::WaypointMismatch { index, id, off_m });
        }
        steps.push(*node);
    }
    let (first, last) = match (steps.first(), steps.last()) {
        (Some(first), Some(last)) => (first, last),
        _ => return Err(ValidationError::EmptyPath),
    };
    if first.id != graph.robot_node {
        return Err(ValidationError::PathNotFromRobotNode {
            first: first.id,
            robot_node: graph.robot_node,
        });
    }
    let edges: HashSet<(u32, u32)> =
        graph.edges.iter().map(|e| (e.a.min(e.b), e.a.max(e.b))).collect();
    for (index, pair) in path.nodes.windows(2).enumerate() {
        let (from, to) = (pair[0], pair[1]);
        if !edges.contains(&(from.min(to), from.max(to))) {
            return Err(ValidationError::NotAdjacent { index, from, to });
        }
    }
    if last.explored {
        return Err(ValidationError::TargetExplored { id: last.id });
    }
    Ok(())
}
