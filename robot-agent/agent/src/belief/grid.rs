//! The belief grid: what the robot knows of each cell.

use fare_sim::{CellIndex, Footprint, GridSpec};

/// Knowledge of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum CellState {
    /// Never observed.
    Unknown = 0,
    /// Observed traversable.
    Free = 1,
    /// Observed blocked.
    Occupied = 2,
}

/// An inclusive rectangle of cells; `None`-like when empty (see [`CellBox::is_empty`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellBox {
    /// Lowest column.
    pub x0: i64,
    /// Lowest row.
    pub y0: i64,
    /// Highest column (inclusive).
    pub x1: i64,
    /// Highest row (inclusive).
    pub y1: i64,
}

impl CellBox {
    /// The empty box.
    pub const EMPTY: CellBox = CellBox { x0: i64::MAX, y0: i64::MAX, x1: i64::MIN, y1: i64::MIN };

    /// Every cell of `spec`.
    pub fn covering(spec: &GridSpec) -> CellBox {
        CellBox { x0: 0, y0: 0, x1: spec.width as i64 - 1, y1: spec.height as i64 - 1 }
    }

    /// Whether the box holds no cell.
    pub fn is_empty(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }

    /// Grows the box to hold `c`.
    pub fn include(&mut self, c: CellIndex) {
        self.x0 = self.x0.min(c.x);
        self.y0 = self.y0.min(c.y);
        self.x1 = self.x1.max(c.x);
        self.y1 = self.y1.max(c.y);
    }

    /// The box grown by `n` cells on every side (empty stays empty).
    pub fn expanded(&self, n: i64) -> CellBox {
        if self.is_empty() {
            return *self;
        }
        CellBox { x0: self.x0 - n, y0: self.y0 - n, x1: self.x1 + n, y1: self.y1 + n }
    }

    /// Whether `c` lies in the box.
    pub fn contains(&self, c: CellIndex) -> bool {
        c.x >= self.x0 && c.x <= self.x1 && c.y >= self.y0 && c.y <= self.y1
    }

    /// Distance from the box to a cell centre, in cells (0 inside).
    pub fn distance_cells(&self, c: CellIndex) -> f64 {
        let dx = (self.x0 - c.x).max(c.x - self.x1).max(0) as f64;
        let dy = (self.y0 - c.y).max(c.y - self.y1).max(0) as f64;
        dx.hypot(dy)
    }
}

/// Free / occupied / unknown per cell, on the same [`GridSpec`] as the map it is built from,
/// and the robot's [`Footprint`]: where its body fits ([`BeliefGrid::is_passable`]) is what
/// the viewpoint graph, edges and paths use; sensing (line of sight) uses the cells as they are.
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefGrid {
    spec: GridSpec,
    cells: Vec<CellState>,
    known: usize,
    footprint: Footprint,
    max_range_m: f64,
}

impl BeliefGrid {
    /// An all-unknown belief for a point robot whose sensor's range is not known (so no beam
    /// counts as stopped short, see [`BeliefGrid::with_body`]).
    pub fn new(spec: GridSpec) -> Self {
        Self {
            cells: vec![CellState::Unknown; spec.len()],
            spec,
            known: 0,
            footprint: Footprint::point(),
            max_range_m: 0.0,
        }
    }

    /// The same belief for `body`: where it may stand is the belief eroded by its footprint,
    /// and a beam that ends short of its sensor's range without a return stopped at territory
    /// it cannot see into (see [`fare_sim::Beam::opaque_cell`]).
    pub fn with_body(mut self, body: &fare_sim::RobotBody) -> Self {
        self.footprint = Footprint::new(body.radius_m, self.spec.resolution_m);
        self.max_range_m = body.lidar.range_m;
        self
    }

    /// The robot's footprint on this grid.
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The sensor's maximum range, metres (0 when not known).
    pub fn max_range_m(&self) -> f64 {
        self.max_range_m
    }

    /// Whether the robot's body fits on `c`: `c` and every cell within its radius are known
    /// free ([`Footprint::traversable`]).
    pub fn is_passable(&self, c: CellIndex) -> bool {
        self.footprint.traversable(c, |n| self.is_free(n))
    }

    /// Geometry of the grid.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// State of `c`; cells off the grid are [`CellState::Occupied`] (nothing can go there).
    pub fn state(&self, c: CellIndex) -> CellState {
        self.spec.index(c).map_or(CellState::Occupied, |i| self.cells[i])
    }

    /// Whether `c` is known free.
    pub fn is_free(&self, c: CellIndex) -> bool {
        self.state(c) == CellState::Free
    }

    /// Whether `c` is on the grid and unknown.
    pub fn is_unknown(&self, c: CellIndex) -> bool {
        self.spec.index(c).is_some_and(|i| self.cells[i] == CellState::Unknown)
    }

    /// Sets `c` to `s`; returns whether anything changed (off-grid cells are ignored).
    pub fn set(&mut self, c: CellIndex, s: CellState) -> bool {
        let Some(i) = self.spec.index(c) else { return false };
        let old = self.cells[i];
        if old == s {
            return false;
        }
        match (old == CellState::Unknown, s == CellState::Unknown) {
            (true, false) => self.known += 1,
            (false, true) => self.known -= 1,
            _ => {}
        }
        self.cells[i] = s;
        true
    }

    /// Number of known (free or occupied) cells.
    pub fn known_count(&self) -> usize {
        self.known
    }

    /// The same belief on the larger geometry `spec`, cell (x, y) moved to
    /// (x + shift.0, y + shift.1); cells `spec` adds are unknown, cells that fall off it are
    /// dropped.
    pub fn regridded(&self, spec: GridSpec, shift: (i64, i64)) -> Self {
        let mut out = Self {
            spec,
            cells: vec![CellState::Unknown; spec.len()],
            known: 0,
            footprint: self.footprint.clone(),
            max_range_m: self.max_range_m,
        };
        for (i, &s) in self.cells.iter().enumerate() {
            if s != CellState::Unknown {
                let c = self.spec.cell_of_index(i);
                out.set(CellIndex::new(c.x + shift.0, c.y + shift.1), s);
            }
        }
        out
    }

    /// Row-major cell states.
    pub fn cells(&self) -> &[CellState] {
        &self.cells
    }
}
