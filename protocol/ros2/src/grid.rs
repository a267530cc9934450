//! Validation of incoming occupancy grids: before the agent reads a cell, the grid's shape,
//! resolution, origin and cell values are checked, and a typed [`GridError`] says what was
//! wrong.
//!
//! Limits: at most [`MAX_GRID_SIDE`] cells a side and [`MAX_GRID_CELLS`] cells in all (a
//! 400 m × 400 m floor at 0.05 m is 8000 × 8000 = 64 Mi cells).

use crate::error::GridError;
use crate::geometry::pose_to_isometry;
use crate::msg::OccupancyGrid;
use nalgebra::Isometry3;

pub use crate::msg::MAX_GRID_CELLS;

/// Most cells along one side of an accepted grid.
pub const MAX_GRID_SIDE: u32 = 32_768;

/// A grid's geometry once it passed [`validate_grid`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridGeometry {
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Cell edge, metres.
    pub resolution: f64,
    /// grid frame ← cell (0, 0)'s outer corner.
    pub origin: Isometry3<f64>,
}

/// Checks `grid`: non-empty, within the limits, `data.len() == width × height`, a positive
/// finite resolution, a usable origin pose, and cells of −1 or 0–100.
pub fn validate_grid(grid: &OccupancyGrid) -> Result<GridGeometry, GridError> {
    let (width, height) = (grid.info.width, grid.info.height);
    if width == 0 || height == 0 {
        return Err(GridError::Empty { width, height });
    }
    let cells = width as u64 * height as u64;
    if width > MAX_GRID_SIDE || height > MAX_GRID_SIDE || cells > MAX_GRID_CELLS as u64 {
        return Err(GridError::TooLarge {
            width,
            height,
            max_side: MAX_GRID_SIDE,
            max_cells: MAX_GRID_CELLS,
        });
    }
    if grid.data.len() as u64 != cells {
        return Err(GridError::DataLength { expected: cells, got: grid.data.len() });
    }
    let res = grid.info.resolution;
    if !res.is_finite() || res <= 0.0 {
        return Err(GridError::BadResolution(res));
    }
    let origin = pose_to_isometry(&grid.info.origin).map_err(GridError::BadOrigin)?;
    if let Some((index, &value)) =
        grid.data.iter().enumerate().find(|&(_, &v)| !(-1..=100).contains(&v))
    {
        return Err(GridError::BadCell { index, value });
    }
    Ok(GridGeometry { width, height, resolution: resolution_m(res), origin })
}

/// A float32 resolution as the decimal it was written as: the shortest decimal that reads
/// back as the same float32 (0.05f32 is 0.0500000007…; this gives 0.05), so grids and cells
/// computed in f64 land where the publisher meant them to, not a hair off at every cell.
pub fn resolution_m(r: f32) -> f64 {
    r.to_string().parse::<f64>().unwrap_or(r as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::GeometryError;
    use crate::msg::Quaternion;

    fn grid(w: u32, h: u32) -> OccupancyGrid {
        let mut g = OccupancyGrid::default();
        g.info.width = w;
        g.info.height = h;
        g.info.resolution = 0.05;
        g.data = vec![-1; (w * h) as usize];
        g
    }

    #[test]
    fn accepts_a_good_grid() {
        let g = validate_grid(&grid(3, 2)).unwrap();
        assert_eq!((g.width, g.height), (3, 2));
        assert_eq!(g.resolution, 0.05);
    }

    #[test]
    fn each_rule_has_its_error() {
        let mut g = grid(3, 2);
        g.data.pop();
        assert_eq!(validate_grid(&g), Err(GridError::DataLength { expected: 6, got: 5 }));
        assert!(matches!(validate_grid(&grid(0, 2)), Err(GridError::Empty { .. })));
        let mut big = grid(1, 1);
        big.info.width = MAX_GRID_SIDE + 1;
        assert!(matches!(validate_grid(&big), Err(GridError::TooLarge { .. })));
        big.info.width = MAX_GRID_SIDE;
        big.info.height = MAX_GRID_SIDE;
        assert!(
            matches!(validate_grid(&big), Err(GridError::TooLarge { .. })),
            "cells over the limit"
        );
        for r in [f32::NAN, f32::INFINITY, 0.0, -0.05] {
            let mut g = grid(2, 2);
            g.info.resolution = r;
            assert!(matches!(validate_grid(&g), Err(GridError::BadResolution(_))), "{r}");
        }
        let mut g = grid(2, 2);
        g.info.origin.position.x = f64::NAN;
        assert!(matches!(
            validate_grid(&g),
            Err(GridError::BadOrigin(GeometryError::NotFinite { .. }))
        ));
        let mut g = grid(2, 2);
        g.info.origin.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(matches!(
            validate_grid(&g),
            Err(GridError::BadOrigin(GeometryError::ZeroQuaternion { .. }))
        ));
        let mut g = grid(2, 2);
        g.data[3] = 101;
        assert_eq!(validate_grid(&g), Err(GridError::BadCell { index: 3, value: 101 }));
    }
}
