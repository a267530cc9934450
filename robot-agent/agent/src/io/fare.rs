//! `--io fare`: FARE's own bincode messages — map updates and poses in (`fare/<robot>/map`,
//! `/pose`), waypoints out (`fare/<robot>/waypoint`). A payload that does not decode is
//! logged, counted and dropped.

use super::{IoReport, Observation, RobotIo};
use crate::error::{Error, Result};
use fare_protocol::{Header, MapUpdateMsg, PoseMsg, WaypointMsg, decode, encode, keys};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

/// The robot's body as seen over Zenoh.
pub struct FareRobot {
    session: zenoh::Session,
    robot: String,
    maps: Subscriber<FifoChannelHandler<Sample>>,
    poses: Subscriber<FifoChannelHandler<Sample>>,
    latest_pose: Option<PoseMsg>,
    /// Payloads that failed to decode.
    pub bad_messages: u64,
}

impl std::fmt::Debug for FareRobot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FareRobot")
            .field("robot", &self.robot)
            .field("bad_messages", &self.bad_messages)
            .finish()
    }
}

impl FareRobot {
    /// Subscribes to the robot's map and pose keys.
    pub fn open(session: zenoh::Session, robot: &str) -> Result<Self> {
        let sub = |k: String| {
            session
                .declare_subscriber(k)
                .wait()
                .map_err(|source| Error::Zenoh { action: "subscribing to the robot", source })
        };
        Ok(Self {
            maps: sub(keys::map(robot))?,
            poses: sub(keys::pose(robot))?,
            session: session.clone(),
            robot: robot.into(),
            latest_pose: None,
            bad_messages: 0,
        })
    }

    fn drain_poses(&mut self) {
        while let Ok(Some(s)) = self.poses.try_recv() {
            match decode::<PoseMsg>(&s.payload().to_bytes()) {
                Ok(p) if p.header.robot_id == self.robot => self.latest_pose = Some(p),
                Ok(_) => self.bad_messages += 1,
                Err(e) => {
                    self.bad_messages += 1;
                    tracing::warn!("rejected pose: {e}");
                }
            }
        }
    }

    /// The newest map update and a pose at least as new, waiting up to `timeout`.
    fn next_pair(&mut self, timeout: Duration) -> Option<(MapUpdateMsg, PoseMsg)> {
        let t0 = Instant::now();
        let mut map: Option<MapUpdateMsg> = None;
        loop {
            // Take the newest map that decodes.
            while let Ok(Some(s)) = self.maps.try_recv() {
                match decode::<MapUpdateMsg>(&s.payload().to_bytes()) {
                    Ok(m) if m.header.robot_id == self.robot => map = Some(m),
                    Ok(_) => self.bad_messages += 1,
                    Err(e) => {
                        self.bad_messages += 1;
                        tracing::warn!("rejected map update: {e}");
                    }
                }
            }
            self.drain_poses();
            if let (Some(m), Some(p)) = (&map, &self.latest_pose)
                && p.header.seq >= m.header.seq
            {
                return Some((m.clone(), p.clone()));
            }
            if t0.elapsed() >= timeout {
                return None;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

impl RobotIo for FareRobot {
    fn next(&mut self, timeout: Duration) -> Option<Observation> {
        self.next_pair(timeout).map(|(map, pose)| Observation { map, pose })
    }

    fn send_goal(&mut self, seq: u64, node: u32, x: f64, y: f64) -> Result<()> {
        let msg = WaypointMsg { header: Header::now(self.robot.clone(), seq), node, x, y };
        let payload = encode(&msg).map_err(|source| Error::Encode { what: "waypoint", source })?;
        self.session
            .put(keys::waypoint(&self.robot), payload)
            .wait()
            .map_err(|source| Error::Zenoh { action: "publishing a waypoint", source })
    }

    fn report(&self) -> IoReport {
        IoReport { io: "fare", bad_messages: self.bad_messages, ros2: None }
    }
}
