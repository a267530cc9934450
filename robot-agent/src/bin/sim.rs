//! `sim`: plays a robot over Zenoh for tests and demos of `robot-agent run`, with either face
//! ([`fare_lab::sim_body`]): `--io fare` publishes map updates and poses on
//! `fare/<robot>/map` and `/pose` and drives to the waypoints on `fare/<robot>/waypoint`;
//! `--io ros2` is a ROS 2 node `fare_sim` with `/map`, `/tf`, `/tf_static` and `/goal_pose`,
//! as a SLAM + Nav2 robot on rmw_zenoh would be.

use clap::Parser;
use fare_agent::episode::DoneReason;
use fare_agent::io::{IoKind, Ros2Config};
use fare_agent::link::{open_session, zenoh_config};
use fare_agent::scenario::Scenario;
use fare_agent_cli::{LogArgs, choice, init_logging, one_line, timeout_s};
use fare_lab::cli::WorldArgs;
use fare_lab::sim_body::{FareBody, MapView, Ros2Body, Shown, SimBody};
use fare_sim::{Point2, Simulator};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// A simulated robot on the Zenoh network.
#[derive(Debug, Parser)]
#[command(
    name = "sim",
    version,
    about = "FARE simulated robot: plays a robot over Zenoh (FARE's messages or a ROS 2 node) for `robot-agent run`.",
    after_help = "Exit status: 0 when the map was completed, 3 when the episode ended otherwise (decision cap, no utility, or no waypoint within --timeout-s), 1 on an error."
)]
struct Cli {
    #[command(flatten)]
    world: WorldArgs,
    /// The face to show: `fare` (FARE's messages) or `ros2` (a ROS 2 node over rmw_zenoh).
    #[arg(long, value_parser = choice(&IoKind::ALL, IoKind::name), default_value = "fare")]
    io: IoKind,
    /// The `[ros2]` table overriding the embedded configs/ros2.toml (with `--io ros2`).
    #[arg(long)]
    ros2_config: Option<PathBuf>,
    /// Zenoh session config (JSON5).
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Robot id used in the Zenoh keys.
    #[arg(long, default_value = "robot")]
    robot_id: String,
    /// Give up when no waypoint arrives for this long, seconds (0.1 to 86400).
    #[arg(long, default_value_t = 30.0, value_parser = timeout_s, allow_negative_numbers = true)]
    timeout_s: f64,
    /// The grid published: `slam` (the box of what was seen plus a margin, growing and moving
    /// its origin as slam_toolbox's does) or `whole` (the world's whole geometry from the start).
    #[arg(long, value_parser = choice(&MapView::ALL, MapView::name), default_value = "slam")]
    map_view: MapView,
    /// Every this many observations, publish one grid re-rendered as a loop closure would
    /// (its content moved by a pixel or two); 0 for never.
    #[arg(long, default_value_t = 0)]
    loop_closure_every: u64,
    /// A blocked goal: goals within R metres of (X, Y), as `X,Y,R`, are refused (the robot
    /// stays put, as behind a closed door) until --blocked-for-s of the robot's clock passed.
    #[arg(long, value_parser = parse_blocked, allow_hyphen_values = true)]
    blocked_goal: Option<(Point2, f64)>,
    /// How long the blocked goal stays blocked, seconds of the robot's clock (0.1 to 86400).
    #[arg(long, default_value_t = 120.0, value_parser = timeout_s)]
    blocked_for_s: f64,
    /// Robot's clock spent on a refused goal (trying, then giving up), seconds (0.1 to 86400).
    #[arg(long, default_value_t = 5.0, value_parser = timeout_s)]
    refused_goal_s: f64,
    /// Folder for metrics.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Logging (default: info).
    #[command(flatten)]
    log: LogArgs,
}

/// Why the simulated robot stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
enum SimEnd {
    /// The episode ended as an in-process one would: complete, decision cap, or the agent
    /// sent the robot to where it stands (no utility left).
    Episode(DoneReason),
    /// No goal arrived within `--timeout-s`.
    AgentSilent,
}

impl SimEnd {
    fn name(self) -> &'static str {
        match self {
            SimEnd::Episode(d) => d.name(),
            SimEnd::AgentSilent => "agent_silent",
        }
    }
}

/// `X,Y,R` with R > 0, all finite.
fn parse_blocked(s: &str) -> Result<(Point2, f64), String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, r] if v.iter().all(|n| n.is_finite()) && r > 0.0 => Ok((Point2::new(x, y), r)),
        _ => Err(format!("want X,Y,R with finite numbers and R > 0, got {s:?}")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(&cli.log.filter("info"));
    match run(&cli) {
        Ok(SimEnd::Episode(DoneReason::Complete)) => ExitCode::SUCCESS,
        Ok(_) => ExitCode::from(3),
        Err(e) => {
            eprintln!("error: {}", one_line(e.chain()));
            ExitCode::FAILURE
        }
    }
}

