//! Steps 1 and 8 of a decision on hardware: the robot's body, behind one interface with two
//! faces.
//!
//! In simulation the decision loop drives the in-process [`fare_sim::Simulator`] directly
//! ([`crate::episode`]); on a robot, a [`RobotIo`] gives the loop the newest map and pose and
//! takes its goals ([`crate::run`]). [`FareRobot`] (`--io fare`) speaks FARE's own bincode
//! messages on `fare/<robot>/map`, `/pose` and `/waypoint`; [`Ros2Robot`] (`--io ros2`) is a
//! ROS 2 node over rmw_zenoh (`/map`, TF, `/goal_pose`, RViz markers). The lab's `sim` binary
//! plays the robot for either face.

pub mod fare;
pub mod record;
pub mod ros2;
pub mod ros2_config;
pub mod visual;

pub use fare::FareRobot;
pub use ros2::Ros2Robot;
pub use ros2_config::Ros2Config;

use crate::decision::Agent;
use crate::error::{Error, Result};
use fare_protocol::{MapUpdateMsg, PoseMsg};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;
use std::time::Duration;

/// Which face the robot's body shows (`--io`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IoKind {
    /// FARE's bincode messages on `fare/<robot>/…` (a hand-written bridge, or `sim`).
    #[default]
    Fare,
    /// A ROS 2 node over rmw_zenoh: `/map`, `/tf` + `/tf_static` (or a pose topic) in,
    /// `/goal_pose` and RViz markers out.
    Ros2,
}

impl IoKind {
    /// Both faces, in the order `--help` lists them.
    pub const ALL: [IoKind; 2] = [IoKind::Fare, IoKind::Ros2];

    /// The name on the command line and in metrics.
    pub fn name(self) -> &'static str {
        match self {
            IoKind::Fare => "fare",
            IoKind::Ros2 => "ros2",
        }
    }
}

impl FromStr for IoKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| Error::UnknownName {
            what: "robot face",
            name: s.into(),
            known: "fare, ros2".into(),
        })
    }
}

impl fmt::Display for IoKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a decision reads from the robot: the newest map (in FARE's internal form, the same
/// for both faces, so map handling lands once) and a pose resolved in the map's frame.
#[derive(Debug, Clone)]
pub struct RobotReading {
    /// The occupancy map.
    pub map: MapUpdateMsg,
    /// The robot's pose in the map frame.
    pub pose: PoseMsg,
}

/// `map` pooled to planning cells of `cell_m` metres by the map files' rule
/// ([`fare_sim::mapfile::pool`]: occupied if any cell is, unknown if most are, free
/// otherwise), so a 0.05 m SLAM grid is planned on as the same map file would be. Values are
/// read with map_server's thresholds ([`fare_sim::Truth::from_occupancy`]) and written back as 0, 100
/// and −1. A map as coarse as `cell_m` or coarser comes back unchanged.
/// The geometry was checked where the map came in (the protocol's and the ROS 2 face's limits).
pub fn pooled(map: &MapUpdateMsg, cell_m: f64) -> MapUpdateMsg {
    use fare_sim::mapfile::pool::{Raster, pool};
    use fare_sim::{GridSpec, Point2, Truth};
    let spec = GridSpec {
        width: map.width,
        height: map.height,
        resolution_m: map.resolution_m,
        origin: Point2::new(map.origin.x, map.origin.y),
    };
    if spec.resolution_m >= cell_m - 1e-9 || map.cells.len() != spec.len() {
        return map.clone();
    }
    let cells = map.cells.iter().map(|&v| Truth::from_occupancy(v)).collect();
    let g = pool(&Raster { spec, cells }, cell_m);
    MapUpdateMsg {
        header: map.header.clone(),
        resolution_m: g.spec.resolution_m,
        origin: map.origin,
        width: g.spec.width,
        height: g.spec.height,
        cells: g.cells.iter().map(|t| t.occupancy()).collect(),
    }
}

/// What a face counted while it ran, for `metrics.json`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct IoReport {
    /// Which face: `fare` or `ros2`.
    pub io: &'static str,
    /// Incoming samples refused (undecodable, wrong robot, bad attachment, bad grid, …).
    pub bad_messages: u64,
    /// The ROS 2 face's counters by reason (absent for `fare`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ros2: Option<ros2::Ros2Counters>,
}

/// The robot's body as the decision loop sees it.
pub trait RobotIo {
    /// The next observation to decide on, waiting up to `timeout`; `None` when the robot
    /// stayed silent (or sent nothing usable) that long.
    fn next(&mut self, timeout: Duration) -> Option<RobotReading>;

    /// Sends the robot to viewpoint `node` at (x, y) metres in the map frame, answering the
    /// observation whose map carried `seq`.
    fn send_goal(&mut self, seq: u64, node: u32, x: f64, y: f64) -> Result<()>;

    /// Shows the agent's state after a decision (RViz markers, the planned path, status);
    /// nothing by default.
    fn show(&mut self, _agent: &Agent) -> Result<()> {
        Ok(())
    }

    /// What the face counted.
    fn report(&self) -> IoReport;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fine_slam_grid_is_pooled_like_a_map_file() {
        // 16 × 8 cells of 0.05 m: the left 0.4 m block free but for one occupied cell, the
        // right one mostly unknown → one occupied and one unknown cell of 0.4 m.
        let mut cells = vec![0i8; 128];
        cells[3 * 16 + 2] = 100;
        for y in 0..6 {
            for x in 8..16 {
                cells[y * 16 + x] = -1;
            }
        }
        let map = MapUpdateMsg {
            header: fare_protocol::Header {
                version: fare_protocol::PROTOCOL_VERSION,
                robot_id: "r".into(),
                seq: 1,
                stamp_ms: 0,
            },
            resolution_m: 0.05,
            origin: fare_protocol::Point { x: -2.0, y: 1.0 },
            width: 16,
            height: 8,
            cells,
        };
        let p = pooled(&map, 0.4);
        assert_eq!((p.width, p.height, p.resolution_m), (2, 1, 0.4));
        assert_eq!((p.origin.x, p.origin.y), (-2.0, 1.0));
        assert_eq!(p.cells, vec![100, -1]);
        let coarse = MapUpdateMsg { resolution_m: 0.4, ..map.clone() };
        assert_eq!(pooled(&coarse, 0.4), coarse);
    }
}
