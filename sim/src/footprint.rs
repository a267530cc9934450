//! The robot's footprint on a grid: which cells its body fits on, and how far each cell is
//! from the nearest non-free cell.
//!
//! The robot is a disc of radius `r`. Like Nav2's inflation layer, distances are measured
//! between cell *centres*: a cell is traversable when it is free and every cell whose centre
//! lies within `r` of its centre is free too (cells off the grid count as not free). The same
//! rule serves the ground truth (what the robot can reach, [`crate::World::reachable`]) and
//! the robot's belief (where it may plan to go), so the two always agree.
//!
//! What the rule means at a given cell size `s`: no cell is inflated while `r < s` (at the
//! default 0.4 m cells and r = 0.3 m, a free cell is traversable; conservative pooling of map
//! files — a cell is occupied when any source pixel is — already keeps every obstacle pixel at
//! least s/2 = 0.2 m from a free cell's centre); at s = 0.2 m the 8 neighbours must be free
//! too, so a gap needs 3 free cells (0.6 m) and laser spikes one or two cells wide close.

use crate::grid::CellIndex;

/// A disc-shaped robot body on a grid of a given cell size.
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    radius_m: f64,
    /// Offsets (cells) of every cell other than the centre whose centre lies within the radius.
    offsets: Vec<(i64, i64)>,
}

impl Footprint {
    /// A body of `radius_m` (≥ 0, metres) on cells of `cell_m` metres.
    pub fn new(radius_m: f64, cell_m: f64) -> Self {
        let radius_m = if radius_m.is_finite() { radius_m.max(0.0) } else { 0.0 };
        // Within 1e-9 cells of the radius counts as inside, so exact multiples are inflated.
        let r_cells = radius_m / cell_m + 1e-9;
        let n = if r_cells.is_finite() { r_cells.floor() as i64 } else { 0 };
        let offsets = (-n..=n)
            .flat_map(|dy| (-n..=n).map(move |dx| (dx, dy)))
            .filter(|&(dx, dy)| {
                (dx, dy) != (0, 0) && ((dx * dx + dy * dy) as f64).sqrt() <= r_cells
            })
            .collect();
        Self { radius_m, offsets }
    }

    /// A point robot: every free cell is traversable.
    pub fn point() -> Self {
        Self { radius_m: 0.0, offsets: Vec::new() }
    }

    /// The radius, metres.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// How many cells away a cell can change whether `c` is traversable (0 when no neighbour
    /// is inflated).
    pub fn reach_cells(&self) -> i64 {
        self.offsets.iter().map(|&(dx, dy)| dx.abs().max(dy.abs())).max().unwrap_or(0)
    }

    /// Whether the body fits on `c`: `c` and every cell whose centre lies within the radius of
    /// `c`'s centre are free according to `is_free`.
    pub fn traversable(&self, c: CellIndex, is_free: impl Fn(CellIndex) -> bool) -> bool {
        is_free(c)
            && self.offsets.iter().all(|&(dx, dy)| is_free(CellIndex::new(c.x + dx, c.y + dy)))
    }
}

/// Per cell, the distance from its centre to the centre of the nearest cell that is not free
/// (or to the grid's outside), in cells; 0 for cells that are not free. A two-pass chamfer
/// transform (steps 1 and √2): within 8 % of the Euclidean distance, exact along rows,
/// columns and diagonals.
pub fn clearance_cells(width: u32, height: u32, free: &[bool]) -> Vec<f64> {
    let (w, h) = (width as usize, height as usize);
    let mut d: Vec<f64> = free.iter().map(|&f| if f { f64::INFINITY } else { 0.0 }).collect();
    let diag = std::f64::consts::SQRT_2;
    // Outside the grid is not free: border cells are one step from it.
    let at = |d: &[f64], x: isize, y: isize| -> f64 {
        if x < 0 || y < 0 || x >= w as isize || y >= h as isize {
            0.0
        } else {
            d[y as usize * w + x as usize]
        }
    };
    for y in 0..h as isize {
        for x in 0..w as isize {
            let i = y as usize * w + x as usize;
            let v = d[i]
                .min(at(&d, x - 1, y) + 1.0)
                .min(at(&d, x, y - 1) + 1.0)
                .min(at(&d, x - 1, y - 1) + diag)
                .min(at(&d, x + 1, y - 1) + diag);
            d[i] = v;
        }
    }
    for y in (0..h as isize).rev() {
        for x in (0..w as isize).rev() {
            let i = y as usize * w + x as usize;
            let v = d[i]
                .min(at(&d, x + 1, y) + 1.0)
                .min(at(&d, x, y + 1) + 1.0)
                .min(at(&d, x + 1, y + 1) + diag)
                .min(at(&d, x - 1, y + 1) + diag);
            d[i] = v;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_neighbour_is_inflated_while_the_radius_is_below_one_cell() {
        assert_eq!(Footprint::new(0.3, 0.4).reach_cells(), 0);
        let f = Footprint::new(0.3, 0.2);
        assert_eq!((f.reach_cells(), f.offsets.len()), (1, 8));
        let f = Footprint::new(0.3, 0.05);
        assert_eq!(f.reach_cells(), 6);
        // Only a point exactly at the radius: (6, 0) is inside, (5, 4) = 6.4 cells is not.
        assert!(f.offsets.contains(&(6, 0)) && !f.offsets.contains(&(5, 4)));
    }

    #[test]
    fn a_gap_needs_three_free_cells_at_a_fifth_of_a_metre() {
        // A corridor of `gap` free rows between walls, 10 cells long.
        for (gap, passes) in [(1, false), (2, false), (3, true)] {
            let free = |c: CellIndex| (0..10).contains(&c.x) && (0..gap).contains(&c.y);
            let f = Footprint::new(0.3, 0.2);
            let any = (0..10).any(|x| (0..gap).any(|y| f.traversable(CellIndex::new(x, y), free)));
            // The corridor's ends are open at x = 0 and 9 only inside; rows 1..gap-1 decide.
            let inner = (1..9).any(|x| (0..gap).any(|y| f.traversable(CellIndex::new(x, y), free)));
            assert_eq!(inner, passes, "gap {gap}");
            assert_eq!(any, passes, "gap {gap}");
        }
    }

    #[test]
    fn clearance_grows_away_from_walls() {
        // 7 × 5, all free: the centre is 3 cells from the outside.
        let d = clearance_cells(7, 5, &[true; 35]);
        assert_eq!(d[2 * 7 + 3], 3.0);
        assert_eq!(d[0], 1.0);
        let mut free = [true; 35];
        free[2 * 7 + 3] = false;
        let d = clearance_cells(7, 5, &free);
        assert_eq!((d[2 * 7 + 3], d[2 * 7 + 4], d[7 + 4]), (0.0, 1.0, std::f64::consts::SQRT_2));
    }
}
