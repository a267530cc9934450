//! Ground truth: which cells are free, occupied or unknown, where the robot starts, and what
//! its footprint can reach.

use crate::error::{Error, Result};
use crate::footprint::Footprint;
use crate::generate::WorldKind;
use crate::grid::{CellIndex, GridSpec};
use crate::math::Point2;
use std::collections::VecDeque;

/// What the ground truth says about one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Truth {
    /// Open floor: the robot may drive here and beams pass through.
    Free = 0,
    /// An obstacle: beams end here with a return.
    Occupied = 1,
    /// Unknown territory of a map file (never mapped): the robot can neither enter it nor see
    /// through it, and it is not part of the area to explore. A beam entering it stops without
    /// a return and without revealing it.
    Unknown = 2,
}

impl Truth {
    /// A ROS `nav_msgs/OccupancyGrid` value read with map_server's thresholds: below 25 free,
    /// above 65 occupied, anything else (−1, 25–65) unknown.
    pub fn from_occupancy(v: i8) -> Self {
        match v {
            0..25 => Truth::Free,
            66..=100 => Truth::Occupied,
            _ => Truth::Unknown,
        }
    }

    /// This state as an OccupancyGrid value: 0, 100 or −1.
    pub fn occupancy(self) -> i8 {
        match self {
            Truth::Free => 0,
            Truth::Occupied => 100,
            Truth::Unknown => -1,
        }
    }
}

/// A ground-truth grid: every cell is [`Truth::Free`], [`Truth::Occupied`] or (map files
/// only) [`Truth::Unknown`].
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Geometry of the grid.
    pub spec: GridSpec,
    /// Row-major cell states.
    pub cells: Vec<Truth>,
}

impl OccupancyGrid {
    /// An all-free grid.
    pub fn new_free(spec: GridSpec) -> Self {
        Self { cells: vec![Truth::Free; spec.len()], spec }
    }

    /// State of `c`; cells off the grid are [`Truth::Unknown`].
    pub fn state(&self, c: CellIndex) -> Truth {
        self.spec.index(c).map_or(Truth::Unknown, |i| self.cells[i])
    }

    /// Whether `c` is on the grid and free.
    pub fn is_free(&self, c: CellIndex) -> bool {
        self.state(c) == Truth::Free
    }

    /// Whether the cell at row-major index `i` is occupied.
    pub fn is_occupied_at(&self, i: usize) -> bool {
        self.cells[i] == Truth::Occupied
    }

    /// Sets `c` (ignored off the grid).
    pub fn set(&mut self, c: CellIndex, t: Truth) {
        if let Some(i) = self.spec.index(c) {
            self.cells[i] = t;
        }
    }

    /// Marks `c` occupied or free (ignored off the grid).
    pub fn set_occupied(&mut self, c: CellIndex, occupied: bool) {
        self.set(c, if occupied { Truth::Occupied } else { Truth::Free });
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.cells.iter().filter(|t| **t == Truth::Free).count()
    }

    /// Cells the robot's body fits on ([`Footprint::traversable`]), row-major.
    pub fn traversable(&self, footprint: &Footprint) -> Vec<bool> {
        (0..self.spec.len())
            .map(|i| footprint.traversable(self.spec.cell_of_index(i), |c| self.is_free(c)))
            .collect()
    }

