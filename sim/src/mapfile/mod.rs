//! Map files: ROS map_server YAML + image ([`ros`]) and DungeonMaps PNGs ([`dungeon`]), read
//! into a [`World`] by [`load`] (or [`World::from_path`]), which picks the reader by the
//! file's extension.
//!
//! Every reader takes the same steps, each in its own module, and fails with
//! [`Error::MapFile`] naming the file and the problem; nothing in a file can make it panic,
//! hang or allocate without bound:
//!
//! 1. read the files under caps (`read`: [`MAX_YAML_BYTES`], [`MAX_IMAGE_BYTES`],
//!    [`MAX_SOURCE_PIXELS`]);
//! 2. turn pixels into ground truth by the format's rules ([`ros`], [`dungeon`]);
//! 3. pool to the planning cell [`MapOptions::cell_m`] ([`pool`]), at most
//!    [`MAX_PLANNING_CELLS`] cells (the error says how to pool coarser or crop);
//! 4. check the start ([`MapOptions::start`], the file's own, or the automatic one) and build
//!    the world (`start`): the start must lie on the map, the robot's body must fit there
//!    ([`Footprint`](crate::Footprint)), and the region it can reach from there must hold at
//!    least [`MIN_START_REGION_M2`].

pub mod dungeon;
pub mod pool;
mod read;
pub mod ros;
mod start;

pub use pool::MAX_PLANNING_CELLS;
pub use read::{MAX_IMAGE_BYTES, MAX_SOURCE_PIXELS, MAX_YAML_BYTES};
pub use start::MIN_START_REGION_M2;

use crate::error::{Error, MapFileError, Result};
use crate::math::Point2;
use crate::world::World;
use std::path::Path;

/// How a map file becomes a [`World`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapOptions {
    /// Planning cell size, metres (0.4 by default): finer maps are pooled to it
    /// ([`pool::pool`]); a map at this resolution or coarser is kept as it is.
    pub cell_m: f64,
    /// Radius of the robot's body, metres (0.3 by default), for the start checks.
    pub robot_radius_m: f64,
    /// A start that overrides the file's own (`--start X,Y`), metres, map frame.
    pub start: Option<Point2>,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self { cell_m: 0.4, robot_radius_m: crate::body::DEFAULT_RADIUS_M, start: None }
    }
}

/// Reads a map file, choosing the format by extension: `.yaml`/`.yml` → map_server,
/// `.png` → DungeonMaps (1 px = 0.1 m).
pub fn load(path: &Path, opts: &MapOptions) -> Result<World> {
    if !(opts.cell_m.is_finite() && opts.cell_m > 0.0) {
        return Err(Error::map_file(
            path,
            MapFileError::Value(format!("cell size {} m", opts.cell_m)),
        ));
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("yaml" | "yml") => ros::load(path, opts),
        Some("png") => {
            let d = dungeon::DungeonOptions { cell_m: opts.cell_m, ..Default::default() };
            dungeon::load(path, &d, opts)
        }
        _ => Err(Error::map_file(path, MapFileError::UnknownFormat)),
    }
}

impl World {
    /// Reads a map file: `.yaml`/`.yml` (ROS map_server) or `.png` (DungeonMaps), pooled and
    /// checked as [`MapOptions`] says ([`load`]).
    pub fn from_path(path: &Path, opts: &MapOptions) -> Result<Self> {
        load(path, opts)
    }
}
