//! Answer one global graph with the heuristic reasoner: what the reasoner service does for
//! every graph a robot publishes, without Zenoh or an LLM — the pure core the robot also runs
//! inline.
//!
//! `cargo run -p fare-reasoner-service --example answer_graph`

use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header, check_path_against_graph};
use fare_reasoner::heuristic::{HeuristicWeights, Memory};
use fare_reasoner::reply::answer;
use fare_reasoner::strategy::GeneratedStrategy;
use fare_reasoner::strategy::weights::weights_for;

fn main() {
    // A corridor of five regions: the robot in region 0, the far end still unexplored and
    // rich, a small unexplored side room (4) off region 1.
    let node =
        |id, x, y, utility| GraphNode { id, x, y, utility, explored: utility == 0, members: 20 };
    let graph = GlobalGraphMsg {
        header: Header::new("r1", 1, 0),
        robot_node: 0,
        nodes: vec![
            node(0, 0.0, 0.0, 0),
            node(1, 8.0, 0.0, 0),
            node(2, 16.0, 0.0, 0),
            node(3, 24.0, 0.0, 90),
            node(4, 8.0, 6.0, 6),
        ],
        edges: vec![
            GraphEdge { a: 0, b: 1, cost_m: 8.0 },
            GraphEdge { a: 1, b: 2, cost_m: 8.0 },
            GraphEdge { a: 2, b: 3, cost_m: 8.0 },
            GraphEdge { a: 1, b: 4, cost_m: 6.0 },
        ],
    };
    let memory = Memory::default();

    // The default weights: utility gained per metre of path.
    let w = HeuristicWeights::default();
    let path =
        answer(&graph, &memory, &w, "heuristic-default", 1, 0).expect("something is unexplored");
    println!("default weights: path {:?} to the rich end of the corridor", path.nodes);
    check_path_against_graph(&path, &graph).expect("every answer checks against its graph");
    assert_eq!(path.nodes, vec![0, 1, 2, 3]);

    // An environment's strategy changes the weights (here: the rule table, no LLM).
    let g = GeneratedStrategy::from_rules("indoor office with long corridors and small side rooms");
    let w = weights_for(&g.strategy);
    let path = answer(&graph, &memory, &w, &g.name(), 2, 0).expect("something is unexplored");
    println!("strategy {:?}: path {:?}, guideposts {:?}", g.name(), path.nodes, path.guideposts);
    assert_eq!(path.nodes.first(), Some(&0), "a path starts where the robot is");
}
