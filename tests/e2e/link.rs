//! The robot ↔ reasoner link across real processes on loopback: zenohd, reasoner-service and
//! robot-agent. Exploration completes whatever happens to the reasoner, the router or the
//! traffic, and guidance resumes when the reasoner comes back.

use fare_e2e::{
    Proc, binary, client_config, free_port, guidance_events, metrics, remote_explorer,
    start_reasoner, start_zenohd,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn robot(dir: &Path, cfg: &Path, id: &str, world: &str, hz: &str) -> Proc {
    remote_explorer(dir, cfg, id, world, hz, &[])
}

fn finish(mut p: Proc, dir: &Path, limit_s: u64) -> Value {
    let status = p
        .wait_for(Duration::from_secs(limit_s))
        .unwrap_or_else(|| panic!("{} did not finish in {limit_s} s", p.name));
    let err = std::fs::read_to_string(dir.join(format!("{}.err", p.name))).unwrap_or_default();
    assert!(status.success(), "{} failed:\n{err}", p.name);
    metrics(&dir.join(&p.name))
}

/// A temp dir with a loopback zenohd, a client config for it and a serving reasoner.
struct Net {
    dir: tempfile::TempDir,
    port: u16,
    cfg: std::path::PathBuf,
    router: Proc,
    reasoner: Proc,
}

impl Net {
    fn up() -> Net {
        let dir = tempfile::tempdir().unwrap();
        let port = free_port();
        let router = start_zenohd(port, dir.path(), "zenohd");
        let cfg = client_config(dir.path(), port);
        let reasoner = start_reasoner(dir.path(), &cfg, "reasoner");
        Net { port, cfg, router, reasoner, dir }
    }
}

fn log(dir: &Path, name: &str) -> String {
    let f =
        |ext: &str| std::fs::read_to_string(dir.join(format!("{name}.{ext}"))).unwrap_or_default();
    format!("{}{}", f("out"), f("err"))
}

fn assert_complete(m: &Value) {
    assert_eq!(m["done_reason"], "complete", "{m}");
    assert!(m["coverage"].as_f64().unwrap() >= 0.99);
}

/// Every loss of the reasoner is followed by fallback in the same decision (unless the robot
/// was already on fallback).
fn assert_fallback_within_one_decision(m: &Value) {
    let ev = m["guidance_events"].as_array().unwrap();
    let mut guided = false;
    for (i, e) in ev.iter().enumerate() {
        match e["event"].as_str().unwrap() {
            "switch_to_guided" => guided = true,
            "switch_to_fallback" => guided = false,
            "reasoner_lost" if guided => {
                let d = e["decision"].as_u64().unwrap();
                let next = ev[i + 1..]
                    .iter()
                    .find(|x| x["event"] == "switch_to_fallback")
                    .expect("a switch to fallback after the loss");
                let k = next["decision"].as_u64().unwrap();
                assert!(k <= d + 1, "reasoner lost at decision {d}, fallback only at {k}");
            }
            _ => {}
        }
    }
}

#[test]
fn reasoner_killed_and_restarted_mid_run() {
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let bot = robot(d, &cfg, "r1", "warehouse", "30");
    std::thread::sleep(Duration::from_secs(4));
    net.reasoner.kill();
    std::thread::sleep(Duration::from_secs(3));
    let mut r2 = start_reasoner(d, &cfg, "reasoner2");
    let m = finish(bot, d, 240);
    assert!(
        r2.terminate(),
        "reasoner did not shut down cleanly on SIGTERM:\n{}",
        log(d, "reasoner2")
    );
    assert_complete(&m);
    let (alive, lost) =
        (guidance_events(&m, "reasoner_alive"), guidance_events(&m, "reasoner_lost"));
    assert!(
        alive.len() >= 2 && !lost.is_empty(),
        "expected alive, lost, alive again: {}",
        m["guidance_events"]
    );
    assert!(lost[0] > alive[0] && alive[1] > lost[0]);
    // Guidance resumed: a path received after the restart switched the robot back to guided.
    let guided_again = guidance_events(&m, "switch_to_guided").into_iter().any(|k| k >= alive[1]);
    assert!(guided_again, "no guided decision after the restart: {}", m["guidance_events"]);
    assert!(m["guided_steps"].as_u64().unwrap() > 0 && m["fallback_steps"].as_u64().unwrap() > 0);
    assert_fallback_within_one_decision(&m);
}

#[test]
fn router_restarted_mid_run() {
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let bot = robot(d, &cfg, "r1", "warehouse", "30");
    std::thread::sleep(Duration::from_secs(4));
    net.router.kill();
    std::thread::sleep(Duration::from_secs(2));
    net.router = start_zenohd(net.port, d, "zenohd2");
    let m = finish(bot, d, 240);
    assert!(net.reasoner.terminate());
    assert_complete(&m);
    let (alive, lost) =
        (guidance_events(&m, "reasoner_alive"), guidance_events(&m, "reasoner_lost"));
    assert!(!lost.is_empty() && alive.len() >= 2, "{}", m["guidance_events"]);
    assert!(
        guidance_events(&m, "switch_to_guided").into_iter().any(|k| k >= alive[1]),
        "{}",
        m["guidance_events"]
    );
    assert_fallback_within_one_decision(&m);
}

#[test]
fn garbage_and_oversized_payloads_are_ignored() {
    use zenoh::Wait;
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let bot = robot(d, &cfg, "r1", "warehouse", "200");
    let session = zenoh::open(zenoh::Config::from_file(&cfg).unwrap()).wait().unwrap();
    let keys = ["graph", "path", "env", "status", "map", "pose", "waypoint"];
    let big = vec![0xA5u8; 9 << 20];
    for round in 0..40u8 {
        for k in keys {
            let key = format!("fare/r1/{k}");
            session.put(&key, vec![round; 1 + round as usize]).wait().unwrap();
            session
                .put(&key, b"\x01\x00\xff\xff\xff\xff\xff\xff\xff\xff garbage".to_vec())
                .wait()
                .unwrap();
            if round % 10 == 0 {
                session.put(&key, big.clone()).wait().unwrap();
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let m = finish(bot, d, 240);
    assert!(net.reasoner.terminate());
    assert_complete(&m);
    assert!(m["link_bad_messages"].as_u64().unwrap() > 0, "{m}");
    assert!(m["paths_received"].as_u64().unwrap() > 0);
    let out = std::fs::read_to_string(d.join("reasoner.out")).unwrap();
    let rejected: u64 = out
        .split(", ")
        .find(|s| s.ends_with("rejected"))
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(rejected > 0, "reasoner reported: {out}");
    session.close().wait().unwrap();
}

#[test]
fn one_reasoner_serves_two_robots() {
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let a = robot(d, &cfg, "alpha", "warehouse", "300");
    let b = robot(d, &cfg, "beta", "indoor", "300");
    let (ma, mb) = (finish(a, d, 240), finish(b, d, 240));
    assert!(net.reasoner.terminate());
    for m in [&ma, &mb] {
        assert_complete(m);
        assert!(m["paths_received"].as_u64().unwrap() > 0, "{m}");
        assert_eq!(m["paths_rejected"], 0, "{m}");
    }
    assert!(std::fs::read_to_string(d.join("reasoner.out")).unwrap().contains("2 robots"));
}

#[test]
fn agent_runs_a_zenoh_robot_played_by_sim() {
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let (mut body, mut mind, body_out, mind_out) =
        body_and_mind(d, &cfg, "hw", &["--world", "indoor", "--size", "small"], &[], "3");
    let s = body.wait_for(Duration::from_secs(200)).expect("sim finished");
    assert!(s.success(), "sim did not complete:\n{}", log(d, "sim"));
    assert!(
        mind.wait_for(Duration::from_secs(30)).is_some_and(|s| s.success()),
        "{}",
        log(d, "agent")
    );
    assert!(net.reasoner.terminate());
    let (b, m) = (metrics(&body_out), metrics(&mind_out));
    assert_eq!(b["done_reason"], "complete", "{b}");
    assert!(b["coverage"].as_f64().unwrap() >= 0.99);
    assert_eq!(b["blocked_moves"], 0, "the agent sent a waypoint through a wall: {b}");
    assert!(m["paths_received"].as_u64().unwrap() > 0, "{m}");
    assert_eq!(m["robot_bad_messages"], 0);
}

/// a SLAM map at its own resolution (small_house, 0.05 m) comes in through
/// `robot-agent run` from the `sim` binary, which serves it unpooled; the agent plans on it
/// pooled to 0.4 m cells and explores it without a blocked move.
#[test]
fn run_pools_a_0_05_m_map_served_by_sim() {
    let mut net = Net::up();
    let (d, cfg) = (net.dir.path(), net.cfg.clone());
    let fine = d.join("fine.toml");
    std::fs::write(&fine, "[graph]\nmap_cell_m = 0.05\n").unwrap();
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../maps/real/small_house/map.yaml");
    let world = ["--world", map.to_str().unwrap(), "--config", fine.to_str().unwrap()];
    let (mut body, mut mind, body_out, mind_out) =
        body_and_mind(d, &cfg, "fine", &world, &["--reasoner", "none"], "10");
    body.wait_for(Duration::from_secs(240)).expect("sim finished");
    let st = mind.wait_for(Duration::from_secs(60)).expect("agent finished");
    assert!(st.success(), "{}", log(d, "agent"));
    assert!(net.reasoner.terminate());
    let (b, m) = (metrics(&body_out), metrics(&mind_out));
    assert!((m["map_resolution_m"].as_f64().unwrap() - 0.05).abs() < 1e-9, "{m}");
    assert!((m["planning_cell_m"].as_f64().unwrap() - 0.4).abs() < 1e-9, "{m}");
    assert_eq!(b["blocked_moves"], 0, "the agent sent a waypoint through a wall: {b}");
    assert!(m["decisions"].as_u64().unwrap() > 10, "{m}");
    assert!(b["coverage"].as_f64().unwrap() >= 0.9, "{b}\n{m}");
}

/// Starts the `sim` binary as the Zenoh robot `id` (its world from `sim_args`) and
/// `robot-agent run` as its mind (`agent_args` added, stopping `timeout_s` after the robot goes
/// quiet); returns both processes and their output folders.
fn body_and_mind(
    d: &Path,
    cfg: &Path,
    id: &str,
    sim_args: &[&str],
    agent_args: &[&str],
    timeout_s: &str,
) -> (Proc, Proc, PathBuf, PathBuf) {
    let c = cfg.to_str().unwrap();
    let (body_out, mind_out) = (d.join("body"), d.join("mind"));
    let body_tail = ["--robot-id", id, "--zenoh-config", c, "--out", body_out.to_str().unwrap()];
    let body = Proc::start("sim", &binary("sim"), &[sim_args, &body_tail].concat(), d);
    let mind_tail =
        ["--zenoh-config", c, "--timeout-s", timeout_s, "--out", mind_out.to_str().unwrap()];
    let mind = Proc::start(
        "agent",
        &binary("robot-agent"),
        &[&["run", "--robot-id", id][..], agent_args, &mind_tail].concat(),
        d,
    );
    (body, mind, body_out, mind_out)
}
