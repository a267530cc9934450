//! The global belief graph as a wire message, and when it is worth sending again.

use crate::communities::GlobalGraph;
use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header, PROTOCOL_VERSION};

/// The message for `g`, with header fields filled in.
pub fn to_msg(g: &GlobalGraph, robot_id: &str, seq: u64, stamp_ms: u64) -> GlobalGraphMsg {
    GlobalGraphMsg {
        header: Header { version: PROTOCOL_VERSION, robot_id: robot_id.to_string(), seq, stamp_ms },
        robot_node: g.robot.0,
        nodes: g
            .nodes
            .iter()
            .map(|n| GraphNode {
                id: n.id.0,
                x: n.pos.x,
                y: n.pos.y,
                utility: n.utility,
                explored: n.explored,
                members: n.members.len() as u32,
            })
            .collect(),
        edges: g.edges.iter().map(|e| GraphEdge { a: e.a.0, b: e.b.0, cost_m: e.cost_m }).collect(),
    }
}

/// Whether `new` differs from `old` in anything the reasoner decides on: nodes, edges,
/// explored flags or the robot's node (utilities alone changing by a little do not count).
pub fn changed_meaningfully(old: &GlobalGraphMsg, new: &GlobalGraphMsg) -> bool {
    old.robot_node != new.robot_node
        || old.nodes.len() != new.nodes.len()
        || old.edges.len() != new.edges.len()
        || old
            .nodes
            .iter()
            .zip(&new.nodes)
            .any(|(a, b)| a.id != b.id || a.explored != b.explored || a.members != b.members)
        || old.edges.iter().zip(&new.edges).any(|(a, b)| (a.a, a.b) != (b.a, b.b))
}
