//! The one point type of the workspace: metres in the world frame, `f64`.
//!
//! parry2d (glam, `f32`) is used only inside [`crate::generate`] to describe obstacles; the
//! conversion happens at that single edge.

use serde::{Deserialize, Serialize};

/// A point or vector in the world frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point2 {
    /// x, metres, world frame (east).
    pub x: f64,
    /// y, metres, world frame (north).
    pub y: f64,
}

impl Point2 {
    /// A point from its coordinates in metres.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `other`, metres. Uses `sqrt` (correctly rounded by IEEE 754)
    /// rather than `hypot` (platform libm), so results are the same on every machine.
    pub fn distance(self, other: Point2) -> f64 {
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        (dx * dx + dy * dy).sqrt()
    }

    /// The point `t` of the way from `self` to `other` (0 = self, 1 = other).
    pub fn lerp(self, other: Point2, t: f64) -> Point2 {
        Point2::new(self.x + (other.x - self.x) * t, self.y + (other.y - self.y) * t)
    }
}
