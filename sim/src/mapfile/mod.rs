//! Map files: ROS map_server YAML + image ([`ros`]) and DungeonMaps PNGs ([`dungeon`]),
//! pooled to the planning cell ([`pool`]) and given a checked start.
//!
//! Every reader checks what it reads and fails with [`Error::MapFile`] naming the file and the
//! problem; nothing in a file can make it panic, hang or allocate without bound:
//!
//! - files are read through [`fare_protocol::input`] (regular files only) with caps of
//!   [`MAX_YAML_BYTES`] and [`MAX_IMAGE_BYTES`];
//! - an image may hold at most [`MAX_SOURCE_PIXELS`] pixels and the pooled grid at most
//!   [`MAX_PLANNING_CELLS`] cells; the error says how to pool (a larger `cell_m`) or crop;
//! - the start ([`MapOptions::start`], the file's own, or the automatic one) must lie on the
//!   map, the robot's body must fit there ([`Footprint`]), and the region it can reach from
//!   there must hold at least [`MIN_START_REGION_M2`].

pub mod dungeon;
pub mod pool;
pub mod ros;

use crate::error::{Error, MapFileError, Result};
use crate::footprint::{Footprint, clearance_cells};
use crate::grid::CellIndex;
use crate::math::Point2;
use crate::world::{OccupancyGrid, World};
use fare_protocol::input::{InputError, MIB, read_bytes, read_text};
use std::path::Path;

/// Largest map YAML read, bytes.
pub const MAX_YAML_BYTES: u64 = MIB;
/// Largest map image read, bytes.
pub const MAX_IMAGE_BYTES: u64 = 256 * MIB;
/// Most pixels a map image may have (8192 × 8192; the ROS 2 grid limit of `fare-ros2`).
pub const MAX_SOURCE_PIXELS: u64 = 64 * 1024 * 1024;
/// Most cells the pooled planning grid may have (e.g. 800 m × 800 m at 0.4 m).
pub const MAX_PLANNING_CELLS: u64 = 4_000_000;
/// Smallest area the robot must be able to reach from its start, square metres: anything
/// smaller is a start in a wall or a speck, not a map to explore.
pub const MIN_START_REGION_M2: f64 = 4.0;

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
        Self { cell_m: 0.4, robot_radius_m: 0.3, start: None }
    }
}

/// Reads a map file, choosing the format by extension: `.yaml`/`.yml` → map_server,
/// `.png` → DungeonMaps (1 px = 0.1 m).
pub fn load(path: &Path, opts: &MapOptions) -> Result<World> {
    if !(opts.cell_m.is_finite() && opts.cell_m > 0.0) {
        return Err(err(path, MapFileError::Value(format!("cell size {} m", opts.cell_m))));
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("yaml" | "yml") => ros::load(path, opts),
        Some("png") => {
            let d = dungeon::DungeonOptions { cell_m: opts.cell_m, ..Default::default() };
            dungeon::load(path, &d, opts)
        }
        _ => Err(Error::MapFile { path: path.to_path_buf(), source: MapFileError::UnknownFormat }),
    }
}

/// Wraps a [`MapFileError`] with the file's path.
pub(crate) fn err(path: &Path, source: MapFileError) -> Error {
    Error::MapFile { path: path.to_path_buf(), source }
}

/// Why a capped read failed, without repeating the path (the caller's error names it).
fn input_err(path: &Path, e: InputError) -> Error {
    let why = match e {
        InputError::Missing { source, .. } | InputError::Read { source, .. } => source.to_string(),
        InputError::NotAFile { kind, .. } => format!("not a regular file (it is a {kind})"),
        InputError::TooLarge { size, limit, .. } => {
            format!("{size} bytes is more than the {limit}-byte limit for map files")
        }
        InputError::NotText { offset, .. } => format!("not UTF-8 text (byte {offset})"),
        other => other.to_string(),
    };
    err(path, MapFileError::Read(why))
}

/// The map YAML's text, capped.
pub(crate) fn read_yaml(path: &Path) -> Result<String> {
    read_text(path, MAX_YAML_BYTES).map_err(|e| input_err(path, e))
}

/// Decodes the image at `path` (PGM or PNG, by content), refusing more than
/// [`MAX_SOURCE_PIXELS`] before decoding.
pub(crate) fn read_image(path: &Path) -> Result<image::DynamicImage> {
    let bytes = read_bytes(path, MAX_IMAGE_BYTES).map_err(|e| input_err(path, e))?;
    let bad = |e: image::ImageError| err(path, MapFileError::Image(e.to_string()));
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(&bytes[..])).with_guessed_format().map_err(
            |e| err(path, MapFileError::Image(format!("cannot tell the image format: {e}"))),
        )
    };
    let (w, h) = reader()?.into_dimensions().map_err(bad)?;
    let pixels = w as u64 * h as u64;
    if pixels == 0 {
        return Err(err(path, MapFileError::Image("image has no pixels".into())));
    }
    if pixels > MAX_SOURCE_PIXELS {
        return Err(err(
            path,
            MapFileError::TooLarge(format!(
                "{w} × {h} pixels is more than the limit of {MAX_SOURCE_PIXELS} pixels; crop the \
                 image to the mapped area or down-sample it"
            )),
        ));
    }
    let mut r = reader()?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(pixels * 8 + MIB);
    r.limits(limits);
    r.decode().map_err(bad)
}

