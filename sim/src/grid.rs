//! Cell geometry shared by ground truth and belief maps, and the exact segment traversal.
//!
//! Every map in FARE (ground truth, the robot's belief, map files) is a row-major grid of square
//! cells described by a [`GridSpec`]. Row 0 is the *lowest* y (the ROS `OccupancyGrid`
//! convention), so image files are flipped on the way in and out.
//!
//! [`trace_segment`] walks every cell a segment touches, in order, including both cells beside
//! an exact corner crossing (a "supercover"). LiDAR beams, line-of-sight checks and graph edge
//! checks all use it, so a ray can never slip diagonally between two wall cells.

use crate::math::Point2;
use serde::{Deserialize, Serialize};

/// A cell's integer coordinates: `x` grows east, `y` grows north; (0, 0) is the lower-left cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct CellIndex {
    /// Column, 0 at the west edge.
    pub x: i64,
    /// Row, 0 at the south edge.
    pub y: i64,
}

impl CellIndex {
    /// A cell from its column and row.
    pub const fn new(x: i64, y: i64) -> Self {
        Self { x, y }
    }
}

/// Size, resolution and placement of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Number of columns.
    pub width: u32,
    /// Number of rows.
    pub height: u32,
    /// Edge length of one cell, metres.
    pub resolution_m: f64,
    /// World position of the lower-left corner of cell (0, 0), metres.
    pub origin: Point2,
}

impl GridSpec {
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether `c` lies on the grid.
    pub fn contains(&self, c: CellIndex) -> bool {
        c.x >= 0 && c.y >= 0 && c.x < self.width as i64 && c.y < self.height as i64
    }

    /// Row-major index of `c`, or `None` off the grid.
    pub fn index(&self, c: CellIndex) -> Option<usize> {
        self.contains(c).then(|| c.y as usize * self.width as usize + c.x as usize)
    }

    /// The cell of a row-major index.
    pub fn cell_of_index(&self, i: usize) -> CellIndex {
        CellIndex::new((i % self.width as usize) as i64, (i / self.width as usize) as i64)
    }

    /// The cell containing world point `p` (it may lie off the grid), from its
    /// [`grid_coords`](Self::grid_coords): a point within 2⁻²¹ cells of a cell boundary
    /// belongs to the cell above it, wherever the origin lies.
    pub fn cell_at(&self, p: Point2) -> CellIndex {
        let (gx, gy) = self.grid_coords(p);
        CellIndex::new(gx.floor() as i64, gy.floor() as i64)
    }

    /// World position of the centre of cell `c`, metres.
    pub fn center(&self, c: CellIndex) -> Point2 {
        Point2::new(
            self.origin.x + (c.x as f64 + 0.5) * self.resolution_m,
            self.origin.y + (c.y as f64 + 0.5) * self.resolution_m,
        )
    }

    /// World size (width, height), metres.
    pub fn extent_m(&self) -> (f64, f64) {
        (self.width as f64 * self.resolution_m, self.height as f64 * self.resolution_m)
    }

    /// Area of one cell, square metres.
    pub fn cell_area_m2(&self) -> f64 {
        self.resolution_m * self.resolution_m
    }

    /// Position of `p` in cells from the grid's origin, rounded to a multiple of 2⁻²⁰ cells.
    ///
    /// Rounding removes the last bits that depend on where the origin lies: the same map at
    /// two origins a whole number of cells apart gives the same fractional part, so traces and
    /// distances computed from these coordinates are identical.
    pub fn grid_coords(&self, p: Point2) -> (f64, f64) {
        const SNAP: f64 = (1u64 << 20) as f64;
        let g = |v: f64, o: f64| ((v - o) / self.resolution_m * SNAP).round() / SNAP;
        (g(p.x, self.origin.x), g(p.y, self.origin.y))
    }

    /// Distance between two world points, metres, computed from their [`grid_coords`]
    /// (so it does not depend on where the grid's origin lies).
    ///
    /// [`grid_coords`]: Self::grid_coords
    pub fn distance_m(&self, a: Point2, b: Point2) -> f64 {
        let ((ax, ay), (bx, by)) = (self.grid_coords(a), self.grid_coords(b));
        (bx - ax).hypot(by - ay) * self.resolution_m
    }
}

