//! `sim`: plays a robot over Zenoh — the simulator publishes map updates and poses on
//! `fare/<robot>/map` and `/pose` and drives to the waypoints received on
//! `fare/<robot>/waypoint`, as a SLAM robot would. For tests and demos of `robot-agent run`.

use clap::Parser;
use fare_agent::cli::WorldArgs;
use fare_agent::link::{open_session, zenoh_config};
use fare_agent::scenario::Scenario;
use fare_protocol::{Header, MapUpdateMsg, Point, PoseMsg, WaypointMsg, decode, encode, keys};
use fare_sim::Simulator;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// A simulated robot on the Zenoh network.
#[derive(Debug, Parser)]
#[command(name = "sim", version, about)]
struct Cli {
    #[command(flatten)]
    world: WorldArgs,
    /// Zenoh session config (JSON5).
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Robot id used in the Zenoh keys.
    #[arg(long, default_value = "robot")]
    robot_id: String,
    /// Give up when no waypoint arrives for this long, seconds.
    #[arg(long, default_value_t = 30.0)]
    timeout_s: f64,
    /// Folder for metrics.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Log filter.
    #[arg(long, default_value = "info", env = "FARE_LOG")]
    log: String,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    fare_agent::cli::init_logging(&cli.log);
    match run(&cli) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(3),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Runs until complete (true), or until the agent stops sending waypoints (false).
fn run(cli: &Cli) -> anyhow::Result<bool> {
    let Scenario { world, config: cfg } = cli.world.spec()?.build()?;
    let session = open_session(zenoh_config(cli.zenoh_config.as_deref())?)?;
    let waypoints = session
        .declare_subscriber(keys::waypoint(&cli.robot_id))
        .wait()
        .map_err(|e| anyhow::anyhow!("zenoh: {e}"))?;
    let name = world.name.clone();
    let mut sim = Simulator::new(world, cfg.sim);
    sim.scan();
    let header = |seq| Header::now(cli.robot_id.clone(), seq);
    let (mut seq, mut blocked, mut done) = (0u64, 0u64, "agent_silent");
    'episode: loop {
        seq += 1;
        let w = sim.world();
        let spec = w.grid.spec;
        let cells = (0..spec.len())
            .map(|i| {
                if !sim.observed()[i] {
                    -1
                } else if w.grid.occupied[i] {
                    100
                } else {
                    0
                }
            })
            .collect();
        let map = MapUpdateMsg {
            header: header(seq),
            resolution_m: spec.resolution_m,
            origin: Point::new(spec.origin.x, spec.origin.y),
            width: spec.width,
            height: spec.height,
            cells,
        };
        let pose = PoseMsg { header: header(seq), x: sim.pose().x, y: sim.pose().y, yaw: 0.0 };
        let (map_bytes, pose_bytes) = (encode(&map)?, encode(&pose)?);
        let publish = || -> anyhow::Result<()> {
            session
                .put(keys::map(&cli.robot_id), map_bytes.clone())
                .wait()
                .map_err(|e| anyhow::anyhow!("zenoh: {e}"))?;
            session
                .put(keys::pose(&cli.robot_id), pose_bytes.clone())
                .wait()
                .map_err(|e| anyhow::anyhow!("zenoh: {e}"))
        };
        publish()?;
        if sim.coverage() >= cfg.complete_coverage {
            done = "complete";
            break;
        }
        if sim.metrics().steps >= cfg.max_steps {
            done = "step_cap";
            break;
        }
        // Wait for the waypoint answering this map update, republishing the update twice a
        // second (as SLAM does), so an agent that starts or reconnects later still gets it.
        let t0 = Instant::now();
        let wp = loop {
            let left = Duration::from_secs_f64(cli.timeout_s).saturating_sub(t0.elapsed());
            if left.is_zero() {
                break 'episode;
            }
            let Ok(Some(s)) = waypoints.recv_timeout(left.min(Duration::from_millis(500))) else {
                publish()?;
                continue;
            };
            match decode::<WaypointMsg>(&s.payload().to_bytes()) {
                Ok(w) if w.header.seq == seq => break w,
                Ok(_) => {}
                Err(e) => tracing::warn!("rejected waypoint: {e}"),
            }
        };
        let to = fare_sim::Point2::new(wp.x, wp.y);
        if to.distance(sim.pose()) < 1e-9 {
            done = "no_utility";
            break;
        }
        if let Err(e) = sim.move_along(&[to]) {
            blocked += 1;
            tracing::warn!("waypoint refused: {e}");
        }
    }
    let m = sim.metrics();
    let report = serde_json::json!({
        "world": name, "seed": cli.world.seed, "robot_id": cli.robot_id, "done_reason": done,
        "coverage": sim.coverage(), "distance_m": m.distance_m, "time_s": m.time_s, "steps": m.steps,
        "blocked_moves": blocked,
    });
    if let Some(out) = &cli.out {
        std::fs::create_dir_all(out)?;
        std::fs::write(out.join("metrics.json"), serde_json::to_string_pretty(&report)?)?;
    }
    println!(
        "sim {}: {} at {:.1}% coverage, {:.1} m, {} steps, {} blocked moves",
        cli.robot_id,
        done,
        sim.coverage() * 100.0,
        m.distance_m,
        m.steps,
        blocked
    );
    Ok(done == "complete")
}
