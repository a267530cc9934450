//! A belief that follows a SLAM map: the grid slam_toolbox, Cartographer or GMapping publish
//! grows as the robot sees more, its origin moves when it grows towards −x or −y, and a loop
//! closure re-renders it.
//!
//! [`MapFollower`] keeps the last grid it was sent at its source resolution and integrates
//! each new one into the [`BeliefGrid`] by what changed:
//!
//! - **Anchored planning cells.** A source pixel belongs to the planning cell of the belief
//!   that holds its centre, and the belief's cells are fixed in the map frame (the first grid's
//!   origin is the anchor; the belief's origin only ever moves by whole multiples of
//!   [`MapFollower::align`] cells), so pooling does not shift when the grid's origin moves by a
//!   fraction of a planning cell, and lattice viewpoints stay where they were.
//! - **Diffed against the last grid.** Rows of the new grid are compared with the overlapping
//!   rows of the last one in spans; only the planning cells holding a changed pixel, or a pixel
//!   the last grid did not have, are pooled again ([`fare_sim::mapfile::pool::PoolCount`], the
//!   map files' rule) from the new grid's pixels. Cells outside the new grid keep what the
//!   belief knew (a grid that shrank or moved forgets nothing), and the belief reaches past the
//!   grid by a margin of unknown cells, so known free cells at the grid's edge are frontier.
//! - **Growth in chunks.** When a grid reaches past the belief,
//!   [`MapFollower::grown_spec`] gives a larger geometry with [`MapFollower::margin`] cells to
//!   spare on each side that grew, and the world model moves its parts onto it
//!   ([`crate::world_model::WorldModel::regrid`]).
//! - **Revisions** are ordinary changes: a pixel that went free → occupied re-pools its cell
//!   to occupied, and the graph update removes the viewpoints and edges it blocks.
//!
//! A grid of another resolution than the first is refused ([`MapRefusal`]); nothing changes.
//! The latest grid also answers whether a goal stands on free pixels with the body's clearance
//! ([`MapFollower::clear_goal`]).

use super::grid::{BeliefGrid, CellState};
use super::update::ChangeSet;
use fare_protocol::MapUpdateMsg;
use fare_sim::mapfile::pool::PoolCount;
use fare_sim::{CellIndex, GridSpec, Point2, Truth};

/// Most cells the belief may grow to (e.g. 800 m × 800 m of 0.4 m cells).
pub const MAX_BELIEF_CELLS: u64 = fare_sim::mapfile::MAX_PLANNING_CELLS;

/// Why a map update was refused; the belief is unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MapRefusal {
    /// The grid's resolution is not the one the run started with.
    #[error(
        "map update at {got} m per cell refused: the run started at {want} m per cell, and a \
         change of resolution is not followed"
    )]
    Resolution {
        /// The update's resolution, metres.
        got: f64,
        /// The first grid's resolution, metres.
        want: f64,
    },
    /// Following the grid would make the belief larger than [`MAX_BELIEF_CELLS`].
    #[error(
        "map update refused: the belief would grow to {width} x {height} planning cells, more \
         than the limit of {MAX_BELIEF_CELLS}"
    )]
    TooLarge {
        /// Width the belief would need, cells.
        width: u64,
        /// Height the belief would need, cells.
        height: u64,
    },
}

impl MapRefusal {
    /// A short name for counters (`metrics.json`).
    pub fn reason(&self) -> &'static str {
        match self {
            MapRefusal::Resolution { .. } => "resolution",
            MapRefusal::TooLarge { .. } => "too_large",
        }
    }
}

/// A larger geometry for the belief ([`MapFollower::grown_spec`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Growth {
    /// The new geometry.
    pub spec: GridSpec,
    /// From the old cell indices to the new ones, cells (multiples of the alignment, ≥ 0).
    pub shift: (i64, i64),
}

