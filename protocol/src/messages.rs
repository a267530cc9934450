//! The messages that cross the robot ↔ reasoner link and the hardware adapter link.
//!
//! Plain serde types with public fields: build them directly, then [`encode`](crate::encode).
//! Each struct's doc gives its key, its wire layout and its size limit. The layout is bincode 2's
//! `config::standard()`: fields in declaration order, integers as varints (one byte below 251),
//! `f64` as 8 little-endian bytes, `i8` and `bool` as one byte, a `String` or `Vec` as a varint
//! length then its elements, an `Option` as a tag byte (0 or 1) then the value, an enum as a
//! varint variant index.
//!
//! Positions are metres in the world frame (x east/right, y north/up, the map's frame), angles
//! radians counter-clockwise from +x, times milliseconds since the UNIX epoch on the sender's
//! clock.

use serde::{Deserialize, Serialize};

use crate::PROTOCOL_VERSION;

/// Carried first by every message.
///
/// Layout: `version` varint, `robot_id` string, `seq` varint, `stamp_ms` varint (5–84 bytes;
/// a current `stamp_ms` takes 9).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Header {
    /// Protocol version of the sender; a receiver rejects any but [`PROTOCOL_VERSION`].
    pub version: u16,
    /// Robot the message is about (1–64 characters of `[A-Za-z0-9_-]`); the same id as in the
    /// key.
    pub robot_id: String,
    /// Sender's sequence number, increasing by one per message of this kind and robot.
    pub seq: u64,
    /// Time the message was made, milliseconds since the UNIX epoch, sender clock.
    pub stamp_ms: u64,
}

impl Header {
    /// A header of the current [`PROTOCOL_VERSION`].
    pub fn new(robot_id: impl Into<String>, seq: u64, stamp_ms: u64) -> Self {
        Self { version: PROTOCOL_VERSION, robot_id: robot_id.into(), seq, stamp_ms }
    }

    /// A header stamped now on this machine's clock ([`now_ms`]).
    pub fn now(robot_id: impl Into<String>, seq: u64) -> Self {
        Self::new(robot_id, seq, now_ms())
    }
}

/// Milliseconds since the UNIX epoch on this machine's clock (0 for a clock set before it):
/// the `stamp_ms` of a message sent now.
pub fn now_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// A position in the world frame.
///
/// Layout: `x`, `y` as `f64` (16 bytes).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// Metres, world frame.
    pub x: f64,
    /// Metres, world frame.
    pub y: f64,
}

impl Point {
    /// The point `(x, y)`.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
}

/// The robot's pruned global belief graph, for the reasoner to plan on.
///
/// Key: `fare/<robot>/graph` (robot → reasoner, see [`keys::graph`](crate::keys::graph)).
/// Layout: header, `robot_node` varint, `nodes` (varint count, then per node `id` varint, `x`,
/// `y` f64, `utility` varint, `explored` byte, `members` varint: 20–32 bytes), `edges` (varint
/// count, then per edge `a`, `b` varint, `cost_m` f64: 10–18 bytes).
/// Limit: 256 KiB encoded, at most [`MAX_GRAPH_NODES`](crate::validate::MAX_GRAPH_NODES) nodes
/// and [`MAX_GRAPH_EDGES`](crate::validate::MAX_GRAPH_EDGES) edges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalGraphMsg {
    /// Common header; `seq` is what a [`GlobalPathMsg::graph_seq`] answers.
    pub header: Header,
    /// Id of the node the robot is at (or nearest to); must be one of `nodes`.
    pub robot_node: u32,
    /// Graph nodes, ids unique.
    pub nodes: Vec<GraphNode>,
    /// Undirected edges between `nodes`.
    pub edges: Vec<GraphEdge>,
}

