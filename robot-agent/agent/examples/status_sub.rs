//! Subscribe to a robot's status: the telemetry `robot-agent` publishes on
//! `fare/<robot>/status` every 10 decisions — guidance mode, decisions per mode, paths
//! received, coverage and pose.
//!
//! ```sh
//! # a robot and a reasoner, peer to peer (see the README), then:
//! cargo run -p fare-agent --example status_sub -- \
//!     --zenoh-config configs/zenoh/peer-reasoner.json5 --count 5
//! # or, alone: the example explores a small world itself on the same Zenoh session
//! cargo run -p fare-agent --example status_sub
//! ```

use clap::Parser;
use fare_agent::episode::Episode;
use fare_agent::link::{Link, open_session, zenoh_config};
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::{ScenarioSpec, WorldSource};
use fare_protocol::{StatusMsg, decode, keys};
use fare_sim::generate::{WorldKind, WorldSize};
use std::path::PathBuf;
use std::time::Duration;
use zenoh::Wait;

/// Prints the status messages of one robot.
#[derive(Parser)]
struct Args {
    /// Zenoh session config (JSON5) to reach the robot; without it, the example runs a small
    /// exploration itself, on the same session.
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Robot id in the keys.
    #[arg(long, default_value = "robot")]
    robot_id: String,
    /// Stop after this many messages.
    #[arg(long, default_value_t = 3)]
    count: usize,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let session = open_session(zenoh_config(args.zenoh_config.as_deref())?)?;
    let key = keys::status(&args.robot_id);
    let statuses = session.declare_subscriber(&key).wait().map_err(anyhow::Error::msg)?;
    println!("subscribed to {key}");
    if args.zenoh_config.is_none() {
        // Play the robot: a greedy exploration whose link publishes on this session.
        let spec = ScenarioSpec::new(WorldSource::Generated {
            kind: WorldKind::Indoor,
            size: WorldSize::Small,
            seed: 1,
        });
        let s = spec.build()?;
        let mut ep = Episode::new(s.world, &s.config, PlannerKind::Greedy.build()?);
        let mut link = Link::open(session.clone(), &args.robot_id)?;
        for _ in 0..10 * args.count {
            if ep.step_linked(&mut link)?.is_some() {
                break;
            }
        }
        println!("explored {} decisions", ep.sim.metrics().steps);
    }
    let mut seen = 0;
    while seen < args.count {
        let Ok(Some(sample)) = statuses.recv_timeout(Duration::from_secs(30)) else { break };
        match decode::<StatusMsg>(&sample.payload().to_bytes()) {
            Ok(s) => {
                seen += 1;
                let coverage = s.coverage.map_or("?".into(), |c| format!("{:.1}%", c * 100.0));
                println!(
                    "decision {:>4}: {:?}, {} guided / {} fallback, {} paths, {coverage} explored, at ({:.1}, {:.1})",
                    s.decisions,
                    s.mode,
                    s.guided_steps,
                    s.fallback_steps,
                    s.paths_received,
                    s.pose.x,
                    s.pose.y
                );
            }
            Err(e) => println!("rejected a status message: {e}"),
        }
    }
    assert_eq!(seen, args.count, "every status message arrived");
    Ok(())
}