/// The last grid, at its source resolution.
#[derive(Debug, Clone, PartialEq)]
struct SourceGrid {
    width: usize,
    height: usize,
    origin: Point2,
    cells: Vec<i8>,
}

/// What a [`MapFollower`] did, for `metrics.json`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct FollowCounters {
    /// Grids integrated.
    pub updates: u64,
    /// Times the belief grew onto a larger geometry.
    pub growths: u64,
    /// Grids refused for a change of resolution.
    pub refused_resolution: u64,
    /// Grids refused because the belief would grow past [`MAX_BELIEF_CELLS`].
    pub refused_too_large: u64,
}

/// Follows a SLAM grid into a belief (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct MapFollower {
    source_m: f64,
    align: i64,
    margin: i64,
    last: Option<SourceGrid>,
    counters: FollowCounters,
}

/// Unknown margin the belief keeps past the grid, metres: growth every ~16 m of new map on a
/// side, not at every update.
pub const MARGIN_M: f64 = 16.0;

/// One axis of a grid against the belief's: which planning cell holds each pixel's centre.
struct Axis {
    pixels: i64,
    /// From the belief's origin to the grid's, metres.
    offset_m: f64,
    pixel_m: f64,
    cell_m: f64,
}

impl Axis {
    fn x(map: &MapUpdateMsg, spec: &GridSpec) -> Self {
        Self::new(map.width, map.origin.x - spec.origin.x, map.resolution_m, spec.resolution_m)
    }

    fn y(map: &MapUpdateMsg, spec: &GridSpec) -> Self {
        Self::new(map.height, map.origin.y - spec.origin.y, map.resolution_m, spec.resolution_m)
    }

    fn new(pixels: u32, offset_m: f64, pixel_m: f64, cell_m: f64) -> Self {
        Self { pixels: i64::from(pixels.max(1)), offset_m, pixel_m, cell_m }
    }

    /// The planning cell holding pixel `i`'s centre.
    fn cell(&self, i: i64) -> i64 {
        ((self.offset_m + (i as f64 + 0.5) * self.pixel_m) / self.cell_m).floor() as i64
    }

    /// The planning cell of every pixel, in order.
    fn cells(&self) -> Vec<i64> {
        (0..self.pixels).map(|i| self.cell(i)).collect()
    }
}

fn belief_state(t: Truth) -> CellState {
    match t {
        Truth::Free => CellState::Free,
        Truth::Occupied => CellState::Occupied,
        Truth::Unknown => CellState::Unknown,
    }
}

impl MapFollower {
    /// A follower for grids of `source_m` metres per pixel. The belief's origin moves in
    /// multiples of `align` cells (the lattice stride and the frontier block divide it), and
    /// grows with `margin` cells (rounded up to `align`) to spare.
    pub fn new(source_m: f64, align: i64, margin: i64) -> Self {
        let align = align.max(1);
        let margin = (margin.max(1) + align - 1) / align * align;
        Self { source_m, align, margin, last: None, counters: FollowCounters::default() }
    }

    /// A follower for grids of `source_m` metres per pixel feeding a belief whose lattice
    /// points lie every `stride` cells and whose frontier blocks are `block` cells: the
    /// belief's origin moves by their least common multiple (so both stay where they are),
    /// with [`MARGIN_M`] of `cell_m` cells to spare.
    pub fn for_belief(source_m: f64, stride: i64, block: i64, cell_m: f64) -> Self {
        let (a, b) = (stride.max(1), block.max(1));
        let (mut x, mut y) = (a, b);
        while y != 0 {
            (x, y) = (y, x % y);
        }
        Self::new(source_m, a / x * b, (MARGIN_M / cell_m).ceil() as i64)
    }

    /// What this follower did so far.
    pub fn counters(&self) -> FollowCounters {
        self.counters
    }

    /// Counts a refusal.
    pub fn refused(&mut self, e: &MapRefusal) {
        match e {
            MapRefusal::Resolution { .. } => self.counters.refused_resolution += 1,
            MapRefusal::TooLarge { .. } => self.counters.refused_too_large += 1,
        }
    }

