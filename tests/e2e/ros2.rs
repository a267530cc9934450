//! The ROS 2 face across real processes on loopback, with no ROS installed:
//!
//! - a Python stand-in for an rmw_zenoh robot (eclipse-zenoh 1.10.2 + rosbags + rclpy, the
//!   script of fare-ros2's wire test in `agent` mode) publishes a real 0.05 m SLAM map
//!   *before* the agent starts, publishes TF mixed with a sample without attachment and one
//!   with an unknown encapsulation, and checks the goals of `robot-agent run --io ros2`
//!   (attachments, sequence numbers, payloads through rosbags and rclpy, graph tokens);
//! - the closed loop `sim --io ros2` + `robot-agent run --io ros2` through zenohd explores
//!   the same 0.05 m map to completion, recording to MCAP, which the Python `mcap` +
//!   `mcap-ros2-support` readers decode channel by channel;
//! - `explore --record` writes an MCAP the same readers decode.

use fare_e2e::{Proc, binary, client_config, free_port, metrics, python_path, start_zenohd};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

pub(crate) fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn small_house() -> PathBuf {
    repo().join("maps/real/small_house/map.yaml")
}

/// A `[ros2]` file that replans quickly (the stand-in's TF keeps one stamp).
fn ros2_config(dir: &Path, extra: &str) -> PathBuf {
    let path = dir.join("ros2.toml");
    std::fs::write(&path, format!("[ros2]\nreplan_period_s = 0.3\n{extra}")).unwrap();
    path
}

fn log(dir: &Path, name: &str) -> String {
    let f =
        |ext: &str| std::fs::read_to_string(dir.join(format!("{name}.{ext}"))).unwrap_or_default();
    format!("{}{}", f("out"), f("err"))
}

/// Starts `robot-agent run --io ros2 --reasoner none` with `extra` arguments, writing
/// metrics.json to `out`.
fn agent(d: &Path, cfg: &Path, ros2: &Path, out: &Path, extra: &[&str]) -> Proc {
    let mut args = vec!["run", "--io", "ros2", "--reasoner", "none"];
    args.extend(["--ros2-config", ros2.to_str().unwrap(), "--zenoh-config", cfg.to_str().unwrap()]);
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend_from_slice(extra);
    Proc::start("agent", &binary("robot-agent"), &args, d)
}

fn mcap_check(file: &Path, png: Option<&Path>) -> Value {
    let mut cmd = Command::new(python_path());
    cmd.arg(repo().join("tests/python/mcap_run.py")).arg(file);
    if let Some(p) = png {
        cmd.arg("--png").arg(p);
    }
    let out = cmd.output().expect("spawn python");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "mcap_run.py: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(stdout.trim()).unwrap()
}

#[test]
fn agent_joins_a_ros2_robot_late_takes_its_latched_map_and_sends_checked_goals() {
    const GOALS: usize = 4;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let port = free_port();
    let mut standin = Command::new(python_path())
        .arg(repo().join("protocol/ros2/tests/python/rmw_standin.py"))
        .args([port.to_string(), small_house().display().to_string(), d.display().to_string()])
        .args([GOALS.to_string(), "90".into(), "agent".into()])
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn the stand-in");
    let stdout = standin.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    let ready = lines.next().expect("a READY line").unwrap();
    assert!(ready.starts_with("READY "), "{ready}");
    // The map is out before the agent exists; it must come from the publisher's cache.
    std::thread::sleep(Duration::from_millis(300));
    let cfg = client_config(d, port);
    let ros2 = ros2_config(d, "");
    let out = d.join("agent");
    let mut agent = agent(d, &cfg, &ros2, &out, &["--timeout-s", "60"]);
    let done = lines.find_map(|l| l.ok().filter(|l| l.starts_with("DONE "))).expect("DONE line");
    let status = standin.wait().unwrap();
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("standin_report.json")).unwrap())
            .unwrap();
    assert!(status.success(), "stand-in failed: {done}\n{report:#}\n{}", log(d, "agent"));
    assert!(report["goals"].as_u64().unwrap() >= GOALS as u64);
    // SIGTERM (as Ctrl-C) ends the run cleanly, well before --timeout-s, with metrics.json.
    assert!(agent.terminate(), "agent did not exit cleanly on SIGTERM:\n{}", log(d, "agent"));
    let m = metrics(&out);
    assert_eq!(m["done_reason"], "interrupted", "{m:#}");
    assert_eq!(m["io"]["io"], "ros2", "{m:#}");
    let r = &m["io"]["ros2"];
    assert!(r["maps_accepted"].as_u64().unwrap() >= 1, "{r:#}");
    assert!(r["goals_sent"].as_u64().unwrap() >= GOALS as u64, "{r:#}");
    let tf = &r["samples"]["tf"];
    assert!(tf["no_attachment"].as_u64().unwrap() >= 1, "sample without attachment: {r:#}");
    assert!(tf["bad_payload"].as_u64().unwrap() >= 1, "unknown encapsulation: {r:#}");
    assert!(tf["accepted"].as_u64().unwrap() >= 1, "{r:#}");
    assert!(m["robot_bad_messages"].as_u64().unwrap() >= 2, "{m:#}");
}

