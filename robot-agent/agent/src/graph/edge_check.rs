//! Line checks on the belief. Line of sight ([`segment_is_free`]: every cell the segment
//! touches is known free) is what utility and visibility use; motion ([`segment_is_passable`]:
//! the robot's body fits on every cell it touches, [`BeliefGrid::is_passable`], passing an
//! exact corner through either side) is what graph edges and tree growth use. Unknown cells block both, as in the reference planners, so the
//! graph never leads into unobserved space.

use crate::belief::BeliefGrid;
use fare_sim::Point2;
use fare_sim::grid::{first_blocking, trace_segment};

/// Whether every cell the segment `a`→`b` touches (including both cells beside an exact
/// corner crossing) is known free.
pub fn segment_is_free(belief: &BeliefGrid, a: Point2, b: Point2) -> bool {
    let spec = belief.spec();
    // The trace stops at the grid edge; an endpoint off the grid is never free.
    belief.is_free(spec.cell_at(b)) && trace_segment(spec, a, b).all(|s| belief.is_free(s.cell))
}

/// Whether the robot's body fits on every cell the segment `a`→`b` touches, where at an exact
/// corner crossing one of the two cells beside the corner suffices ([`first_blocking`]: the
/// simulator's rule for motion too).
pub fn segment_is_passable(belief: &BeliefGrid, a: Point2, b: Point2) -> bool {
    let spec = belief.spec();
    belief.is_passable(spec.cell_at(b))
        && first_blocking(spec, a, b, |c| belief.is_passable(c)).is_none()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::CellState;
    use fare_sim::{CellIndex, GridSpec};

    /// A known-free 20 × 10 belief with a wall along row 5, cells of `res`.
    fn belief(res: f64) -> BeliefGrid {
        let spec = GridSpec { width: 20, height: 10, resolution_m: res, origin: Point2::default() };
        let mut b = BeliefGrid::new(spec).with_body(&fare_sim::RobotBody::default());
        for i in 0..spec.len() {
            let c = spec.cell_of_index(i);
            b.set(c, if c.y == 5 { CellState::Occupied } else { CellState::Free });
        }
        b
    }

    #[test]
    fn motion_keeps_the_body_off_walls_and_sight_does_not() {
        // At 0.2 m cells the 8 neighbours count: a segment along row 4, next to the wall,
        // is in sight but not passable; along row 3 it is both.
        let b = belief(0.2);
        let row = |y: i64| {
            (b.spec().center(CellIndex::new(2, y)), b.spec().center(CellIndex::new(17, y)))
        };
        let (a4, e4) = row(4);
        assert!(segment_is_free(&b, a4, e4) && !segment_is_passable(&b, a4, e4));
        let (a3, e3) = row(3);
        assert!(segment_is_free(&b, a3, e3) && segment_is_passable(&b, a3, e3));
        // At 0.4 m cells (r = 0.3 m < one cell) every free cell is passable.
        let b = belief(0.4);
        let (a4, e4) =
            (b.spec().center(CellIndex::new(2, 4)), b.spec().center(CellIndex::new(17, 4)));
        assert!(segment_is_passable(&b, a4, e4));
    }
}
