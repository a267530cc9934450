//! Integration tests of the simulator, one module per topic.

mod lidar;
mod mapfiles;
mod util;
mod worlds;