    /// Forgets the last grid, so the next one is integrated whole (as by a new follower with
    /// this one's anchor and counters).
    pub fn forget_last(&mut self) {
        self.last = None;
    }

    /// Counts a growth of the belief.
    pub fn grew(&mut self) {
        self.counters.growths += 1;
    }

    /// Multiple of cells the belief's origin moves by.
    pub fn align(&self) -> i64 {
        self.align
    }

    /// Cells of unknown margin the belief keeps past a grid that made it grow.
    pub fn margin(&self) -> i64 {
        self.margin
    }

    /// The belief's geometry for the first grid `map`, in planning cells of `cell_m` (the
    /// source's own when coarser): the first grid's origin is the anchor, and the belief
    /// reaches [`MapFollower::margin`] cells past it on every side.
    pub fn initial_spec(&self, map: &MapUpdateMsg, cell_m: f64) -> GridSpec {
        let cell_m = cell_m.max(map.resolution_m);
        let anchor = GridSpec {
            width: 1,
            height: 1,
            resolution_m: cell_m,
            origin: Point2::new(map.origin.x, map.origin.y),
        };
        let b = self.pixel_box(map, &anchor);
        let m = self.margin;
        let origin =
            Point2::new(map.origin.x - m as f64 * cell_m, map.origin.y - m as f64 * cell_m);
        GridSpec {
            width: (b.2 + 1 + 2 * m) as u32,
            height: (b.3 + 1 + 2 * m) as u32,
            resolution_m: cell_m,
            origin,
        }
    }

    /// The planning cells (x0, y0, x1, y1) of `spec` that hold the centres of `map`'s pixels.
    fn pixel_box(&self, map: &MapUpdateMsg, spec: &GridSpec) -> (i64, i64, i64, i64) {
        let (x, y) = (Axis::x(map, spec), Axis::y(map, spec));
        (x.cell(0), y.cell(0), x.cell(x.pixels - 1), y.cell(y.pixels - 1))
    }

    /// Refuses a grid this follower cannot integrate (see [`MapRefusal`]).
    pub fn check(&self, map: &MapUpdateMsg) -> Result<(), MapRefusal> {
        if (map.resolution_m - self.source_m).abs() > 1e-9 * self.source_m.max(1.0) {
            return Err(MapRefusal::Resolution { got: map.resolution_m, want: self.source_m });
        }
        Ok(())
    }

    /// When `map` reaches past the belief `spec`, the geometry that holds it with
    /// [`MapFollower::margin`] cells to spare on each side that grew, and the shift (cells,
    /// multiples of [`MapFollower::align`], ≥ 0) from `spec`'s cell indices to the new ones;
    /// `None` when it fits.
    ///
    /// # Errors
    /// [`MapRefusal::Resolution`] (see [`MapFollower::check`]), [`MapRefusal::TooLarge`] past
    /// [`MAX_BELIEF_CELLS`].
    pub fn grown_spec(
        &self,
        map: &MapUpdateMsg,
        spec: &GridSpec,
    ) -> Result<Option<Growth>, MapRefusal> {
        self.check(map)?;
        let (x0, y0, x1, y1) = self.pixel_box(map, spec);
        let (w, h) = (spec.width as i64, spec.height as i64);
        if x0 >= 0 && y0 >= 0 && x1 < w && y1 < h {
            return Ok(None);
        }
        let (a, m) = (self.align, self.margin);
        let low = |v: i64| if v >= 0 { 0 } else { (v - m).div_euclid(a) * a };
        let (nx0, ny0) = (low(x0), low(y0));
        let (nx1, ny1) = (if x1 < w { w - 1 } else { x1 + m }, if y1 < h { h - 1 } else { y1 + m });
        let (nw, nh) = ((nx1 - nx0 + 1) as u64, (ny1 - ny0 + 1) as u64);
        if nw * nh > MAX_BELIEF_CELLS {
            return Err(MapRefusal::TooLarge { width: nw, height: nh });
        }
        let c = spec.resolution_m;
        let grown = GridSpec {
            width: nw as u32,
            height: nh as u32,
            resolution_m: c,
            origin: Point2::new(spec.origin.x + nx0 as f64 * c, spec.origin.y + ny0 as f64 * c),
        };
        Ok(Some(Growth { spec: grown, shift: (-nx0, -ny0) }))
    }

