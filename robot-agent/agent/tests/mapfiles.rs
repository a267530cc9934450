//! Real SLAM maps: the planning resolution does not change what exploration
//! achieves, and bad map input is one clear error.

use fare_agent::episode::{DoneReason, Episode};
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::{ScenarioSpec, WorldSource};
use fare_sim::Footprint;
use std::path::{Path, PathBuf};

fn small_house() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/real/small_house/map.yaml")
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
fn a_0_05_m_map_and_the_same_map_pooled_to_0_4_m_end_alike() {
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

/// Every SLAM map in the repository ends `complete` (≥ 99 % of its observable area) with
/// `greedy` and with `fare` from the automatic start: one-cell doors and one-cell passages off
/// the lattice (ipa_office's rooms and ring, ucsd_6f's last rooms) are reached and seen.
#[test]
fn every_repository_map_ends_complete_with_greedy_and_fare() {
    let runs: Vec<_> = repository_maps()
        .iter()
        .flat_map(|dir| {
            [PlannerKind::Greedy, PlannerKind::Fare]
                .map(|p| (ScenarioSpec::new(WorldSource::MapFile(dir.clone())), p))
        })
        .collect();
    for (spec, planner, end) in run_all(runs) {
        assert_eq!(end.done, DoneReason::Complete, "{:?}: {planner} {end:?}", spec.world);
    }
}

/// Every `maps/real/*/map.yaml`, sorted.
fn repository_maps() -> Vec<PathBuf> {
    let maps = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/real");
    let mut v: Vec<_> = std::fs::read_dir(&maps)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path().join("map.yaml")))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    assert!(v.len() >= 6, "{v:?}");
    v
}

/// How one episode ended.
#[derive(Debug, Clone, Copy)]
struct End {
    done: DoneReason,
    coverage: f64,
    /// Bridges the world model added ([`fare_agent::graph::bridge`]).
    bridges: u64,
}

/// Runs every (scenario, planner) episode on its own thread.
fn run_all(runs: Vec<(ScenarioSpec, PlannerKind)>) -> Vec<(ScenarioSpec, PlannerKind, End)> {
    std::thread::scope(|s| {
        let handles: Vec<_> = runs
            .into_iter()
            .map(|(spec, planner)| {
                s.spawn(move || {
                    let sc = spec.build().unwrap();
                    let mut ep = Episode::new(sc.world, &sc.config, planner.build().unwrap());
                    let done = ep.run_planned(planner.uses_strategy(), |_| {}).unwrap();
                    let end = End {
                        done,
                        coverage: ep.sim.coverage(),
                        bridges: ep.agent.model.bridges(),
                    };
                    (spec, planner, end)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// From starts drawn at random among the cells the footprint reaches (two per map, a seed
/// no tuning used), every map in the repository ends complete too.
#[test]
fn every_repository_map_ends_complete_from_random_starts() {
    let mut runs = Vec::new();
    for map in repository_maps() {
        let map = WorldSource::MapFile(map);
        let sc = ScenarioSpec::new(map.clone()).build().unwrap();
        let body = Footprint::new(sc.config.sim.body.radius_m, sc.world.grid.spec.resolution_m);
        for start in sc.world.random_starts(&body, 2, 20261225) {
            let spec = ScenarioSpec { start: Some(start), ..ScenarioSpec::new(map.clone()) };
            runs.push((spec, PlannerKind::Greedy));
        }
    }
    assert_eq!(runs.len(), 2 * repository_maps().len());
    for (spec, planner, end) in run_all(runs) {
        assert_eq!(
            end.done,
            DoneReason::Complete,
            "{:?} from {:?}: {planner} {end:?}",
            spec.world,
            spec.start
        );
    }
}

/// A corridor strewn with single-pixel specks (tests/data/specked_corridor): from its start
/// the lattice alone reaches no viewpoint that sees a frontier after two decisions (2.3 % of
/// the observable area); the bridges walk the body through the gaps, and the run completes.
#[test]
fn bridges_take_the_robot_through_gaps_the_lattice_misses() {
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/specked_corridor/map.yaml");
    let runs = [PlannerKind::Greedy, PlannerKind::Fare]
        .map(|p| (ScenarioSpec::new(WorldSource::MapFile(map.clone())), p))
        .to_vec();
    for (_, planner, end) in run_all(runs) {
        assert_eq!(end.done, DoneReason::Complete, "{planner}: {end:?}");
        assert!(end.coverage >= 0.99 && end.bridges >= 1, "{planner}: {end:?}");
    }
}
