//! Integration tests of the robot agent, one module per topic.

mod global_graph;
mod graph_invariants;
mod guidance;
mod incremental;
mod mapfiles;
mod policy;
mod util;
