//! The agent on a robot: map and pose come in over Zenoh (from SLAM, or from the lab's `sim`
//! binary) through one of the two faces of [`RobotIo`] (`fare` or `ros2`), goals go out, and
//! the reasoner link works as in the simulator. When no utility is left the robot is sent to
//! where it stands, and the run ends; a [`StopFlag`] set from outside (the binary's SIGINT or
//! SIGTERM handler) ends it too, with the recording written. Decisions get the real time
//! since the start ([`WallClock`]).
//!
//! [`run`] is a library function of a plain [`RunSpec`]: it installs no signal handler and
//! writes no report file; the command line (`fare-agent-cli`) does both around it.

use crate::clock::WallClock;
use crate::config::{AgentConfig, ConfigBase};
use crate::decision::{Agent, Sensing};
use crate::error::{Error, Result};
use crate::io::record::RunRecorder;
use crate::io::{FareRobot, IoKind, IoReport, RobotIo, RobotReading, Ros2Config, Ros2Robot};
use crate::link::{GuidanceSource, Link, open_session, zenoh_config};
use crate::planner::PlannerKind;
use fare_sim::{GridSpec, Point2};
use serde::Serialize;
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Where global guidance comes from in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunReasoner {
    /// A `reasoner-service` on the Zenoh network.
    #[default]
    Remote,
    /// The reasoner service in this process, on the robot's Zenoh session (cargo feature
    /// `embedded-reasoner`).
    Embedded,
    /// No reasoner: local frontier guidance only.
    None,
}

impl RunReasoner {
    /// Every mode, in the order `--help` lists them.
    pub const ALL: [RunReasoner; 3] =
        [RunReasoner::Remote, RunReasoner::Embedded, RunReasoner::None];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RunReasoner::Remote => "remote",
            RunReasoner::Embedded => "embedded",
            RunReasoner::None => "none",
        }
    }
}

impl FromStr for RunReasoner {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| Error::UnknownName {
            what: "reasoner mode",
            name: s.into(),
            known: "remote, embedded, none".into(),
        })
    }
}

impl fmt::Display for RunReasoner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a run is asked to do.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSpec {
    /// The robot's face.
    pub io: IoKind,
    /// The `[ros2]` table overriding the embedded `configs/ros2.toml` (with [`IoKind::Ros2`]).
    pub ros2_config: Option<PathBuf>,
    /// Record map, pose, goals, graph markers, path and guidance events into this MCAP file.
    pub record: Option<PathBuf>,
    /// Zenoh session config (JSON5); without one, a peer that listens nowhere.
    pub zenoh_config: Option<PathBuf>,
    /// Robot id used in the Zenoh keys.
    pub robot_id: String,
    /// Global guidance.
    pub reasoner: RunReasoner,
    /// Planner (default: `guided` with a reasoner, `greedy` without).
    pub planner: Option<PlannerKind>,
    /// Planner TOML overriding the embedded map defaults.
    pub config: Option<PathBuf>,
    /// Give up when the robot sends nothing for this long (at least 0.1 s is waited).
    pub timeout: Duration,
}

/// Asks a running [`run`] to end (cheap to clone; every clone sets the same flag).
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag not yet set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the run to end: it stops at its next wait for the robot.
    pub fn stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether a stop was asked for.
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnd {
    /// No reachable viewpoint had utility left: exploration done.
    NoUtility,
    /// The robot sent nothing usable within the timeout.
    RobotSilent,
    /// A stop was asked for ([`StopFlag::stop`]).
    Interrupted,
}

impl RunEnd {
    /// The name written to metrics.
    pub fn name(self) -> &'static str {
        match self {
            RunEnd::NoUtility => "no_utility",
            RunEnd::RobotSilent => "robot_silent",
            RunEnd::Interrupted => "interrupted",
        }
    }
}