    /// Integrates `map` into `belief` (whose geometry holds it: see
    /// [`MapFollower::grown_spec`]), pooling again only the planning cells that hold a pixel
    /// that changed since the last grid; changed cells go into `changes`.
    ///
    /// # Errors
    /// [`MapRefusal::Resolution`]; nothing changes.
    pub fn integrate(
        &mut self,
        map: &MapUpdateMsg,
        belief: &mut BeliefGrid,
        changes: &mut ChangeSet,
    ) -> Result<(), MapRefusal> {
        if let Err(e) = self.check(map) {
            self.refused(&e);
            return Err(e);
        }
        self.counters.updates += 1;
        let spec = *belief.spec();
        let (cols, rows) = (Axis::x(map, &spec).cells(), Axis::y(map, &spec).cells());
        let (w, h) = (map.width as usize, map.height as usize);
        let dirty = self.dirty_cells(map, &cols, &rows);
        // Pixel ranges of each planning column / row the grid covers (both monotonic).
        let span = |v: &[i64]| {
            let mut s: Vec<(i64, usize, usize)> = Vec::new();
            for (i, &c) in v.iter().enumerate() {
                match s.last_mut() {
                    Some(last) if last.0 == c => last.2 = i + 1,
                    _ => s.push((c, i, i + 1)),
                }
            }
            s
        };
        let (col_span, row_span) = (span(&cols[..w]), span(&rows[..h]));
        let (c0, r0) = (cols[0], rows[0]);
        for (cx, cy) in dirty {
            let (_, px0, px1) = col_span[(cx - c0) as usize];
            let (_, py0, py1) = row_span[(cy - r0) as usize];
            let mut count = PoolCount::default();
            for py in py0..py1 {
                for &v in &map.cells[py * w + px0..py * w + px1] {
                    count.add(Truth::from_occupancy(v));
                }
            }
            let cell = CellIndex::new(cx, cy);
            if belief.set(cell, belief_state(count.state())) {
                changes.push(cell);
            }
        }
        match &mut self.last {
            Some(last) => {
                last.cells.clear();
                last.cells.extend_from_slice(&map.cells);
                (last.width, last.height) = (w, h);
                last.origin = Point2::new(map.origin.x, map.origin.y);
            }
            None => {
                self.last = Some(SourceGrid {
                    width: w,
                    height: h,
                    origin: Point2::new(map.origin.x, map.origin.y),
                    cells: map.cells.clone(),
                })
            }
        }
        Ok(())
    }

