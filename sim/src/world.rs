//! Ground truth: which cells are occupied, where the robot starts, and what is reachable.

use crate::error::{Error, Result};
use crate::generate::WorldKind;
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use std::collections::VecDeque;
use std::path::Path;

/// A ground-truth occupancy grid: every cell is free or occupied (map files' "unknown" cells
/// are read as occupied: nothing there can be explored).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Geometry of the grid.
    pub spec: GridSpec,
    /// Row-major, `true` = occupied.
    pub occupied: Vec<bool>,
}

impl OccupancyGrid {
    /// An all-free grid.
    pub fn new_free(spec: GridSpec) -> Self {
        Self { occupied: vec![false; spec.len()], spec }
    }

    /// Whether `c` is on the grid and free.
    pub fn is_free(&self, c: CellIndex) -> bool {
        self.spec.index(c).is_some_and(|i| !self.occupied[i])
    }

    /// Marks `c` occupied (ignored off the grid).
    pub fn set_occupied(&mut self, c: CellIndex, occupied: bool) {
        if let Some(i) = self.spec.index(c) {
            self.occupied[i] = occupied;
        }
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.occupied.iter().filter(|o| !**o).count()
    }

    /// Labels the 4-connected free regions: per cell the region index (`u32::MAX` for
    /// occupied cells), and each region's size in cells. One pass over the grid.
    pub fn components(&self) -> (Vec<u32>, Vec<usize>) {
        let mut label = vec![u32::MAX; self.spec.len()];
        let mut sizes = Vec::new();
        let mut queue = VecDeque::new();
        for i in 0..self.spec.len() {
            if self.occupied[i] || label[i] != u32::MAX {
                continue;
            }
            let id = sizes.len() as u32;
            let mut size = 0;
            label[i] = id;
            queue.push_back(self.spec.cell_of_index(i));
            while let Some(c) = queue.pop_front() {
                size += 1;
                for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                    let n = CellIndex::new(c.x + dx, c.y + dy);
                    if let Some(j) = self.spec.index(n)
                        && !self.occupied[j]
                        && label[j] == u32::MAX
                    {
                        label[j] = id;
                        queue.push_back(n);
                    }
                }
            }
            sizes.push(size);
        }
        (label, sizes)
    }

    /// Free cells 4-connected to `start` (row-major mask). Empty if `start` is not free.
    pub fn reachable_from(&self, start: CellIndex) -> Vec<bool> {
        let Some(s) = self.spec.index(start).filter(|&i| !self.occupied[i]) else {
            return vec![false; self.spec.len()];
        };
        let (label, _) = self.components();
        label.iter().map(|&l| l == label[s]).collect()
    }

    /// A canonical byte encoding (header + one byte per cell), used to compare worlds exactly.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.spec.len() + 40);
        out.extend_from_slice(&self.spec.width.to_le_bytes());
        out.extend_from_slice(&self.spec.height.to_le_bytes());
        out.extend_from_slice(&self.spec.resolution_m.to_le_bytes());
        out.extend_from_slice(&self.spec.origin.x.to_le_bytes());
        out.extend_from_slice(&self.spec.origin.y.to_le_bytes());
        out.extend(self.occupied.iter().map(|&o| o as u8));
        out
    }
}

/// A world to explore: ground truth plus the robot's start position, and what made it.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Human-readable name (`indoor`, `forest`, `warehouse`, or the map file's stem).
    pub name: String,
    /// The generator that made this world; `None` for a map file or a hand-built world, which
    /// say nothing about what they show.
    pub kind: Option<WorldKind>,
    /// The ground-truth map.
    pub grid: OccupancyGrid,
    /// Start position, metres, world frame; always on a free cell.
    pub start: Point2,
}

impl World {
    /// The environment description of a generated world ([`WorldKind::description`]); `None`
    /// for a map file, whatever its name.
    pub fn description(&self) -> Option<&'static str> {
        self.kind.map(WorldKind::description)
    }

    /// Builds a world that no generator made (a map file, a test fixture), checking that the
    /// start lies on a free cell.
    pub fn new(name: impl Into<String>, grid: OccupancyGrid, start: Point2) -> Result<Self> {
        let c = grid.spec.cell_at(start);
        if !grid.is_free(c) {
            return Err(Error::InvalidWorld(format!(
                "start ({:.2}, {:.2}) is not on a free cell",
                start.x, start.y
            )));
        }
        Ok(Self { name: name.into(), kind: None, grid, start })
    }

    /// A world the generator of `kind` made, named after it.
    pub fn generated(kind: WorldKind, grid: OccupancyGrid, start: Point2) -> Result<Self> {
        Ok(Self { kind: Some(kind), ..Self::new(kind.name(), grid, start)? })
    }

    /// Reads a map file: `.yaml`/`.yml` (ROS map_server) or `.png` (DungeonMaps).
    pub fn from_path(path: &Path) -> Result<Self> {
        crate::mapfile::load(path)
    }

    /// Mask of ground-truth free cells reachable from the start (4-connected).
    pub fn reachable(&self) -> Vec<bool> {
        self.grid.reachable_from(self.grid.spec.cell_at(self.start))
    }

    /// Canonical bytes of the world (grid + start), for exact comparisons and hashing.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = self.grid.to_bytes();
        b.extend_from_slice(&self.start.x.to_le_bytes());
        b.extend_from_slice(&self.start.y.to_le_bytes());
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reachable_does_not_leak_through_walls() {
        let spec = GridSpec { width: 10, height: 5, resolution_m: 1.0, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for y in 0..5 {
            g.set_occupied(CellIndex::new(4, y), true);
        }
        let r = g.reachable_from(CellIndex::new(0, 0));
        assert_eq!(r.iter().filter(|b| **b).count(), 20);
        assert!(World::new("t", g, Point2::new(4.5, 2.5)).is_err());
    }

    #[test]
    fn issue_18_only_a_generated_world_has_a_description() {
        let spec = GridSpec { width: 4, height: 4, resolution_m: 1.0, origin: Point2::default() };
        let g = OccupancyGrid::new_free(spec);
        // A map file named after a generated kind is still a map file.
        let map = World::new("forest", g.clone(), Point2::new(1.5, 1.5)).unwrap();
        assert_eq!((map.kind, map.description()), (None, None));
        let forest = World::generated(WorldKind::Forest, g, Point2::new(1.5, 1.5)).unwrap();
        assert_eq!(forest.name, "forest");
        assert_eq!(forest.description(), Some(WorldKind::Forest.description()));
    }
}