/// A node of the [`GlobalGraphMsg`]: a viewpoint, or a cluster of viewpoints after pruning.
///
/// Layout: `id` varint, `x`, `y` f64, `utility` varint, `explored` byte, `members` varint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphNode {
    /// Global node id, stable across graphs of one robot for as long as the node lives.
    pub id: u32,
    /// Metres, world frame.
    pub x: f64,
    /// Metres, world frame.
    pub y: f64,
    /// Number of frontier cells observable from the node (paper eq. 3); 0 once explored.
    pub utility: u32,
    /// Whether nothing is left to observe from the node; a path must end at an unexplored one.
    pub explored: bool,
    /// Number of viewpoints merged into this node by pruning (1 for an unpruned node).
    pub members: u32,
}

/// An undirected edge of the [`GlobalGraphMsg`].
///
/// Layout: `a`, `b` varint, `cost_m` f64.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraphEdge {
    /// Id of one end node.
    pub a: u32,
    /// Id of the other end node (not `a`).
    pub b: u32,
    /// Travel cost between the ends, metres of collision-free path; finite and non-negative.
    pub cost_m: f64,
}

/// Who chose a [`GlobalPathMsg`].
///
/// Layout: varint variant index (`Heuristic` 0, `Llm` 1, `RuleFallback` 2), one byte. New
/// variants go at the end so that older indices keep their meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PathSource {
    /// The reasoner's own heuristic: no LLM is configured, or its answer is still pending.
    Heuristic,
    /// The LLM's choice, checked against the graph.
    Llm,
    /// The heuristic's answer given in place of an LLM answer that failed or was refused
    /// (after its retry): timeout, HTTP error, truncated or invalid path.
    RuleFallback,
}

/// A global path the reasoner proposes to the robot.
///
/// Key: `fare/<robot>/path` (reasoner → robot, see [`keys::path`](crate::keys::path)).
/// Layout: header, `graph_seq` varint, `nodes` (varint count, then varints), `waypoints` (varint
/// count, then 16 bytes each), `strategy` string, `source` one byte, `guideposts` (4-byte
/// float, varint, 4-byte float).
/// Limit: 16 KiB encoded, 1 to [`MAX_PATH_NODES`](crate::validate::MAX_PATH_NODES) nodes, a
/// strategy of at most [`MAX_STRATEGY_BYTES`](crate::validate::MAX_STRATEGY_BYTES) bytes.
/// [`check_path_against_graph`](crate::check_path_against_graph) ties it to the graph it answers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GlobalPathMsg {
    /// Common header; `robot_id` is the robot the path is for.
    pub header: Header,
    /// `header.seq` of the [`GlobalGraphMsg`] this path was planned on.
    pub graph_seq: u64,
    /// Global node ids from the robot's node (first) to the target (last), each adjacent to the
    /// next by a graph edge.
    pub nodes: Vec<u32>,
    /// Positions of `nodes`, one per node, metres in the world frame, for clients that do not
    /// hold the graph.
    pub waypoints: Vec<Point>,
    /// Free text naming or explaining the strategy (for logs and displays), UTF-8.
    pub strategy: String,
    /// Who chose the path.
    pub source: PathSource,
    /// How the robot turns this path into guideposts: the strategy's local side.
    pub guideposts: GuidepostWeights,
}

/// How the robot picks the viewpoint its guideposts lead to while it follows a path: the
/// frontier viewpoint with the best `utility^utility_exponent / path metres`, those inside the
/// path's target global node weighted by `1 + target_bonus`, among the viewpoints with at
/// least `min_utility` (all of them when none has that much).
///
/// The reasoner sets these from its exploration strategy, so an environment-conditioned
/// strategy reaches the robot's fast policy through its guideposts; valid ranges are checked
/// on decode (see [`GuidepostWeights::check`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuidepostWeights {
    /// Exponent of a viewpoint's utility, 0–4 (1 = gain per metre; 2 = chase large unknown
    /// areas and let small shadows be seen on the way).
    pub utility_exponent: f32,
    /// Viewpoints seeing fewer frontier points than this wait until nothing bigger is left,
    /// 0–10 000 (0 = none wait).
    pub min_utility: u32,
    /// Extra weight of viewpoints inside the path's target global node, 0–10.
    pub target_bonus: f32,
}

