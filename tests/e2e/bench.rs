//! `robot-agent bench`: one row per episode, failures reported (never dropped), and a table.

use fare_e2e::robot_agent;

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
    let table = std::fs::read_to_string(d.join("b/table.md")).unwrap();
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
    std::fs::write(d.join("short.toml"), "[episode]\nmax_steps = 4\n").unwrap();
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
        (["--planners", "nearest,teleport"], "unknown planner"),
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
