//! The simulated robot's side of either face, for the `sim` binary: it publishes what the
//! simulator's robot has seen and where it stands, and takes the goal that answers it.
//!
//! - [`FareBody`]: `MapUpdateMsg` + `PoseMsg` on `fare/<robot>/map` and `/pose`, a
//!   `WaypointMsg` back whose `seq` names the update it answers.
//! - [`Ros2Body`]: a ROS 2 node `fare_sim` like a SLAM robot: the grid on `/map`
//!   (transient-local), `map → odom` on `/tf_static` and `odom → base_link` on `/tf`, goals
//!   on `/goal_pose`. A goal answers the pose whose stamp it carries.
//!
//! Either publishes a [`Shown`] grid: by default SLAM-like ([`MapView::Slam`]: the box of
//! what was seen plus a margin, so size and origin change), or the whole geometry.

use fare_agent::error::{Error, Result};
use fare_agent::io::Ros2Config;
use fare_agent::io::visual;
use fare_protocol::{Header, MapUpdateMsg, Point, PoseMsg, WaypointMsg, decode, encode, keys};
use fare_ros2::geometry::isometry_to_transform;
use fare_ros2::msg::{
    Header as RosHeader, OccupancyGrid, PoseStamped, TFMessage, Time, TransformStamped,
};
use fare_ros2::{Qos, RosNode, RosPublisher, RosSubscription};
use fare_sim::{GridSpec, Point2, Simulator};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::time::Duration;
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

/// What the simulated robot has seen: −1 unknown, 100 occupied, 0 free (row-major from the
/// map origin, like an occupancy grid). Unknown territory of a map file is never seen.
pub fn observed_cells(sim: &Simulator) -> Vec<i8> {
    let w = sim.world();
    (0..w.grid.spec.len())
        .map(|i| if sim.observed()[i] { w.grid.cells[i].occupancy() } else { -1 })
        .collect()
}

/// Which grid the simulated robot publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapView {
    /// Like slam_toolbox, Cartographer or GMapping: the box of what was seen plus
    /// [`SLAM_MARGIN_M`], within the world, so size and origin change as it explores.
    #[default]
    Slam,
    /// The world's whole geometry from the start (unknown where not seen yet).
    Whole,
}

impl MapView {
    /// Both, in the order `--help` lists them.
    pub const ALL: [MapView; 2] = [MapView::Slam, MapView::Whole];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MapView::Slam => "slam",
            MapView::Whole => "whole",
        }
    }
}

/// Unknown margin a SLAM-like grid keeps around what was seen, metres.
pub const SLAM_MARGIN_M: f64 = 1.0;

/// One published grid: geometry and cells (−1 / 0 / 100).
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    /// Geometry of the grid.
    pub spec: GridSpec,
    /// Row-major cells.
    pub cells: Vec<i8>,
}

impl Shown {
    /// The grid `view` shows of what `sim` has seen, its content moved by `shift` cells (a
    /// loop closure re-rendering the map; (0, 0) for none).
    pub fn of(sim: &Simulator, view: MapView, shift: (i64, i64)) -> Self {
        let spec = sim.world().grid.spec;
        let seen = observed_cells(sim);
        let (x0, y0, x1, y1) = match view {
            MapView::Whole => (0, 0, spec.width as i64 - 1, spec.height as i64 - 1),
            MapView::Slam => {
                let mut b = (i64::MAX, i64::MAX, i64::MIN, i64::MIN);
                for (i, &v) in seen.iter().enumerate() {
                    if v != -1 {
                        let c = spec.cell_of_index(i);
                        b = (b.0.min(c.x), b.1.min(c.y), b.2.max(c.x), b.3.max(c.y));
                    }
                }
                if b.0 > b.2 {
                    let c = spec.cell_at(sim.pose());
                    b = (c.x, c.y, c.x, c.y);
                }
                let m = (SLAM_MARGIN_M / spec.resolution_m).ceil() as i64;
                let (w, h) = (spec.width as i64, spec.height as i64);
                ((b.0 - m).max(0), (b.1 - m).max(0), (b.2 + m).min(w - 1), (b.3 + m).min(h - 1))
            }
        };
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        let at = |x: i64, y: i64| {
            let c = fare_sim::CellIndex::new(x - shift.0, y - shift.1);
            spec.index(c).map_or(-1, |i| seen[i])
        };
        let cells = (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| (x, y))).map(|(x, y)| at(x, y));
        let r = spec.resolution_m;
        Self {
            spec: GridSpec {
                width: w as u32,
                height: h as u32,
                resolution_m: r,
                origin: Point2::new(spec.origin.x + x0 as f64 * r, spec.origin.y + y0 as f64 * r),
            },
            cells: cells.collect(),
        }
    }

    /// Whether the cell under `p` is free (0) in this grid.
    pub fn is_free_at(&self, p: Point2) -> bool {
        let c = self.spec.cell_at(p);
        self.spec.index(c).is_some_and(|i| self.cells[i] == 0)
    }
}