impl GuidepostWeights {
    /// Utility per metre, no waiting, no pull to the target: the robot's own frontier choice
    /// (the `greedy` planner's rule), used when no path is followed.
    pub const FRONTIER: Self = Self { utility_exponent: 1.0, min_utility: 0, target_bonus: 0.0 };

    /// Largest [`utility_exponent`](Self::utility_exponent).
    pub const MAX_UTILITY_EXPONENT: f32 = 4.0;
    /// Largest [`min_utility`](Self::min_utility).
    pub const MAX_MIN_UTILITY: u32 = 10_000;
    /// Largest [`target_bonus`](Self::target_bonus).
    pub const MAX_TARGET_BONUS: f32 = 10.0;

    /// Whether every field is in its range (what decoding a path checks).
    pub fn check(&self) -> Result<(), crate::ValidationError> {
        crate::validate::guideposts(self)
    }
}

impl Default for GuidepostWeights {
    /// The frontier rule with a small pull to the path's target.
    fn default() -> Self {
        Self { target_bonus: 0.25, ..Self::FRONTIER }
    }
}

/// A natural-language description of the environment, for the reasoner's prompt.
///
/// Key: `fare/<robot>/env` (robot → reasoner, see [`keys::env`](crate::keys::env)).
/// Layout: header, `description` string.
/// Limit: 16 KiB encoded, a description of at most
/// [`MAX_DESCRIPTION_BYTES`](crate::validate::MAX_DESCRIPTION_BYTES) bytes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EnvironmentMsg {
    /// Common header.
    pub header: Header,
    /// What the environment is (e.g. "an office floor with a long corridor"), UTF-8.
    pub description: String,
}

/// Whether the robot is following the reasoner's guidance.
///
/// Layout: varint variant index (`Guided` 0, `Fallback` 1), one byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GuidanceMode {
    /// Following a global path from the reasoner.
    Guided,
    /// Deciding alone (no fresh path, or the reasoner is gone).
    Fallback,
}

/// The robot agent's telemetry.
///
/// Key: `fare/<robot>/status` (robot → anyone, see [`keys::status`](crate::keys::status)).
/// Layout: header, `mode` one byte, five counters as varints, `coverage` tag byte then f64,
/// `pose` 16 bytes.
/// Limit: 4 KiB encoded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusMsg {
    /// Common header.
    pub header: Header,
    /// Current guidance mode.
    pub mode: GuidanceMode,
    /// Decisions taken since the agent started.
    pub decisions: u64,
    /// Decisions taken while [`GuidanceMode::Guided`].
    pub guided_steps: u64,
    /// Decisions taken while [`GuidanceMode::Fallback`].
    pub fallback_steps: u64,
    /// Number of changes of mode since the agent started.
    pub mode_switches: u64,
    /// Global paths received (and accepted) since the agent started.
    pub paths_received: u64,
    /// Explored fraction of the reachable free area, 0–1, when known (simulation).
    pub coverage: Option<f64>,
    /// Robot position, metres, world frame.
    pub pose: Point,
}

/// One reason the reasoner refused or lost LLM answers, and how often.
///
/// Layout: `reason` string, `count` varint.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RejectCount {
    /// Short snake_case reason, e.g. `unknown_id`, `not_adjacent`, `timeout` (≤ 64 bytes).
    pub reason: String,
    /// Answers lost for that reason since the reasoner started serving this robot.
    pub count: u64,
}

