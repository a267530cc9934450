//! `robot-agent explore` as a user runs it: every planner on every world completes, on map
//! files too, and bad input fails with a message that names the problem.

use fare_e2e::{metrics, robot_agent};
use std::path::Path;

/// Runs an exploration into a fresh folder and checks the outputs; returns metrics.json.
fn explore_ok(extra: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut args = vec!["explore", "--quiet", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let run = robot_agent(&args, dir.path());
    assert!(run.ok(), "robot-agent {args:?} failed:\n{}", run.stderr());
    let m = metrics(&out);
    for key in [
        "world",
        "seed",
        "planner",
        "coverage",
        "done_reason",
        "distance_m",
        "time_s",
        "steps",
        "decision_ms_mean",
        "decision_ms_p95",
    ] {
        assert!(m.get(key).is_some(), "metrics.json lacks {key}: {m}");
    }
    let csv = std::fs::read_to_string(out.join("coverage.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows[0], "step,distance_m,time_s,coverage,decision_ms,x_m,y_m");
    assert_eq!(
        rows.len() as u64,
        m["steps"].as_u64().unwrap() + 2,
        "one row per decision plus the start"
    );
    let last_cov: f64 = rows.last().unwrap().split(',').nth(3).unwrap().parse().unwrap();
    assert!((last_cov - m["coverage"].as_f64().unwrap()).abs() < 1e-5);
    // Every move is a straight segment: the distance column grows by the length between
    // consecutive positions (printed to the centimetre).
    let field = |row: &str, i: usize| -> f64 { row.split(',').nth(i).unwrap().parse().unwrap() };
    for pair in rows[1..].windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let moved = (field(b, 5) - field(a, 5)).hypot(field(b, 6) - field(a, 6));
        let driven = field(b, 1) - field(a, 1);
        assert!((moved - driven).abs() < 0.02, "x_m,y_m do not follow the distance: {a} → {b}");
    }
    let png = image::open(out.join("trajectory.png")).expect("trajectory.png is a PNG");
    assert!(png.width() >= 200 && png.height() >= 100);
    m
}

fn assert_complete(m: &serde_json::Value) {
    assert_eq!(m["done_reason"], "complete", "{m}");
    assert!(m["coverage"].as_f64().unwrap() >= 0.99, "{m}");
    assert!(m["distance_m"].as_f64().unwrap() > 10.0, "{m}");
    let (d, t) = (m["distance_m"].as_f64().unwrap(), m["time_s"].as_f64().unwrap());
    assert!((t - d / 2.0).abs() < 1e-6, "time is distance at 2 m/s: {m}");
}

macro_rules! complete_on_defaults {
    ($($name:ident: $world:expr, $planner:expr;)*) => {$(
        #[test]
        fn $name() {
            for seed in ["1", "2", "3"] {
                let m = explore_ok(&["--world", $world, "--planner", $planner, "--seed", seed]);
                assert_complete(&m);
                assert_eq!(m["world"], $world);
                assert_eq!(m["seed"].as_u64(), seed.parse().ok());
                assert_eq!(m["planner"], $planner);
            }
        }
    )*};
}

complete_on_defaults! {
    indoor_nearest_completes_seeds_1_to_3: "indoor", "nearest";
    indoor_greedy_completes_seeds_1_to_3: "indoor", "greedy";
    forest_nearest_completes_seeds_1_to_3: "forest", "nearest";
    forest_greedy_completes_seeds_1_to_3: "forest", "greedy";
    warehouse_nearest_completes_seeds_1_to_3: "warehouse", "nearest";
    warehouse_greedy_completes_seeds_1_to_3: "warehouse", "greedy";
}

/// The benchmark baselines, on the small worlds to keep the suite quick.
macro_rules! complete_on_small_worlds {
    ($($name:ident: $world:expr, $planner:expr;)*) => {$(
        #[test]
        fn $name() {
            for seed in ["1", "2", "3"] {
                let m = explore_ok(&[
                    "--world", $world, "--size", "small", "--planner", $planner, "--seed", seed,
                ]);
                assert_complete(&m);
                assert_eq!(m["planner"], $planner);
            }
        }
    )*};
}

complete_on_small_worlds! {
    small_indoor_tare_completes_seeds_1_to_3: "indoor", "tare";
    small_indoor_dsvp_completes_seeds_1_to_3: "indoor", "dsvp";
    small_forest_tare_completes_seeds_1_to_3: "forest", "tare";
    small_forest_dsvp_completes_seeds_1_to_3: "forest", "dsvp";
    small_warehouse_tare_completes_seeds_1_to_3: "warehouse", "tare";
    small_warehouse_dsvp_completes_seeds_1_to_3: "warehouse", "dsvp";
    small_indoor_rl_completes_seeds_1_to_3: "indoor", "rl";
    small_indoor_fare_completes_seeds_1_to_3: "indoor", "fare";
    small_forest_rl_completes_seeds_1_to_3: "forest", "rl";
    small_forest_fare_completes_seeds_1_to_3: "forest", "fare";
    small_warehouse_rl_completes_seeds_1_to_3: "warehouse", "rl";
    small_warehouse_fare_completes_seeds_1_to_3: "warehouse", "fare";
}

#[test]
fn fare_is_the_default_and_the_inline_reasoner_steers_it() {
    let m = explore_ok(&["--world", "indoor", "--size", "small"]);
    assert_complete(&m);
    assert_eq!(m["planner"], "fare");
    assert!(m["guided_steps"].as_u64().unwrap() > 0, "{m}");
}

#[test]
fn a_bad_model_file_is_named_and_nothing_runs() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.fpm"), b"not a model").unwrap();
    let run = robot_agent(
        &["explore", "--quiet", "--planner", "rl", "--model", "bad.fpm", "--out", "out"],
        dir.path(),
    );
    assert!(!run.ok());
    assert!(run.stderr().contains("bad.fpm"), "{}", run.stderr());
    assert!(!dir.path().join("out/metrics.json").exists());
}

#[test]
fn dsvp_explores_the_same_way_every_time() {
    let run = || {
        let m = explore_ok(&["--world", "forest", "--size", "small", "--planner", "dsvp"]);
        (m["distance_m"].as_f64().unwrap(), m["steps"].as_u64().unwrap())
    };
    assert_eq!(run(), run());
}

#[test]
fn the_bare_command_works_on_embedded_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let run = robot_agent(&["explore", "--world", "warehouse"], dir.path());
    assert!(run.ok(), "{}", run.stderr());
    let m = metrics(&dir.path().join("runs/explore"));
    assert_complete(&m);
    assert!(run.stdout().contains("complete"), "{}", run.stdout());
}

