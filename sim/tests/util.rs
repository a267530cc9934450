//! Shared helpers: world fixtures, hashing, and map errors as the binaries print them.

use fare_sim::generate::{WorldKind, WorldSize, generate};
use fare_sim::{MapOptions, World};
use std::path::Path;

/// FNV-1a 64-bit hash, for pinning generated worlds.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// Every kind of world at the given size and seed.
pub fn all_worlds(size: WorldSize, seed: u64) -> Vec<World> {
    WorldKind::ALL.iter().map(|&k| generate(k, size, seed).unwrap()).collect()
}

/// Why the map file at `path` does not load with `opts`, as the binaries print it: the error
/// and its causes, `: `-separated. Panics if it loads.
pub fn load_error(path: &Path, opts: &MapOptions) -> String {
    let e = World::from_path(path, opts).expect_err("the map loads");
    format!("{:#}", anyhow::Error::new(e))
}
