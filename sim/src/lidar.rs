//! A 360° 2D LiDAR on the ground-truth grid, and the single rule of what a beam reveals.
//!
//! A beam stops at the first occupied cell (it never sees through a wall), at the first cell
//! of unknown territory ([`Truth::Unknown`]: it stops there without a return and reveals
//! nothing of it), or at its range.
//! [`Beam::revealed_cells`] turns a measured beam back into cell observations; the simulator
//! uses it to keep its own record of what has been observed, and the robot's belief map uses
//! it to integrate scans, so both always agree cell for cell.

use crate::grid::{CellIndex, GridSpec, trace_ray};
use crate::math::Point2;
use crate::world::{OccupancyGrid, Truth};
use serde::{Deserialize, Serialize};

/// Sensor parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LidarConfig {
    /// Maximum range, metres (8 m, as on the paper's hardware, by default).
    pub range_m: f64,
    /// Angle between neighbouring beams, degrees (360 / step beams per scan).
    pub angle_step_deg: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self { range_m: 8.0, angle_step_deg: 1.0 }
    }
}

impl LidarConfig {
    /// Number of beams in one scan.
    pub fn beam_count(&self) -> usize {
        (360.0 / self.angle_step_deg).round().max(1.0) as usize
    }

    /// Angle of beam `k`, radians, world frame. Beams sit half a step off the axes so that a
    /// beam from a cell centre never runs exactly through a cell corner at 45°.
    pub fn beam_angle(&self, k: usize) -> f64 {
        ((k as f64 + 0.5) * 360.0 / self.beam_count() as f64).to_radians()
    }
}

/// One measured beam.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// Direction, radians, world frame (0 = +x, counter-clockwise).
    pub angle_rad: f64,
    /// Measured distance, metres: to the entry of the first occupied cell when `hit`; to the
    /// entry of the first unknown cell when the beam ran into unknown territory (no return);
    /// else the sensor's maximum range.
    pub range_m: f64,
    /// Whether the beam ended on an obstacle.
    pub hit: bool,
}

/// One full revolution of the sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// Sensor position, metres, world frame.
    pub origin: Point2,
    /// Beams, in order of angle.
    pub beams: Vec<Beam>,
}

/// What a beam says about one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellObservation {
    /// The beam passed through the cell.
    Free,
    /// The beam ended in the cell.
    Occupied,
}

impl Beam {
    /// End point of the beam, metres.
    pub fn end(&self, origin: Point2) -> Point2 {
        Point2::new(
            origin.x + self.angle_rad.cos() * self.range_m,
            origin.y + self.angle_rad.sin() * self.range_m,
        )
    }

    /// The cells this beam observed, in order from the sensor: free cells up to the range,
    /// then, for a hit, the occupied cell.
    pub fn revealed_cells(
        &self,
        spec: &GridSpec,
        origin: Point2,
    ) -> impl Iterator<Item = (CellIndex, CellObservation)> + use<> {
        // Trace one cell beyond the range so that the hit cell is always reached.
        let reach = self.range_m + if self.hit { spec.resolution_m } else { 0.0 };
        let dir = (self.angle_rad.cos(), self.angle_rad.sin());
        let (range, hit) = (self.range_m, self.hit);
        let mut finished = false;
        // The first cell is the sensor's own: free, even when the sensor sits on its boundary
        // and the beam stops at distance 0 in the next cell.
        let mut first = true;
        trace_ray(spec, origin, dir, reach).map_while(move |step| {
            if finished {
                return None;
            }
            if std::mem::take(&mut first) || step.t_enter < range {
                Some((step.cell, CellObservation::Free))
            } else if hit {
                finished = true;
                Some((step.cell, CellObservation::Occupied))
            } else {
                None
            }
        })
    }
}

impl Beam {
    /// The cell of unknown territory this beam stopped at without a return: `Some` only when
    /// it ended short of `max_range_m` with no hit. Nothing can be seen through or driven into
    /// that cell.
    pub fn opaque_cell(
        &self,
        spec: &GridSpec,
        origin: Point2,
        max_range_m: f64,
    ) -> Option<CellIndex> {
        if self.hit || self.range_m >= max_range_m - 1e-9 {
            return None;
        }
        let dir = (self.angle_rad.cos(), self.angle_rad.sin());
        // At an exact corner crossing two or three cells share the entry distance and the
        // beam does not say which stopped it: then none is named.
        // The sensor's own cell never stopped it (it may share entry distance 0 with the next
        // cell when the sensor sits on their boundary).
        let mut at_end = trace_ray(spec, origin, dir, self.range_m + spec.resolution_m)
            .skip(1)
            .skip_while(|s| s.t_enter < self.range_m)
            .take_while(|s| s.t_enter <= self.range_m);
        match (at_end.next(), at_end.next()) {
            (Some(s), None) => Some(s.cell),
            _ => None,
        }
    }
}

