//! `--io ros2`: the agent as a ROS 2 node over rmw_zenoh, no ROS installed. In: the SLAM
//! occupancy grid (transient-local, so a map published before the agent started arrives) and
//! the robot pose from TF (`map` ← `odom` ← `base_link`) or a pose topic. Out: one
//! `geometry_msgs/PoseStamped` per goal on `/goal_pose` (Nav2's bt_navigator makes it a
//! NavigateToPose goal), and for RViz/Foxglove the global belief graph, the planned path and a
//! status line ([`super::visual`]).
//!
//! [`Ros2Inputs`] is the wire-free half: it takes decoded messages, checks them and turns a
//! grid into the same [`MapUpdateMsg`] `--io fare` receives (so map handling lands once for
//! both faces), and answers an [`RobotReading`] only with a pose it could resolve. Every
//! refusal — a bad grid, a bad transform, a pose it cannot resolve or that is stale — is
//! logged with its reason and counted in [`Ros2Counters`] (`metrics.json`), never a panic.

use super::ros2_config::{PoseSource, Ros2Config};
use super::{IoReport, RobotIo, RobotReading, visual};
use crate::decision::Agent;
use crate::error::Result;
use fare_protocol::{Header as FareHeader, MapUpdateMsg, Message, Point as FarePoint, PoseMsg};
use fare_ros2::geometry::{self, planar, pose_to_isometry};
use fare_ros2::msg::{
    Header, MarkerArray, OccupancyGrid, Odometry, Path, PoseStamped, PoseWithCovarianceStamped,
    StringMsg, TFMessage, Time,
};
use fare_ros2::tf::Lookup;
use fare_ros2::{
    GridError, Qos, RosNode, RosPublisher, RosSubscription, SubscriptionStats, TfBuffer, TfError,
    TfFrames, validate_grid,
};
use nalgebra::Isometry3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Counts of one subscription, for the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SampleCounts {
    /// Samples decoded.
    pub accepted: u64,
    /// Samples without the rmw_zenoh attachment.
    pub no_attachment: u64,
    /// Samples with a malformed attachment.
    pub bad_attachment: u64,
    /// Payloads that did not decode (unknown encapsulation, truncated, malformed).
    pub bad_payload: u64,
}

impl From<SubscriptionStats> for SampleCounts {
    fn from(s: SubscriptionStats) -> Self {
        Self {
            accepted: s.accepted,
            no_attachment: s.no_attachment,
            bad_attachment: s.bad_attachment,
            bad_payload: s.bad_payload,
        }
    }
}

/// Why the ROS 2 face refused an input, or could not resolve the robot's pose: what it counts
/// by [`reason`](Refusal::reason) in [`Ros2Counters`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Refusal {
    /// A grid whose `data` length is not `width × height`.
    DataLength,
    /// A grid with no cells.
    Empty,
    /// A grid with more cells than the face takes.
    TooLarge,
    /// A grid resolution that is not a positive finite number.
    BadResolution,
    /// A grid origin that is not finite.
    BadOrigin,
    /// A grid cell outside −1..=100.
    BadCell,
    /// A grid in another frame than the map frame.
    WrongFrame,
    /// A grid whose origin is rotated (only axis-aligned grids are taken).
    RotatedOrigin,
    /// A grid beyond the belief's own limits.
    BeyondBeliefLimits,
    /// A frame the transform tree does not hold.
    UnknownFrame,
    /// Two frames the transform tree does not connect.
    NotConnected,
    /// A transform that would close a loop in the tree.
    Loop,
    /// A transform whose frame ids are empty or equal.
    BadFrameIds,
    /// A transform that is not finite or not a rotation.
    BadTransform,
    /// A chain of transforms deeper than the tree allows.
    TooDeep,
    /// A pose from a chain with a transform older than `max_pose_age_s`.
    Stale,
    /// A pose message that is not a finite pose.
    BadPose,
    /// A refusal of a kind newer than this face.
    Other,
}

