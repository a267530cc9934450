//! How far the policy's move strays from the guidepost waypoint w_t* (the next node on the
//! guideposts' path, see [`crate::guidance::guideposts`]): the paper's deviation distance d_t
//! and the instruction-following reward r_dev it sets.

use fare_sim::Point2;

/// The paper's deviation distance d_t = ‖w_t − w_t*‖ / (4 Δnode √2), in [0, 1] for two
/// neighbours of one node.
pub fn deviation(chosen: Point2, guide: Point2, node_resolution_m: f64) -> f64 {
    chosen.distance(guide) / (4.0 * node_resolution_m * std::f64::consts::SQRT_2)
}

/// The instruction-following reward r_dev = −(e^{d} − 1) / (e − 1): 0 on the guidepost,
/// −1 at d = 1.
pub fn deviation_reward(d: f64) -> f64 {
    -(d.exp() - 1.0) / (std::f64::consts::E - 1.0)
}
