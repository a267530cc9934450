//! Map files: ROS map_server YAML + image ([`ros`]) and DungeonMaps PNGs ([`dungeon`]).
//!
//! Every reader checks what it reads and fails with [`Error::MapFile`] naming the file and the
//! problem; nothing in a file can make it panic.

pub mod dungeon;
pub mod ros;

use crate::error::{Error, MapFileError, Result};
use crate::grid::CellIndex;
use crate::math::Point2;
use crate::world::{OccupancyGrid, World};
use std::path::Path;

/// Reads a map file, choosing the format by extension: `.yaml`/`.yml` → map_server,
/// `.png` → DungeonMaps (1 px = 0.1 m, 0.4 m cells).
pub fn load(path: &Path) -> Result<World> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("yaml" | "yml") => ros::load(path),
        Some("png") => dungeon::load(path, &dungeon::DungeonOptions::default()),
        _ => Err(Error::MapFile { path: path.to_path_buf(), source: MapFileError::UnknownFormat }),
    }
}

/// Wraps a [`MapFileError`] with the file's path.
pub(crate) fn err(path: &Path, source: MapFileError) -> Error {
    Error::MapFile { path: path.to_path_buf(), source }
}

/// A start for maps that carry none: the free cell nearest the centroid of the largest
/// 4-connected free region.
pub(crate) fn auto_start(grid: &OccupancyGrid) -> Option<Point2> {
    let spec = grid.spec;
    let (labels, sizes) = grid.components();
    let label = &labels;
    // Largest region; the first one found on a tie.
    let best = (0..sizes.len()).max_by(|&a, &b| sizes[a].cmp(&sizes[b]).then(b.cmp(&a)))? as u32;
    let members = || {
        (0..spec.len())
            .filter(move |&j| label[j] == best)
            .map(|j| spec.center(spec.cell_of_index(j)))
    };
    let (sx, sy) = members().fold((0.0, 0.0), |(x, y), c| (x + c.x, y + c.y));
    let n = sizes[best as usize] as f64;
    let centroid = Point2::new(sx / n, sy / n);
    members().min_by(|a, b| a.distance(centroid).total_cmp(&b.distance(centroid)))
}

/// The free cell nearest `c` within `max_cells` (Chebyshev rings), if any.
pub(crate) fn nearest_free(
    grid: &OccupancyGrid,
    c: CellIndex,
    max_cells: i64,
) -> Option<CellIndex> {
    for r in 0..=max_cells {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx.abs().max(dy.abs()) == r && grid.is_free(CellIndex::new(c.x + dx, c.y + dy)) {
                    return Some(CellIndex::new(c.x + dx, c.y + dy));
                }
            }
        }
    }
    None
}