impl Refusal {
    /// The reason's name in logs and `metrics.json`.
    pub fn reason(self) -> &'static str {
        match self {
            Refusal::DataLength => "data_length",
            Refusal::Empty => "empty",
            Refusal::TooLarge => "too_large",
            Refusal::BadResolution => "bad_resolution",
            Refusal::BadOrigin => "bad_origin",
            Refusal::BadCell => "bad_cell",
            Refusal::WrongFrame => "wrong_frame",
            Refusal::RotatedOrigin => "rotated_origin",
            Refusal::BeyondBeliefLimits => "beyond_belief_limits",
            Refusal::UnknownFrame => "unknown_frame",
            Refusal::NotConnected => "not_connected",
            Refusal::Loop => "loop",
            Refusal::BadFrameIds => "bad_frame_ids",
            Refusal::BadTransform => "bad_transform",
            Refusal::TooDeep => "too_deep",
            Refusal::Stale => "stale",
            Refusal::BadPose => "bad_pose",
            Refusal::Other => "other",
        }
    }

    /// The reason of a grid check's error.
    pub fn of_grid(e: &GridError) -> Self {
        match e {
            GridError::Empty { .. } => Refusal::Empty,
            GridError::TooLarge { .. } => Refusal::TooLarge,
            GridError::DataLength { .. } => Refusal::DataLength,
            GridError::BadResolution(_) => Refusal::BadResolution,
            GridError::BadOrigin(_) => Refusal::BadOrigin,
            GridError::BadCell { .. } => Refusal::BadCell,
            #[allow(unreachable_patterns)]
            _ => Refusal::Other,
        }
    }

    /// The reason of a transform tree's error.
    pub fn of_tf(e: &TfError) -> Self {
        match e {
            TfError::UnknownFrame { .. } => Refusal::UnknownFrame,
            TfError::NotConnected { .. } => Refusal::NotConnected,
            TfError::Loop { .. } => Refusal::Loop,
            TfError::BadFrameIds { .. } => Refusal::BadFrameIds,
            TfError::BadTransform { .. } => Refusal::BadTransform,
            TfError::TooDeep { .. } => Refusal::TooDeep,
            _ => Refusal::Other,
        }
    }
}

/// Counts by [`Refusal::reason`].
pub type RefusalCounts = BTreeMap<&'static str, u64>;

/// What the ROS 2 face counted, by reason (`metrics.json` → `io.ros2`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Ros2Counters {
    /// Per subscribed topic, the samples received and refused before decoding.
    pub samples: BTreeMap<String, SampleCounts>,
    /// Grids turned into map updates.
    pub maps_accepted: u64,
    /// Grids refused, by reason.
    pub grids_rejected: RefusalCounts,
    /// Transforms refused, by reason.
    pub transforms_rejected: RefusalCounts,
    /// Poses that could not be resolved when new data arrived, by reason: no decision, no
    /// goal.
    pub poses_unresolved: RefusalCounts,
    /// Goals published.
    pub goals_sent: u64,
}

impl Ros2Counters {
    /// Everything refused: samples, grids, transforms (not unresolved poses, which are a
    /// state, not a message).
    pub fn refused(&self) -> u64 {
        let s: u64 =
            self.samples.values().map(|c| c.no_attachment + c.bad_attachment + c.bad_payload).sum();
        s + self.grids_rejected.values().sum::<u64>()
            + self.transforms_rejected.values().sum::<u64>()
    }
}

fn bump(map: &mut RefusalCounts, r: Refusal) {
    *map.entry(r.reason()).or_default() += 1;
}

/// A robot pose resolved in the map frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedPose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading about +z, radians.
    pub yaw: f64,
    /// Stamp of the data it came from (the oldest moving transform, or the pose message).
    pub stamp: Time,
}

/// The checked state behind the ROS 2 face: the newest usable map, the TF buffer, the newest
/// resolved pose, and the counters.
#[derive(Debug)]
pub struct Ros2Inputs {
    robot_id: String,
    frames: TfFrames,
    max_pose_age: Duration,
    tf: TfBuffer,
    /// Newest stamp of a moving transform accepted: the robot's clock as TF shows it.
    newest_tf: Option<Time>,
    /// The latest pose-topic message, in its own frame.
    topic_pose: Option<(String, Isometry3<f64>, Time)>,
    map: Option<MapUpdateMsg>,
    map_seq: u64,
    pose: Option<ResolvedPose>,
    /// Whether a transform or pose arrived since the pose was last resolved.
    pose_dirty: bool,
    last_reason: Option<Refusal>,
    /// Counters.
    pub counters: Ros2Counters,
}

