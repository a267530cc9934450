//! Real SLAM maps (issue 12): the planning resolution does not change what exploration
//! achieves, and bad map input is one clear error.

use fare_agent::episode::{DoneReason, Episode};
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::{ScenarioSpec, WorldSource};
use std::path::{Path, PathBuf};

fn small_house() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../maps/real/small_house/map.yaml")
}

/// Greedy on the map pooled to `cell_m`: (done reason, distance m, observable m², cell m).
fn greedy(map: &Path, cell_m: f64, dir: &Path) -> (DoneReason, f64, f64, f64) {
    let toml = dir.join(format!("cell_{cell_m}.toml"));
    std::fs::write(&toml, format!("[graph]\nmap_cell_m = {cell_m}\n")).unwrap();
    let spec = ScenarioSpec {
        config: Some(toml),
        ..ScenarioSpec::new(WorldSource::MapFile(map.to_path_buf()))
    };
    let s = spec.build().unwrap();
    let res = s.world.grid.spec.resolution_m;
    let mut ep = Episode::new(s.world, &s.config, PlannerKind::Greedy.build().unwrap());
    let done = ep.run(|_| {}).unwrap();
    let m = ep.sim.metrics();
    (done, m.distance_m, m.observable_m2, res)
}

/// The same SLAM map at its own 0.05 m and pooled to 0.4 m: both runs end `complete`, and
/// the distances differ by at most a quarter (the 0.05 m robot plans around the same walls
/// with finer cells and a footprint inflated by 6 cells instead of none).
#[test]
fn issue_12_a_0_05_m_map_and_the_same_map_pooled_to_0_4_m_end_alike() {
    let dir = tempfile::tempdir().unwrap();
    let fine = greedy(&small_house(), 0.05, dir.path());
    let coarse = greedy(&small_house(), 0.4, dir.path());
    assert_eq!((fine.3, coarse.3), (0.05, 0.4));
    assert_eq!(
        (fine.0, coarse.0),
        (DoneReason::Complete, DoneReason::Complete),
        "{fine:?} {coarse:?}"
    );
    eprintln!("0.05 m: {fine:?}\n0.4 m: {coarse:?}");
    let rel = (fine.1 - coarse.1).abs() / coarse.1;
    assert!(rel <= 0.25, "distance {:.1} m at 0.05 m vs {:.1} m at 0.4 m", fine.1, coarse.1);
    eprintln!("0.05 m: {fine:?}\n0.4 m: {coarse:?}\nrelative distance difference {rel:.3}");
}
