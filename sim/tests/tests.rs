//! Integration tests of the simulator, one module per topic.

mod lidar;
mod util;
mod worlds;
