//! The simulated robot: moves along straight segments, scans on the way, keeps score.
//!
//! The score is coverage of the **observable** area: every free cell that a beam (the LiDAR's
//! rules: straight, stopped by anything not free, within range) could reveal from some cell of
//! the region the robot's footprint can reach from the start. Cells nobody could see from
//! anywhere the robot can go are not the planner's failure.

use crate::body::RobotBody;
use crate::error::{Error, Result};
use crate::footprint::Footprint;
use crate::grid::{CellIndex, GridSpec};
use crate::grid::{first_blocking, trace_segment};
use crate::lidar::{Scan, cast_scan};
use crate::math::Point2;
use crate::metrics::{CoverageSample, EpisodeMetrics};
use crate::world::OccupancyGrid;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Simulation parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// The robot: its footprint (the region it can reach is computed with this
    /// [`Footprint`]) and its sensor.
    pub body: RobotBody,
    /// Maximum speed used to turn distance into time, m/s (2 m/s in the paper's simulation).
    pub speed_mps: f64,
    /// Distance between scans while moving, metres (one scan is always taken at the end).
    pub scan_spacing_m: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self { body: RobotBody::default(), speed_mps: 2.0, scan_spacing_m: 1.0 }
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
    observable: Vec<bool>,
    observable_count: usize,
    observed_observable: usize,
    metrics: EpisodeMetrics,
}

