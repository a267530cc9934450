//! `graph.json`: G_t, its Louvain communities and modularity, and the global graph as
//! published to the reasoner. External tools (the networkx checks) read this file.

use crate::communities::{GlobalGraph, community_shares, edge_count};
use crate::decision::Agent;
use crate::error::{Error, Result};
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

/// A global node as the reasoner sees it (the prompt-sized view).
#[derive(Debug, Serialize)]
pub struct PromptNode {
    /// Global id.
    pub id: u32,
    /// Centroid position, metres, rounded to 0.1 m.
    pub x: f64,
    /// Centroid position, metres, rounded to 0.1 m.
    pub y: f64,
    /// Summed utility.
    pub utility: u32,
    /// No utility left.
    pub explored: bool,
}

/// A global edge as the reasoner sees it.
#[derive(Debug, Serialize)]
pub struct PromptEdge {
    /// One end.
    pub a: u32,
    /// Other end.
    pub b: u32,
    /// Path length, metres, rounded to 0.1 m.
    pub cost: f64,
}

/// The global graph in prompt form: the nodes and edges the reasoner gets.
#[derive(Debug, Serialize)]
pub struct PromptGraph {
    /// Where the robot is.
    pub robot: u32,
    /// Global nodes.
    pub nodes: Vec<PromptNode>,
    /// Global edges.
    pub edges: Vec<PromptEdge>,
}

fn r1(v: f64) -> f64 {
    (v * 10.0).round() / 10.0
}

impl PromptGraph {
    /// The prompt view of `g`.
    pub fn of(g: &GlobalGraph) -> Self {
        PromptGraph {
            robot: g.robot.0,
            nodes: g
                .nodes
                .iter()
                .map(|n| PromptNode {
                    id: n.id.0,
                    x: r1(n.pos.x),
                    y: r1(n.pos.y),
                    utility: n.utility,
                    explored: n.explored,
                })
                .collect(),
            edges: g
                .edges
                .iter()
                .map(|e| PromptEdge { a: e.a.0, b: e.b.0, cost: r1(e.cost_m) })
                .collect(),
        }
    }

    /// Size of the compact JSON text, bytes.
    pub fn json_bytes(&self) -> usize {
        serde_json::to_string(self).map_or(0, |s| s.len())
    }
}

/// A global node with its detail.
#[derive(Debug, Serialize)]
pub struct JsonGlobalNode {
    /// Global id.
    pub id: u32,
    /// Centroid, metres.
    pub x: f64,
    /// Centroid, metres.
    pub y: f64,
    /// The member viewpoint used as centroid.
    pub viewpoint: u32,
    /// Summed utility.
    pub utility: u32,
    /// No utility left.
    pub explored: bool,
    /// Number of member viewpoints.
    pub members: usize,
    /// Indices into `communities`: the kept one, then the merged ones.
    pub communities: Vec<usize>,
}

/// The global graph with its detail.
#[derive(Debug, Serialize)]
pub struct JsonGlobalGraph {
    /// The robot's global node.
    pub robot: u32,
    /// Global nodes.
    pub nodes: Vec<JsonGlobalNode>,
    /// Global edges.
    pub edges: Vec<PromptEdge>,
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
    /// The global graph.
    pub global_graph: JsonGlobalGraph,
    /// Bytes of the global graph in compact prompt form.
    pub prompt_bytes: usize,
}

impl GraphExport {
    /// Collects the export from an agent and its current global graph.
    pub fn new(world: &str, seed: u64, steps: u32, agent: &Agent, g: &GlobalGraph) -> Self {
        let a = &g.analysis;
        let prompt = PromptGraph::of(g);
        let nodes = a
            .nodes
            .iter()
            .map(|&n| {
                let v = agent.graph.node(n);
                JsonNode { id: n.0, x: v.pos.x, y: v.pos.y, utility: agent.utility.value(n) }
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
        let prompt_bytes = prompt.json_bytes();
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
            global_graph: JsonGlobalGraph {
                robot: g.robot.0,
                nodes: g
                    .nodes
                    .iter()
                    .map(|n| JsonGlobalNode {
                        id: n.id.0,
                        x: n.pos.x,
                        y: n.pos.y,
                        viewpoint: n.viewpoint.0,
                        utility: n.utility,
                        explored: n.explored,
                        members: n.members.len(),
                        communities: n.communities.clone(),
                    })
                    .collect(),
                edges: prompt.edges,
            },
            prompt_bytes,
        }
    }

    /// Writes the export as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        let err = |m: String| Error::Output { path: path.into(), message: m };
        let text = serde_json::to_string(self).map_err(|e| err(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| err(e.to_string()))
    }
}