impl fmt::Display for RunEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a run reports (`metrics.json`).
#[derive(Debug, Serialize)]
pub struct RunReport {
    /// Robot id.
    pub robot_id: String,
    /// Decisions made.
    pub decisions: u64,
    /// Decisions steered by a reasoner path.
    pub guided_steps: u64,
    /// Decisions on local frontier guidance.
    pub fallback_steps: u64,
    /// Changes of mode.
    pub mode_switches: u64,
    /// Valid reasoner paths accepted.
    pub paths_received: u64,
    /// Robot payloads refused (undecodable, bad attachment, bad grid or transform).
    pub robot_bad_messages: u64,
    /// What the robot face counted (`io`: `fare` or `ros2`; the ROS 2 face's counters by
    /// reason).
    pub io: IoReport,
    /// Why it stopped.
    pub done_reason: RunEnd,
    /// Resolution of the robot's first map as it arrived, metres per cell.
    pub map_resolution_m: f64,
    /// Planning cell the maps were pooled to (`graph.map_cell_m`, or the map's own when
    /// coarser), metres.
    pub planning_cell_m: f64,
}

/// How long one receive from the robot may block before the stop flag is looked at again.
const STOP_CHECK: Duration = Duration::from_millis(100);

/// The next reading within `timeout`, its map pooled to `cell_m` ([`crate::io::pooled`]),
/// and the map's resolution as it arrived. The face's own receive does the waiting, in slices
/// of [`STOP_CHECK`] so that a stop is seen; `Err(RunEnd::Interrupted)` when stopped.
fn wait_next(
    robot: &mut dyn RobotIo,
    timeout: Duration,
    cell_m: f64,
    stop: &StopFlag,
) -> std::result::Result<Option<(RobotReading, f64)>, RunEnd> {
    let t0 = Instant::now();
    loop {
        if stop.is_stopped() {
            return Err(RunEnd::Interrupted);
        }
        let left = timeout.saturating_sub(t0.elapsed());
        if left.is_zero() {
            return Ok(None);
        }
        if let Some(o) = robot.next(left.min(STOP_CHECK)) {
            let (map, res) = (crate::io::pooled(&o.map, cell_m), o.map.resolution_m);
            return Ok(Some((RobotReading { map, ..o }, res)));
        }
    }
}

/// Runs the agent against a robot on the Zenoh network until no utility is left, the robot
/// goes silent, or `stop` is set. Every file is checked before anything is declared on the
/// network, and the planner is built first, so a bad input fails before the robot moves.
///
/// # Errors
/// A bad config, model or Zenoh config; the robot silent before its first map
/// ([`Error::RobotSilent`]) or a stop before it ([`Error::Interrupted`]); a Zenoh or
/// recording failure.
pub fn run(spec: &RunSpec, stop: &StopFlag) -> Result<RunReport> {
    let default_planner =
        if spec.reasoner == RunReasoner::None { PlannerKind::Greedy } else { PlannerKind::Guided };
    let planner = spec.planner.unwrap_or(default_planner);
    let cfg = AgentConfig::load(ConfigBase::Map, spec.config.as_deref())?;
    let planner_box = planner.build_with(&cfg.planner, None)?;
    let ros2_cfg = (spec.io == IoKind::Ros2)
        .then(|| Ros2Config::load(spec.ros2_config.as_deref()))
        .transpose()?;
    if spec.reasoner == RunReasoner::Embedded && !crate::link::EMBEDDED_REASONER {
        return Err(Error::NoEmbeddedReasoner);
    }
    let mut recorder = spec.record.as_deref().map(RunRecorder::create).transpose()?;
    let session = open_session(zenoh_config(spec.zenoh_config.as_deref())?)?;
    let embedded = (spec.reasoner == RunReasoner::Embedded)
        .then(|| crate::link::start_embedded_reasoner(session.clone()))
        .transpose()?;
    let mut link = match spec.reasoner {
        RunReasoner::None => None,
        _ => Some(Link::open(session.clone(), &spec.robot_id)?),
    };
    let mut robot: Box<dyn RobotIo> = match ros2_cfg {
        None => Box::new(FareRobot::open(session, &spec.robot_id)?),
        Some(c) => Box::new(Ros2Robot::open(&session, &spec.robot_id, c)?),
    };
    let timeout = spec.timeout.max(Duration::from_millis(100));

    let cell_m = cfg.map_cell_m;
    let (first, map_resolution_m) = match wait_next(robot.as_mut(), timeout, cell_m, stop) {
        Ok(Some(first)) => first,
        Ok(None) => {
            return Err(Error::RobotSilent {
                robot: spec.robot_id.clone(),
                timeout_s: timeout.as_secs_f64(),
            });
        }
        Err(_) => return Err(Error::Interrupted),
    };
    let (map, pose) = (&first.map, &first.pose);
    let grid = GridSpec {
        width: map.width,
        height: map.height,
        resolution_m: map.resolution_m,
        origin: Point2::new(map.origin.x, map.origin.y),
    };
    let mut agent = Agent::new(grid, Point2::new(pose.x, pose.y), &cfg, planner_box);
    tracing::info!(robot = %spec.robot_id, width = map.width, height = map.height, "robot connected");
    let guidance = link.as_mut().map(|l| l as &mut dyn GuidanceSource);
    let done_reason = drive(
        &mut agent,
        robot.as_mut(),
        guidance,
        first,
        Waits { timeout, cell_m, stop },
        recorder.as_mut(),
    )?;
    if let Some(r) = recorder {
        tracing::info!(messages = r.messages(), "recording written");
        r.finish()?;
    }
    drop(embedded);
    let c = agent.guidance.counters;
    Ok(RunReport {
        robot_id: spec.robot_id.clone(),
        decisions: agent.guidance.decision(),
        guided_steps: c.guided_steps,
        fallback_steps: c.fallback_steps,
        mode_switches: c.mode_switches,
        paths_received: c.paths_received,
        robot_bad_messages: robot.report().bad_messages,
        io: robot.report(),
        done_reason,
        map_resolution_m,
        planning_cell_m: grid.resolution_m,
    })
}

