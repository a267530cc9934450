//! Integration tests of the robot agent, one module per topic.

mod graph_invariants;
mod incremental;
mod util;
