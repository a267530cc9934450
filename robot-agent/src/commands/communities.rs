//! `robot-agent communities`: Louvain and modularity on any graph given as JSON, for checking
//! against other implementations and timing.
//!
//! Input: `{"nodes": [ids…] or a count, "edges": [[u, v], …]}` (undirected; duplicate edges
//! are merged; self-loops and unknown ids are errors; at most [`MAX_NODES`] nodes in a file
//! of at most [`MAX_GRAPH_BYTES`], so no count in the file can make it allocate more than a
//! few hundred MB). Output: `{"communities": [[ids…]…],
//! "modularity": Q, "community_q": […], "louvain_ms_mean": …, "repeat": n}`.

use crate::cli::CommunitiesArgs;
use crate::error::{Error, Result};
use fare_agent::communities::{
    community_shares, community_terms, edge_count, louvain, total_modularity,
};
use fare_protocol::input::{MIB, read_text};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::time::Instant;

/// Most nodes an input graph may have.
pub const MAX_NODES: usize = 1_000_000;

/// Largest input file, bytes (a million-node graph with five million edges fits).
pub const MAX_GRAPH_BYTES: u64 = 64 * MIB;

#[derive(Deserialize)]
#[serde(untagged)]
enum Nodes {
    Count(u64),
    Ids(Vec<u64>),
}

#[derive(Deserialize)]
struct Input {
    nodes: Nodes,
    edges: Vec<[u64; 2]>,
}

/// What the command writes.
#[derive(Debug, Serialize)]
pub struct Output {
    /// Communities as lists of input ids.
    pub communities: Vec<Vec<u64>>,
    /// Total modularity.
    pub modularity: f64,
    /// Each community's share of the modularity, same order.
    pub community_q: Vec<f64>,
    /// Mean Louvain time over `repeat` runs, milliseconds.
    pub louvain_ms_mean: f64,
    /// Number of timed runs.
    pub repeat: u32,
    /// Nodes and edges of the input graph.
    pub size: (usize, usize),
}

/// Parses the input graph into dense adjacency lists and the id of each dense node.
fn parse(text: &str, source: &str) -> Result<(Vec<Vec<u32>>, Vec<u64>)> {
    let err = |problem: String| Error::GraphInput { source_name: source.into(), problem };
    let input: Input = serde_json::from_str(text)
        .map_err(|e| Error::GraphJson { source_name: source.into(), source: e })?;
    let n = match &input.nodes {
        Nodes::Count(n) => *n,
        Nodes::Ids(v) => v.len() as u64,
    };
    if n > MAX_NODES as u64 {
        return Err(err(format!("\"nodes\" has {n} nodes, more than the limit of {MAX_NODES}")));
    }
    let ids: Vec<u64> = match input.nodes {
        Nodes::Count(n) => (0..n).collect(),
        Nodes::Ids(v) => v,
    };
    let dense: HashMap<u64, u32> = ids.iter().enumerate().map(|(i, &id)| (id, i as u32)).collect();
    if dense.len() != ids.len() {
        return Err(err("node ids are not unique".into()));
    }
    let mut adj = vec![Vec::new(); ids.len()];
    for [u, v] in input.edges {
        let (Some(&a), Some(&b)) = (dense.get(&u), dense.get(&v)) else {
            return Err(err(format!("edge [{u}, {v}] names a node that is not in \"nodes\"")));
        };
        if a == b {
            return Err(err(format!("self-loop on node {u}")));
        }
        adj[a as usize].push(b);
        adj[b as usize].push(a);
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    Ok((adj, ids))
}

/// Runs the command.
pub fn run(args: &CommunitiesArgs) -> Result<Output> {
    let source = args.graph.display().to_string();
    let text = read_text(&args.graph, MAX_GRAPH_BYTES)?;
    let (adj, ids) = parse(&text, &source)?;
    let repeat = args.repeat.max(1);
    let t0 = Instant::now();
    let mut partition = louvain(&adj, args.seed);
    for _ in 1..repeat {
        partition = louvain(&adj, args.seed);
    }
    let louvain_ms_mean = t0.elapsed().as_secs_f64() * 1e3 / repeat as f64;
    let m = edge_count(&adj);
    let out = Output {
        communities: partition
            .members()
            .into_iter()
            .map(|c| c.into_iter().map(|i| ids[i as usize]).collect())
            .collect(),
        modularity: total_modularity(&adj, &partition),
        community_q: community_shares(&community_terms(&adj, &partition), m),
        louvain_ms_mean,
        repeat,
        size: (adj.len(), m),
    };
    let text = serde_json::to_string(&out).map_err(|e| Error::write(&args.out, e))?;
    std::fs::write(&args.out, text).map_err(|e| Error::write(&args.out, e))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn malformed_graphs_are_rejected_with_the_reason() {
        for (text, want) in [
            (r#"{"nodes": 3, "edges": [[0, 5]]}"#, "[0, 5] names a node"),
            (r#"{"nodes": 3, "edges": [[1, 1]]}"#, "self-loop"),
            (r#"{"nodes": [1, 1], "edges": []}"#, "not unique"),
            (r#"{"nodes": 3}"#, "missing field `edges`"),
            (r#"{"nodes": 3, "edges": [[0]]}"#, "invalid length"),
            // a count is never trusted with an allocation
            (r#"{"nodes": 4000000000, "edges": []}"#, "more than the limit of 1000000"),
            (r#"{"nodes": 1e300, "edges": []}"#, "did not match any variant"),
            (r#"{"nodes": -1, "edges": []}"#, "did not match any variant"),
        ] {
            let e = fare_agent::error::error_line(&parse(text, "g.json").unwrap_err());
            assert!(e.contains(want) && e.contains("g.json"), "{e}");
        }
        let (adj, ids) =
            parse(r#"{"nodes": [7, 9, 4], "edges": [[7, 9], [9, 7], [9, 4]]}"#, "g").unwrap();
        assert_eq!(adj, vec![vec![1], vec![0, 2], vec![1]]);
        assert_eq!(ids, vec![7, 9, 4]);
    }
}