impl Ros2Inputs {
    /// Empty state for robot `robot_id` with the frames and staleness of `cfg`.
    pub fn new(robot_id: &str, cfg: &Ros2Config) -> Self {
        Self {
            robot_id: robot_id.into(),
            frames: cfg.tf_frames(),
            max_pose_age: Duration::from_secs_f64(cfg.max_pose_age_s),
            tf: TfBuffer::new(),
            newest_tf: None,
            topic_pose: None,
            map: None,
            map_seq: 0,
            pose: None,
            pose_dirty: false,
            last_reason: None,
            counters: Ros2Counters::default(),
        }
    }

    /// Checks a grid and keeps it as the current map; a refused grid leaves the previous map.
    pub fn on_grid(&mut self, grid: &OccupancyGrid) -> std::result::Result<(), String> {
        match self.convert(grid) {
            Ok(m) => {
                self.counters.maps_accepted += 1;
                self.map = Some(m);
                Ok(())
            }
            Err((r, why)) => {
                bump(&mut self.counters.grids_rejected, r);
                tracing::warn!(reason = r.reason(), "refused occupancy grid: {why}");
                Err(why)
            }
        }
    }

    fn convert(
        &mut self,
        grid: &OccupancyGrid,
    ) -> std::result::Result<MapUpdateMsg, (Refusal, String)> {
        let geo = validate_grid(grid).map_err(|e| (Refusal::of_grid(&e), e.to_string()))?;
        let frame = fare_ros2::frame_name(&grid.header.frame_id);
        if frame != fare_ros2::frame_name(&self.frames.map) {
            return Err((
                Refusal::WrongFrame,
                format!(
                    "grid in frame {:?}, the map frame is {:?}",
                    grid.header.frame_id, self.frames.map
                ),
            ));
        }
        let (ox, oy, yaw) = planar(&geo.origin);
        let tilt = geo.origin.rotation.angle();
        if yaw.abs() > 1e-6 || tilt > 1e-6 {
            return Err((
                Refusal::RotatedOrigin,
                format!("grid origin rotated by {tilt} rad: only axis-aligned grids are supported"),
            ));
        }
        self.map_seq += 1;
        let msg = MapUpdateMsg {
            header: FareHeader::now(self.robot_id.clone(), self.map_seq),
            resolution_m: geo.resolution,
            origin: FarePoint::new(ox, oy),
            width: geo.width,
            height: geo.height,
            cells: grid.data.clone(),
        };
        // The belief's own limits (today: fare_protocol's map rules, MAX_MAP_CELLS).
        msg.validate().map_err(|e| (Refusal::BeyondBeliefLimits, e.to_string()))?;
        Ok(msg)
    }

    /// Applies a `/tf` (or, when `is_static`, `/tf_static`) message; refused transforms are
    /// counted, the others stored.
    pub fn on_tf(&mut self, msg: &TFMessage, is_static: bool) {
        for t in &msg.transforms {
            match self.tf.set_transform(t, is_static) {
                Ok(()) => {
                    if !is_static
                        && self.newest_tf.is_none_or(|n| n.as_nanos() < t.header.stamp.as_nanos())
                    {
                        self.newest_tf = Some(t.header.stamp);
                    }
                }
                Err(e) => {
                    bump(&mut self.counters.transforms_rejected, Refusal::of_tf(&e));
                    tracing::warn!("refused transform: {e}");
                }
            }
        }
        self.pose_dirty = true;
    }

    /// Takes a pose message (odometry or AMCL-style) in frame `frame`.
    pub fn on_pose(&mut self, frame: &str, pose: &fare_ros2::msg::Pose, stamp: Time) {
        match pose_to_isometry(pose) {
            Ok(iso) => self.topic_pose = Some((fare_ros2::frame_name(frame).into(), iso, stamp)),
            Err(e) => {
                self.topic_pose = None;
                self.unresolved(Refusal::BadPose, &e.to_string());
            }
        }
        self.pose_dirty = true;
    }

