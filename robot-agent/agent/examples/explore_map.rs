//! Explore a map file: load it, explore it with the greedy planner, print how it went.
//!
//! `cargo run -p fare-agent --example explore_map -- [MAP]` with a ROS map_server
//! `.yaml` or a DungeonMaps `.png`; without one, a small generated warehouse is written as a
//! map_server map first.

use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::{ScenarioSpec, WorldSource};
use fare_sim::generate::{WorldKind, WorldSize, generate};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let dir = tempfile::tempdir()?;
    let map = match std::env::args().nth(1) {
        Some(path) => PathBuf::from(path),
        None => {
            let path = dir.path().join("depot.yaml");
            let world = generate(WorldKind::Warehouse, WorldSize::Small, 7)?;
            fare_sim::mapfile::ros::save(&world, &path)?;
            println!("wrote a 40 m x 30 m warehouse to {}", path.display());
            path
        }
    };
    // A map file gets the embedded map defaults (configs/planner/map.toml).
    let scenario = ScenarioSpec::new(WorldSource::MapFile(map)).build()?;
    let spec = scenario.world.grid.spec;
    println!(
        "{}: {} x {} cells of {} m",
        scenario.world.name, spec.width, spec.height, spec.resolution_m
    );
    let mut ep = Episode::new(scenario.world, &scenario.config, PlannerKind::Greedy.build()?);
    let done = ep.run(|e| {
        if e.sim.metrics().steps % 50 == 0 {
            println!(
                "  {} decisions, {:.0}% explored",
                e.sim.metrics().steps,
                e.sim.coverage() * 100.0
            );
        }
    })?;
    let m = ep.sim.metrics();
    println!(
        "{}: {:.1} m in {} decisions, {:.1}% explored",
        done.name(),
        m.distance_m,
        m.steps,
        ep.sim.coverage() * 100.0
    );
    assert!(m.distance_m > 0.0 && ep.sim.coverage() > 0.0, "the robot moved and saw something");
    Ok(())
}
