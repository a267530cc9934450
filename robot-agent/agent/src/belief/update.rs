//! Scan integration: LiDAR beams → cell states, with a record of what changed (SLAM grids:
//! [`super::slam`]).
//!
//! The cells a beam reveals are defined once, by [`fare_sim::Beam::revealed_cells`], so the
//! belief and the simulator's ground-truth bookkeeping agree exactly.

use super::grid::{BeliefGrid, CellBox, CellState};
#[cfg(doc)]
use fare_sim::GridSpec;
use fare_sim::lidar::CellObservation;
use fare_sim::{CellIndex, Scan};

/// Cells whose state changed in one update, and their bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct ChangeSet {
    /// Changed cells, each once, in the order they changed.
    pub cells: Vec<CellIndex>,
    /// Bounding box of `cells`.
    pub bbox: CellBox,
}

impl Default for ChangeSet {
    fn default() -> Self {
        Self { cells: Vec::new(), bbox: CellBox::EMPTY }
    }
}

impl ChangeSet {
    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    pub(crate) fn push(&mut self, c: CellIndex) {
        self.cells.push(c);
        self.bbox.include(c);
    }
}

impl BeliefGrid {
    /// Integrates one scan: free along each beam, occupied where it hit, and occupied where a
    /// beam stopped short of the sensor's range without a return (territory that can be
    /// neither seen into nor entered: its frontier is dead, not worth visiting). Returns what
    /// changed.
    pub fn update_from_scan(&mut self, scan: &Scan, changes: &mut ChangeSet) {
        let spec = *self.spec();
        let max_range = self.max_range_m();
        for beam in &scan.beams {
            if let Some(cell) = beam.opaque_cell(&spec, scan.origin, max_range)
                && self.is_unknown(cell)
                && self.set(cell, CellState::Occupied)
            {
                changes.push(cell);
            }
            for (cell, obs) in beam.revealed_cells(&spec, scan.origin) {
                let s = match obs {
                    CellObservation::Free => CellState::Free,
                    CellObservation::Occupied => CellState::Occupied,
                };
                if self.set(cell, s) {
                    changes.push(cell);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_sim::lidar::{LidarConfig, cast_scan};
    use fare_sim::{GridSpec, OccupancyGrid, Point2, Truth};

    #[test]
    fn a_beam_stopped_by_unknown_territory_kills_its_frontier() {
        // Unknown territory from column 20 on: beams stop there without a return; the belief
        // marks the cell they stopped at occupied, so no frontier faces it.
        let spec = GridSpec { width: 30, height: 30, resolution_m: 0.4, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for y in 0..30 {
            for x in 20..30 {
                g.set(CellIndex::new(x, y), Truth::Unknown);
            }
        }
        let o = Point2::new(6.2, 6.2);
        let scan = cast_scan(&g, o, &LidarConfig::default());
        let mut b = BeliefGrid::new(spec).with_body(&fare_sim::RobotBody::default());
        let mut ch = ChangeSet::default();
        b.update_from_scan(&scan, &mut ch);
        assert_eq!(b.state(CellIndex::new(19, 15)), CellState::Free);
        assert_eq!(b.state(CellIndex::new(20, 15)), CellState::Occupied);
        assert_eq!(b.state(CellIndex::new(21, 15)), CellState::Unknown);
        // Without the sensor's range the belief cannot tell, and leaves the cell unknown.
        let mut plain = BeliefGrid::new(spec);
        plain.update_from_scan(&scan, &mut ChangeSet::default());
        assert_eq!(plain.state(CellIndex::new(20, 15)), CellState::Unknown);
    }

    #[test]
    fn a_sensor_on_a_cell_boundary_keeps_its_own_cell_free() {
        // The robot stands exactly on the boundary between its free cell (row 10) and a wall
        // (row 9) or unknown territory: beams pointing down stop at distance 0. Its own cell
        // must stay free (it used to be marked as their hit, leaving the start with no edges).
        let spec = GridSpec { width: 20, height: 20, resolution_m: 0.4, origin: Point2::default() };
        for below in [Truth::Occupied, Truth::Unknown] {
            let mut g = OccupancyGrid::new_free(spec);
            for x in 0..20 {
                for y in 0..10 {
                    g.set(CellIndex::new(x, y), below);
                }
            }
            let o = Point2::new(4.2, 4.0);
            assert_eq!(spec.cell_at(o), CellIndex::new(10, 10));
            let scan = cast_scan(&g, o, &LidarConfig::default());
            let mut b = BeliefGrid::new(spec).with_body(&fare_sim::RobotBody::default());
            b.update_from_scan(&scan, &mut ChangeSet::default());
            assert_eq!(b.state(CellIndex::new(10, 10)), CellState::Free, "{below:?}");
            assert!(b.is_passable(CellIndex::new(10, 10)));
            assert_eq!(b.state(CellIndex::new(10, 9)), CellState::Occupied, "{below:?}");
        }
    }
}
