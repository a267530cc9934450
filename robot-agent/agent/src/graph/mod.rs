//! Steps 3–4 of a decision: the collision-free viewpoint graph G_t and node utility.
//!
//! [`ViewpointGraph`] keeps lattice viewpoints at `node_resolution` in known free space, with
//! edges to lattice neighbours in a 5 × 5 neighbourhood that cross only known free cells
//! ([`edge_check`]). [`Utility`] counts, per node, the down-sampled frontiers within range and
//! in line of sight (paper eq. 3). [`paths`] gives shortest paths from the robot, within its component ([`reach`]). All of it is
//! updated around the cells that changed, never rebuilt whole. Where the lattice misses what
//! the body can walk to, [`bridge`] adds viewpoints before an episode would end.

pub mod bridge;
pub mod edge_check;
pub mod paths;
pub mod reach;
pub mod utility;
pub mod viewpoint_graph;

pub use paths::ShortestPaths;
pub use reach::Reach;
pub use utility::Utility;
pub use viewpoint_graph::{EdgeChanges, Node, NodeId, ViewpointGraph};