/// Two boundary crossings closer than this (metres) are treated as one corner crossing.
const TIE_M: f64 = 1e-9;

/// One cell visited by [`trace_segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceStep {
    /// The cell.
    pub cell: CellIndex,
    /// Distance from the segment's start at which the segment enters the cell, metres
    /// (0 for the first cell; for the two cells beside a corner crossing, the distance of the
    /// corner).
    pub t_enter: f64,
    /// One of the two cells beside an exact corner crossing (the diagonal cell follows them).
    pub beside_corner: bool,
}

/// Iterator over the cells a segment touches; see [`trace_segment`].
#[derive(Debug, Clone)]
pub struct SegmentTrace {
    spec: GridSpec,
    cur: CellIndex,
    end: CellIndex,
    step_x: i64,
    step_y: i64,
    t_max_x: f64,
    t_max_y: f64,
    t_delta_x: f64,
    t_delta_y: f64,
    t_cur: f64,
    len: f64,
    pending: [Option<TraceStep>; 3],
    done: bool,
}

/// Walks, in order, every on-grid cell the segment `a`→`b` touches, starting with the cell of
/// `a` and ending with the cell of `b` (or where the segment leaves the grid).
///
/// Where the segment passes exactly through a cell corner, both cells beside the corner are
/// yielded (same `t_enter`) before the diagonal one, so a wall made of 4-connected cells can
/// never be crossed.
pub fn trace_segment(spec: &GridSpec, a: Point2, b: Point2) -> SegmentTrace {
    // Direction and length from grid coordinates, so that they do not depend on the origin.
    let ((ax, ay), (bx, by)) = (spec.grid_coords(a), spec.grid_coords(b));
    let len_cells = (bx - ax).hypot(by - ay);
    let dir =
        if len_cells > 0.0 { ((bx - ax) / len_cells, (by - ay) / len_cells) } else { (0.0, 0.0) };
    trace_ray(spec, a, dir, len_cells * spec.resolution_m)
}

/// The first cell that stops a body moving along the segment `a`→`b` over cells where `ok`
/// holds, or `None` when it passes. Every cell the segment touches must be `ok`, except at an
/// exact corner crossing, where the diagonal cell and one of the two cells beside the corner
/// suffice: the motion is then a 4-connected walk of `ok` cells (through either side), the
/// connectivity the reachable region is measured with, so a 4-connected wall is never crossed
/// and a one-cell staircase corridor can be driven. Sight does not use this rule: a beam
/// through a corner needs both cells beside it free ([`trace_segment`]).
pub fn first_blocking(
    spec: &GridSpec,
    a: Point2,
    b: Point2,
    ok: impl Fn(CellIndex) -> bool,
) -> Option<CellIndex> {
    // Beside a corner: the first side cell, and whether either side is ok so far.
    let mut side: Option<(CellIndex, bool)> = None;
    for s in trace_segment(spec, a, b) {
        if s.beside_corner {
            side = Some(match side {
                None => (s.cell, ok(s.cell)),
                Some((first, any)) => (first, any || ok(s.cell)),
            });
            continue;
        }
        if let Some((first, false)) = side.take() {
            return Some(first);
        }
        if !ok(s.cell) {
            return Some(s.cell);
        }
    }
    side.and_then(|(first, any)| (!any).then_some(first))
}

/// Like [`trace_segment`] for the ray from `a` along the unit vector `dir` up to `len` metres.
///
/// Two traces with the same `a` and `dir` give bit-identical `t_enter` values whatever their
/// lengths, which is what lets a beam's measured range be matched to its hit cell.
pub fn trace_ray(spec: &GridSpec, a: Point2, dir: (f64, f64), len: f64) -> SegmentTrace {
    let (ux, uy) = dir;
    let res = spec.resolution_m;
    // Everything in grid coordinates: frame-independent (see `GridSpec::grid_coords`).
    let (gx, gy) = spec.grid_coords(a);
    let cur = CellIndex::new(gx.floor() as i64, gy.floor() as i64);
    let (ex, ey) = (gx + ux * len / res, gy + uy * len / res);
    let end = CellIndex::new(ex.floor() as i64, ey.floor() as i64);
    let axis = |u: f64, g: f64, c: i64| -> (i64, f64, f64) {
        if u > 0.0 {
            (1, ((c + 1) as f64 - g) * res / u, res / u)
        } else if u < 0.0 {
            (-1, (c as f64 - g) * res / u, -res / u)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        }
    };
    let (step_x, t_max_x, t_delta_x) = axis(ux, gx, cur.x);
    let (step_y, t_max_y, t_delta_y) = axis(uy, gy, cur.y);
    let first =
        spec.contains(cur).then_some(TraceStep { cell: cur, t_enter: 0.0, beside_corner: false });
    SegmentTrace {
        spec: *spec,
        cur,
        end,
        step_x,
        step_y,
        t_max_x,
        t_max_y,
        t_delta_x,
        t_delta_y,
        t_cur: 0.0,
        len,
        pending: [first, None, None],
        done: first.is_none(),
    }
}