/// The simulated robot's link to the agent.
pub trait SimBody {
    /// Publishes observation `seq`: the grid `map`, and the pose `pose` (heading `yaw`) at
    /// `stamp` on the robot's clock.
    fn publish(
        &mut self,
        map: &Shown,
        pose: Point2,
        yaw: f64,
        seq: u64,
        stamp: Duration,
    ) -> Result<()>;
    /// Publishes the last observation again (for an agent that joined late).
    fn republish(&mut self) -> Result<()>;
    /// The goal answering observation `seq`, waiting up to `wait`; others are dropped.
    fn goal(&mut self, seq: u64, wait: Duration) -> Option<Point2>;
}

fn zerr(action: &'static str) -> impl FnOnce(zenoh::Error) -> Error {
    move |source| Error::Zenoh { action, source }
}

/// `--io fare`.
pub struct FareBody {
    session: zenoh::Session,
    robot: String,
    waypoints: Subscriber<FifoChannelHandler<Sample>>,
    last: Option<(Vec<u8>, Vec<u8>)>,
}

impl FareBody {
    /// Subscribes to `fare/<robot>/waypoint`.
    pub fn open(session: zenoh::Session, robot: &str) -> Result<Self> {
        let waypoints = session
            .declare_subscriber(keys::waypoint(robot))
            .wait()
            .map_err(zerr("subscribing to waypoints"))?;
        Ok(Self { session, robot: robot.into(), waypoints, last: None })
    }
}

impl SimBody for FareBody {
    fn publish(
        &mut self,
        shown: &Shown,
        at: Point2,
        yaw: f64,
        seq: u64,
        _stamp: Duration,
    ) -> Result<()> {
        let spec = shown.spec;
        let map = MapUpdateMsg {
            header: Header::now(self.robot.clone(), seq),
            resolution_m: spec.resolution_m,
            origin: Point::new(spec.origin.x, spec.origin.y),
            width: spec.width,
            height: spec.height,
            cells: shown.cells.clone(),
        };
        let pose = PoseMsg { header: Header::now(self.robot.clone(), seq), x: at.x, y: at.y, yaw };
        let map = encode(&map).map_err(|source| Error::Encode { what: "map update", source })?;
        let pose = encode(&pose).map_err(|source| Error::Encode { what: "pose", source })?;
        self.last = Some((map, pose));
        self.republish()
    }

    fn republish(&mut self) -> Result<()> {
        let Some((map, pose)) = &self.last else { return Ok(()) };
        self.session
            .put(keys::map(&self.robot), map.clone())
            .wait()
            .map_err(zerr("publishing the map"))?;
        self.session
            .put(keys::pose(&self.robot), pose.clone())
            .wait()
            .map_err(zerr("publishing the pose"))
    }

