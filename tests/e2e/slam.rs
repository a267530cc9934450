//! A real robot's SLAM, played by `sim --io ros2` against `robot-agent run --io ros2`
//! through zenohd: grids that grow and move their origin as slam_toolbox's do (the default
//! `--map-view slam`), grids re-rendered by a loop closure, and a goal the robot cannot reach.

use super::ros2::repo;
use serde_json::Value;
use std::time::Duration;

/// Every map of `maps/real/`.
const REAL_MAPS: [&str; 6] =
    ["small_house", "ipa_office", "ucsd_6f", "nav2_warehouse", "stata_basement", "ipa_plant"];

/// One closed loop on `maps/real/<map>` with `sim_args` and `agent_args`
/// ([`super::ros2::closed_loop`]): (sim metrics, agent metrics).
fn closed_loop(map: &str, sim_args: &[&str], agent_args: &[&str]) -> (Value, Value) {
    let dir = tempfile::tempdir().unwrap();
    let world = repo().join("maps/real").join(map).join("map.yaml");
    super::ros2::closed_loop(dir.path(), &world, sim_args, agent_args, Duration::from_secs(900))
}

fn n(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

#[test]
fn slam_like_grids_complete_every_real_map_within_1_1_times_the_decisions_of_whole_grids() {
    for map in REAL_MAPS {
        let (slam_sim, slam) = closed_loop(map, &[], &[]);
        let (whole_sim, whole) = closed_loop(map, &["--map-view", "whole"], &[]);
        eprintln!("{map}: slam {slam_sim} {slam}\nwhole {whole_sim} {whole}");
        for (sm, am) in [(&slam_sim, &slam), (&whole_sim, &whole)] {
            assert_eq!(sm["done_reason"], "complete", "{map}: {sm:#}");
            assert!(sm["coverage"].as_f64().unwrap() >= 0.99, "{map}: {sm:#}");
            assert_eq!(n(&sm["goals_not_free"]), 0, "{map}: {sm:#}");
            assert_eq!(am["io"]["ros2"]["grids_rejected"], serde_json::json!({}), "{am:#}");
        }
        assert_eq!(slam_sim["map_view"], "slam");
        // The SLAM-like grid grew: its size and origin changed, and nothing was refused.
        assert_eq!(n(&slam["map"]["refused_resolution"]), 0, "{slam:#}");
        let (ds, dw) = (n(&slam["decisions"]), n(&whole["decisions"]));
        assert!(
            ds as f64 <= 1.1 * dw as f64,
            "{map}: {ds} decisions against {dw} with whole grids"
        );
    }
}

#[test]
fn a_loop_closure_run_sends_no_goal_into_a_cell_the_latest_grid_does_not_show_free() {
    let (sm, am) = closed_loop("small_house", &["--loop-closure-every", "3"], &[]);
    assert_eq!(sm["done_reason"], "complete", "{sm:#}");
    assert!(n(&sm["loop_closures"]) >= 10, "{sm:#}");
    // The sim checks every goal against the grid it last published.
    // (The truth may still refuse a move planned on a re-rendered grid: `blocked_moves`.)
    assert_eq!(n(&sm["goals_not_free"]), 0, "{sm:#}\n{am:#}");
    assert!(n(&am["map"]["updates"]) >= n(&sm["steps"]), "{am:#}");
}

#[test]
fn a_blocked_goal_is_given_up_after_the_progress_timeout_and_the_run_still_completes() {
    // The first goals out of small_house's start (6.1, -2.3) lie within 1 m of (5.7, -2.3):
    // refused (5 s of the robot's clock each) for the first 40 s.
    let sim = ["--blocked-goal", "5.7,-2.3,1.0", "--blocked-for-s", "40", "--refused-goal-s", "5"];
    let agent = ["--progress-timeout-s", "10", "--give-up-s", "30"];
    let (sm, am) = closed_loop("small_house", &sim, &agent);
    assert_eq!(sm["done_reason"], "complete", "{sm:#}\n{am:#}");
    assert!(n(&sm["goals_refused"]) >= 2, "{sm:#}");
    assert!(n(&am["goals"]["given_up"]) >= 1, "{am:#}");
}