/// Runs until the episode ends or the agent stops sending waypoints.
fn run(cli: &Cli) -> anyhow::Result<SimEnd> {
    let Scenario { world, config: cfg } = cli.world.spec()?.build()?;
    let session = open_session(zenoh_config(cli.zenoh_config.as_deref())?)?;
    let mut body: Box<dyn SimBody> = match cli.io {
        IoKind::Fare => Box::new(FareBody::open(session.clone(), &cli.robot_id)?),
        IoKind::Ros2 => {
            Box::new(Ros2Body::open(&session, Ros2Config::load(cli.ros2_config.as_deref())?)?)
        }
    };
    let name = world.name.clone();
    let mut sim = Simulator::new(world, cfg.sim);
    sim.scan();
    let (mut seq, mut blocked, mut done, mut yaw) = (0u64, 0u64, SimEnd::AgentSilent, 0.0f64);
    // The robot's clock: 0.1 s per observation, the time driven, and the time refused goals
    // cost.
    let mut refused_s = 0.0;
    let (mut refused, mut not_free, mut closures) = (0u64, 0u64, 0u64);
    'episode: loop {
        seq += 1;
        let closure = cli.loop_closure_every > 0 && seq.is_multiple_of(cli.loop_closure_every);
        let shift = if closure {
            closures += 1;
            [(1, 0), (0, -1), (-2, 1), (1, 2)][(closures % 4) as usize]
        } else {
            (0, 0)
        };
        let shown = Shown::of(&sim, cli.map_view, shift);
        let clock_s = seq as f64 * 0.1 + sim.metrics().time_s + refused_s;
        body.publish(&shown, sim.pose(), yaw, seq, Duration::from_secs_f64(clock_s))?;
        if sim.coverage() >= cfg.complete_coverage {
            done = SimEnd::Episode(DoneReason::Complete);
            break;
        }
        if sim.metrics().steps >= cfg.max_steps {
            done = SimEnd::Episode(DoneReason::StepCap);
            break;
        }
        // Wait for the goal answering this observation, publishing it again twice a second
        // (as SLAM and TF do), so an agent that starts or reconnects later still gets it.
        let t0 = Instant::now();
        let mut published = Instant::now();
        // `--timeout-s` is within 0.1..=86400 (clap), so it fits a Duration.
        let timeout = Duration::from_secs_f64(cli.timeout_s);
        let to = loop {
            let left = timeout.saturating_sub(t0.elapsed());
            if left.is_zero() {
                break 'episode;
            }
            if let Some(to) = body.goal(seq, left.min(Duration::from_millis(100))) {
                break to;
            }
            if published.elapsed() >= Duration::from_millis(500) {
                body.republish()?;
                published = Instant::now();
            }
        };
        let from = sim.pose();
        if to.distance(from) < 1e-6 {
            done = SimEnd::Episode(DoneReason::NoUtility);
            break;
        }
        if !shown.is_free_at(to) {
            not_free += 1;
            tracing::warn!(
                x = to.x,
                y = to.y,
                "goal on a cell the published grid does not show free"
            );
        }
        if let Some((c, r)) = cli.blocked_goal
            && to.distance(c) <= r
            && clock_s < cli.blocked_for_s
        {
            refused += 1;
            refused_s += cli.refused_goal_s;
            tracing::info!(x = to.x, y = to.y, "goal refused: blocked");
            continue;
        }
        match sim.move_along(&[to]) {
            Ok(_) => yaw = (to.y - from.y).atan2(to.x - from.x),
            Err(e) => {
                blocked += 1;
                tracing::warn!("waypoint refused: {e}");
            }
        }
    }
    let m = sim.metrics();
    let report = serde_json::json!({
        "world": name, "seed": cli.world.seed, "robot_id": cli.robot_id, "done_reason": done.name(),
        "coverage": sim.coverage(), "distance_m": m.distance_m, "time_s": m.time_s, "steps": m.steps,
        "blocked_moves": blocked, "goals_refused": refused, "goals_not_free": not_free,
        "loop_closures": closures, "map_view": cli.map_view.name(),
    });
    if let Some(out) = &cli.out {
        std::fs::create_dir_all(out)?;
        std::fs::write(out.join("metrics.json"), serde_json::to_string_pretty(&report)?)?;
    }
    println!(
        "sim {}: {} at {:.1}% coverage, {:.1} m, {} steps, {} blocked moves",
        cli.robot_id,
        done.name(),
        sim.coverage() * 100.0,
        m.distance_m,
        m.steps,
        blocked
    );
    Ok(done)
}