    /// The planning cells (x, y) holding a pixel of `map` that differs from the last grid's
    /// pixel at the same place, or that the last grid did not have; each once.
    fn dirty_cells(&self, map: &MapUpdateMsg, cols: &[i64], rows: &[i64]) -> Vec<(i64, i64)> {
        let (w, h) = (map.width as usize, map.height as usize);
        let r = map.resolution_m;
        // Whole pixels from the last grid's origin to the new one's, when the shift is one.
        let offset = self.last.as_ref().and_then(|l| {
            let (dx, dy) = ((map.origin.x - l.origin.x) / r, (map.origin.y - l.origin.y) / r);
            let whole = |v: f64| (v - v.round()).abs() < 1e-6;
            (whole(dx) && whole(dy)).then(|| (l, dx.round() as i64, dy.round() as i64))
        });
        let mut out: Vec<(i64, i64)> = Vec::new();
        let mark = |y: usize, x0: usize, x1: usize, out: &mut Vec<(i64, i64)>| {
            let cy = rows[y];
            for &cx in &cols[x0..x1] {
                if out.last() != Some(&(cx, cy)) {
                    out.push((cx, cy));
                }
            }
        };
        let Some((last, dx, dy)) = offset else {
            for y in 0..h {
                mark(y, 0, w, &mut out);
            }
            return dedup(out);
        };
        // Chunks small enough that a change marks few cells, large enough to compare fast.
        const CHUNK: usize = 32;
        for y in 0..h {
            let ly = y as i64 + dy;
            let row = &map.cells[y * w..(y + 1) * w];
            if ly < 0 || ly >= last.height as i64 {
                mark(y, 0, w, &mut out);
                continue;
            }
            // Overlap of this row with the last grid's row ly, in this grid's columns.
            let x0 = (-dx).clamp(0, w as i64) as usize;
            let x1 = (last.width as i64 - dx).clamp(0, w as i64) as usize;
            if x0 >= x1 {
                mark(y, 0, w, &mut out);
                continue;
            }
            mark(y, 0, x0, &mut out);
            mark(y, x1, w, &mut out);
            let lrow = &last.cells[ly as usize * last.width..][..last.width];
            let mut x = x0;
            while x < x1 {
                let e = (x + CHUNK).min(x1);
                let lx = (x as i64 + dx) as usize;
                if row[x..e] != lrow[lx..lx + (e - x)] {
                    for i in x..e {
                        if row[i] != lrow[(i as i64 + dx) as usize] {
                            mark(y, i, i + 1, &mut out);
                        }
                    }
                }
                x = e;
            }
        }
        dedup(out)
    }

    /// The goal nearest `p`, within `search_m` of it, that stands on a free pixel of the latest
    /// grid with every pixel within `clearance_m` free too; `None` when there is none (or no
    /// grid yet).
    pub fn clear_goal(&self, p: Point2, clearance_m: f64, search_m: f64) -> Option<Point2> {
        let g = self.last.as_ref()?;
        let r = self.source_m;
        let free = |x: i64, y: i64| {
            x >= 0
                && y >= 0
                && (x as usize) < g.width
                && (y as usize) < g.height
                && Truth::from_occupancy(g.cells[y as usize * g.width + x as usize]) == Truth::Free
        };
        let k = (clearance_m / r).ceil() as i64;
        let disk: Vec<(i64, i64)> = (-k..=k)
            .flat_map(|dy| (-k..=k).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| ((dx * dx + dy * dy) as f64).sqrt() * r <= clearance_m + 1e-9)
            .collect();
        let (px, py) =
            (((p.x - g.origin.x) / r).floor() as i64, ((p.y - g.origin.y) / r).floor() as i64);
        let s = (search_m / r).ceil() as i64;
        let mut candidates: Vec<(i64, i64)> =
            (-s..=s).flat_map(|dy| (-s..=s).map(move |dx| (dx, dy))).collect();
        candidates.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
        candidates
            .into_iter()
            .filter(|&(dx, dy)| ((dx * dx + dy * dy) as f64).sqrt() * r <= search_m + 1e-9)
            .map(|(dx, dy)| (px + dx, py + dy))
            .find(|&(x, y)| disk.iter().all(|&(dx, dy)| free(x + dx, y + dy)))
            .map(|(x, y)| {
                let at = |i: i64, o: f64| o + (i as f64 + 0.5) * r;
                let centre = Point2::new(at(x, g.origin.x), at(y, g.origin.y));
                // A clear pixel under (or within half a pixel of) the point keeps the point
                // itself: the robot is sent exactly where its graph's edges were checked to
                // (grid resolutions arrive as float32, so the pixel's centre may differ from
                // the viewpoint's by a hair, and a hair decides a diagonal past a corner).
                if (x, y) == (px, py) || centre.distance(p) < 0.5 * r { p } else { centre }
            })
    }
}

