//! A reasoner's answer as a path message ready to publish: the nodes of a path, their
//! positions, the strategy's name and guidepost weights, checked against the graph it answers
//! before anyone sees it.
//!
//! [`answer`] is the heuristic reasoner's whole reply — [`plan`] then [`path_msg`] — pure and
//! synchronous: the service publishes it, and the robot agent runs it inline in its own
//! decision loop. The stamp is passed in, so an inline reply is the same every run.

use crate::heuristic::{HeuristicWeights, Memory, plan};
use fare_protocol::error::error_line;
use fare_protocol::validate::check_path_against_graph;
use fare_protocol::{GlobalGraphMsg, GlobalPathMsg, GuidepostWeights, Header, PathSource, Point};
use std::collections::HashMap;

/// What a path message says besides its nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signature<'a> {
    /// Name of the strategy in force (echoed to the robot).
    pub strategy: &'a str,
    /// How the robot should turn the path into guideposts.
    pub guideposts: GuidepostWeights,
    /// Who chose the path.
    pub source: PathSource,
}

/// A path message over `nodes` of `graph`, the `seq`-th the reasoner sends this robot, made at
/// `stamp_ms`; `None` (logged) if it fails [`check_path_against_graph`].
pub fn path_msg(
    graph: &GlobalGraphMsg,
    nodes: Vec<u32>,
    sig: Signature<'_>,
    seq: u64,
    stamp_ms: u64,
) -> Option<GlobalPathMsg> {
    let pos: HashMap<u32, Point> =
        graph.nodes.iter().map(|n| (n.id, Point { x: n.x, y: n.y })).collect();
    let path = GlobalPathMsg {
        header: Header::new(graph.header.robot_id.clone(), seq, stamp_ms),
        graph_seq: graph.header.seq,
        waypoints: nodes.iter().map(|id| pos.get(id).copied().unwrap_or_default()).collect(),
        nodes,
        strategy: sig.strategy.to_string(),
        source: sig.source,
        guideposts: sig.guideposts,
    };
    match check_path_against_graph(&path, graph) {
        Ok(()) => Some(path),
        Err(e) => {
            tracing::error!(robot = %graph.header.robot_id, source = ?sig.source, "invalid path, not published: {}", error_line(&e));
            None
        }
    }
}

/// The heuristic reasoner's answer to `graph` with `weights` under the strategy named
/// `strategy`, checked against the graph: synchronous and deterministic. `None` when nothing
/// unexplored is reachable.
pub fn answer(
    graph: &GlobalGraphMsg,
    memory: &Memory,
    weights: &HeuristicWeights,
    strategy: &str,
    seq: u64,
    stamp_ms: u64,
) -> Option<GlobalPathMsg> {
    let nodes = plan(graph, memory, weights)?;
    let sig = Signature { strategy, guideposts: weights.guideposts, source: PathSource::Heuristic };
    path_msg(graph, nodes, sig, seq, stamp_ms)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::{GraphEdge, GraphNode};

    #[test]
    fn an_answer_is_checked_and_signed() {
        let node = |id, explored| GraphNode {
            id,
            x: f64::from(id),
            y: 0.0,
            utility: 4,
            explored,
            members: 2,
        };
        let g = GlobalGraphMsg {
            header: Header::new("r", 3, 0),
            robot_node: 0,
            nodes: vec![node(0, true), node(1, false)],
            edges: vec![GraphEdge { a: 0, b: 1, cost_m: 1.0 }],
        };
        let w = HeuristicWeights::default();
        let p = answer(&g, &Memory::default(), &w, "s", 9, 77).unwrap();
        assert_eq!((p.nodes.as_slice(), p.graph_seq, p.header.seq), (&[0, 1][..], 3, 9));
        assert_eq!((p.header.stamp_ms, p.strategy.as_str()), (77, "s"));
        assert_eq!(p.guideposts, w.guideposts);
        // A path that is not a path of the graph is never made.
        let sig = Signature { strategy: "s", guideposts: w.guideposts, source: PathSource::Llm };
        assert!(path_msg(&g, vec![1, 0], sig, 10, 0).is_none());
    }
}