    fn goal(&mut self, seq: u64, wait: Duration) -> Option<Point2> {
        let s = self.waypoints.recv_timeout(wait).ok()??;
        match decode::<WaypointMsg>(&s.payload().to_bytes()) {
            Ok(w) if w.header.seq == seq => Some(Point2::new(w.x, w.y)),
            Ok(_) => None,
            Err(e) => {
                tracing::warn!("rejected waypoint: {e}");
                None
            }
        }
    }
}

/// The fixed `map → odom` offset the simulated robot's TF shows (as if odometry had drifted),
/// so the agent really composes the chain.
fn map_to_odom() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.5, -0.3, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 0.2),
    )
}

/// `--io ros2`.
pub struct Ros2Body {
    cfg: Ros2Config,
    map_pub: RosPublisher<OccupancyGrid>,
    tf_pub: RosPublisher<TFMessage>,
    /// Holds the latched `map → odom`.
    _tf_static_pub: RosPublisher<TFMessage>,
    goals: RosSubscription<PoseStamped>,
    stamp: Time,
    tf: Option<TFMessage>,
    _node: RosNode,
}

impl Ros2Body {
    /// Declares the node `fare_sim` with its publishers and the goal subscription.
    pub fn open(session: &zenoh::Session, cfg: Ros2Config) -> Result<Self> {
        let node = RosNode::declare(session, cfg.node_named("fare_sim"))?;
        let t = &cfg.topics;
        let mut tf_static_pub = node.publisher::<TFMessage>(&t.tf_static, Qos::latched(1))?;
        let frames = &cfg.frames;
        tf_static_pub.publish(&TFMessage {
            transforms: vec![TransformStamped {
                header: RosHeader::new(Time::default(), frames.map.clone()),
                child_frame_id: frames.odom.clone(),
                transform: isometry_to_transform(&map_to_odom()),
            }],
        })?;
        Ok(Self {
            map_pub: node.publisher(&t.map, Qos::latched(1))?,
            tf_pub: node.publisher(&t.tf, Qos::reliable(100))?,
            goals: node.subscription(&t.goal, Qos::reliable(10))?,
            _tf_static_pub: tf_static_pub,
            stamp: Time::default(),
            tf: None,
            _node: node,
            cfg,
        })
    }
}

impl SimBody for Ros2Body {
    fn publish(
        &mut self,
        shown: &Shown,
        at: Point2,
        yaw: f64,
        _seq: u64,
        stamp: Duration,
    ) -> Result<()> {
        // The robot's clock; a stamp must grow, so one that would not is moved on by 1 ns.
        let ns = (stamp.as_nanos().min(i64::MAX as u128) as i64).max(self.stamp.as_nanos() + 1);
        self.stamp = Time::from_nanos(ns);
        let frames = &self.cfg.frames;
        let grid = visual::grid_message(&shown.spec, shown.cells.clone(), &frames.map, self.stamp);
        self.map_pub.publish(&grid)?;
        let base = Isometry3::from_parts(
            Translation3::new(at.x, at.y, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        self.tf = Some(TFMessage {
            transforms: vec![TransformStamped {
                header: RosHeader::new(self.stamp, frames.odom.clone()),
                child_frame_id: frames.base.clone(),
                transform: isometry_to_transform(&(map_to_odom().inverse() * base)),
            }],
        });
        self.republish()
    }

    fn republish(&mut self) -> Result<()> {
        if let Some(tf) = &self.tf {
            self.tf_pub.publish(tf)?;
        }
        Ok(())
    }

    fn goal(&mut self, _seq: u64, wait: Duration) -> Option<Point2> {
        let g = self.goals.recv_timeout(wait)?.message;
        if g.header.stamp != self.stamp
            || fare_ros2::frame_name(&g.header.frame_id) != self.cfg.frames.map
        {
            tracing::debug!("dropped a goal for another pose or frame");
            return None;
        }
        let p = g.pose.position;
        (p.x.is_finite() && p.y.is_finite()).then(|| Point2::new(p.x, p.y))
    }
}
