//! Generated worlds: determinism, sizes, and that they are explorable.

use crate::util::{all_worlds, fnv1a};
use fare_sim::generate::{WorldKind, WorldSize, generate};

#[test]
fn same_seed_gives_byte_identical_worlds() {
    for kind in WorldKind::ALL {
        for seed in [1, 2, 99] {
            let a = generate(kind, WorldSize::Medium, seed).unwrap().to_bytes();
            let b = generate(kind, WorldSize::Medium, seed).unwrap().to_bytes();
            assert_eq!(a, b, "{kind} seed {seed}");
        }
        let a = generate(kind, WorldSize::Medium, 1).unwrap().to_bytes();
        let b = generate(kind, WorldSize::Medium, 2).unwrap().to_bytes();
        assert_ne!(a, b, "{kind}: seeds 1 and 2 gave the same world");
    }
}

/// Pins the generators' output: a change here means every seed now names a different world
/// (benchmarks and reported numbers would no longer be comparable), or the arithmetic is not
/// the same on this machine.
#[test]
fn generated_worlds_match_their_pinned_hashes() {
    let got: Vec<(String, u64)> = all_worlds(WorldSize::Medium, 1)
        .iter()
        .map(|w| (w.name.clone(), fnv1a(&w.to_bytes())))
        .collect();
    let want = [("indoor", INDOOR_1), ("forest", FOREST_1), ("warehouse", WAREHOUSE_1)];
    for ((name, h), (wname, wh)) in got.iter().zip(want) {
        assert_eq!((name.as_str(), *h), (wname, wh), "hashes of medium seed 1: {got:x?}");
    }
}

const INDOOR_1: u64 = 0x53f6_bd50_76be_9fa7;
const FOREST_1: u64 = 0x44a5_bbe2_04f2_0c37;
const WAREHOUSE_1: u64 = 0xdd2d_1562_05d1_bdef;

#[test]
fn sizes_scale_the_world() {
    for (size, w, h) in
        [(WorldSize::Small, 100, 75), (WorldSize::Medium, 200, 150), (WorldSize::Large, 325, 250)]
    {
        for world in all_worlds(size, 5) {
            assert_eq!((world.grid.spec.width, world.grid.spec.height), (w, h), "{}", world.name);
        }
    }
}

#[test]
fn nearly_all_free_space_is_reachable_from_the_start() {
    for seed in 1..=5 {
        for size in [WorldSize::Small, WorldSize::Large] {
            for world in all_worlds(size, seed) {
                let fp = fare_sim::Footprint::new(0.3, world.grid.spec.resolution_m);
                let reachable = world.reachable(&fp).iter().filter(|r| **r).count();
                let free = world.grid.free_count();
                let share = reachable as f64 / free as f64;
                assert!(
                    share > 0.97,
                    "{} seed {seed}: only {:.1}% of free cells reachable",
                    world.name,
                    share * 100.0
                );
                assert!(reachable as f64 * 0.16 > 300.0, "{} seed {seed} is tiny", world.name);
            }
        }
    }
}

/// A world knows what made it: a map file named after a generated kind is still a map file,
/// with no description for the reasoner (not the generated forest's).
#[test]
fn a_map_file_named_forest_yaml_has_no_description() {
    let forest = generate(WorldKind::Forest, WorldSize::Small, 1).unwrap();
    assert_eq!(forest.kind, Some(WorldKind::Forest));
    assert_eq!(forest.description(), Some(WorldKind::Forest.description()));
    let dir = tempfile::tempdir().unwrap();
    let yaml = dir.path().join("forest.yaml");
    fare_sim::mapfile::ros::save(&forest, &yaml).unwrap();
    let map = fare_sim::World::from_path(&yaml, &fare_sim::MapOptions::default()).unwrap();
    assert_eq!(map.name, "forest");
    assert_eq!((map.kind, map.description()), (None, None));
}
