//! Pooling a fine map to the planning cell: one rule for map_server maps, DungeonMaps and the
//! grids SLAM sends to `robot-agent run`.
//!
//! Each source pixel belongs to the planning cell that holds its centre. A planning cell is
//! **occupied** if any of its pixels is occupied (conservative: a wall one pixel thick stays a
//! wall, and no obstacle pixel lies within half a cell of a free cell's centre), else
//! **unknown** if more than half of its pixels are unknown (so a laser spike — a free ray one
//! or two pixels wide into unknown — and free specks in unknown margins disappear, while a
//! free cell with a few unknown pixels, e.g. behind furniture, stays free), else **free**.
//! Cells are aligned to the source's lower-left corner, so the origin does not move; partial
//! cells at the top and right edges are judged by the pixels they have.
//!
//! A map file's planning grid may have at most [`MAX_PLANNING_CELLS`] cells; the readers check
//! their estimate of it before they pool.

use crate::error::{Error, MapFileError, Result};
use crate::grid::GridSpec;
use crate::math::Point2;
use crate::world::{OccupancyGrid, Truth};
use std::path::Path;

/// A grid at its source resolution, before pooling.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Geometry at the source resolution.
    pub spec: GridSpec,
    /// Row-major (row 0 = lowest y) pixel states.
    pub cells: Vec<Truth>,
}

/// Width and height of the planning grid `spec` pools to at `cell_m` (the source itself when
/// it is as coarse as `cell_m` or coarser).
pub fn pooled_size(spec: &GridSpec, cell_m: f64) -> (u64, u64) {
    if spec.resolution_m >= cell_m - 1e-9 {
        return (spec.width as u64, spec.height as u64);
    }
    // One cell past the one holding the last pixel's centre (no cell is left without pixels).
    let n = |px: u32| {
        ((px.max(1) as f64 - 0.5) * spec.resolution_m / cell_m).floor().max(0.0) as u64 + 1
    };
    (n(spec.width), n(spec.height))
}

/// Most cells the pooled planning grid of a map file may have (e.g. 800 m × 800 m at 0.4 m).
pub const MAX_PLANNING_CELLS: u64 = 4_000_000;

