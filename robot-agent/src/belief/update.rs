//! Scan integration: LiDAR beams → cell states, with a record of what changed.
//!
//! The cells a beam reveals are defined once, by [`fare_sim::Beam::revealed_cells`], so the
//! belief and the simulator's ground-truth bookkeeping agree exactly.

use super::grid::{BeliefGrid, CellBox, CellState};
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

impl BeliefGrid {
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
