//! `robot-agent run`: the agent on a robot. Map and pose come in over Zenoh (from SLAM, or
//! from the `sim` binary) through one of the two faces of [`RobotIo`] (`--io fare` or
//! `--io ros2`), goals go out; the reasoner link works as in `explore`. When no utility is
//! left the robot is sent to where it stands, and the run ends; SIGINT (Ctrl-C) or SIGTERM
//! end it too, with metrics.json and the recording written. Decisions get the real time
//! since the start ([`WallClock`]).

use super::create_out_dir;
use crate::cli::{RunArgs, RunReasoner};
use crate::clock::WallClock;
use crate::config::{AgentConfig, ConfigBase};
use crate::decision::{Agent, Sensing};
use crate::error::{Error, Result};
use crate::io::record::RunRecorder;
use crate::io::{FareRobot, IoKind, IoReport, Observation, RobotIo, Ros2Config, Ros2Robot};
use crate::link::{GuidanceSource, Link, open_session, zenoh_config};
use crate::planner::PlannerKind;
use fare_sim::{GridSpec, Point2};
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What `run` writes to `metrics.json`.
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
    /// Why it stopped: `no_utility`, `robot_silent` or `interrupted` (SIGINT/SIGTERM).
    pub done_reason: String,
    /// Resolution of the robot's first map as it arrived, metres per cell.
    pub map_resolution_m: f64,
    /// Planning cell the maps were pooled to (`graph.map_cell_m`, or the map's own when
    /// coarser), metres.
    pub planning_cell_m: f64,
}

/// Set by SIGINT or SIGTERM.
static STOP: AtomicBool = AtomicBool::new(false);

/// How often a wait for the robot looks at [`STOP`].
const STOP_POLL: Duration = Duration::from_millis(200);

/// The next observation within `timeout`, its map pooled to `cell_m` ([`crate::io::pooled`]),
/// and the map's resolution as it arrived, in slices so that a stop request is seen; `Err`
/// when stopped.
fn wait_next(
    robot: &mut dyn RobotIo,
    timeout: Duration,
    cell_m: f64,
) -> std::result::Result<Option<(Observation, f64)>, ()> {
    let t0 = Instant::now();
    loop {
        if STOP.load(Ordering::Relaxed) {
            return Err(());
        }
        let left = timeout.saturating_sub(t0.elapsed());
        if left.is_zero() {
            return Ok(None);
        }
        let slice = Instant::now();
        if let Some(o) = robot.next(left.min(STOP_POLL)) {
            let (map, res) = (crate::io::pooled(&o.map, cell_m), o.map.resolution_m);
            return Ok(Some((Observation { map, ..o }, res)));
        }
        // a face that answered early (it counts silence itself) is not asked in a busy loop
        std::thread::sleep(
            STOP_POLL.saturating_sub(slice.elapsed()).min(Duration::from_millis(20)),
        );
    }
}