/// Writes a generated world as a map file with the simulator's own writers.
fn write_map(dir: &Path, kind: &str, file: &str) -> String {
    use fare_sim::generate::{WorldSize, generate};
    let world = generate(kind.parse().unwrap(), WorldSize::Small, 11).unwrap();
    let path = dir.join(file);
    if file.ends_with(".png") {
        fare_sim::mapfile::dungeon::save(&world, &path, &Default::default()).unwrap();
    } else {
        fare_sim::mapfile::ros::save(&world, &path).unwrap();
    }
    path.to_str().unwrap().to_string()
}

#[test]
fn dungeon_map_by_path_completes_with_each_planner() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "indoor", "img_office.png");
    for planner in ["nearest", "greedy", "tare", "dsvp"] {
        let m = explore_ok(&["--world", &map, "--planner", planner]);
        assert_complete(&m);
        assert_eq!(m["world"], "img_office");
    }
}

#[test]
fn ros_map_by_path_completes() {
    let dir = tempfile::tempdir().unwrap();
    let map = write_map(dir.path(), "warehouse", "depot.yaml");
    let m = explore_ok(&["--world", &map, "--planner", "nearest"]);
    assert_complete(&m);
}

#[test]
fn bad_input_fails_with_a_message_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let yaml = write_map(d, "forest", "bad.yaml");
    std::fs::write(
        &yaml,
        std::fs::read_to_string(&yaml).unwrap().replace("resolution: 0.4", "resolution: zero"),
    )
    .unwrap();
    std::fs::write(d.join("broken.png"), b"\x89PNG\r\n\x1a\ntruncated").unwrap();
    std::fs::write(d.join("bad.toml"), "[graph]\nnode_resolution_m = 99.0\n").unwrap();
    std::fs::write(d.join("typo.toml"), "[graph]\nnode_resolution = 1.0\n").unwrap();
    let (broken, bad_cfg, typo_cfg) =
        (d.join("broken.png"), d.join("bad.toml"), d.join("typo.toml"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--world", &yaml], "bad.yaml"),
        (vec!["--world", broken.to_str().unwrap()], "broken.png"),
        (vec!["--world", "jungle"], "neither a world kind"),
        (vec!["--world", "indoor", "--size", "huge"], "bad size"),
        (
            vec!["--world", "indoor", "--planner", "teleport"],
            "invalid value 'teleport' for '--planner",
        ),
        (
            vec!["--world", "indoor", "--config", bad_cfg.to_str().unwrap()],
            "graph.node_resolution_m must be",
        ),
        (
            vec!["--world", "indoor", "--config", typo_cfg.to_str().unwrap()],
            "unknown key graph.node_resolution",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["explore", "--quiet", "--out", "out"];
        args.extend(extra.iter().copied());
        let run = robot_agent(&args, d);
        assert!(!run.ok(), "{args:?} should fail");
        assert!(
            run.stderr().contains(want),
            "{args:?}: expected {want:?} in stderr:\n{}",
            run.stderr()
        );
        assert!(!run.stderr().contains("panicked"), "{}", run.stderr());
        assert!(!d.join("out/metrics.json").exists(), "a failed run must not leave results");
    }
}

/// CLI choices are value enums: `--help` lists them, so the planners and reasoners a build
/// offers are documented by the binary itself.
#[test]
fn the_help_lists_every_choice() {
    let dir = tempfile::tempdir().unwrap();
    let run = robot_agent(&["explore", "-h"], dir.path());
    assert!(run.ok(), "{}", run.stderr());
    let help = run.stdout();
    for want in [
        "[possible values: nearest, greedy, explore-lite, guided, tare, dsvp, rl, fare, fare-nopath, fare-nostrategy, oracle-lookahead, oracle]",
        "[possible values: inline, embedded, remote, none]",
    ] {
        assert!(help.contains(want), "{want:?} not in:\n{help}");
    }
    let run = robot_agent(&["run", "-h"], dir.path());
    assert!(run.stdout().contains("[possible values: remote, embedded, none]"), "{}", run.stdout());
    let run = robot_agent(&["explore", "--reasoner", "cloud", "--quiet"], dir.path());
    assert!(!run.ok());
    assert!(run.stderr().contains("invalid value 'cloud' for '--reasoner"), "{}", run.stderr());
}

#[test]
fn the_readme_demo_command_names_one_binary() {
    // `cargo run -p fare-robot-agent -- explore ...` must pick robot-agent although the
    // package also builds `sim`.
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../robot-agent/Cargo.toml"))
            .unwrap();
    assert!(manifest.contains("default-run = \"robot-agent\""));
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md")).unwrap();
    assert!(
        readme.contains("cargo run --release -p fare-robot-agent -- explore --world warehouse")
    );
    assert!(readme.contains("./scripts/test.sh"));
}

/// a newcomer's first run shows its progress and the summary, not a screen of INFO
/// logs (stderr is not a terminal here, so progress comes as plain lines); `-v` brings the
/// logs back.
#[test]
fn explore_shows_progress_and_its_summary_not_info_logs() {
    let dir = tempfile::tempdir().unwrap();
    let explore = |extra: &[&str]| {
        let out = std::process::Command::new(fare_e2e::binary("robot-agent"))
            .args(["explore", "--world", "forest", "--size", "small", "--planner", "guided"])
            .args(["--out", "out"])
            .args(extra)
            .current_dir(dir.path())
            .env_remove("FARE_LOG")
            .env_remove("RUST_LOG")
            .output()
            .expect("spawn robot-agent");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
        (text(&out.stdout), text(&out.stderr))
    };
    let (stdout, stderr) = explore(&[]);
    assert!(!stderr.contains("INFO"), "{stderr}");
    let progress: Vec<&str> = stderr.lines().filter(|l| l.starts_with("explored ")).collect();
    assert!(progress.len() >= 3, "{stderr}");
    assert_eq!(progress.len(), stderr.lines().count(), "nothing but progress: {stderr}");
    assert!(stdout.starts_with("forest seed 1 guided: complete at "), "{stdout}");
    let (_, verbose) = explore(&["-v"]);
    assert!(verbose.contains("INFO"), "{verbose}");
    let (_, quiet) = explore(&["--quiet"]);
    assert!(quiet.is_empty(), "{quiet}");
}

#[test]
fn where_distance_goes_reads_explore_runs() {
    let dir = tempfile::tempdir().unwrap();
    for seed in ["1", "2"] {
        let args = ["explore", "--quiet", "--world", "warehouse", "--size", "small", "--planner"];
        let out = format!("run{seed}");
        let run = robot_agent(
            &[&args[..], &["greedy", "--seed", seed, "--out", &out]].concat(),
            dir.path(),
        );
        assert!(run.ok(), "{}", run.stderr());
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../scripts/where-distance-goes.py");
    let run_dir = |r: &str| dir.path().join(r).to_str().unwrap().to_owned();
    let out = fare_e2e::python(&[script, &run_dir("run1"), &run_dir("run2")]);
    assert!(out.ok(), "{}{}", out.stdout(), out.stderr());
    let text = out.stdout();
    let row = text.lines().find(|l| l.starts_with("| warehouse | greedy | 2 |")).expect(&text);
    // Distance is the mean of the two runs; every share is a percentage.
    let d: Vec<f64> = ["run1", "run2"]
        .iter()
        .map(|r| metrics(&dir.path().join(r))["distance_m"].as_f64().unwrap())
        .collect();
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let mean: f64 = cells[4].parse().unwrap();
    assert!((mean - (d[0] + d[1]) / 2.0).abs() < 0.06, "{row} against {d:?}");
    for share in &cells[5..9] {
        let p: f64 = share.trim_end_matches(" %").parse().unwrap();
        assert!((0.0..=100.0).contains(&p), "{row}");
    }
    // A folder without the runs' files is refused with its name, not a traceback.
    let bad = fare_e2e::python(&[script, &run_dir("nowhere")]);
    assert!(!bad.ok());
    assert!(
        bad.stderr().contains("nowhere") && !bad.stderr().contains("Traceback"),
        "{}",
        bad.stderr()
    );
}
