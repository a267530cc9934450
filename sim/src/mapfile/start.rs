//! The last step of every map reader: the start of the robot, checked where one was asked
//! for and picked where none was, and the [`World`] built around it.
//!
//! A requested start ([`MapOptions::start`](super::MapOptions::start), the file's own, or a
//! DungeonMaps marker) must lie on the map and the robot's body must fit there
//! ([`Footprint`]); without one, the start is the cell of greatest clearance in the largest
//! region the robot fits in. Either way the region the robot can reach from its start must
//! hold at least [`MIN_START_REGION_M2`].

use crate::error::{Error, MapFileError, Result};
use crate::footprint::{Footprint, clearance_cells};
use crate::grid::CellIndex;
use crate::math::Point2;
use crate::world::{OccupancyGrid, Truth, World};
use std::path::Path;

/// Smallest area the robot must be able to reach from its start, square metres: anything
/// smaller is a start in a wall or a speck, not a map to explore.
pub const MIN_START_REGION_M2: f64 = 4.0;

/// Checks `requested` (or picks the automatic start) on the pooled `grid` and builds the
/// world. `what` names where a requested start came from (`start:`, `--start`, the marker).
pub(crate) fn world_with_start(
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
        let free: Vec<bool> = grid.cells.iter().map(|t| *t == Truth::Free).collect();
        clearance_cells(spec.width, spec.height, &free)
    };
    let no_start = |m: String| Error::map_file(path, MapFileError::NoStart(m));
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
                    Truth::Free => "free",
                    Truth::Occupied => "occupied",
                    Truth::Unknown => "unknown",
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