impl SegmentTrace {
    /// Moves to the next cell(s), filling `pending` in visiting order.
    fn advance(&mut self) {
        if self.cur == self.end || self.t_cur > self.len {
            self.done = true;
            return;
        }
        let (x, y) = (self.cur.x, self.cur.y);
        // Crossings closer than TIE_M count as a corner crossing, so that a segment and its
        // reverse touch the same cells despite rounding.
        if self.t_max_x < self.t_max_y - TIE_M {
            self.t_cur = self.t_max_x;
            self.cur.x += self.step_x;
            self.t_max_x += self.t_delta_x;
        } else if self.t_max_y < self.t_max_x - TIE_M {
            self.t_cur = self.t_max_y;
            self.cur.y += self.step_y;
            self.t_max_y += self.t_delta_y;
        } else if self.t_max_x.is_finite() {
            // Exact corner crossing: both side cells are touched, then the diagonal one.
            self.t_cur = self.t_max_x.min(self.t_max_y);
            let t = self.t_cur;
            let side_x = CellIndex::new(x + self.step_x, y);
            let side_y = CellIndex::new(x, y + self.step_y);
            self.cur = CellIndex::new(x + self.step_x, y + self.step_y);
            self.t_max_x += self.t_delta_x;
            self.t_max_y += self.t_delta_y;
            if self.t_cur > self.len {
                self.done = true;
                return;
            }
            self.pending = [
                Some(TraceStep { cell: side_x, t_enter: t, beside_corner: true }),
                Some(TraceStep { cell: side_y, t_enter: t, beside_corner: true }),
                Some(TraceStep { cell: self.cur, t_enter: t, beside_corner: false }),
            ];
            self.clip_pending();
            return;
        } else {
            self.done = true;
            return;
        }
        if self.t_cur > self.len {
            self.done = true;
            return;
        }
        self.pending = [
            Some(TraceStep { cell: self.cur, t_enter: self.t_cur, beside_corner: false }),
            None,
            None,
        ];
        self.clip_pending();
    }

    /// Ends the walk at the first pending cell that lies off the grid.
    fn clip_pending(&mut self) {
        for i in 0..3 {
            if let Some(s) = self.pending[i]
                && !self.spec.contains(s.cell)
            {
                for p in &mut self.pending[i..] {
                    *p = None;
                }
                self.done = true;
                return;
            }
        }
    }
}

impl Iterator for SegmentTrace {
    type Item = TraceStep;