    fn unresolved(&mut self, r: Refusal, why: &str) {
        bump(&mut self.counters.poses_unresolved, r);
        if self.last_reason != Some(r) {
            tracing::warn!(reason = r.reason(), "robot pose not resolved: {why}");
        }
        self.last_reason = Some(r);
        self.pose = None;
    }

    fn stale(&self, l: &Lookup) -> Option<String> {
        let (oldest, newest) = (l.oldest_stamp?, self.newest_tf?);
        let age_ns = newest.as_nanos() - oldest.as_nanos();
        (age_ns > self.max_pose_age.as_nanos() as i64).then(|| {
            format!(
                "a transform of the chain is {:.2} s older than the newest on /tf",
                age_ns as f64 / 1e9
            )
        })
    }

    /// Resolves the robot pose from TF (`source` = [`PoseSource::Tf`]) or from the latest pose
    /// message brought into the map frame, if new data arrived since the last try.
    pub fn resolve(&mut self, source: PoseSource) {
        if !self.pose_dirty {
            return;
        }
        self.pose_dirty = false;
        let map = fare_ros2::frame_name(&self.frames.map).to_string();
        let found = match source {
            PoseSource::Tf => self
                .tf
                .robot_pose(&self.frames)
                .map(|l| (l.iso, l.oldest_stamp.unwrap_or_default(), Some(l))),
            PoseSource::Odometry | PoseSource::Pose => {
                let Some((frame, iso, stamp)) = self.topic_pose.clone() else {
                    return;
                };
                if frame == map {
                    Ok((iso, stamp, None))
                } else {
                    self.tf.lookup(&map, &frame).map(|l| (l.iso * iso, stamp, Some(l)))
                }
            }
        };
        match found {
            Ok((iso, stamp, lookup)) => {
                if let Some(why) = lookup.as_ref().and_then(|l| self.stale(l)) {
                    return self.unresolved(Refusal::Stale, &why);
                }
                let (x, y, yaw) = planar(&iso);
                self.pose = Some(ResolvedPose { x, y, yaw, stamp });
                self.last_reason = None;
            }
            Err(e) => self.unresolved(Refusal::of_tf(&e), &e.to_string()),
        }
    }

    /// The map and pose to decide on, when both are there.
    pub fn reading(&self) -> Option<(RobotReading, ResolvedPose)> {
        let (map, p) = (self.map.as_ref()?, self.pose?);
        let pose = PoseMsg {
            header: FareHeader::now(self.robot_id.clone(), self.map_seq),
            x: p.x,
            y: p.y,
            yaw: p.yaw,
        };
        let stamp = Duration::from_nanos(p.stamp.as_nanos().max(0) as u64);
        Some((RobotReading { map: map.clone(), pose, stamp }, p))
    }

    /// Sequence number of the current map (0 before the first).
    pub fn map_seq(&self) -> u64 {
        self.map_seq
    }
}

/// The goal message for (x, y) in `frame`, facing away from `from`, stamped `stamp`.
pub fn goal_message(frame: &str, stamp: Time, from: &ResolvedPose, x: f64, y: f64) -> PoseStamped {
    let (dx, dy) = (x - from.x, y - from.y);
    let yaw = if dx.hypot(dy) > 1e-6 { dy.atan2(dx) } else { from.yaw };
    PoseStamped { header: Header::new(stamp, frame), pose: geometry::planar_pose(x, y, yaw) }
}

enum PoseSub {
    Tf,
    Odometry(RosSubscription<Odometry>),
    Pose(RosSubscription<PoseWithCovarianceStamped>),
}

