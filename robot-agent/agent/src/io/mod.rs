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
    /// The robot's clock at the pose (the TF or pose stamp on ROS 2, the pose header's
    /// `stamp_ms` on FARE's face): what goal progress is timed by.
    pub stamp: Duration,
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
