//! Episode metrics kept by the simulator: what the robot travelled and what it has seen.

use serde::{Deserialize, Serialize};

/// One sample of the exploration curve, taken after every move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoverageSample {
    /// Moves made so far.
    pub step: u32,
    /// Distance travelled so far, metres.
    pub distance_m: f64,
    /// Travel time so far at the configured speed, seconds.
    pub time_s: f64,
    /// Explored fraction of the observable free area, 0–1.
    pub coverage: f64,
}

/// Metrics of one episode, from ground truth.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Distance travelled, metres.
    pub distance_m: f64,
    /// Travel time at the configured maximum speed, seconds (distance / speed).
    pub time_s: f64,
    /// Moves executed.
    pub steps: u32,
    /// Observed part of the observable free area, square metres.
    pub explored_m2: f64,
    /// Area the robot's footprint can reach from the start, square metres.
    pub reachable_m2: f64,
    /// Free area that can be seen from the reachable area (line of sight, within sensor
    /// range), square metres: what coverage and `complete` are measured against.
    pub observable_m2: f64,
    /// The exploration curve: one sample per move (and one at the start).
    pub curve: Vec<CoverageSample>,
}

impl EpisodeMetrics {
    /// Explored area per metre travelled, square metres per metre (0 before any motion).
    pub fn explored_per_metre(&self) -> f64 {
        if self.distance_m > 0.0 { self.explored_m2 / self.distance_m } else { 0.0 }
    }
}
