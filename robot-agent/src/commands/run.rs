//! `robot-agent run`: the agent on a robot. Map updates and poses come in over Zenoh (from
//! SLAM, or from the `sim` binary), waypoints go out; the reasoner link works as in
//! `explore`. When no utility is left the robot is sent to where it stands, and the run ends.

use crate::cli::RunArgs;
use crate::config::{AgentConfig, ConfigBase};
use crate::decision::{Agent, Sensing};
use crate::error::{Error, Result};
use crate::io::ZenohRobot;
use crate::link::{EmbeddedReasoner, GuidanceSource, Link, zenoh_config};
use crate::planner::PlannerKind;
use fare_reasoner::service::ServiceConfig;
use fare_sim::{GridSpec, Point2};
use serde::Serialize;
use std::time::Duration;
use zenoh::Wait;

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
    /// Robot payloads that failed to decode.
    pub robot_bad_messages: u64,
    /// Why it stopped: `no_utility` or `robot_silent`.
    pub done_reason: String,
}

/// Runs the agent against a robot on the Zenoh network until no utility is left.
pub fn run(args: &RunArgs) -> Result<RunReport> {
    let planner: PlannerKind = args
        .planner
        .as_deref()
        .unwrap_or(if args.reasoner == "none" { "greedy" } else { "guided" })
        .parse()?;
    let cfg = AgentConfig::load(ConfigBase::Map, args.config.as_deref())?;
    let session = zenoh::open(zenoh_config(args.zenoh_config.as_deref())?)
        .wait()
        .map_err(|e| Error::Link(format!("opening the zenoh session: {e}")))?;
    let embedded = match args.reasoner.as_str() {
        "embedded" => Some(EmbeddedReasoner::start(session.clone(), ServiceConfig::default())?),
        "remote" | "none" => None,
        other => {
            return Err(Error::Link(format!(
                "--reasoner must be none, embedded or remote, got {other:?}"
            )));
        }
    };
    let mut link = if args.reasoner == "none" {
        None
    } else {
        Some(Link::open(session.clone(), &args.robot_id)?)
    };
    let mut robot = ZenohRobot::open(session, &args.robot_id)?;
    let timeout = Duration::from_secs_f64(args.timeout_s.max(0.1));

    let Some((mut map, mut pose)) = robot.next(timeout) else {
        return Err(Error::Link(format!(
            "no map update and pose from robot {:?} within {} s",
            args.robot_id, args.timeout_s
        )));
    };
    let spec = GridSpec {
        width: map.width,
        height: map.height,
        resolution_m: map.resolution_m,
        origin: Point2::new(map.origin.x, map.origin.y),
    };
    let mut agent = Agent::new(
        spec,
        Point2::new(pose.x, pose.y),
        &cfg,
        planner.build_with(&cfg.planner, None)?,
    );
    tracing::info!(robot = %args.robot_id, width = map.width, height = map.height, "robot connected");
    let done_reason = loop {
        if let Some(l) = link.as_mut() {
            l.before_decision(&mut agent);
        }
        let here = Point2::new(pose.x, pose.y);
        let d = agent.decide_on(Sensing::Map(&map));
        agent.relocate(here);
        if let Some(l) = link.as_mut() {
            l.after_decision(&mut agent, None, here);
        }
        let (node, at) = match d.choice {
            Some(c) => (c.waypoint, agent.graph.node(c.waypoint).pos),
            None => (agent.robot(), here),
        };
        robot.send_waypoint(map.header.seq, node.0, at.x, at.y)?;
        if d.choice.is_none() {
            tracing::info!(
                decision = agent.guidance.decision(),
                "no utility left: exploration done"
            );
            break "no_utility";
        }
        agent.arrive(node);
        match robot.next(timeout) {
            Some((m, p)) => (map, pose) = (m, p),
            None => break "robot_silent",
        }
    };
    drop(embedded);
    let c = agent.guidance.counters;
    let report = RunReport {
        robot_id: args.robot_id.clone(),
        decisions: agent.guidance.decision(),
        guided_steps: c.guided_steps,
        fallback_steps: c.fallback_steps,
        mode_switches: c.mode_switches,
        paths_received: c.paths_received,
        robot_bad_messages: robot.bad_messages,
        done_reason: done_reason.into(),
    };
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out)
            .map_err(|e| Error::Output { path: out.clone(), message: e.to_string() })?;
        let path = out.join("metrics.json");
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::Output { path: path.clone(), message: e.to_string() })?;
        std::fs::write(&path, text).map_err(|e| Error::Output { path, message: e.to_string() })?;
    }
    Ok(report)
}
