//! The agent on a robot: map and pose come in over Zenoh (from SLAM, or from the lab's `sim`
//! binary) through one of the two faces of [`RobotIo`] (`fare` or `ros2`), goals go out, and
//! the reasoner link works as in the simulator. The belief follows the SLAM grid as it grows
//! and changes ([`crate::belief::slam`]), and goals that make no progress are given up
//! ([`crate::goal_watch`]). When no utility is left the robot is sent to
//! where it stands, and the run ends; a [`StopFlag`] set from outside (the binary's SIGINT or
//! SIGTERM handler) ends it too, with the recording written. Decisions get the real time
//! since the start ([`WallClock`]).
//!
//! [`run`] is a library function of a plain [`RunSpec`]: it installs no signal handler and
//! writes no report file; the command line (`fare-agent-cli`) does both around it.

use crate::belief::FollowCounters;
use crate::clock::WallClock;
use crate::config::{AgentConfig, ConfigBase};
use crate::decision::{Agent, Sensing};
use crate::error::{Error, Result};
use crate::goal_watch::{GoalCounters, GoalRules, GoalWatch};
use crate::graph::NodeId;
use crate::io::record::RunRecorder;
use crate::io::{FareRobot, IoKind, IoReport, RobotIo, RobotReading, Ros2Config, Ros2Robot};
use crate::link::{GuidanceSource, Link, open_session, zenoh_config};
use crate::planner::PlannerKind;
use fare_sim::Point2;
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
    /// When a goal counts as failed, and for how long its viewpoint is given up.
    pub goals: GoalRules,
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
    /// How the SLAM grids were followed (integrated, growths of the belief, refused).
    pub map: FollowCounters,
    /// Goals given up without progress, waypoints refused as not clear, viewpoints reopened.
    pub goals: GoalCounters,
    /// Viewpoints added where the lattice missed what the body could reach
    /// ([`crate::graph::bridge`]).
    pub bridges: u64,
}

/// How long one receive from the robot may block before the stop flag is looked at again.
const STOP_CHECK: Duration = Duration::from_millis(100);

/// The next reading within `timeout`. The face's own receive does the waiting, in slices of
/// [`STOP_CHECK`] so that a stop is seen; `Err(RunEnd::Interrupted)` when stopped.
fn wait_next(
    robot: &mut dyn RobotIo,
    timeout: Duration,
    stop: &StopFlag,
) -> std::result::Result<Option<RobotReading>, RunEnd> {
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
            return Ok(Some(o));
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

    let first = match wait_next(robot.as_mut(), timeout, stop) {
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
    let map_resolution_m = map.resolution_m;
    let mut agent = Agent::for_map(map, Point2::new(pose.x, pose.y), &cfg, planner_box);
    tracing::info!(robot = %spec.robot_id, width = map.width, height = map.height, "robot connected");
    let clearance_m = cfg.sim.body.radius_m;
    let search_m = cfg.node_resolution_m / 2.0;
    let guidance = link.as_mut().map(|l| l as &mut dyn GuidanceSource);
    let mut watch = GoalWatch::new(spec.goals);
    let done_reason = drive(
        &mut agent,
        robot.as_mut(),
        guidance,
        first,
        Waits { timeout, stop, clearance_m, search_m },
        &mut watch,
        recorder.as_mut(),
    )?;
    if let Some(r) = recorder {
        tracing::info!(messages = r.messages(), "recording written");
        r.finish()?;
    }
    // The embedded reasoner (a thread, with `embedded-reasoner`) stops here, not before.
    #[allow(clippy::drop_non_drop)]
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
        planning_cell_m: agent.model.belief.spec().resolution_m,
        map: agent.model.follower.as_ref().map(|f| f.counters()).unwrap_or_default(),
        goals: watch.counters,
        bridges: agent.model.bridges(),
    })
}

/// How a run waits for the robot, and how far goals must stay from what is not free.
#[derive(Clone, Copy)]
struct Waits<'a> {
    timeout: Duration,
    stop: &'a StopFlag,
    /// The body's radius: every pixel of the latest grid this close to a goal is free.
    clearance_m: f64,
    /// How far from its viewpoint a goal may be moved to find that clearance.
    search_m: f64,
}

/// A robot this close to its goal stands on the goal's node (Nav2's default
/// `xy_goal_tolerance`), metres.
const GOAL_TOLERANCE_M: f64 = 0.25;

/// Most waypoints refused as not clear in one decision before the robot is left with its
/// last goal.
const MAX_UNCLEAR: usize = 8;

