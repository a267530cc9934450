//! Builds a 16-node graph and a 6-node path on it, checks the path against the graph, encodes
//! both, prints their sizes, decodes them and checks nothing changed.
//!
//! Run with `cargo run -p fare-protocol --example roundtrip`.

use fare_protocol::{
    GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, GuidepostWeights, Header, PathSource,
    Point, check_path_against_graph, decode, encode, keys,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = "r1";
    let stamp_ms = 1_767_225_600_000; // 2026-01-01T00:00:00Z
    // A 4 x 4 grid, 2 m apart; the lower half explored.
    let nodes: Vec<GraphNode> = (0..16u32)
        .map(|i| GraphNode {
            id: i,
            x: f64::from(i % 4) * 2.0,
            y: f64::from(i / 4) * 2.0,
            utility: if i < 8 { 0 } else { 12 + i },
            explored: i < 8,
            members: 1 + i % 3,
        })
        .collect();
    // 24 grid edges and 6 diagonals.
    let mut edges = Vec::new();
    for i in 0..16u32 {
        if i % 4 < 3 {
            edges.push(GraphEdge { a: i, b: i + 1, cost_m: 2.0 });
        }
        if i < 12 {
            edges.push(GraphEdge { a: i, b: i + 4, cost_m: 2.0 });
        }
    }
    for i in [0u32, 2, 5, 6, 8, 10] {
        edges.push(GraphEdge { a: i, b: i + 5, cost_m: 2.0 * 2f64.sqrt() });
    }
    let graph =
        GlobalGraphMsg { header: Header::new(robot, 41, stamp_ms), robot_node: 0, nodes, edges };

    // The reasoner's answer: along the bottom, then up to an unexplored node.
    let route = [0u32, 1, 2, 6, 10, 14];
    let path = GlobalPathMsg {
        header: Header::new(robot, 7, stamp_ms + 350),
        graph_seq: graph.header.seq,
        nodes: route.to_vec(),
        waypoints: route
            .iter()
            .map(|&i| Point::new(graph.nodes[i as usize].x, graph.nodes[i as usize].y))
            .collect(),
        strategy: "frontier-nearest".into(),
        source: PathSource::Llm,
        guideposts: GuidepostWeights::default(),
    };
    check_path_against_graph(&path, &graph)?;

    let graph_bytes = encode(&graph)?;
    let path_bytes = encode(&path)?;
    println!(
        "graph: {} nodes, {} edges -> {} bytes on {}",
        graph.nodes.len(),
        graph.edges.len(),
        graph_bytes.len(),
        keys::graph(robot)
    );
    println!(
        "path: {} nodes -> {} bytes on {}",
        path.nodes.len(),
        path_bytes.len(),
        keys::path(robot)
    );

    let graph_back: GlobalGraphMsg = decode(&graph_bytes)?;
    let path_back: GlobalPathMsg = decode(&path_bytes)?;
    assert_eq!(graph_back, graph);
    assert_eq!(path_back, path);
    check_path_against_graph(&path_back, &graph_back)?;
    println!("decoded both unchanged; the path still checks against the graph");
    Ok(())
}
