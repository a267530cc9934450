//! Line checks on the belief: a segment is clear when every cell it touches is known free.
//!
//! Graph edges and utility's line of sight use the same test; unknown cells block, as in the
//! reference planners, so the graph never leads into unobserved space.

use crate::belief::BeliefGrid;
use fare_sim::Point2;
use fare_sim::grid::trace_segment;

/// Whether every cell the segment `a`→`b` touches (including both cells beside an exact
/// corner crossing) is known free.
pub fn segment_is_free(belief: &BeliefGrid, a: Point2, b: Point2) -> bool {
    let spec = belief.spec();
    // The trace stops at the grid edge; an endpoint off the grid is never free.
    belief.is_free(spec.cell_at(b)) && trace_segment(spec, a, b).all(|s| belief.is_free(s.cell))
}