    /// Labels the 4-connected regions of `mask`: per cell the region index (`u32::MAX`
    /// outside the mask), and each region's size in cells. One pass over the grid.
    pub fn components(&self, mask: &[bool]) -> (Vec<u32>, Vec<usize>) {
        let mut label = vec![u32::MAX; self.spec.len()];
        let mut sizes = Vec::new();
        let mut queue = VecDeque::new();
        for i in 0..self.spec.len() {
            if !mask[i] || label[i] != u32::MAX {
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
                        && mask[j]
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

    /// Cells of `mask` 4-connected to `start` within it (row-major). Empty if `start` is not
    /// in the mask.
    pub fn region_of(&self, mask: &[bool], start: CellIndex) -> Vec<bool> {
        let mut out = vec![false; self.spec.len()];
        let Some(s) = self.spec.index(start).filter(|&i| mask[i]) else { return out };
        out[s] = true;
        let mut queue = VecDeque::from([start]);
        while let Some(c) = queue.pop_front() {
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let n = CellIndex::new(c.x + dx, c.y + dy);
                if let Some(j) = self.spec.index(n)
                    && mask[j]
                    && !out[j]
                {
                    out[j] = true;
                    queue.push_back(n);
                }
            }
        }
        out
    }

    /// Cells the robot of `footprint` can reach from `start`: traversable cells 4-connected
    /// to it through traversable cells (row-major). Empty if the start is not traversable.
    pub fn reachable_from(&self, start: CellIndex, footprint: &Footprint) -> Vec<bool> {
        self.region_of(&self.traversable(footprint), start)
    }

    /// A canonical byte encoding (header + one byte per cell), used to compare worlds exactly.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.spec.len() + 40);
        out.extend_from_slice(&self.spec.width.to_le_bytes());
        out.extend_from_slice(&self.spec.height.to_le_bytes());
        out.extend_from_slice(&self.spec.resolution_m.to_le_bytes());
        out.extend_from_slice(&self.spec.origin.x.to_le_bytes());
        out.extend_from_slice(&self.spec.origin.y.to_le_bytes());
        out.extend(self.cells.iter().map(|&t| t as u8));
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

    /// Mask of cells the robot of `footprint` can reach from the start
    /// ([`OccupancyGrid::reachable_from`]).
    pub fn reachable(&self, footprint: &Footprint) -> Vec<bool> {
        self.grid.reachable_from(self.grid.spec.cell_at(self.start), footprint)
    }

    /// `n` starts drawn uniformly, without repeats, from the cells the robot of `footprint`
    /// can reach from this world's start (so each one has the footprint's clearance and sees
    /// the same observable area), as cell centres; the same `seed` draws the same starts.
    /// Fewer than `n` when fewer cells are reachable.
    pub fn random_starts(&self, footprint: &Footprint, n: usize, seed: u64) -> Vec<Point2> {
        use rand::seq::IndexedRandom;
        let cells: Vec<usize> = self
            .reachable(footprint)
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.then_some(i))
            .collect();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
        let spec = self.grid.spec;
        cells.choose_multiple(&mut rng, n).map(|&i| spec.center(spec.cell_of_index(i))).collect()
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
    fn random_starts_are_distinct_reachable_cells_and_follow_the_seed() {
        let spec = GridSpec { width: 20, height: 10, resolution_m: 0.5, origin: Point2::default() };
        let mut grid = OccupancyGrid::new_free(spec);
        // A wall at x = 5 cells leaves the robot the left side only.
        for y in 0..10 {
            grid.set(CellIndex::new(5, y), Truth::Occupied);
        }
        let world = World::new("w", grid, Point2::new(1.25, 2.25)).unwrap();
        let fp = Footprint::new(0.2, 0.5);
        let reach = world.reachable(&fp);
        let a = world.random_starts(&fp, 8, 7);
        assert_eq!(a.len(), 8);
        for p in &a {
            let c = spec.cell_at(*p);
            assert!(reach[spec.index(c).unwrap()], "{p:?} not reachable");
        }
        let mut cells: Vec<_> = a.iter().map(|p| spec.cell_at(*p)).collect();
        cells.sort_by_key(|c| (c.x, c.y));
        cells.dedup();
        assert_eq!(cells.len(), 8, "starts repeat: {a:?}");
        assert_eq!(world.random_starts(&fp, 8, 7), a);
        assert_ne!(world.random_starts(&fp, 8, 8), a);
        let all = reach.iter().filter(|r| **r).count();
        assert_eq!(world.random_starts(&fp, all + 5, 1).len(), all);
    }

    #[test]
    fn occupancy_values_follow_map_servers_thresholds() {
        for (v, want) in
            [(0, Truth::Free), (24, Truth::Free), (25, Truth::Unknown), (65, Truth::Unknown)]
                .into_iter()
                .chain([
                    (66, Truth::Occupied),
                    (100, Truth::Occupied),
                    (-1, Truth::Unknown),
                    (101, Truth::Unknown),
                ])
        {
            assert_eq!(Truth::from_occupancy(v), want, "{v}");
        }
        for t in [Truth::Free, Truth::Occupied, Truth::Unknown] {
            assert_eq!(Truth::from_occupancy(t.occupancy()), t);
        }
    }

    #[test]
    fn reachable_does_not_leak_through_walls() {
        let spec = GridSpec { width: 10, height: 5, resolution_m: 1.0, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for y in 0..5 {
            g.set_occupied(CellIndex::new(4, y), true);
        }
        let r = g.reachable_from(CellIndex::new(0, 0), &Footprint::point());
        assert_eq!(r.iter().filter(|b| **b).count(), 20);
        assert!(World::new("t", g, Point2::new(4.5, 2.5)).is_err());
    }

    #[test]
    fn only_a_generated_world_has_a_description() {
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
