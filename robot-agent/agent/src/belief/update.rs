//! Scan integration: LiDAR beams → cell states, with a record of what changed.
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

    fn push(&mut self, c: CellIndex) {
        self.cells.push(c);
        self.bbox.include(c);
    }
}

/// A map update that does not fit this belief.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("map update {got} does not match the belief grid {want}")]
pub struct MapMismatch {
    /// The update's geometry.
    pub got: String,
    /// The belief's geometry.
    pub want: String,
}

/// ROS OccupancyGrid value → belief state, by map_server's thresholds
/// ([`fare_sim::Truth::from_occupancy`]).
fn occupancy_state(v: i8) -> CellState {
    match fare_sim::Truth::from_occupancy(v) {
        fare_sim::Truth::Free => CellState::Free,
        fare_sim::Truth::Occupied => CellState::Occupied,
        fare_sim::Truth::Unknown => CellState::Unknown,
    }
}

impl BeliefGrid {
    /// Geometry of a map update, in the same words as [`GridSpec`]'s fields.
    fn describe(width: u32, height: u32, res: f64, x: f64, y: f64) -> String {
        format!("{width} x {height} cells of {res} m at ({x}, {y})")
    }

    /// Integrates a whole-map update from SLAM (the hardware adapter's input). The update
    /// must have this belief's geometry; otherwise nothing changes.
    pub fn update_from_map(
        &mut self,
        msg: &fare_protocol::MapUpdateMsg,
        changes: &mut ChangeSet,
    ) -> Result<(), MapMismatch> {
        let s = *self.spec();
        let same = msg.width == s.width
            && msg.height == s.height
            && (msg.resolution_m - s.resolution_m).abs() < 1e-9
            && (msg.origin.x - s.origin.x).abs() < 1e-9
            && (msg.origin.y - s.origin.y).abs() < 1e-9
            && msg.cells.len() == s.len();
        if !same {
            return Err(MapMismatch {
                got: Self::describe(
                    msg.width,
                    msg.height,
                    msg.resolution_m,
                    msg.origin.x,
                    msg.origin.y,
                ),
                want: Self::describe(s.width, s.height, s.resolution_m, s.origin.x, s.origin.y),
            });
        }
        for (i, &v) in msg.cells.iter().enumerate() {
            let c = s.cell_of_index(i);
            if self.set(c, occupancy_state(v)) {
                changes.push(c);
            }
        }
        Ok(())
    }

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
