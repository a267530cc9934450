//! Which down-sampled frontier points a position would see: within a range and in line of
//! sight over known free cells (unknown blocks), the test node utility uses (paper eq. 3),
//! here for any position — a candidate viewpoint of TARE's set cover or a vertex of DSVP's
//! random tree.

use crate::belief::{BeliefGrid, FrontierMap};
use crate::graph::edge_check::segment_is_free;
use fare_sim::{CellIndex, Point2};

/// Frontier points within `range_m` of `pos` whose segment from `pos` crosses only known
/// free cells.
pub fn visible_frontier<'a>(
    belief: &'a BeliefGrid,
    frontiers: &'a FrontierMap,
    pos: Point2,
    range_m: f64,
) -> impl Iterator<Item = CellIndex> + 'a {
    let spec = *belief.spec();
    let radius_cells = (range_m / spec.resolution_m).ceil() as i64 + 1;
    frontiers.points_near(spec.cell_at(pos), radius_cells).filter(move |&f| {
        let p = spec.center(f);
        spec.distance_m(pos, p) <= range_m && segment_is_free(belief, pos, p)
    })
}
