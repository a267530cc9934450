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

/// When the global graph is worth (re)sending: after a refresh, a meaningful change, or every
/// [`RESEND_EVERY`](GraphSchedule::RESEND_EVERY) decisions (so a reasoner that just started
/// gets one soon). Shared by the Zenoh link and the inline reasoner.
#[derive(Debug, Clone)]
pub struct GraphSchedule {
    robot: String,
    seq: u64,
    last_sent: Option<(GlobalGraphMsg, u64)>,
    refreshes_seen: u32,
}

impl GraphSchedule {
    /// Decisions after which an unchanged graph is sent again.
    pub const RESEND_EVERY: u64 = 10;

    /// A schedule for `robot` that has sent nothing yet.
    pub fn new(robot: &str) -> Self {
        Self { robot: robot.into(), seq: 0, last_sent: None, refreshes_seen: 0 }
    }

    /// The message to send now for `g`, if one is due; it counts as sent.
    pub fn due(
        &mut self,
        g: &GlobalGraph,
        refreshes: u32,
        decision: u64,
        stamp_ms: u64,
    ) -> Option<GlobalGraphMsg> {
        let candidate = to_msg(g, &self.robot, self.seq + 1, stamp_ms);
        let due = match &self.last_sent {
            None => true,
            Some((old, at)) => {
                refreshes != self.refreshes_seen
                    || changed_meaningfully(old, &candidate)
                    || decision >= at + Self::RESEND_EVERY
            }
        };
        if !due {
            return None;
        }
        self.seq += 1;
        self.refreshes_seen = refreshes;
        self.last_sent = Some((candidate.clone(), decision));
        Some(candidate)
    }
}