/// Runs the agent against a robot on the Zenoh network until no utility is left, the robot
/// goes silent, or SIGINT/SIGTERM.
pub fn run(args: &RunArgs) -> Result<RunReport> {
    let default_planner =
        if args.reasoner == RunReasoner::None { PlannerKind::Greedy } else { PlannerKind::Guided };
    let planner = args.planner.unwrap_or(default_planner);
    let cfg = AgentConfig::load(ConfigBase::Map, args.config.as_deref())?;
    // Built before anything goes on the network, so a planner that cannot run here fails first.
    let planner_box = planner.build_with(&cfg.planner, None)?;
    // Every file is checked before anything is declared on the network.
    let ros2_cfg = (args.io == IoKind::Ros2)
        .then(|| Ros2Config::load(args.ros2_config.as_deref()))
        .transpose()?;
    let mut recorder = args.record.as_deref().map(RunRecorder::create).transpose()?;
    let session = open_session(zenoh_config(args.zenoh_config.as_deref())?)?;
    #[cfg(feature = "embedded-reasoner")]
    let embedded = (args.reasoner == RunReasoner::Embedded)
        .then(|| crate::link::EmbeddedReasoner::start_default(session.clone()))
        .transpose()?;
    let mut link = match args.reasoner {
        RunReasoner::None => None,
        _ => Some(Link::open(session.clone(), &args.robot_id)?),
    };
    let mut robot: Box<dyn RobotIo> = match ros2_cfg {
        None => Box::new(FareRobot::open(session, &args.robot_id)?),
        Some(c) => Box::new(Ros2Robot::open(&session, &args.robot_id, c)?),
    };
    let timeout = Duration::from_secs_f64(args.timeout_s.max(0.1));
    if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed)) {
        tracing::warn!("no SIGINT/SIGTERM handler: {e}");
    }

    let cell_m = cfg.map_cell_m;
    let map_resolution_m;
    let first = match wait_next(robot.as_mut(), timeout, cell_m) {
        Ok(Some((o, source_res))) => {
            map_resolution_m = source_res;
            o
        }
        Ok(None) => {
            return Err(Error::RobotSilent {
                robot: args.robot_id.clone(),
                timeout_s: args.timeout_s,
            });
        }
        Err(()) => return Err(Error::Interrupted),
    };
    let (map, pose) = (&first.map, &first.pose);
    let spec = GridSpec {
        width: map.width,
        height: map.height,
        resolution_m: map.resolution_m,
        origin: Point2::new(map.origin.x, map.origin.y),
    };
    let mut agent = Agent::new(spec, Point2::new(pose.x, pose.y), &cfg, planner_box);
    tracing::info!(robot = %args.robot_id, width = map.width, height = map.height, "robot connected");
    let guidance = link.as_mut().map(|l| l as &mut dyn GuidanceSource);
    let done_reason =
        drive(&mut agent, robot.as_mut(), guidance, first, timeout, cell_m, recorder.as_mut())?;
    if let Some(r) = recorder {
        tracing::info!(messages = r.messages(), "recording written");
        r.finish()?;
    }
    #[cfg(feature = "embedded-reasoner")]
    drop(embedded);
    let c = agent.guidance.counters;
    let report = RunReport {
        robot_id: args.robot_id.clone(),
        decisions: agent.guidance.decision(),
        guided_steps: c.guided_steps,
        fallback_steps: c.fallback_steps,
        mode_switches: c.mode_switches,
        paths_received: c.paths_received,
        robot_bad_messages: robot.report().bad_messages,
        io: robot.report(),
        done_reason: done_reason.into(),
        map_resolution_m,
        planning_cell_m: spec.resolution_m,
    };
    if let Some(out) = &args.out {
        create_out_dir(out)?;
        let path = out.join("metrics.json");
        let text = serde_json::to_string_pretty(&report).map_err(|e| Error::write(&path, e))?;
        std::fs::write(&path, text).map_err(|e| Error::write(&path, e))?;
    }
    Ok(report)
}

/// Decides on each map update and pose the robot sends, on the wall clock, until no utility
/// is left (`no_utility`), the robot goes silent (`robot_silent`) or a signal asks to stop
/// (`interrupted`).
fn drive(
    agent: &mut Agent,
    robot: &mut dyn RobotIo,
    mut guidance: Option<&mut dyn GuidanceSource>,
    mut obs: Observation,
    timeout: Duration,
    cell_m: f64,
    mut recorder: Option<&mut RunRecorder>,
) -> Result<&'static str> {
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
            return Ok("no_utility");
        }
        agent.arrive(node);
        match wait_next(robot, timeout, cell_m) {
            Ok(Some((o, _))) => obs = o,
            Ok(None) => return Ok("robot_silent"),
            Err(()) => {
                tracing::info!("stop requested: ending the run");
                return Ok("interrupted");
            }
        }
    }
}
