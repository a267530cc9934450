//! `--io fare`: FARE's own bincode messages — map updates and poses in (`fare/<robot>/map`,
//! `/pose`), waypoints out (`fare/<robot>/waypoint`). A payload that does not decode is
//! logged, counted and dropped.

use super::{IoReport, RobotIo, RobotReading};
use crate::error::{Error, Result};
use fare_protocol::error::error_line;
use fare_protocol::{Header, MapUpdateMsg, PoseMsg, WaypointMsg, decode, encode, keys};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::pubsub::Subscriber;

/// A payload from the robot, as it arrived.
enum Incoming {
    Map(Vec<u8>),
    Pose(Vec<u8>),
}

/// The robot's body as seen over Zenoh.
pub struct FareRobot {
    session: zenoh::Session,
    robot: String,
    /// Map updates and poses, in arrival order, through one channel: one blocking receive
    /// waits for either.
    incoming: Receiver<Incoming>,
    _subscribers: [Subscriber<()>; 2],
    latest_map: Option<MapUpdateMsg>,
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
        let (tx, incoming) = mpsc::channel();
        let sub = |k: String, wrap: fn(Vec<u8>) -> Incoming| {
            let tx = tx.clone();
            session
                .declare_subscriber(k)
                .callback(move |s| {
                    // The receiver is gone only once the robot face is dropped.
                    let _ = tx.send(wrap(s.payload().to_bytes().into_owned()));
                })
                .wait()
                .map_err(|source| Error::Zenoh { action: "subscribing to the robot", source })
        };
        let maps = sub(keys::map(robot), Incoming::Map)?;
        let poses = sub(keys::pose(robot), Incoming::Pose)?;
        Ok(Self {
            session: session.clone(),
            robot: robot.into(),
            incoming,
            _subscribers: [maps, poses],
            latest_map: None,
            latest_pose: None,
            bad_messages: 0,
        })
    }

    /// Decodes one payload into the newest map or pose; refuses (logs, counts) what does not
    /// decode or names another robot.
    fn take(&mut self, msg: Incoming) {
        match msg {
            Incoming::Map(bytes) => match decode::<MapUpdateMsg>(&bytes) {
                Ok(m) if m.header.robot_id == self.robot => self.latest_map = Some(m),
                Ok(_) => self.bad_messages += 1,
                Err(e) => {
                    self.bad_messages += 1;
                    tracing::warn!("rejected map update: {}", error_line(&e));
                }
            },
            Incoming::Pose(bytes) => match decode::<PoseMsg>(&bytes) {
                Ok(p) if p.header.robot_id == self.robot => self.latest_pose = Some(p),
                Ok(_) => self.bad_messages += 1,
                Err(e) => {
                    self.bad_messages += 1;
                    tracing::warn!("rejected pose: {}", error_line(&e));
                }
            },
        }
    }

    /// The newest map update and a pose at least as new, waiting up to `timeout`; a map is
    /// handed out once.
    fn next_pair(&mut self, timeout: Duration) -> Option<(MapUpdateMsg, PoseMsg)> {
        let deadline = Instant::now() + timeout;
        loop {
            while let Ok(msg) = self.incoming.try_recv() {
                self.take(msg);
            }
            if let (Some(m), Some(p)) = (&self.latest_map, &self.latest_pose)
                && p.header.seq >= m.header.seq
            {
                let pose = p.clone();
                return self.latest_map.take().map(|m| (m, pose));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            match self.incoming.recv_timeout(left) {
                Ok(msg) => self.take(msg),
                Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => return None,
            }
        }
    }
}

impl RobotIo for FareRobot {
    fn next(&mut self, timeout: Duration) -> Option<RobotReading> {
        self.next_pair(timeout).map(|(map, pose)| {
            let stamp = Duration::from_millis(pose.header.stamp_ms);
            RobotReading { map, pose, stamp }
        })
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