    fn next(&mut self) -> Option<TraceStep> {
        loop {
            for p in &mut self.pending {
                if let Some(s) = p.take() {
                    return Some(s);
                }
            }
            if self.done {
                return None;
            }
            self.advance();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> GridSpec {
        GridSpec { width: 10, height: 10, resolution_m: 1.0, origin: Point2::new(0.0, 0.0) }
    }

    #[test]
    fn straight_trace_visits_each_cell_once_in_order() {
        let cells: Vec<_> = trace_segment(&spec(), Point2::new(0.5, 0.5), Point2::new(4.5, 0.5))
            .map(|s| s.cell.x)
            .collect();
        assert_eq!(cells, vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn diagonal_corner_crossing_yields_both_side_cells() {
        let cells: Vec<_> = trace_segment(&spec(), Point2::new(0.5, 0.5), Point2::new(2.5, 2.5))
            .map(|s| (s.cell.x, s.cell.y))
            .collect();
        assert_eq!(cells, vec![(0, 0), (1, 0), (0, 1), (1, 1), (2, 1), (1, 2), (2, 2)]);
    }

    #[test]
    fn a_segment_and_its_reverse_touch_the_same_cells() {
        let s = GridSpec { width: 400, height: 400, resolution_m: 0.4, origin: Point2::default() };
        for k in 0..2000i64 {
            let (i, j) = (k % 97 + 2, (k * 7) % 89 + 2);
            let (di, dj) = ((k % 5) - 2, ((k / 5) % 5) - 2);
            let a = s.center(CellIndex::new(i * 3, j * 3));
            let b = s.center(CellIndex::new((i + di) * 3, (j + dj) * 3));
            let mut f: Vec<_> = trace_segment(&s, a, b).map(|t| t.cell).collect();
            let mut r: Vec<_> = trace_segment(&s, b, a).map(|t| t.cell).collect();
            f.sort();
            r.sort();
            assert_eq!(f, r, "{a:?} -> {b:?}");
        }
    }

    #[test]
    fn trace_stops_at_grid_edge() {
        let n = trace_segment(&spec(), Point2::new(5.5, 5.5), Point2::new(25.5, 5.5)).count();
        assert_eq!(n, 5);
    }

    #[test]
    fn t_enter_is_distance_along_segment() {
        let steps: Vec<_> =
            trace_segment(&spec(), Point2::new(0.25, 0.5), Point2::new(3.0, 0.5)).collect();
        assert!((steps[1].t_enter - 0.75).abs() < 1e-12);
        assert!((steps[2].t_enter - 1.75).abs() < 1e-12);
    }

    #[test]
    fn every_step_is_a_4_neighbour_of_the_previous_or_a_corner_diagonal() {
        let s = spec();
        for k in 0..200 {
            let a = Point2::new(0.1 + (k as f64 * 0.37) % 9.8, 0.1 + (k as f64 * 0.73) % 9.8);
            let b = Point2::new(0.1 + (k as f64 * 1.91) % 9.8, 0.1 + (k as f64 * 0.29) % 9.8);
            let cells: Vec<_> = trace_segment(&s, a, b).map(|t| t.cell).collect();
            assert_eq!(cells.first(), Some(&s.cell_at(a)));
            assert_eq!(cells.last(), Some(&s.cell_at(b)));
            for w in cells.windows(2) {
                let d = (w[0].x - w[1].x).abs() + (w[0].y - w[1].y).abs();
                assert!(d <= 2, "jump {w:?}");
            }
        }
    }

    #[test]
    fn motion_passes_a_corner_through_either_side_but_never_a_4_connected_wall() {
        let spec = GridSpec { width: 6, height: 6, resolution_m: 1.0, origin: Point2::default() };
        let c = |x, y| spec.center(CellIndex::new(x, y));
        // (0,0) → (1,1) passes the corner between (1,0) and (0,1).
        let blocked = |walls: &[(i64, i64)]| {
            let walls: Vec<CellIndex> = walls.iter().map(|&(x, y)| CellIndex::new(x, y)).collect();
            first_blocking(&spec, c(0, 0), c(1, 1), |q| !walls.contains(&q))
        };
        assert_eq!(blocked(&[]), None);
        assert_eq!(blocked(&[(1, 0)]), None, "one side free: a 4-connected walk exists");
        assert_eq!(blocked(&[(0, 1)]), None);
        assert_eq!(blocked(&[(1, 0), (0, 1)]), Some(CellIndex::new(1, 0)), "a diagonal wall");
        assert_eq!(blocked(&[(1, 1)]), Some(CellIndex::new(1, 1)));
        // Off a corner every touched cell counts: (0,0) → (2,1) crosses (1,0) and (1,1).
        let q = |walls: &[(i64, i64)]| {
            let walls: Vec<CellIndex> = walls.iter().map(|&(x, y)| CellIndex::new(x, y)).collect();
            first_blocking(&spec, c(0, 0), c(2, 1), |p| !walls.contains(&p))
        };
        assert_eq!(q(&[(1, 0)]), Some(CellIndex::new(1, 0)));
        assert_eq!(q(&[(1, 1)]), Some(CellIndex::new(1, 1)));
        assert_eq!(q(&[(0, 1)]), None);
    }
}