/// The reasoner's telemetry for one robot: its LLM calls and the paths it published.
///
/// Key: `fare/<robot>/status/reasoner` (reasoner → anyone, see
/// [`keys::reasoner_status`](crate::keys::reasoner_status)).
/// Layout: header, nine counters as varints, `latency_ms_p50`, `latency_ms_p95`,
/// `latency_ms_max` f64, `rejected` (varint count, then [`RejectCount`]s), `strategy` string.
/// Limit: 4 KiB encoded, at most [`MAX_REJECT_REASONS`](crate::validate::MAX_REJECT_REASONS)
/// reasons.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReasonerStatusMsg {
    /// Common header (`seq` counts this robot's reasoner status messages).
    pub header: Header,
    /// HTTP requests sent to the LLM server (retries included).
    pub llm_calls: u64,
    /// LLM answers that were valid paths.
    pub llm_valid: u64,
    /// Retries sent after a refused answer.
    pub llm_retries: u64,
    /// Requests that ran past their timeout.
    pub llm_timeouts: u64,
    /// Prompt tokens over all calls, as the server reported them.
    pub prompt_tokens: u64,
    /// Completion tokens over all calls, as the server reported them.
    pub completion_tokens: u64,
    /// Paths published that the LLM chose.
    pub paths_llm: u64,
    /// Paths published from the heuristic while no LLM answer was due.
    pub paths_heuristic: u64,
    /// Heuristic paths published because the LLM's answer failed.
    pub paths_rule_fallback: u64,
    /// Median LLM call latency, milliseconds (0 before the first call).
    pub latency_ms_p50: f64,
    /// 95th-percentile LLM call latency, milliseconds.
    pub latency_ms_p95: f64,
    /// Slowest LLM call, milliseconds.
    pub latency_ms_max: f64,
    /// Refused or lost answers by reason.
    pub rejected: Vec<RejectCount>,
    /// Name of the strategy in force for this robot.
    pub strategy: String,
}

/// An occupancy grid from the hardware adapter (a ROS `nav_msgs/OccupancyGrid` in spirit).
///
/// Key: `fare/<robot>/map` (adapter → robot agent, see [`keys::map`](crate::keys::map)).
/// Layout: header, `resolution_m` f64, `origin` 16 bytes, `width`, `height` varints, `cells`
/// (varint count, then one byte per cell).
/// Limit: 8 MiB encoded, at most [`MAX_MAP_CELLS`](crate::validate::MAX_MAP_CELLS) cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapUpdateMsg {
    /// Common header.
    pub header: Header,
    /// Side of a square cell, metres; finite and positive.
    pub resolution_m: f64,
    /// World-frame position of the lower-left corner of the lower-left cell, metres.
    pub origin: Point,
    /// Cells per row (along +x).
    pub width: u32,
    /// Rows (along +y).
    pub height: u32,
    /// `width * height` cells, row-major from the lower-left cell (index `row * width + col`),
    /// ROS OccupancyGrid values: -1 unknown, 0 free … 100 occupied (probability in percent).
    pub cells: Vec<i8>,
}

/// The robot's pose from the hardware adapter.
///
/// Key: `fare/<robot>/pose` (adapter → robot agent, see [`keys::pose`](crate::keys::pose)).
/// Layout: header, `x`, `y`, `yaw` f64.
/// Limit: 1 KiB encoded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseMsg {
    /// Common header.
    pub header: Header,
    /// Metres, world frame.
    pub x: f64,
    /// Metres, world frame.
    pub y: f64,
    /// Heading, radians counter-clockwise from +x, world frame.
    pub yaw: f64,
}

/// The next waypoint for the hardware adapter to drive to.
///
/// Key: `fare/<robot>/waypoint` (robot agent → adapter, see
/// [`keys::waypoint`](crate::keys::waypoint)).
/// Layout: header, `node` varint, `x`, `y` f64.
/// Limit: 1 KiB encoded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointMsg {
    /// Common header.
    pub header: Header,
    /// Viewpoint-graph node id the waypoint is.
    pub node: u32,
    /// Metres, world frame.
    pub x: f64,
    /// Metres, world frame.
    pub y: f64,
}