/// The closed loop `sim --io ros2` + `run --io ros2 --reasoner none` through a zenohd on
/// `world`, with `sim_args` and `agent_args`, logs and outputs in `d`: the sim must finish
/// within `limit` and both must exit successfully. Returns (sim metrics, agent metrics).
pub(crate) fn closed_loop(
    d: &Path,
    world: &Path,
    sim_args: &[&str],
    agent_args: &[&str],
    limit: Duration,
) -> (Value, Value) {
    let port = free_port();
    let _router = start_zenohd(port, d, "zenohd");
    let cfg = client_config(d, port);
    let ros2 = ros2_config(d, "");
    let (sim_out, agent_out) = (d.join("sim"), d.join("agent"));
    let mut args = vec!["--io", "ros2", "--ros2-config", ros2.to_str().unwrap()];
    args.extend(["--world", world.to_str().unwrap(), "--zenoh-config", cfg.to_str().unwrap()]);
    args.extend(["--timeout-s", "60", "--out", sim_out.to_str().unwrap()]);
    args.extend_from_slice(sim_args);
    let mut sim = Proc::start("sim", &binary("sim"), &args, d);
    let mut a = vec!["--timeout-s", "20"];
    a.extend_from_slice(agent_args);
    let mut agent = agent(d, &cfg, &ros2, &agent_out, &a);
    let st = sim.wait_for(limit).unwrap_or_else(|| panic!("sim finishes within {limit:?}"));
    let sm = metrics(&sim_out);
    let world = world.display();
    assert!(st.success(), "{world}: sim {sm:#}\n{}\n{}", log(d, "sim"), log(d, "agent"));
    let st = agent.wait_for(Duration::from_secs(60)).expect("agent ends after the sim");
    assert!(st.success(), "{}", log(d, "agent"));
    (sm, metrics(&agent_out))
}

#[test]
fn closed_loop_sim_and_agent_over_ros2_explore_a_real_map_and_record_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mcap = d.join("run.mcap");
    let record = ["--record", mcap.to_str().unwrap()];
    let (sm, am) = closed_loop(d, &small_house(), &[], &record, Duration::from_secs(240));
    assert_eq!(sm["done_reason"], "complete", "{sm:#}");
    let r = &am["io"]["ros2"];
    assert_eq!(r["grids_rejected"], serde_json::json!({}), "{am:#}");
    assert!(r["goals_sent"].as_u64().unwrap() >= sm["steps"].as_u64().unwrap(), "{am:#}\n{sm:#}");
    let read = mcap_check(&mcap, std::env::var_os("FARE_MCAP_PNG").map(PathBuf::from).as_deref());
    let decisions = am["decisions"].as_u64().unwrap();
    assert_eq!(read["messages"]["/goal_pose"].as_u64().unwrap(), decisions, "{read}");
    eprintln!("closed loop: sim {sm}\nagent {am}\nmcap {read}");
}

#[test]
fn explore_records_an_mcap_that_the_python_readers_decode() {
    let dir = tempfile::tempdir().unwrap();
    let (out, mcap) = (dir.path().join("out"), dir.path().join("explore.mcap"));
    let run = fare_e2e::robot_agent(
        &[
            "explore",
            "--quiet",
            "--world",
            "indoor",
            "--size",
            "small",
            "--reasoner",
            "inline",
            "--planner",
            "guided",
            "--record",
            mcap.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(run.ok(), "{}", run.stderr());
    let m = metrics(&out);
    let read = mcap_check(&mcap, None);
    let steps = m["steps"].as_u64().unwrap();
    assert!(read["messages"]["/map"].as_u64().unwrap() >= steps, "{read} vs {m}");
    assert!(read["messages"]["/fare/guidance_events"].as_u64().unwrap() >= 1, "{read}");
}

#[test]
fn a_bad_ros2_config_is_refused_before_anything_is_declared() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[ros2]\ndomain_id = 999\n").unwrap();
    let args = ["run", "--io", "ros2", "--ros2-config", bad.to_str().unwrap(), "--timeout-s", "1"];
    let run = fare_e2e::robot_agent(&args, dir.path());
    assert!(!run.ok());
    assert!(run.stderr().contains("ros2.domain_id"), "{}", run.stderr());
    assert!(!run.stderr().contains("no map update"), "refused before waiting: {}", run.stderr());
}