/// Refuses a map file (`path`) whose planning grid would be `width` × `height` cells of
/// `cell_m` metres when that is more than [`MAX_PLANNING_CELLS`]; the error says how to pool
/// coarser or crop.
pub(crate) fn check_planning_cells(
    path: &Path,
    width: u64,
    height: u64,
    cell_m: f64,
) -> Result<()> {
    if width * height > MAX_PLANNING_CELLS {
        return Err(Error::map_file(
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

/// The pixels of one planning cell so far, and the cell's state by the rule above
/// ([`PoolCount::state`]): the one home of the rule, for whole maps ([`pool`]) and for the
/// cells of a live grid that changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PoolCount {
    occupied: bool,
    unknown: u32,
    total: u32,
}

impl PoolCount {
    /// Counts one pixel.
    pub fn add(&mut self, t: Truth) {
        self.total += 1;
        match t {
            Truth::Occupied => self.occupied = true,
            Truth::Unknown => self.unknown += 1,
            Truth::Free => {}
        }
    }

    /// The cell's state: occupied if any pixel is, else unknown if more than half are, else
    /// free.
    pub fn state(&self) -> Truth {
        if self.occupied {
            Truth::Occupied
        } else if 2 * self.unknown > self.total {
            Truth::Unknown
        } else {
            Truth::Free
        }
    }
}

/// Pools `src` to cells of `cell_m` metres by the rule above. A source as coarse as `cell_m`
/// or coarser is returned unchanged. The caller checks [`pooled_size`] against its limit.
pub fn pool(src: &Raster, cell_m: f64) -> OccupancyGrid {
    let s = src.spec;
    if s.resolution_m >= cell_m - 1e-9 {
        return OccupancyGrid { spec: s, cells: src.cells.clone() };
    }
    let (cw, ch) = pooled_size(&s, cell_m);
    let spec =
        GridSpec { width: cw as u32, height: ch as u32, resolution_m: cell_m, origin: s.origin };
    // Which planning column/row holds each source column/row (by pixel centre).
    let to_cell = |p: u32, n: u64| {
        ((((p as f64 + 0.5) * s.resolution_m) / cell_m).floor() as u64).min(n - 1) as usize
    };
    let col: Vec<usize> = (0..s.width).map(|x| to_cell(x, cw)).collect();
    let mut counts = vec![PoolCount::default(); spec.len()];
    for y in 0..s.height {
        let row = to_cell(y, ch) * cw as usize;
        let line = &src.cells[y as usize * s.width as usize..][..s.width as usize];
        for (x, &t) in line.iter().enumerate() {
            counts[row + col[x]].add(t);
        }
    }
    let cells = counts.iter().map(PoolCount::state).collect();
    OccupancyGrid { spec, cells }
}

/// `src` rotated by `yaw` (radians, counter-clockwise) about its origin, resampled (nearest
/// pixel) onto an axis-aligned raster of the same resolution that holds all of it; pixels of
/// the new raster outside the rotated map are unknown. A yaw within 1e-12 of 0 changes
/// nothing.
pub fn rotate(src: Raster, yaw: f64) -> Raster {
    if yaw.abs() < 1e-12 {
        return src;
    }
    let s = src.spec;
    let (w, h) = s.extent_m();
    let (sin, cos) = yaw.sin_cos();
    let corners = [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)]
        .map(|(x, y)| (s.origin.x + cos * x - sin * y, s.origin.y + sin * x + cos * y));
    let min_x = corners.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let min_y = corners.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    let max_x = corners.iter().map(|c| c.0).fold(f64::NEG_INFINITY, f64::max);
    let max_y = corners.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max);
    let res = s.resolution_m;
    let spec = GridSpec {
        width: ((max_x - min_x) / res - 1e-6).ceil().max(1.0) as u32,
        height: ((max_y - min_y) / res - 1e-6).ceil().max(1.0) as u32,
        resolution_m: res,
        origin: Point2::new(min_x, min_y),
    };
    let mut cells = vec![Truth::Unknown; spec.len()];
    for (i, cell) in cells.iter_mut().enumerate() {
        let p = spec.center(spec.cell_of_index(i));
        let (dx, dy) = (p.x - s.origin.x, p.y - s.origin.y);
        // Back into the source's frame.
        let (u, v) = ((cos * dx + sin * dy) / res, (-sin * dx + cos * dy) / res);
        if u >= 0.0 && v >= 0.0 && u < s.width as f64 && v < s.height as f64 {
            *cell = src.cells[v as usize * s.width as usize + u as usize];
        }
    }
    Raster { spec, cells }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raster(w: u32, h: u32, res: f64, f: impl Fn(u32, u32) -> Truth) -> Raster {
        let spec =
            GridSpec { width: w, height: h, resolution_m: res, origin: Point2::new(-1.0, 2.0) };
        let cells =
            (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
        Raster { spec, cells }
    }

    #[test]
    fn any_occupied_pixel_makes_a_wall_and_a_majority_of_unknown_makes_unknown() {
        // 16 × 8 px of 0.05 m → 2 × 1 cells of 0.4 m.
        let r = raster(16, 8, 0.05, |x, y| match (x, y) {
            (3, 3) => Truth::Occupied,
            (8.., 0..5) => Truth::Unknown, // 40 of 64 pixels
            _ => Truth::Free,
        });
        let g = pool(&r, 0.4);
        assert_eq!((g.spec.width, g.spec.height, g.spec.origin), (2, 1, r.spec.origin));
        assert_eq!(g.cells, vec![Truth::Occupied, Truth::Unknown]);
        // A two-pixel spike of free into unknown disappears; half unknown stays free.
        let spike = raster(8, 8, 0.05, |x, _| if x < 2 { Truth::Free } else { Truth::Unknown });
        assert_eq!(pool(&spike, 0.4).cells, vec![Truth::Unknown]);
        let half = raster(8, 8, 0.05, |x, _| if x < 4 { Truth::Free } else { Truth::Unknown });
        assert_eq!(pool(&half, 0.4).cells, vec![Truth::Free]);
    }

    #[test]
    fn uneven_ratios_and_partial_cells_pool_every_pixel_once() {
        // 0.03 m pixels into 0.4 m cells: 27 px span 0.81 m, but the last pixel's centre
        // (0.795 m) lies in the second cell: 2 cells, the second holding pixels 13–26.
        let r = raster(27, 1, 0.03, |x, _| if x == 26 { Truth::Occupied } else { Truth::Free });
        let g = pool(&r, 0.4);
        assert_eq!((g.spec.width, g.spec.height), (2, 1));
        assert_eq!(g.cells, vec![Truth::Free, Truth::Occupied]);
        let r = raster(28, 1, 0.03, |_, _| Truth::Free);
        assert_eq!(pool(&r, 0.4).spec.width, 3);
        // A map as coarse as the cell is kept.
        let coarse = raster(3, 2, 0.5, |_, _| Truth::Free);
        assert_eq!(pool(&coarse, 0.4).spec, coarse.spec);
    }

    #[test]
    fn rotating_by_a_half_turn_mirrors_the_map_about_its_origin() {
        let r =
            raster(4, 2, 1.0, |x, y| if (x, y) == (0, 0) { Truth::Occupied } else { Truth::Free });
        let t = rotate(r, std::f64::consts::PI);
        assert_eq!((t.spec.width, t.spec.height), (4, 2));
        assert!((t.spec.origin.x - (-5.0)).abs() < 1e-9 && t.spec.origin.y.abs() < 1e-9);
        // The pixel at the origin's corner is now at the top right.
        assert_eq!(t.cells[7], Truth::Occupied);
        assert_eq!(t.cells.iter().filter(|c| **c == Truth::Occupied).count(), 1);
    }
}
