//! Community detection and modularity for the compact global belief graph (paper eqs. 6–10).
//!
//! The slow-thinking module (the reasoner) cannot reason over the full viewpoint graph G_t: it
//! has thousands of nodes. The robot therefore condenses it into a compact global graph whose
//! nodes are communities of viewpoints. [`louvain()`] finds those communities (Louvain
//! community detection, Blondel et al. 2008) and [`modularity`] scores them, per community and
//! in total ([`community_terms`], [`total_modularity`]), so that communities contributing
//! little structure can be pruned before the graph is sent to the reasoner.
//!
//! [`global_graph`] turns them into the global belief graph: top-k communities by modularity,
//! pruned ones merged into their most-connected kept neighbour, one global node each.
//!
//! Louvain and modularity work on plain adjacency lists (`&[Vec<u32>]`, an unweighted, undirected simple graph),
//! so they can be tested and timed apart from the viewpoint graph.
//!
//! ```
//! use fare_agent::communities::{louvain, total_modularity};
//! // Two triangles joined by the edge 2–3.
//! let adjacency =
//!     vec![vec![1, 2], vec![0, 2], vec![0, 1, 3], vec![2, 4, 5], vec![3, 5], vec![3, 4]];
//! let partition = louvain(&adjacency, 0);
//! assert_eq!(partition.members(), vec![vec![0, 1, 2], vec![3, 4, 5]]);
//! assert!((total_modularity(&adjacency, &partition) - 5.0 / 14.0).abs() < 1e-12);
//! ```

pub mod global_graph;
pub mod louvain;
pub mod modularity;

pub use global_graph::{
    GlobalEdge, GlobalGraph, GlobalGraphConfig, GlobalGraphState, GlobalId, GlobalNode,
};
pub use louvain::{
    DEFAULT_THRESHOLD, LouvainOptions, Partition, louvain, louvain_from, louvain_with,
    louvain_with_threshold,
};
pub use modularity::{
    CommunityTerm, community_shares, community_terms, edge_count, total_modularity,
};

/// A fully saturated colour (r, g, b in 0–1) for community `k`: golden-angle steps around the
/// hue circle, so neighbouring indices differ (the report pictures and the RViz markers).
pub fn community_hue(k: usize) -> (f64, f64, f64) {
    let h = (k as f64 * 0.618_033_988_75).fract() * 6.0;
    let x = 1.0 - (h % 2.0 - 1.0).abs();
    match h as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    }
}