/// Casts a full scan from `origin` on the ground truth.
pub fn cast_scan(grid: &OccupancyGrid, origin: Point2, cfg: &LidarConfig) -> Scan {
    let beams = (0..cfg.beam_count())
        .map(|k| {
            let angle = cfg.beam_angle(k);
            let dir = (angle.cos(), angle.sin());
            let stop =
                trace_ray(&grid.spec, origin, dir, cfg.range_m).find(|s| !grid.is_free(s.cell));
            match stop.map(|s| (s, grid.state(s.cell))) {
                Some((s, Truth::Occupied)) => {
                    Beam { angle_rad: angle, range_m: s.t_enter, hit: true }
                }
                Some((s, _)) => Beam { angle_rad: angle, range_m: s.t_enter, hit: false },
                None => Beam { angle_rad: angle, range_m: cfg.range_m, hit: false },
            }
        })
        .collect();
    Scan { origin, beams }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    /// A closed 10 m × 10 m room with 0.4 m walls inside a larger empty map.
    fn closed_room() -> OccupancyGrid {
        let spec = GridSpec { width: 60, height: 60, resolution_m: 0.4, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for i in 10..=35 {
            for (x, y) in [(i, 10), (i, 35), (10, i), (35, i)] {
                g.set_occupied(CellIndex::new(x, y), true);
            }
        }
        g
    }

    #[test]
    fn rays_never_leave_a_closed_room() {
        let g = closed_room();
        let cfg = LidarConfig { range_m: 30.0, angle_step_deg: 0.25 };
        for &(x, y) in &[(5.0, 5.0), (4.41, 13.9), (13.99, 13.99), (8.0, 12.1)] {
            let o = Point2::new(x, y);
            let scan = cast_scan(&g, o, &cfg);
            for b in &scan.beams {
                assert!(b.hit, "beam at {} escaped", b.angle_rad);
                for (c, obs) in b.revealed_cells(&g.spec, o) {
                    assert!(
                        (11..35).contains(&c.x) && (11..35).contains(&c.y)
                            || obs == CellObservation::Occupied,
                        "saw {c:?} outside"
                    );
                    assert_eq!(obs == CellObservation::Occupied, !g.is_free(c), "{c:?}");
                }
            }
        }
    }

    #[test]
    fn beams_stop_at_unknown_territory_without_a_return_and_reveal_nothing_of_it() {
        let spec = GridSpec { width: 30, height: 30, resolution_m: 0.4, origin: Point2::default() };
        let mut g = OccupancyGrid::new_free(spec);
        for y in 0..30 {
            g.set(CellIndex::new(20, y), Truth::Unknown);
        }
        let o = Point2::new(6.2, 6.2);
        let cfg = LidarConfig::default();
        let scan = cast_scan(&g, o, &cfg);
        let east = &scan.beams[0];
        assert!(!east.hit && east.range_m < 8.0 && east.range_m > 1.7, "{east:?}");
        assert_eq!(east.opaque_cell(&spec, o, 8.0).map(|c| c.x), Some(20));
        for b in &scan.beams {
            assert!(b.revealed_cells(&spec, o).all(|(c, _)| c.x < 20), "{b:?}");
        }
        assert_eq!(scan.beams[180].opaque_cell(&spec, o, 8.0), None);
    }

    #[test]
    fn free_space_beams_reach_full_range() {
        let spec =
            GridSpec { width: 100, height: 100, resolution_m: 0.4, origin: Point2::default() };
        let g = OccupancyGrid::new_free(spec);
        let scan = cast_scan(&g, Point2::new(20.0, 20.0), &LidarConfig::default());
        assert_eq!(scan.beams.len(), 360);
        assert!(scan.beams.iter().all(|b| !b.hit && b.range_m == 8.0));
    }
}