impl Simulator {
    /// Puts the robot at the world's start. No scan is taken yet.
    pub fn new(world: World, cfg: SimConfig) -> Self {
        let (reachable, observable) = target_area(&world, &cfg);
        let count = |m: &[bool]| m.iter().filter(|r| **r).count();
        let observable_count = count(&observable);
        let area = world.grid.spec.cell_area_m2();
        let metrics = EpisodeMetrics {
            reachable_m2: count(&reachable) as f64 * area,
            observable_m2: observable_count as f64 * area,
            ..Default::default()
        };
        Self {
            pose: world.start,
            observed: vec![false; world.grid.spec.len()],
            reachable,
            observable,
            observable_count,
            observed_observable: 0,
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
        let scan = cast_scan(&self.world.grid, self.pose, &self.cfg.body.lidar);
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

    /// Explored fraction of the observable free area, 0–1.
    pub fn coverage(&self) -> f64 {
        if self.observable_count == 0 {
            return 1.0;
        }
        self.observed_observable as f64 / self.observable_count as f64
    }

    /// Metrics so far.
    pub fn metrics(&self) -> &EpisodeMetrics {
        &self.metrics
    }

    /// Row-major mask of cells observed so far.
    pub fn observed(&self) -> &[bool] {
        &self.observed
    }

    /// Row-major mask of the cells the robot's footprint can reach from the start.
    pub fn reachable(&self) -> &[bool] {
        &self.reachable
    }

    /// Row-major mask of the observable free cells (see the module docs).
    pub fn observable(&self) -> &[bool] {
        &self.observable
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
        match first_blocking(&grid.spec, a, b, |c| grid.is_free(c)) {
            Some(c) => Err(blocked(c)),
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
                    if self.observable[i] {
                        self.observed_observable += 1;
                    }
                }
            }
        }
        self.metrics.explored_m2 = self.observed_observable as f64 * spec.cell_area_m2();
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

/// What an episode on `world` is measured against: the cells the robot's footprint can reach
/// from the start, and the free cells observable from them ([`observable_from`]), as
/// row-major masks.
pub fn target_area(world: &World, cfg: &SimConfig) -> (Vec<bool>, Vec<bool>) {
    let footprint = Footprint::new(cfg.body.radius_m, world.grid.spec.resolution_m);
    let reachable = world.reachable(&footprint);
    let observable = observable_from(&world.grid, &reachable, cfg.body.lidar.range_m);
    (reachable, observable)
}

/// Reachable cells tried as viewpoints per candidate cell, nearest first.
const VIEWPOINTS_PER_CELL: usize = 64;

/// The free cells a beam could reveal from a cell of `reachable` (within `range_m`, every
/// cell before it free, as [`crate::lidar`] traces). Every reachable cell is observable. Only
/// free cells within range of the reachable region and in a 4-connected free component that
/// holds a reachable cell can be seen at all (a trace of free cells is 4-connected); each is
/// tested from its [`VIEWPOINTS_PER_CELL`] nearest reachable cells within range — a cell
/// visible only from farther away is not counted (it still counts once seen, never as missed).
pub fn observable_from(grid: &OccupancyGrid, reachable: &[bool], range_m: f64) -> Vec<bool> {
    let spec = grid.spec;
    let mut out = reachable.to_vec();
    let r = (range_m / spec.resolution_m).floor().max(0.0) as i64;
    let near = within_chebyshev(&spec, reachable, r);
    let free: Vec<bool> = grid.cells.iter().map(|t| *t == crate::world::Truth::Free).collect();
    let (label, sizes) = grid.components(&free);
    let mut seen_component = vec![false; sizes.len()];
    for (i, &l) in label.iter().enumerate() {
        if reachable[i] && l != u32::MAX {
            seen_component[l as usize] = true;
        }
    }
    // Offsets within range, nearest first (ties in a fixed order).
    let mut offsets: Vec<(i64, i64)> = (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| {
            (dx, dy) != (0, 0) && ((dx * dx + dy * dy) as f64).sqrt() * spec.resolution_m <= range_m
        })
        .collect();
    offsets.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
    for i in 0..spec.len() {
        if out[i] || !near[i] || !free[i] || !seen_component[label[i] as usize] {
            continue;
        }
        let c = spec.cell_of_index(i);
        let target = spec.center(c);
        out[i] = offsets
            .iter()
            .map(|&(dx, dy)| CellIndex::new(c.x + dx, c.y + dy))
            .filter(|&q| spec.index(q).is_some_and(|j| reachable[j]))
            .take(VIEWPOINTS_PER_CELL)
            .any(|q| {
                trace_segment(&spec, spec.center(q), target)
                    .all(|s| s.cell == c || grid.is_free(s.cell))
            });
    }
    out
}

/// Cells within `r` cells (Chebyshev) of a cell of `mask`: two passes of a 1-D sliding
/// window, O(cells).
fn within_chebyshev(spec: &GridSpec, mask: &[bool], r: i64) -> Vec<bool> {
    let (w, h) = (spec.width as i64, spec.height as i64);
    let spread = |src: &[bool], along_x: bool| -> Vec<bool> {
        let mut out = vec![false; src.len()];
        let (n, lines) = if along_x { (w, h) } else { (h, w) };
        for line in 0..lines {
            let idx = |k: i64| {
                if along_x { (line * w + k) as usize } else { (k * w + line) as usize }
            };
            // Distance to the last set cell seen, forwards then backwards.
            let mut last = i64::MIN / 2;
            for k in 0..n {
                if src[idx(k)] {
                    last = k;
                }
                out[idx(k)] = k - last <= r;
            }
            let mut next = i64::MAX / 2;
            for k in (0..n).rev() {
                if src[idx(k)] {
                    next = k;
                }
                if next - k <= r {
                    out[idx(k)] = true;
                }
            }
        }
        out
    };
    spread(&spread(mask, true), false)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn the_observable_area_is_what_can_be_seen_from_where_the_robot_can_go() {
        // 0.2 m cells (r = 0.3 m inflates the 8 neighbours): a room x 0..9, a wall at x = 10,
        // a closet x 11..19 behind it. Cells along the room's walls are too close to them to
        // stand on but are seen; the closet is neither.
        let spec = GridSpec { width: 20, height: 10, resolution_m: 0.2, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for y in 0..10 {
            g.set_occupied(CellIndex::new(10, y), true);
        }
        let w = World::new("room", g, Point2::new(1.0, 1.0)).unwrap();
        let sim = Simulator::new(w, SimConfig::default());
        let (reach, obs) = (sim.reachable(), sim.observable());
        let at = |x, y| spec.index(CellIndex::new(x, y)).unwrap();
        assert!(reach[at(3, 3)] && obs[at(3, 3)]);
        assert!(!reach[at(9, 3)] && obs[at(9, 3)] && !reach[at(0, 0)] && obs[at(0, 0)]);
        assert!(!obs[at(15, 3)] && !reach[at(15, 3)]);
        let m = sim.metrics();
        assert!((m.reachable_m2 - 8.0 * 8.0 * 0.04).abs() < 1e-9, "{m:?}");
        assert!((m.observable_m2 - 10.0 * 10.0 * 0.04).abs() < 1e-9, "{m:?}");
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
