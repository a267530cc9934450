//! Scenario helpers: start an episode, run it for a while.

use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_sim::World;
use fare_sim::generate::{CELL_M, Obstacles, WorldKind, WorldSize, generate};
use fare_sim::{GridSpec, Point2};
use rand::{Rng, SeedableRng};

/// A generated world with its embedded config and the given planner.
pub fn episode(kind: WorldKind, size: WorldSize, seed: u64, planner: PlannerKind) -> Episode {
    let cfg = AgentConfig::embedded(ConfigBase::from(kind)).unwrap();
    Episode::new(generate(kind, size, seed).unwrap(), &cfg, planner.build().unwrap())
}

/// A random 30 m × 24 m world of scattered boxes and discs, start in a cleared middle.
pub fn random_world(seed: u64) -> World {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (30.0, 24.0);
    let mut o = Obstacles::default();
    o.boundary(w, h);
    let start = Point2::new(15.2, 12.2);
    for _ in 0..rng.random_range(5..40) {
        let c = Point2::new(rng.random_range(1.0..w - 1.0), rng.random_range(1.0..h - 1.0));
        if c.distance(start) < 3.0 {
            continue;
        }
        // Nothing reaches within 1 m of the start (a long box centred 3 m away could cover it).
        if rng.random_bool(0.5) {
            let r = rng.random_range(0.1..1.5);
            if c.distance(start) - r > 1.0 {
                o.disc(c, r);
            }
        } else {
            let (hx, hy) = (rng.random_range(0.1..3.0), rng.random_range(0.1..1.0));
            let (dx, dy) =
                (((start.x - c.x).abs() - hx).max(0.0), ((start.y - c.y).abs() - hy).max(0.0));
            if dx.hypot(dy) > 1.0 {
                o.rect(c.x - hx, c.y - hy, c.x + hx, c.y + hy);
            }
        }
    }
    let spec = GridSpec {
        width: (w / CELL_M) as u32,
        height: (h / CELL_M) as u32,
        resolution_m: CELL_M,
        origin: Point2::default(),
    };
    World::new("random", o.rasterise(spec), start).unwrap()
}