/// The agent's ROS 2 node.
pub struct Ros2Robot {
    node: RosNode,
    cfg: Ros2Config,
    inputs: Ros2Inputs,
    map_sub: RosSubscription<OccupancyGrid>,
    tf_sub: RosSubscription<TFMessage>,
    tf_static_sub: RosSubscription<TFMessage>,
    pose_sub: PoseSub,
    goal_pub: RosPublisher<PoseStamped>,
    markers_pub: RosPublisher<MarkerArray>,
    path_pub: RosPublisher<Path>,
    status_pub: RosPublisher<StringMsg>,
    /// (map seq, pose stamp) of the last observation handed out, and when.
    last: Option<((u64, i64), Instant)>,
    /// The pose the last observation carried: goals are stamped with its stamp.
    decided_on: Option<ResolvedPose>,
    /// Where the last goal went (for the planned path).
    last_goal: Option<(f64, f64)>,
    /// When a sample last decoded: the robot is silent after `timeout` without one.
    last_input: Instant,
    /// Whether a sample decoded since the last observation (replanning needs a robot that
    /// still publishes).
    input_since_last: bool,
}

impl std::fmt::Debug for Ros2Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ros2Robot")
            .field("node", &self.node)
            .field("counters", &self.inputs.counters)
            .finish()
    }
}

impl Ros2Robot {
    /// Declares the node, its subscriptions and publishers on `session`.
    pub fn open(session: &zenoh::Session, robot_id: &str, cfg: Ros2Config) -> Result<Self> {
        let node = RosNode::declare(session, cfg.node())?;
        let t = &cfg.topics;
        let pose_sub = match cfg.pose_source {
            PoseSource::Tf => PoseSub::Tf,
            PoseSource::Odometry => {
                PoseSub::Odometry(node.subscription(&t.pose, Qos::reliable(10))?)
            }
            PoseSource::Pose => PoseSub::Pose(node.subscription(&t.pose, Qos::reliable(10))?),
        };
        Ok(Self {
            map_sub: node.subscription(&t.map, Qos::latched(1))?,
            tf_sub: node.subscription(&t.tf, Qos::reliable(100))?,
            tf_static_sub: node.subscription(&t.tf_static, Qos::latched(100))?,
            pose_sub,
            goal_pub: node.publisher(&t.goal, Qos::reliable(10))?,
            markers_pub: node.publisher(&t.graph_markers, Qos::latched(1))?,
            path_pub: node.publisher(&t.path, Qos::latched(1))?,
            status_pub: node.publisher(&t.status, Qos::reliable(10))?,
            inputs: Ros2Inputs::new(robot_id, &cfg),
            node,
            cfg,
            last: None,
            decided_on: None,
            last_goal: None,
            last_input: Instant::now(),
            input_since_last: false,
        })
    }

    /// Takes everything queued on the subscriptions; returns whether anything decoded came.
    fn pump(&mut self) -> bool {
        let mut any = false;
        if let Some(g) = self.map_sub.latest() {
            any = true;
            let _ = self.inputs.on_grid(&g.message);
        }
        while let Some(m) = self.tf_static_sub.try_recv() {
            any = true;
            self.inputs.on_tf(&m.message, true);
        }
        while let Some(m) = self.tf_sub.try_recv() {
            any = true;
            self.inputs.on_tf(&m.message, false);
        }
        match &mut self.pose_sub {
            PoseSub::Tf => {}
            PoseSub::Odometry(s) => {
                if let Some(m) = s.latest() {
                    any = true;
                    let o = m.message;
                    self.inputs.on_pose(&o.header.frame_id, &o.pose.pose, o.header.stamp);
                }
            }
            PoseSub::Pose(s) => {
                if let Some(m) = s.latest() {
                    any = true;
                    let p = m.message;
                    self.inputs.on_pose(&p.header.frame_id, &p.pose.pose, p.header.stamp);
                }
            }
        }
        self.inputs.resolve(self.cfg.pose_source);
        any
    }

    fn counters(&self) -> Ros2Counters {
        let mut c = self.inputs.counters.clone();
        let t = &self.cfg.topics;
        c.samples.insert(t.map.clone(), self.map_sub.stats().into());
        c.samples.insert(t.tf.clone(), self.tf_sub.stats().into());
        c.samples.insert(t.tf_static.clone(), self.tf_static_sub.stats().into());
        let pose_stats = match &self.pose_sub {
            PoseSub::Tf => None,
            PoseSub::Odometry(s) => Some(s.stats()),
            PoseSub::Pose(s) => Some(s.stats()),
        };
        if let Some(s) = pose_stats {
            c.samples.insert(t.pose.clone(), s.into());
        }
        c
    }
}