/// Decides on each map update and pose the robot sends, on the wall clock, until no utility
/// is left, the robot goes silent or a stop is asked for. Each goal is a free pixel of the
/// latest grid with the body's clearance; a goal without progress is given up ([`GoalWatch`]).
fn drive(
    agent: &mut Agent,
    robot: &mut dyn RobotIo,
    mut guidance: Option<&mut dyn GuidanceSource>,
    mut obs: RobotReading,
    waits: Waits<'_>,
    watch: &mut GoalWatch,
    mut recorder: Option<&mut RunRecorder>,
) -> Result<RunEnd> {
    let clock = WallClock::start();
    let mut last_goal: Option<(NodeId, Point2)> = None;
    loop {
        if let Some(g) = guidance.as_deref_mut() {
            g.before_decision(agent, clock.now());
        }
        let here = Point2::new(obs.pose.x, obs.pose.y);
        let now = obs.stamp;
        for n in watch.expired(now) {
            agent.model.graph.reopen(n, &agent.model.belief);
        }
        // A robot within GOAL_TOLERANCE_M of its goal stands on the goal's node; one that did
        // not get there decides from the viewpoint nearest where it stands (and the node it
        // was sent to keeps its utility). Before the first decision no node is active, and the
        // robot stays on its start node, which stands where it does.
        match last_goal {
            Some((node, at)) if at.distance(here) <= GOAL_TOLERANCE_M => agent.arrive(node),
            _ => agent.relocate(here),
        }
        let mut d = agent.decide_on(Sensing::Map(&obs.map), clock.now());
        // The goal: the waypoint, moved to the nearest pixel with the body's clearance. A goal
        // without progress for the timeout is given up, and a waypoint without clearance is
        // closed; either way the decision is taken again.
        let mut goal = None;
        for _ in 0..=MAX_UNCLEAR {
            let Some(c) = d.choice else { break };
            let dist =
                agent.model.paths.distance(&agent.model.graph, c.goal).unwrap_or(f64::INFINITY);
            if watch.given_up(c.goal, c.waypoint, dist, now) {
                tracing::warn!(
                    goal = c.goal.0,
                    "no progress towards the goal: given up for a while"
                );
                for n in [c.goal, c.waypoint] {
                    if n != agent.robot() {
                        agent.model.graph.close(n);
                    }
                }
                d = agent.decide_on(Sensing::Map(&obs.map), clock.now());
                continue;
            }
            let pos = agent.model.graph.node(c.waypoint).pos;
            let follower = agent.model.follower.as_ref();
            match follower.and_then(|f| f.clear_goal(pos, waits.clearance_m, waits.search_m)) {
                Some(at) => {
                    goal = Some((c.waypoint, at));
                    break;
                }
                None => {
                    tracing::debug!(node = c.waypoint.0, "waypoint not clear in the latest grid");
                    watch.not_clear(c.waypoint, now);
                    agent.model.graph.close(c.waypoint);
                    d = agent.decide_on(Sensing::Map(&obs.map), clock.now());
                }
            }
        }
        if let Some(g) = guidance.as_deref_mut() {
            g.after_decision(agent, None, here, clock.now());
        }
        // Without a choice the robot is sent to where it stands: exploration is done.
        let sent = if d.choice.is_none() { Some((agent.robot(), here)) } else { goal };
        match sent {
            Some((node, at)) => {
                let from = agent.model.graph.node(agent.robot()).pos;
                tracing::debug!(from.x, from.y, here.x, here.y, at.x, at.y, "goal sent");
                robot.send_goal(obs.map.header.seq, node.0, at.x, at.y)?;
            }
            None => tracing::warn!("no waypoint is clear in the latest grid: no goal sent"),
        }
        last_goal = goal;
        robot.show(agent)?;
        if let Some(r) = recorder.as_deref_mut() {
            let t_ns = fare_protocol::now_ms().saturating_mul(1_000_000);
            r.decision(agent, t_ns, here, obs.pose.yaw, sent.map(|g| g.1))?;
        }
        if d.choice.is_none() {
            tracing::info!(
                decision = agent.guidance.decision(),
                "no utility left: exploration done"
            );
            return Ok(RunEnd::NoUtility);
        }
        match wait_next(robot, waits.timeout, waits.stop) {
            Ok(Some(o)) => obs = o,
            Ok(None) => return Ok(RunEnd::RobotSilent),
            Err(end) => {
                tracing::info!("stop requested: ending the run");
                return Ok(end);
            }
        }
    }
}
