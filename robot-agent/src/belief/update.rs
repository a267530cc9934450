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

/// ROS OccupancyGrid value → belief state (map_server's thresholds: < 25 free, > 65 occupied).
fn occupancy_state(v: i8) -> CellState {
    match v {
        0..25 => CellState::Free,
        66..=100 => CellState::Occupied,
        _ => CellState::Unknown,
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

    /// Integrates one scan: free along each beam, occupied where it hit. Returns what changed.
    pub fn update_from_scan(&mut self, scan: &Scan, changes: &mut ChangeSet) {
        let spec = *self.spec();
        for beam in &scan.beams {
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