/// How a run waits for the robot.
#[derive(Clone, Copy)]
struct Waits<'a> {
    timeout: Duration,
    cell_m: f64,
    stop: &'a StopFlag,
}

/// Decides on each map update and pose the robot sends, on the wall clock, until no utility
/// is left, the robot goes silent or a stop is asked for.
fn drive(
    agent: &mut Agent,
    robot: &mut dyn RobotIo,
    mut guidance: Option<&mut dyn GuidanceSource>,
    mut obs: RobotReading,
    waits: Waits<'_>,
    mut recorder: Option<&mut RunRecorder>,
) -> Result<RunEnd> {
    let clock = WallClock::start();
    loop {
        if let Some(g) = guidance.as_deref_mut() {
            g.before_decision(agent, clock.now());
        }
        let here = Point2::new(obs.pose.x, obs.pose.y);
        let d = agent.decide_on(Sensing::Map(&obs.map), clock.now());
        agent.relocate(here);
        if let Some(g) = guidance.as_deref_mut() {
            g.after_decision(agent, None, here, clock.now());
        }
        let (node, at) = match d.choice {
            Some(c) => (c.waypoint, agent.model.graph.node(c.waypoint).pos),
            None => (agent.robot(), here),
        };
        robot.send_goal(obs.map.header.seq, node.0, at.x, at.y)?;
        robot.show(agent)?;
        if let Some(r) = recorder.as_deref_mut() {
            let t_ns = fare_protocol::now_ms().saturating_mul(1_000_000);
            r.decision(agent, t_ns, here, obs.pose.yaw, Some(at))?;
        }
        if d.choice.is_none() {
            tracing::info!(
                decision = agent.guidance.decision(),
                "no utility left: exploration done"
            );
            return Ok(RunEnd::NoUtility);
        }
        agent.arrive(node);
        match wait_next(robot, waits.timeout, waits.cell_m, waits.stop) {
            Ok(Some((o, _))) => obs = o,
            Ok(None) => return Ok(RunEnd::RobotSilent),
            Err(end) => {
                tracing::info!("stop requested: ending the run");
                return Ok(end);
            }
        }
    }
}