fn dedup(mut v: Vec<(i64, i64)>) -> Vec<(i64, i64)> {
    v.sort_unstable();
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_protocol::{Header, Point};

    fn grid(w: u32, h: u32, origin: (f64, f64), f: impl Fn(i64, i64) -> i8) -> MapUpdateMsg {
        // Pixel (x, y) at world ((x + 0.5)·0.05 + origin): f gets world pixel indices so two
        // grids with different origins can show the same world.
        let (ox, oy) = ((origin.0 / 0.05).round() as i64, (origin.1 / 0.05).round() as i64);
        MapUpdateMsg {
            header: Header::new("r", 1, 0),
            resolution_m: 0.05,
            origin: Point::new(origin.0, origin.1),
            width: w,
            height: h,
            cells: (0..h as i64)
                .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
                .map(|(x, y)| f(x + ox, y + oy))
                .collect(),
        }
    }

    fn follow(
        f: &mut MapFollower,
        b: &mut BeliefGrid,
        map: &MapUpdateMsg,
    ) -> (ChangeSet, Option<(i64, i64)>) {
        let mut shift = None;
        if let Some(g) = f.grown_spec(map, b.spec()).unwrap() {
            *b = b.regridded(g.spec, g.shift);
            shift = Some(g.shift);
        }
        let mut ch = ChangeSet::default();
        f.integrate(map, b, &mut ch).unwrap();
        (ch, shift)
    }

    fn world(x: i64, y: i64) -> i8 {
        if x == 40 && y == 40 { 100 } else { 0 }
    }

    #[test]
    fn a_grid_that_grows_towards_minus_x_keeps_cells_anchored_and_knowledge_kept() {
        let mut f = MapFollower::new(0.05, 3, 6);
        let first = grid(80, 80, (0.0, 0.0), world);
        let mut b = BeliefGrid::new(f.initial_spec(&first, 0.4));
        assert_eq!(b.spec().origin, Point2::new(-6.0 * 0.4, -6.0 * 0.4));
        let (ch, _) = follow(&mut f, &mut b, &first);
        assert_eq!(ch.cells.len(), 100, "10 × 10 planning cells revealed");
        let wall = b.spec().cell_at(Point2::new(2.02, 2.02));
        assert_eq!(b.state(wall), CellState::Occupied);
        // Beyond the grid the belief is unknown, so the grid's free edge is frontier.
        assert!(b.is_unknown(b.spec().cell_at(Point2::new(4.1, 1.0))));
        // The grid grows 60 px (3 m, not a whole planning cell) towards −x, past the margin,
        // and shrinks in y.
        let grown = grid(140, 40, (-3.0, 0.0), world);
        let (ch, shift) = follow(&mut f, &mut b, &grown);
        let shift = shift.expect("the belief grew");
        assert_eq!(shift.0 % 3, 0);
        assert!(shift.0 > 0 && shift.1 == 0);
        // Planning cells did not move: the wall is where it was, and cells above the shrunk
        // grid kept their state.
        assert_eq!(b.state(b.spec().cell_at(Point2::new(2.02, 2.02))), CellState::Occupied);
        assert_eq!(b.state(b.spec().cell_at(Point2::new(1.0, 3.5))), CellState::Free);
        // Only the newly seen columns changed: x in [-3, 0) pools into 8 cells per row (the
        // first one partial), rows 0..40 px = 5 planning rows.
        assert!(ch.cells.iter().all(|c| b.spec().center(*c).x < 0.0), "{:?}", ch.cells);
        assert_eq!(ch.cells.len(), 8 * 5);
    }

    #[test]
    fn only_cells_with_changed_pixels_are_pooled_again_and_revisions_follow() {
        let mut f = MapFollower::new(0.05, 1, 2);
        let a = grid(160, 160, (0.0, 0.0), |_, _| 0);
        let mut b = BeliefGrid::new(f.initial_spec(&a, 0.4));
        follow(&mut f, &mut b, &a);
        let (ch, _) = follow(&mut f, &mut b, &a);
        assert!(ch.is_empty());
        // A loop closure draws a wall one pixel thick: free → occupied in the cells it crosses.
        let wall = grid(160, 160, (0.0, 0.0), |x, y| if x == 100 && y < 60 { 100 } else { 0 });
        let (ch, _) = follow(&mut f, &mut b, &wall);
        assert_eq!(ch.cells.len(), 60 / 8 + 1);
        assert!(ch.cells.iter().all(|&c| b.state(c) == CellState::Occupied));
        // …and the next one removes it again.
        let (ch, _) = follow(&mut f, &mut b, &a);
        assert_eq!(ch.cells.len(), 60 / 8 + 1);
        assert!(ch.cells.iter().all(|&c| b.state(c) == CellState::Free));
    }

    #[test]
    fn a_whole_grid_pools_as_a_map_file_does() {
        // The map files' pooling and the follower's agree cell for cell on the grid's extent.
        let f_px = |x: i64, y: i64| match (x * 7 + y * 13) % 29 {
            0 => 100,
            1..=9 => -1,
            _ => 0,
        };
        let map = grid(83, 61, (-2.0, 1.0), f_px);
        let mut f = MapFollower::new(0.05, 1, 2);
        let mut b = BeliefGrid::new(f.initial_spec(&map, 0.4));
        follow(&mut f, &mut b, &map);
        let raster = fare_sim::mapfile::pool::Raster {
            spec: GridSpec {
                width: 83,
                height: 61,
                resolution_m: 0.05,
                origin: Point2::new(-2.0, 1.0),
            },
            cells: map.cells.iter().map(|&v| Truth::from_occupancy(v)).collect(),
        };
        let pooled = fare_sim::mapfile::pool::pool(&raster, 0.4);
        for i in 0..pooled.spec.len() {
            let c = pooled.spec.cell_of_index(i);
            let mine = b.state(b.spec().cell_at(pooled.spec.center(c)));
            assert_eq!(mine, belief_state(pooled.cells[i]), "cell {c:?}");
        }
    }

    #[test]
    fn a_change_of_resolution_is_refused_and_changes_nothing() {
        let mut f = MapFollower::new(0.05, 1, 2);
        let a = grid(40, 40, (0.0, 0.0), |_, _| 0);
        let mut b = BeliefGrid::new(f.initial_spec(&a, 0.4));
        follow(&mut f, &mut b, &a);
        let before = b.clone();
        let mut coarse = a.clone();
        coarse.resolution_m = 0.1;
        let e = f.integrate(&coarse, &mut b, &mut ChangeSet::default()).unwrap_err();
        assert_eq!(e.reason(), "resolution");
        assert!(e.to_string().contains("0.1 m per cell refused"), "{e}");
        assert_eq!(b, before);
    }

    #[test]
    fn goals_snap_to_the_nearest_pixel_with_the_bodys_clearance() {
        let mut f = MapFollower::new(0.05, 1, 2);
        // Free, with an occupied column at x = 1.0 m and unknown above y = 1.5 m.
        let a = grid(60, 60, (0.0, 0.0), |x, y| match (x, y) {
            (20, _) => 100,
            (_, 30..) => -1,
            _ => 0,
        });
        let mut b = BeliefGrid::new(f.initial_spec(&a, 0.4));
        follow(&mut f, &mut b, &a);
        let clear = Point2::new(2.0, 0.5);
        assert_eq!(f.clear_goal(clear, 0.3, 0.5), Some(clear));
        let near_wall = f.clear_goal(Point2::new(1.1, 0.5), 0.3, 0.5).unwrap();
        assert!(near_wall.x >= 1.05 + 0.3, "{near_wall:?}");
        assert!(f.clear_goal(Point2::new(1.0, 1.45), 0.3, 0.1).is_none());
    }
}
