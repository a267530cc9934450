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

/// Map files (`.png`, `.yaml`, `.yml`) in `dir`, sorted.
pub fn map_files(dir: &Path) -> Result<Vec<String>> {
    let err = |m: String| Error::Output { path: dir.into(), message: m };
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| err(e.to_string()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| matches!(e, "png" | "yaml" | "yml"))
        })
        .filter_map(|p| p.to_str().map(str::to_string))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(err("no .png or .yaml maps in the folder".into()));
    }
    Ok(v)
}