/// The pooled grid must stay under [`MAX_PLANNING_CELLS`].
pub(crate) fn check_cells(path: &Path, width: u64, height: u64, cell_m: f64) -> Result<()> {
    if width * height > MAX_PLANNING_CELLS {
        return Err(err(
            path,
            MapFileError::TooLarge(format!(
                "{width} × {height} planning cells of {cell_m} m is more than the limit of \
                 {MAX_PLANNING_CELLS} cells; pool to a larger cell (`graph.map_cell_m` in the \
                 planner TOML) or crop the map"
            )),
        ));
    }
    Ok(())
}

/// Checks `requested` (or picks the automatic start) on the pooled `grid` and builds the
/// world. `what` names where a requested start came from (`start:`, `--start`, the marker).
pub(crate) fn finish(
    path: &Path,
    name: String,
    grid: OccupancyGrid,
    requested: Option<(Point2, &str)>,
    radius_m: f64,
) -> Result<World> {
    let spec = grid.spec;
    let footprint = Footprint::new(radius_m, spec.resolution_m);
    let traversable = grid.traversable(&footprint);
    let clearance = || {
        let free: Vec<bool> = grid.cells.iter().map(|t| *t == crate::world::Truth::Free).collect();
        clearance_cells(spec.width, spec.height, &free)
    };
    let no_start = |m: String| err(path, MapFileError::NoStart(m));
    let start = match requested {
        Some((p, what)) => {
            let c = spec.cell_at(p);
            let Some(i) = spec.index(c) else {
                let (w, h) = spec.extent_m();
                return Err(no_start(format!(
                    "{what} ({:.2}, {:.2}) lies outside the map, which spans x {:.2}..{:.2}, y {:.2}..{:.2}",
                    p.x,
                    p.y,
                    spec.origin.x,
                    spec.origin.x + w,
                    spec.origin.y,
                    spec.origin.y + h
                )));
            };
            if !traversable[i] {
                let state = match grid.cells[i] {
                    crate::world::Truth::Free => "free",
                    crate::world::Truth::Occupied => "occupied",
                    crate::world::Truth::Unknown => "unknown",
                };
                return Err(no_start(format!(
                    "{what} ({:.2}, {:.2}) is in collision: its cell is {state} with a clearance of \
                     {:.2} m to the nearest cell that is not free, less than the robot's radius of \
                     {radius_m} m",
                    p.x,
                    p.y,
                    clearance()[i] * spec.resolution_m
                )));
            }
            p
        }
        None => {
            let (labels, sizes) = grid.components(&traversable);
            let Some(best) =
                (0..sizes.len()).max_by(|&a, &b| sizes[a].cmp(&sizes[b]).then(b.cmp(&a)))
            else {
                return Err(no_start(format!(
                    "the map has no free cell the robot (radius {radius_m} m) fits on"
                )));
            };
            let d = clearance();
            // Greatest clearance in the largest region; the first such cell in row-major order.
            let i = (0..spec.len())
                .filter(|&i| labels[i] == best as u32)
                .max_by(|&a, &b| d[a].total_cmp(&d[b]).then(b.cmp(&a)))
                .ok_or_else(|| no_start("the largest region is empty".into()))?;
            spec.center(spec.cell_of_index(i))
        }
    };
    let region = grid.region_of(&traversable, spec.cell_at(start));
    let area = region.iter().filter(|r| **r).count() as f64 * spec.cell_area_m2();
    if area < MIN_START_REGION_M2 {
        return Err(no_start(format!(
            "the robot (radius {radius_m} m) can reach only {area:.2} m² from its start ({:.2}, \
             {:.2}), less than the minimum of {MIN_START_REGION_M2} m² (a start inside a wall or \
             an enclosed speck)",
            start.x, start.y
        )));
    }
    World::new(name, grid, start).map_err(|e| no_start(e.to_string()))
}

/// The traversable cell nearest `c` within `max_cells` (Chebyshev rings), if any.
pub(crate) fn nearest_traversable(
    grid: &OccupancyGrid,
    footprint: &Footprint,
    c: CellIndex,
    max_cells: i64,
) -> Option<CellIndex> {
    for r in 0..=max_cells {
        for dy in -r..=r {
            for dx in -r..=r {
                let n = CellIndex::new(c.x + dx, c.y + dy);
                if dx.abs().max(dy.abs()) == r && footprint.traversable(n, |c| grid.is_free(c)) {
                    return Some(n);
                }
            }
        }
    }
    None
}

impl World {
    /// Reads a map file: `.yaml`/`.yml` (ROS map_server) or `.png` (DungeonMaps), pooled and
    /// checked as [`MapOptions`] says ([`load`]).
    pub fn from_path(path: &Path, opts: &MapOptions) -> Result<Self> {
        load(path, opts)
    }
}
