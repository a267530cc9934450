//! `--record FILE.mcap` on `explore` and `run`: after every decision, what the agent believes
//! and does, as ROS 2 messages in MCAP (fare-ros2's [`McapRecorder`]: profile `ros2`,
//! `ros2msg` schemas, CDR), so a run opens in Foxglove and plays back.
//!
//! Channels: `/map` (the belief as an occupancy grid), `/tf` (map → base_link), `/goal_pose`,
//! `/fare/global_graph` (markers), `/fare/plan` (path), `/fare/status` and
//! `/fare/guidance_events` (JSON strings). `explore` stamps with simulated time, `run` with
//! the wall clock.

use super::visual;
use crate::belief::CellState;
use crate::decision::Agent;
use crate::error::Result;
use fare_ros2::McapRecorder;
use fare_ros2::geometry::{isometry_to_transform, planar_pose, pose_to_isometry};
use fare_ros2::msg::{
    Header, OccupancyGrid, PoseStamped, StringMsg, TFMessage, Time, TransformStamped,
};
use fare_sim::Point2;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// The frame everything is recorded in.
const MAP: &str = "map";

/// Records a run, decision by decision.
pub struct RunRecorder {
    mcap: McapRecorder<BufWriter<File>>,
    events_written: usize,
}

impl std::fmt::Debug for RunRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunRecorder").field("mcap", &self.mcap).finish()
    }
}

/// The agent's belief as an occupancy grid (0 free, 100 occupied, −1 unknown).
pub fn belief_grid(agent: &Agent, stamp: Time) -> OccupancyGrid {
    let b = &agent.model.belief;
    let s = *b.spec();
    let data = (0..s.len())
        .map(|i| match b.state(s.cell_of_index(i)) {
            CellState::Unknown => -1,
            CellState::Free => 0,
            CellState::Occupied => 100,
        })
        .collect();
    visual::grid_message(&s, data, MAP, stamp)
}

impl RunRecorder {
    /// Creates (or truncates) `path`.
    pub fn create(path: &Path) -> Result<Self> {
        Ok(Self { mcap: McapRecorder::create(path)?, events_written: 0 })
    }

    /// Records the state after one decision at `t_ns` (ns, simulated or since the epoch): the
    /// robot at `robot` heading `yaw`, sent to `goal` (if any).
    pub fn decision(
        &mut self,
        agent: &Agent,
        t_ns: u64,
        robot: Point2,
        yaw: f64,
        goal: Option<Point2>,
    ) -> Result<()> {
        let stamp = Time::from_nanos(t_ns.min(i64::MAX as u64) as i64);
        self.mcap.write("/map", t_ns, &belief_grid(agent, stamp))?;
        let base = pose_to_isometry(&planar_pose(robot.x, robot.y, yaw))
            .map_err(|e| fare_ros2::Error::Mcap(format!("robot pose: {e}")))?;
        let tf = TFMessage {
            transforms: vec![TransformStamped {
                header: Header::new(stamp, MAP),
                child_frame_id: "base_link".into(),
                transform: isometry_to_transform(&base),
            }],
        };
        self.mcap.write("/tf", t_ns, &tf)?;
        if let Some(g) = goal {
            let (dx, dy) = (g.x - robot.x, g.y - robot.y);
            let heading = if dx.hypot(dy) > 1e-6 { dy.atan2(dx) } else { yaw };
            let msg = PoseStamped {
                header: Header::new(stamp, MAP),
                pose: planar_pose(g.x, g.y, heading),
            };
            self.mcap.write("/goal_pose", t_ns, &msg)?;
        }
        self.mcap.write("/fare/global_graph", t_ns, &visual::graph_markers(agent, MAP, stamp))?;
        let goal_xy = goal.map(|g| (g.x, g.y));
        self.mcap.write("/fare/plan", t_ns, &visual::planned_path(agent, MAP, stamp, goal_xy))?;
        self.mcap.write("/fare/status", t_ns, &visual::status(agent, &[]))?;
        for e in &agent.guidance.events[self.events_written.min(agent.guidance.events.len())..] {
            let data =
                serde_json::json!({"decision": e.decision, "event": e.event, "reason": e.reason});
            self.mcap.write(
                "/fare/guidance_events",
                t_ns,
                &StringMsg { data: data.to_string() },
            )?;
        }
        self.events_written = agent.guidance.events.len();
        Ok(())
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.mcap.messages()
    }

    /// Writes the index and closes the file.
    pub fn finish(self) -> Result<()> {
        Ok(self.mcap.finish()?)
    }
}
