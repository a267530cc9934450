//! `robot-agent bench`: one row per episode, failures reported (never dropped), and a table.

use fare_e2e::robot_agent;
use std::path::Path;

#[test]
fn bench_writes_every_episode_and_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = robot_agent(
        &[
            "bench",
            "--quiet",
            "--worlds",
            "warehouse,indoor",
            "--planners",
            "nearest,greedy",
            "--runs",
            "2",
            "--size",
            "small",
            "--out",
            "b",
        ],
        d,
    );
    assert!(run.ok(), "{}", run.stderr());
    let csv = std::fs::read_to_string(d.join("b/results.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2 * 2 * 2, "{csv}");
    assert!(rows.iter().all(|r| r.contains(",complete,")), "{csv}");
    // Backtracking is measured: part of the distance, never more than all of it.
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    for r in &rows {
        let f: Vec<&str> = r.split(',').collect();
        let (d, back): (f64, f64) =
            (f[col("distance_m")].parse().unwrap(), f[col("retraced_m")].parse().unwrap());
        let share: f64 = f[col("retraced_share")].parse().unwrap();
        assert!(back >= 0.0 && back < d, "{r}");
        assert!((share - back / d).abs() < 1e-3, "{r}");
    }
    let table = std::fs::read_to_string(d.join("b/table.md")).unwrap();
    assert!(table.contains("retraced (m, share)"), "{table}");
    for row in [
        "| indoor | greedy |",
        "| indoor | nearest |",
        "| warehouse | greedy |",
        "| warehouse | nearest |",
    ] {
        assert!(table.contains(row), "{table}");
    }
    assert_eq!(table.matches("| 2/2 |").count(), 4, "{table}");
    for png in [
        "coverage_indoor.png",
        "coverage_warehouse.png",
        "trajectory_indoor_greedy.png",
        "trajectory_warehouse_nearest.png",
    ] {
        let img = image::open(d.join("b").join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert!(img.width() >= 400, "{png}");
    }
}

#[test]
fn failed_episodes_stay_in_the_results() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A cap of exactly 4: the cap grows with the free area unless max_steps_per_m2 is 0.
    std::fs::write(d.join("short.toml"), "[episode]\nmax_steps = 4\nmax_steps_per_m2 = 0\n")
        .unwrap();
    let run = robot_agent(
        &[
            "bench",
            "--quiet",
            "--worlds",
            "forest",
            "--planners",
            "greedy",
            "--runs",
            "2",
            "--size",
            "small",
            "--config",
            "short.toml",
            "--out",
            "b",
        ],
        d,
    );
    assert!(run.ok(), "{}", run.stderr());
    let csv = std::fs::read_to_string(d.join("b/results.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.contains(",step_cap,")).count(), 2, "{csv}");
    let table = std::fs::read_to_string(d.join("b/table.md")).unwrap();
    assert!(table.contains("| 0/2 |"), "{table}");
}

#[test]
fn bad_planner_or_world_fails_before_running() {
    let dir = tempfile::tempdir().unwrap();
    for (args, want) in [
        (["--planners", "nearest,teleport"], "invalid value 'teleport' for '--planners"),
        (["--worlds", "indoor,moon"], "moon"),
    ] {
        let mut a = vec!["bench", "--quiet", "--runs", "1", "--out", "b"];
        a.extend(args);
        let run = robot_agent(&a, dir.path());
        assert!(!run.ok());
        assert!(run.stderr().contains(want), "{}", run.stderr());
        assert!(!dir.path().join("b/results.csv").exists());
    }
}

#[test]
fn the_default_planners_are_every_planner_but_the_slow_lookahead() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = ["bench", "--quiet", "--worlds", "warehouse", "--runs", "1", "--size", "small"];
    let run = robot_agent(&[&args[..], &["--out", "b"]].concat(), d);
    assert!(run.ok(), "{}", run.stderr());
    let table = std::fs::read_to_string(d.join("b/table.md")).unwrap();
    let planners = [
        "nearest",
        "greedy",
        "explore-lite",
        "guided",
        "tare",
        "dsvp",
        "rl",
        "fare",
        "fare-nopath",
        "fare-nostrategy",
        "oracle",
    ];
    for p in planners {
        assert!(table.contains(&format!("| warehouse | {p} |")), "{p} missing:\n{table}");
    }
    assert!(table.contains("| mapping | graph | communities | guidance | policy |"), "{table}");
    let csv = std::fs::read_to_string(d.join("b/results.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.contains(",complete,")).count(), planners.len(), "{csv}");
    assert!(table.contains("| × oracle |"), "{table}");
    assert!(!csv.contains("oracle-lookahead"), "run only when named:\n{csv}");
}

#[test]
fn the_ablation_planners_run_and_differ_where_they_should() {
    // rl (neither), fare-nopath (strategy only), fare-nostrategy (path only), fare (both).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let planners = "rl,fare-nopath,fare-nostrategy,fare";
    let args = ["bench", "--quiet", "--worlds", "indoor", "--runs", "2", "--size", "small"];
    let run = robot_agent(&[&args[..], &["--planners", planners, "--out", "b"]].concat(), d);
    assert!(run.ok(), "{}", run.stderr());
    let csv = std::fs::read_to_string(d.join("b/results.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4 * 2, "{csv}");
    assert!(rows.iter().all(|r| r[col("done_reason")] == "complete"), "{csv}");
    // The runs of one planner, as (seed, distance) in seed order.
    let runs = |p: &str| {
        let mut v: Vec<(String, String)> = rows
            .iter()
            .filter(|r| r[col("planner")] == p)
            .map(|r| (r[col("seed")].to_string(), r[col("distance_m")].to_string()))
            .collect();
        v.sort();
        v
    };
    for p in planners.split(',') {
        assert_eq!(runs(p).len(), 2, "{p}: {csv}");
    }
    // Each ablation changes the route on some seed: the path and the strategy both matter.
    assert_ne!(runs("fare"), runs("fare-nopath"), "{csv}");
    assert_ne!(runs("fare"), runs("rl"), "{csv}");
}

/// Writes two small generated worlds as DungeonMaps PNGs (the sim's own writer).
fn write_dungeon_maps(dir: &Path) {
    use fare_sim::generate::{WorldKind, WorldSize, generate};
    std::fs::create_dir_all(dir).unwrap();
    for (kind, name) in [(WorldKind::Indoor, "img_1.png"), (WorldKind::Warehouse, "img_2.png")] {
        let world = generate(kind, WorldSize::Custom { width_m: 24.0, height_m: 18.0 }, 3).unwrap();
        fare_sim::mapfile::dungeon::save(&world, &dir.join(name), &Default::default()).unwrap();
    }
}

#[test]
fn dungeon_maps_run_under_ariadne_rules_with_pixel_distances() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_dungeon_maps(&d.join("maps"));
    let run = robot_agent(
        &["bench", "--quiet", "--maps", "maps", "--planners", "nearest,tare", "--out", "b"],
        d,
    );
    assert!(run.ok(), "{}", run.stderr());
    let csv = std::fs::read_to_string(d.join("b/results.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 2, "{csv}");
    for r in &rows {
        let m: f64 = r[col("distance_m")].parse().unwrap();
        let px: f64 = r[col("distance_px")].parse().unwrap();
        assert!((px - m * 10.0).abs() < 0.1, "1 px = 0.1 m: {r:?}");
        let steps: u32 = r[col("steps")].parse().unwrap();
        assert!(steps <= 128, "ARiADNE's cap: {r:?}");
        // Done at ≤ 250 unknown free px, or failed at the cap — never dropped.
        let coverage: f64 = r[col("coverage")].parse().unwrap();
        match r[col("done_reason")] {
            "complete" => assert!(coverage > 0.9, "{r:?}"),
            "no_utility" => {}
            "step_cap" => assert_eq!(steps, 128),
            other => panic!("unexpected {other}: {r:?}"),
        }
    }
    let table = std::fs::read_to_string(d.join("b/table.md")).unwrap();
    assert!(table.contains("--protocol ariadne"), "{table}");
    assert!(table.contains("| distance (px) |"), "{table}");
    assert!(table.contains("| maps (2 maps) | nearest |"), "{table}");
    assert!(d.join("b/coverage_maps.png").exists());

    // The native protocol drops the cap: the same maps may take more than 128 decisions.
    let native = robot_agent(
        &[
            "bench",
            "--quiet",
            "--maps",
            "maps",
            "--planners",
            "nearest",
            "--protocol",
            "native",
            "--out",
            "n",
        ],
        d,
    );
    assert!(native.ok(), "{}", native.stderr());
    let t = std::fs::read_to_string(d.join("n/table.md")).unwrap();
    assert!(t.contains("--protocol native") && t.contains("| 2/2 |"), "{t}");
}

#[test]
fn the_ariadne_protocol_needs_dungeon_maps() {
    let dir = tempfile::tempdir().unwrap();
    for (args, want) in [
        (vec!["--protocol", "ariadne"], "DungeonMaps PNGs only"),
        (vec!["--protocol", "pixels"], "[possible values: auto, native, ariadne]"),
    ] {
        let mut a = vec!["bench", "--quiet", "--runs", "1", "--worlds", "indoor", "--out", "b"];
        a.extend(args);
        let run = robot_agent(&a, dir.path());
        assert!(!run.ok());
        assert!(run.stderr().contains(want), "{}", run.stderr());
        assert!(!dir.path().join("b/results.csv").exists());
    }
}

/// one map_server map among DungeonMaps PNGs used to switch the whole folder to the
/// native rules silently; under `--protocol auto` it is an error, and `native` runs them all.
#[test]
fn a_folder_mixing_map_formats_needs_an_explicit_protocol() {
    use fare_sim::generate::{WorldKind, WorldSize, generate};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_dungeon_maps(&d.join("maps"));
    let world = generate(WorldKind::Forest, WorldSize::Custom { width_m: 24.0, height_m: 18.0 }, 2)
        .unwrap();
    fare_sim::mapfile::ros::save(&world, &d.join("maps/forest.yaml")).unwrap();
    let run = robot_agent(
        &["bench", "--quiet", "--maps", "maps", "--planners", "greedy", "--out", "b"],
        d,
    );
    assert!(!run.ok(), "a mixed folder ran under auto:\n{}", run.stdout());
    assert!(
        run.stderr().contains("mixes DungeonMaps .png and map_server .yaml"),
        "{}",
        run.stderr()
    );
    assert!(!d.join("b/results.csv").exists());
    let native = robot_agent(
        &[
            "bench",
            "--quiet",
            "--maps",
            "maps",
            "--planners",
            "greedy",
            "--protocol",
            "native",
            "--out",
            "n",
        ],
        d,
    );
    assert!(native.ok(), "{}", native.stderr());
    let csv = std::fs::read_to_string(d.join("n/results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
}
