//! `graph.json`: G_t, its Louvain communities and modularity, and the global graph exactly as
//! the robot publishes it to the reasoner (the wire message, [`to_msg`]), with how each global
//! node was made. External tools (the networkx checks, the prompt tests) read this file.

use crate::error::{Error, Result};
use fare_agent::communities::{GlobalGraph, community_shares, edge_count};
use fare_agent::decision::Agent;
use fare_agent::link::graph_msg::to_msg;
use fare_protocol::{GlobalGraphMsg, encode};
use serde::Serialize;
use std::path::Path;

/// A viewpoint of G_t.
#[derive(Debug, Serialize)]
pub struct JsonNode {
    /// Viewpoint id.
    pub id: u32,
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Utility the planner sees.
    pub utility: u32,
}

/// What the wire message leaves out of a global node: how it was made.
#[derive(Debug, Serialize)]
pub struct GlobalNodeDetail {
    /// Global id (as in `global_graph.nodes`).
    pub id: u32,
    /// The member viewpoint used as centroid.
    pub viewpoint: u32,
    /// Indices into `communities`: the kept one, then the merged ones.
    pub communities: Vec<usize>,
}

/// Everything in `graph.json`.
#[derive(Debug, Serialize)]
pub struct GraphExport {
    /// World name.
    pub world: String,
    /// World seed.
    pub seed: u64,
    /// Decisions explored before the export.
    pub steps: u32,
    /// The robot's viewpoint.
    pub robot: u32,
    /// G_t's viewpoints.
    pub nodes: Vec<JsonNode>,
    /// G_t's edges (viewpoint id pairs, each once).
    pub edges: Vec<[u32; 2]>,
    /// Louvain communities before pruning (viewpoint ids).
    pub communities: Vec<Vec<u32>>,
    /// Total modularity Q (eq. 6, the fraction networkx's `modularity` computes).
    pub modularity: f64,
    /// Each community's share of Q, same order (the paper's Q(c) divided by 2m); they sum to
    /// `modularity`.
    pub community_q: Vec<f64>,
    /// Indices of the kept communities, highest Q(c) first.
    pub kept: Vec<usize>,
    /// The global graph as published on `fare/<robot>/graph` (robot id `robot`, seq 1).
    pub global_graph: GlobalGraphMsg,
    /// Per global node, what the message leaves out, in the message's node order.
    pub global_detail: Vec<GlobalNodeDetail>,
    /// Bytes of the encoded message on the wire; `None` when it does not encode (too large, or
    /// an edge without a finite cost), so the robot would not send it.
    pub message_bytes: Option<usize>,
}

impl GraphExport {
    /// Collects the export from an agent and its current global graph.
    pub fn new(world: &str, seed: u64, steps: u32, agent: &Agent, g: &GlobalGraph) -> Self {
        let a = &g.analysis;
        let msg = to_msg(g, "robot", 1, 0);
        let nodes = a
            .nodes
            .iter()
            .map(|&n| {
                let v = agent.model.graph.node(n);
                let utility = agent.model.utility.value(n);
                JsonNode { id: n.0, x: v.pos.x, y: v.pos.y, utility }
            })
            .collect();
        let edges = a
            .adjacency
            .iter()
            .enumerate()
            .flat_map(|(u, nb)| {
                nb.iter()
                    .filter(move |&&v| v as usize > u)
                    .map(move |&v| [a.nodes[u].0, a.nodes[v as usize].0])
            })
            .collect();
        let message_bytes = encode(&msg).ok().map(|b| b.len());
        GraphExport {
            world: world.to_string(),
            seed,
            steps,
            robot: agent.robot().0,
            nodes,
            edges,
            communities: a
                .communities()
                .into_iter()
                .map(|c| c.into_iter().map(|n| n.0).collect())
                .collect(),
            modularity: a.modularity,
            community_q: community_shares(&a.terms, edge_count(&a.adjacency)),
            kept: a.kept.clone(),
            global_detail: g
                .nodes
                .iter()
                .map(|n| GlobalNodeDetail {
                    id: n.id.0,
                    viewpoint: n.viewpoint.0,
                    communities: n.communities.clone(),
                })
                .collect(),
            global_graph: msg,
            message_bytes,
        }
    }

    /// Writes the export as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).map_err(|e| Error::write(path, e))?;
        std::fs::write(path, text).map_err(|e| Error::write(path, e))
    }
}