impl RobotIo for Ros2Robot {
    /// A new observation once the map or the pose changed (a new grid, a newer pose stamp),
    /// or `replan_period_s` after the last one when nothing changed but the robot still
    /// publishes; `None` once nothing usable arrived for `timeout`.
    fn next(&mut self, timeout: Duration) -> Option<RobotReading> {
        let t0 = Instant::now();
        let replan = Duration::from_secs_f64(self.cfg.replan_period_s);
        loop {
            if self.pump() {
                self.last_input = Instant::now();
                self.input_since_last = true;
            }
            if self.last_input.elapsed() >= timeout {
                return None;
            }
            if let Some((obs, pose)) = self.inputs.reading() {
                let key = (self.inputs.map_seq(), pose.stamp.as_nanos());
                let due = match self.last {
                    None => true,
                    Some((k, at)) => k != key || (self.input_since_last && at.elapsed() >= replan),
                };
                if due {
                    self.last = Some((key, Instant::now()));
                    self.input_since_last = false;
                    self.decided_on = Some(pose);
                    return Some(obs);
                }
            }
            if t0.elapsed() >= timeout {
                return None;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    fn send_goal(&mut self, _seq: u64, _node: u32, x: f64, y: f64) -> Result<()> {
        // Only an observation with a resolved pose is handed out, so there is one here.
        let Some(from) = self.decided_on else {
            tracing::warn!("no resolved pose: goal not sent");
            return Ok(());
        };
        let goal = goal_message(&self.cfg.frames.map, from.stamp, &from, x, y);
        self.goal_pub.publish(&goal)?;
        self.inputs.counters.goals_sent += 1;
        self.last_goal = Some((x, y));
        Ok(())
    }

    fn show(&mut self, agent: &Agent) -> Result<()> {
        let Some(from) = self.decided_on else { return Ok(()) };
        let frame = &self.cfg.frames.map;
        let markers = visual::graph_markers(agent, frame, from.stamp);
        self.markers_pub.publish(&markers)?;
        let path = visual::planned_path(agent, frame, from.stamp, self.last_goal);
        self.path_pub.publish(&path)?;
        let c = &self.inputs.counters;
        let status =
            visual::status(agent, &[("goals_sent", c.goals_sent), ("refused_inputs", c.refused())]);
        self.status_pub.publish(&status)?;
        Ok(())
    }

    fn report(&self) -> IoReport {
        let c = self.counters();
        IoReport { io: "ros2", bad_messages: c.refused(), ros2: Some(c) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_ros2::geometry::isometry_to_transform;
    use fare_ros2::msg::{Quaternion, TransformStamped};
    use nalgebra::{Translation3, UnitQuaternion};

    fn cfg() -> Ros2Config {
        Ros2Config::load(None).unwrap()
    }

    fn grid(w: u32, h: u32) -> OccupancyGrid {
        let mut g = OccupancyGrid::default();
        g.header.frame_id = "map".into();
        g.info.width = w;
        g.info.height = h;
        g.info.resolution = 0.05;
        g.info.origin.position.x = -1.0;
        g.data = vec![0; (w * h) as usize];
        g
    }

    fn tf(parent: &str, child: &str, x: f64, yaw: f64, sec: i32) -> TransformStamped {
        let iso = Isometry3::from_parts(
            Translation3::new(x, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        TransformStamped {
            header: Header::new(Time { sec, nanosec: 0 }, parent),
            child_frame_id: child.into(),
            transform: isometry_to_transform(&iso),
        }
    }

    fn tfs(ts: Vec<TransformStamped>) -> TFMessage {
        TFMessage { transforms: ts }
    }

    /// Inputs with a good map and a good map → odom → base_link chain.
    fn ready() -> Ros2Inputs {
        let mut i = Ros2Inputs::new("r1", &cfg());
        i.on_grid(&grid(40, 30)).unwrap();
        i.on_tf(&tfs(vec![tf("map", "odom", 1.0, std::f64::consts::FRAC_PI_2, 5)]), true);
        i.on_tf(&tfs(vec![tf("odom", "base_link", 2.0, 0.0, 5)]), false);
        i.resolve(PoseSource::Tf);
        i
    }

    #[test]
    fn a_good_grid_and_tf_give_the_map_update_of_the_fare_face_and_a_composed_pose() {
        let i = ready();
        let (obs, pose) = i.reading().expect("an observation");
        assert_eq!((obs.map.width, obs.map.height, obs.map.cells.len()), (40, 30, 1200));
        assert!(
            (obs.map.resolution_m - 0.05).abs() < 1e-7 && (obs.map.origin.x + 1.0).abs() < 1e-12
        );
        assert!(obs.map.validate().is_ok());
        // map ← odom turns odom's +x into map's +y
        assert!((pose.x - 1.0).abs() < 1e-9 && (pose.y - 2.0).abs() < 1e-9, "{pose:?}");
        assert!((obs.pose.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(pose.stamp, Time { sec: 5, nanosec: 0 });
        assert_eq!(i.counters.maps_accepted, 1);
    }

    #[test]
    fn each_bad_grid_is_refused_with_its_reason_and_keeps_the_last_good_map() {
        let mut i = ready();
        let mut cases: Vec<(&str, OccupancyGrid)> = Vec::new();
        let mut g = grid(40, 30);
        g.data.pop();
        cases.push(("data_length", g));
        let mut g = grid(40, 30);
        g.info.width = 0;
        cases.push(("empty", g));
        let mut g = grid(1, 1);
        g.info.width = fare_ros2::grid::MAX_GRID_SIDE + 1;
        cases.push(("too_large", g));
        for r in [f32::NAN, f32::INFINITY, 0.0] {
            let mut g = grid(4, 4);
            g.info.resolution = r;
            cases.push(("bad_resolution", g));
        }
        let mut g = grid(4, 4);
        g.info.origin.position.y = f64::NAN;
        cases.push(("bad_origin", g));
        let mut g = grid(4, 4);
        g.info.origin.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        cases.push(("bad_origin", g));
        let mut g = grid(4, 4);
        g.data[2] = 120;
        cases.push(("bad_cell", g));
        let mut g = grid(4, 4);
        g.header.frame_id = "odom".into();
        cases.push(("wrong_frame", g));
        let mut g = grid(4, 4);
        g.info.origin = fare_ros2::geometry::planar_pose(0.0, 0.0, 0.3);
        cases.push(("rotated_origin", g));
        // within fare-ros2's wire limit, beyond what the belief takes today
        cases.push(("beyond_belief_limits", grid(3000, 3000)));
        let n = cases.len();
        for (reason, g) in cases {
            assert!(i.on_grid(&g).is_err(), "{reason}");
        }
        let c = &i.counters.grids_rejected;
        assert_eq!(c.values().sum::<u64>(), n as u64, "{c:?}");
        assert_eq!(c["bad_resolution"], 3);
        assert_eq!(c["bad_origin"], 2);
        for r in [
            "data_length",
            "empty",
            "too_large",
            "bad_cell",
            "wrong_frame",
            "rotated_origin",
            "beyond_belief_limits",
        ] {
            assert_eq!(c[r], 1, "{r}: {c:?}");
        }
        let (obs, _) = i.reading().expect("the last good map stays");
        assert_eq!((obs.map.width, obs.map.height), (40, 30));
        assert_eq!(i.counters.refused(), n as u64);
    }

    #[test]
    fn bad_transforms_are_counted_and_an_unresolved_pose_gives_no_observation() {
        let mut i = ready();
        assert!(i.reading().is_some());
        // a loop, a zero quaternion, a NaN translation: refused, the chain stays
        let mut zero = tf("odom", "wheel", 0.0, 0.0, 6);
        zero.transform.rotation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        let mut nan = tf("odom", "wheel", 0.0, 0.0, 6);
        nan.transform.translation.x = f64::NAN;
        i.on_tf(&tfs(vec![tf("base_link", "map", 0.0, 0.0, 6), zero, nan]), false);
        i.resolve(PoseSource::Tf);
        let c = &i.counters.transforms_rejected;
        assert_eq!((c["loop"], c["bad_transform"]), (1, 2), "{c:?}");
        assert!(i.reading().is_some(), "refused transforms change nothing");

        // a stale chain: odometry runs on, SLAM's map → odom stopped 5 s ago
        let mut i = Ros2Inputs::new("r1", &cfg());
        i.on_grid(&grid(40, 30)).unwrap();
        i.on_tf(
            &tfs(vec![tf("map", "odom", 0.0, 0.0, 1), tf("odom", "base_link", 0.0, 0.0, 1)]),
            false,
        );
        i.resolve(PoseSource::Tf);
        assert!(i.reading().is_some());
        i.on_tf(&tfs(vec![tf("odom", "base_link", 0.5, 0.0, 6)]), false);
        i.resolve(PoseSource::Tf);
        assert!(i.reading().is_none(), "never a decision from a stale pose");
        assert_eq!(i.counters.poses_unresolved["stale"], 1);

        // missing frames: no base_link yet, then two trees that do not meet
        let mut i = Ros2Inputs::new("r1", &cfg());
        i.on_grid(&grid(40, 30)).unwrap();
        i.on_tf(&tfs(vec![tf("map", "odom", 0.0, 0.0, 1)]), true);
        i.resolve(PoseSource::Tf);
        assert!(i.reading().is_none());
        i.on_tf(&tfs(vec![tf("world", "base_link", 0.0, 0.0, 1)]), false);
        i.resolve(PoseSource::Tf);
        assert!(i.reading().is_none());
        let u = &i.counters.poses_unresolved;
        assert_eq!((u["unknown_frame"], u["not_connected"]), (1, 1), "{u:?}");
    }

    #[test]
    fn a_pose_topic_in_the_odom_frame_goes_through_tf_and_bad_poses_are_refused() {
        let mut i = Ros2Inputs::new("r1", &cfg());
        i.on_grid(&grid(40, 30)).unwrap();
        i.on_tf(&tfs(vec![tf("map", "odom", 3.0, 0.0, 1)]), true);
        i.on_pose(
            "odom",
            &fare_ros2::geometry::planar_pose(1.0, 2.0, 0.0),
            Time { sec: 2, nanosec: 0 },
        );
        i.resolve(PoseSource::Odometry);
        let (_, p) = i.reading().unwrap();
        assert!((p.x - 4.0).abs() < 1e-9 && (p.y - 2.0).abs() < 1e-9 && p.stamp.sec == 2);
        let mut bad = fare_ros2::geometry::planar_pose(1.0, 2.0, 0.0);
        bad.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        i.on_pose("odom", &bad, Time { sec: 3, nanosec: 0 });
        i.resolve(PoseSource::Odometry);
        assert!(i.reading().is_none(), "no decision from a pose that did not resolve");
        assert_eq!(i.counters.poses_unresolved["bad_pose"], 1);
        let mut inf = fare_ros2::geometry::planar_pose(1.0, 2.0, 0.0);
        inf.position.x = f64::INFINITY;
        i.on_pose("odom", &inf, Time { sec: 4, nanosec: 0 });
        assert_eq!(i.counters.poses_unresolved["bad_pose"], 2);
    }

    #[test]
    fn goals_face_away_from_the_robot_and_carry_the_pose_stamp() {
        let from = ResolvedPose { x: 1.0, y: 1.0, yaw: 0.3, stamp: Time { sec: 9, nanosec: 7 } };
        let g = goal_message("map", from.stamp, &from, 1.0, 3.0);
        assert_eq!((g.header.frame_id.as_str(), g.header.stamp), ("map", from.stamp));
        let (_, _, yaw) = planar(&pose_to_isometry(&g.pose).unwrap());
        assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        let here = goal_message("map", from.stamp, &from, 1.0, 1.0);
        let (_, _, yaw) = planar(&pose_to_isometry(&here.pose).unwrap());
        assert!((yaw - 0.3).abs() < 1e-9, "a goal where it stands keeps its heading");
    }
}
