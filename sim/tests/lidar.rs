//! LiDAR against generated worlds: beams never pass through walls, and what they reveal
//! always matches ground truth.

use crate::util::all_worlds;
use fare_sim::generate::WorldSize;
use fare_sim::lidar::{CellObservation, LidarConfig, cast_scan};
use fare_sim::{CellIndex, Point2};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn beams_reveal_ground_truth_and_stop_at_the_first_wall(seed in 1u64..1000, fx in 0.0f64..1.0, fy in 0.0f64..1.0, step in 0.3f64..2.0) {
        for world in all_worlds(WorldSize::Small, seed) {
            let spec = world.grid.spec;
            let (w, h) = spec.extent_m();
            let origin = Point2::new(fx * w, fy * h);
            if !world.grid.is_free(spec.cell_at(origin)) {
                continue;
            }
            let cfg = LidarConfig { range_m: 8.0, angle_step_deg: step };
            let scan = cast_scan(&world.grid, origin, &cfg);
            for beam in &scan.beams {
                prop_assert!(beam.range_m <= 8.0 + 1e-9);
                let cells: Vec<(CellIndex, CellObservation)> = beam.revealed_cells(&spec, origin).collect();
                for (k, (c, obs)) in cells.iter().enumerate() {
                    match obs {
                        CellObservation::Free => prop_assert!(world.grid.is_free(*c), "{}: beam saw occupied {:?} as free", world.name, c),
                        CellObservation::Occupied => {
                            prop_assert!(!world.grid.is_free(*c));
                            prop_assert_eq!(k, cells.len() - 1, "beam went on past a wall");
                        }
                    }
                }
                prop_assert_eq!(beam.hit, cells.last().is_some_and(|(_, o)| *o == CellObservation::Occupied));
                // Nothing revealed lies beyond the measured range (plus the hit cell).
                let end = beam.end(origin);
                for (c, _) in &cells {
                    prop_assert!(spec.center(*c).distance(origin) <= origin.distance(end) + spec.resolution_m);
                }
            }
        }
    }
}
