//! The reasoner service loop: graphs in on `fare/*/graph`, paths out on `fare/<robot>/path`.
//!
//! One service serves many robots: it keeps a [`Memory`] per robot id (taken from the key),
//! declares the liveliness token `fare/<robot>/alive/reasoner` for every robot it serves, and
//! answers each graph with the heuristic reasoner. A payload that does not decode, or whose
//! robot id disagrees with its key, is logged, counted and dropped. A path is published only
//! after it has been checked against the graph it answers.

use crate::heuristic::{HeuristicWeights, Memory, plan};
use fare_protocol::codec::{decode, encode};
use fare_protocol::validate::check_path_against_graph;
use fare_protocol::{
    GlobalGraphMsg, GlobalPathMsg, Header, PROTOCOL_VERSION, PathSource, Point, keys,
};
use std::collections::HashMap;
use std::time::{SystemTime, UNIX_EPOCH};
use tokio::sync::watch;
use zenoh::liveliness::LivelinessToken;

/// How the service answers.
#[derive(Debug, Clone, PartialEq)]
pub struct ServiceConfig {
    /// Name of the strategy, echoed in every path.
    pub strategy: String,
    /// Weights of the heuristic reasoner.
    pub weights: HeuristicWeights,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        Self { strategy: "heuristic-default".into(), weights: HeuristicWeights::default() }
    }
}

/// Counters of a service run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ServiceStats {
    /// Graphs decoded and answered or found without an unexplored node.
    pub graphs: u64,
    /// Paths published.
    pub paths: u64,
    /// Payloads rejected (malformed, oversized, wrong version, key/id mismatch).
    pub rejected: u64,
    /// Robots served.
    pub robots: u64,
}

struct RobotState {
    memory: Memory,
    seq: u64,
    _token: LivelinessToken,
}

/// Milliseconds since the UNIX epoch on this machine's clock.
pub fn now_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64)
}

/// Answers one graph: the heuristic path, checked against the graph. `None` when nothing
/// unexplored is reachable.
pub fn answer(
    graph: &GlobalGraphMsg,
    memory: &Memory,
    cfg: &ServiceConfig,
    seq: u64,
) -> Option<GlobalPathMsg> {
    let nodes = plan(graph, memory, &cfg.weights)?;
    let pos: HashMap<u32, Point> =
        graph.nodes.iter().map(|n| (n.id, Point { x: n.x, y: n.y })).collect();
    let path = GlobalPathMsg {
        header: Header {
            version: PROTOCOL_VERSION,
            robot_id: graph.header.robot_id.clone(),
            seq,
            stamp_ms: now_ms(),
        },
        graph_seq: graph.header.seq,
        waypoints: nodes.iter().map(|id| pos[id]).collect(),
        nodes,
        strategy: cfg.strategy.clone(),
        source: PathSource::Heuristic,
    };
    match check_path_against_graph(&path, graph) {
        Ok(()) => Some(path),
        Err(e) => {
            tracing::error!(robot = %graph.header.robot_id, "heuristic produced an invalid path, not published: {e}");
            None
        }
    }
}

/// Serves until `shutdown` turns true (or its sender is dropped).
pub async fn serve(
    session: zenoh::Session,
    cfg: ServiceConfig,
    mut shutdown: watch::Receiver<bool>,
) -> zenoh::Result<ServiceStats> {
    let sub = session.declare_subscriber(keys::ALL_GRAPHS).await?;
    if *shutdown.borrow() {
        return Ok(ServiceStats::default());
    }
    let mut robots: HashMap<String, RobotState> = HashMap::new();
    let mut stats = ServiceStats::default();
    tracing::info!(key = keys::ALL_GRAPHS, "reasoner serving");
    loop {
        let sample = tokio::select! {
            s = sub.recv_async() => match s { Ok(s) => s, Err(_) => break },
            _ = shutdown.changed() => break,
        };
        if *shutdown.borrow() {
            break;
        }
        let key = sample.key_expr().as_str().to_string();
        let Some(robot) = keys::robot_of(&key).map(str::to_string) else {
            stats.rejected += 1;
            tracing::warn!(%key, "graph on a key without a robot id, dropped");
            continue;
        };
        let bytes = sample.payload().to_bytes();
        let graph: GlobalGraphMsg = match decode(&bytes) {
            Ok(g) => g,
            Err(e) => {
                stats.rejected += 1;
                tracing::warn!(%robot, bytes = bytes.len(), "rejected graph: {e}");
                continue;
            }
        };
        if graph.header.robot_id != robot {
            stats.rejected += 1;
            tracing::warn!(%robot, claimed = %graph.header.robot_id, "graph's robot id does not match its key, dropped");
            continue;
        }
        stats.graphs += 1;
        if !robots.contains_key(&robot) {
            let token = session.liveliness().declare_token(keys::reasoner_alive(&robot)).await?;
            tracing::info!(%robot, "serving a new robot");
            robots.insert(
                robot.clone(),
                RobotState { memory: Memory::default(), seq: 0, _token: token },
            );
            stats.robots += 1;
        }
        let Some(state) = robots.get_mut(&robot) else { continue };
        state.seq += 1;
        let Some(path) = answer(&graph, &state.memory, &cfg, state.seq) else {
            tracing::debug!(%robot, "no unexplored global node reachable");
            continue;
        };
        match encode(&path) {
            Ok(payload) => {
                session.put(keys::path(&robot), payload).await?;
                state.memory.record(graph.robot_node, &path.nodes);
                stats.paths += 1;
                tracing::debug!(%robot, graph_seq = graph.header.seq, nodes = ?path.nodes, "path published");
            }
            Err(e) => tracing::error!(%robot, "could not encode path: {e}"),
        }
    }
    tracing::info!(?stats, "reasoner stopped");
    Ok(stats)
}
