//! The robot's body: its footprint and its sensor — one type that the simulator moves and
//! scores, the map loaders check starts with, and the robot's belief inflates and senses by.

use crate::lidar::LidarConfig;
use serde::{Deserialize, Serialize};

/// Radius of the robot's body unless a config says otherwise, metres.
pub const DEFAULT_RADIUS_M: f64 = 0.3;

/// What the robot is: how wide, and what it sees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobotBody {
    /// Radius of the footprint, metres: where the robot may stand and drive is the free space
    /// eroded by it ([`Footprint`](crate::Footprint)); what it sees is not.
    pub radius_m: f64,
    /// The range sensor.
    pub lidar: LidarConfig,
}

impl Default for RobotBody {
    fn default() -> Self {
        Self { radius_m: DEFAULT_RADIUS_M, lidar: LidarConfig::default() }
    }
}
