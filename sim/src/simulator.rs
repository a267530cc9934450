//! The simulated robot: moves along straight segments, scans on the way, keeps score.

use crate::error::{Error, Result};
use crate::grid::trace_segment;
use crate::lidar::{LidarConfig, Scan, cast_scan};
use crate::math::Point2;
use crate::metrics::{CoverageSample, EpisodeMetrics};
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Simulation parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// The range sensor.
    pub lidar: LidarConfig,
    /// Maximum speed used to turn distance into time, m/s (2 m/s in the paper's simulation).
    pub speed_mps: f64,
    /// Distance between scans while moving, metres (one scan is always taken at the end).
    pub scan_spacing_m: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self { lidar: LidarConfig::default(), speed_mps: 2.0, scan_spacing_m: 1.0 }
    }
}

/// A robot in a world. Ground truth lives here; planners only ever see [`Scan`]s.
#[derive(Debug, Clone)]
pub struct Simulator {
    world: World,
    cfg: SimConfig,
    pose: Point2,
    observed: Vec<bool>,
    reachable: Vec<bool>,
    reachable_count: usize,
    observed_reachable: usize,
    metrics: EpisodeMetrics,
}

impl Simulator {
    /// Puts the robot at the world's start. No scan is taken yet.
    pub fn new(world: World, cfg: SimConfig) -> Self {
        let reachable = world.reachable();
        let reachable_count = reachable.iter().filter(|r| **r).count();
        let area = world.grid.spec.cell_area_m2();
        let metrics =
            EpisodeMetrics { reachable_m2: reachable_count as f64 * area, ..Default::default() };
        Self {
            pose: world.start,
            observed: vec![false; world.grid.spec.len()],
            reachable,
            reachable_count,
            observed_reachable: 0,
            metrics,
            world,
            cfg,
        }
    }

    /// The world being explored (ground truth: for evaluation and drawing only).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The simulation parameters.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// Current robot position, metres.
    pub fn pose(&self) -> Point2 {
        self.pose
    }

    /// Scans at the current position and records what it revealed.
    pub fn scan(&mut self) -> Scan {
        let scan = cast_scan(&self.world.grid, self.pose, &self.cfg.lidar);
        self.record(&scan);
        if self.metrics.curve.is_empty() {
            self.push_sample();
        }
        scan
    }

    /// Moves through `waypoints` in straight segments, scanning every `scan_spacing_m` and at
    /// the end. Counts as one step. If any segment crosses a cell that is not free (or leaves
    /// the map), nothing moves and [`Error::Blocked`] is returned.
    pub fn move_along(&mut self, waypoints: &[Point2]) -> Result<Vec<Scan>> {
        let mut from = self.pose;
        for &to in waypoints {
            self.check_segment(from, to)?;
            from = to;
        }
        let mut scans = Vec::new();
        let mut since_scan = 0.0;
        for &to in waypoints {
            let len = self.pose.distance(to);
            let start = self.pose;
            let mut travelled = 0.0;
            while len - travelled > 1e-9 {
                let step = (self.cfg.scan_spacing_m - since_scan).min(len - travelled);
                travelled += step;
                since_scan += step;
                self.pose = start.lerp(to, travelled / len);
                if since_scan >= self.cfg.scan_spacing_m - 1e-9 {
                    scans.push(self.scan());
                    since_scan = 0.0;
                }
            }
            self.pose = to;
            self.metrics.distance_m += len;
        }
        if since_scan > 0.0 || scans.is_empty() {
            scans.push(self.scan());
        }
        self.metrics.steps += 1;
        self.metrics.time_s = self.metrics.distance_m / self.cfg.speed_mps;
        self.push_sample();
        Ok(scans)
    }

    /// Explored fraction of the reachable free area, 0–1.
    pub fn coverage(&self) -> f64 {
        if self.reachable_count == 0 {
            return 1.0;
        }
        self.observed_reachable as f64 / self.reachable_count as f64
    }

    /// Metrics so far.
    pub fn metrics(&self) -> &EpisodeMetrics {
        &self.metrics
    }

    /// Row-major mask of cells observed so far.
    pub fn observed(&self) -> &[bool] {
        &self.observed
    }

    /// Row-major mask of ground-truth free cells reachable from the start.
    pub fn reachable(&self) -> &[bool] {
        &self.reachable
    }

    fn check_segment(&self, a: Point2, b: Point2) -> Result<()> {
        let grid = &self.world.grid;
        let blocked = |c: crate::CellIndex| Error::Blocked {
            from_x: a.x,
            from_y: a.y,
            to_x: b.x,
            to_y: b.y,
            cell_x: c.x,
            cell_y: c.y,
        };
        let end = grid.spec.cell_at(b);
        if !grid.is_free(end) {
            return Err(blocked(end));
        }
        match trace_segment(&grid.spec, a, b).find(|s| !grid.is_free(s.cell)) {
            Some(s) => Err(blocked(s.cell)),
            None => Ok(()),
        }
    }

    fn record(&mut self, scan: &Scan) {
        let spec = self.world.grid.spec;
        for beam in &scan.beams {
            for (cell, _) in beam.revealed_cells(&spec, scan.origin) {
                if let Some(i) = spec.index(cell)
                    && !self.observed[i]
                {
                    self.observed[i] = true;
                    if self.reachable[i] {
                        self.observed_reachable += 1;
                    }
                }
            }
        }
        self.metrics.explored_m2 = self.observed_reachable as f64 * spec.cell_area_m2();
    }

    fn push_sample(&mut self) {
        let coverage = self.coverage();
        self.metrics.curve.push(CoverageSample {
            step: self.metrics.steps,
            distance_m: self.metrics.distance_m,
            time_s: self.metrics.time_s,
            coverage,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellIndex, GridSpec};
    use crate::world::OccupancyGrid;

    fn corridor() -> World {
        let spec = GridSpec { width: 50, height: 10, resolution_m: 0.4, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for x in 0..50 {
            g.set_occupied(CellIndex::new(x, 0), true);
            g.set_occupied(CellIndex::new(x, 9), true);
        }
        g.set_occupied(CellIndex::new(25, 4), true);
        World::new("corridor", g, Point2::new(1.0, 2.0)).unwrap()
    }

    #[test]
    fn moving_accumulates_distance_and_scans_along_the_way() {
        let mut sim = Simulator::new(corridor(), SimConfig::default());
        sim.scan();
        let c0 = sim.coverage();
        let scans = sim.move_along(&[Point2::new(5.0, 2.0), Point2::new(8.0, 2.0)]).unwrap();
        assert_eq!(scans.len(), 7);
        assert!((sim.metrics().distance_m - 7.0).abs() < 1e-9);
        assert!((sim.metrics().time_s - 3.5).abs() < 1e-9);
        assert!(sim.coverage() > c0);
        assert_eq!(sim.metrics().curve.len(), 2);
    }

    #[test]
    fn blocked_move_changes_nothing() {
        let mut sim = Simulator::new(corridor(), SimConfig::default());
        sim.scan();
        let before = sim.metrics().clone();
        let err = sim.move_along(&[Point2::new(18.0, 1.8)]).unwrap_err();
        assert!(matches!(err, Error::Blocked { cell_x: 25, cell_y: 4, .. }), "{err}");
        assert_eq!(sim.pose(), Point2::new(1.0, 2.0));
        assert_eq!(sim.metrics(), &before);
    }
}
