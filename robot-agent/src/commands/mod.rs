//! The subcommands, each a function of its parsed arguments; `main` only dispatches.

pub mod bench;
pub mod communities;
pub mod explore;
pub mod graph;
pub mod run;
pub mod train;

use crate::cli::WorldArgs;
use crate::config::{AgentConfig, ConfigBase};
use crate::error::{Error, Result};
use fare_sim::World;
use fare_sim::generate::{WorldKind, WorldSize, generate};
use std::path::Path;

/// Builds the world and its configuration from the command line.
pub fn world_and_config(args: &WorldArgs) -> Result<(World, AgentConfig)> {
    let (world, base) = match args.world.parse::<WorldKind>() {
        Ok(kind) => {
            let size: WorldSize = args.size.parse()?;
            let base = match kind {
                WorldKind::Indoor => ConfigBase::Indoor,
                WorldKind::Forest => ConfigBase::Forest,
                WorldKind::Warehouse => ConfigBase::Warehouse,
            };
            (generate(kind, size, args.seed)?, base)
        }
        Err(_) => {
            let path = Path::new(&args.world);
            if !path.exists() {
                return Err(Error::Sim(fare_sim::Error::InvalidWorld(format!(
                    "{:?} is neither a world kind (indoor, forest, warehouse) nor an existing map file",
                    args.world
                ))));
            }
            (World::from_path(path)?, ConfigBase::Map)
        }
    };
    let mut cfg = AgentConfig::load(base, args.config.as_deref())?;
    if let Some(n) = args.max_steps {
        cfg.max_steps = n.max(1);
    }
    Ok((world, cfg))
}
