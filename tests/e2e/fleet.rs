//! Many robots, one reasoner, across real processes on loopback: eight `robot-agent explore
//! --reasoner remote` (different ids, worlds and seeds) share one `reasoner-service` through
//! one zenohd. The router is restarted mid-run, then the reasoner killed and restarted; every
//! robot falls back each time, resumes guided exploration, and completes; the reasoner that
//! served them to the end forgets every robot once it has left.

use fare_e2e::{
    Proc, client_config, free_port, guidance_events, metrics, remote_explorer, start_reasoner,
    start_zenohd,
};
use std::path::Path;
use std::time::Duration;

/// (robot id, world, seed, decisions per second): small worlds, paced so that every run
/// lasts ~30 s and the restarts below happen while all eight explore.
const FLEET: [(&str, &str, &str, &str); 8] = [
    ("in1", "indoor", "1", "5"),
    ("in2", "indoor", "2", "5"),
    ("in3", "indoor", "3", "5"),
    ("fo1", "forest", "1", "2"),
    ("fo2", "forest", "2", "2"),
    ("wa1", "warehouse", "1", "3"),
    ("wa2", "warehouse", "2", "3"),
    ("wa3", "warehouse", "3", "3"),
];

fn robot(dir: &Path, cfg: &Path, (id, world, seed, hz): (&str, &str, &str, &str)) -> Proc {
    remote_explorer(dir, cfg, id, world, hz, &["--size", "small", "--seed", seed])
}

/// Reads `name.out`'s stop summary: "N graphs, N paths, N rejected, N robots, N dropped, …".
fn summary(dir: &Path, name: &str, field: &str) -> u64 {
    let out = std::fs::read_to_string(dir.join(format!("{name}.out"))).unwrap_or_default();
    out.lines()
        .find_map(|l| l.strip_prefix("reasoner-service: "))
        .and_then(|l| l.split(", ").find(|s| s.ends_with(field)))
        .and_then(|s| s.split(' ').next()?.parse().ok())
        .unwrap_or_else(|| panic!("no {field:?} in {name}.out:\n{out}"))
}

#[test]
fn eight_robots_share_one_reasoner_through_router_and_reasoner_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let port = free_port();
    let mut router = start_zenohd(port, d, "zenohd");
    let cfg = client_config(d, port);
    let mut first = start_reasoner(d, &cfg, "reasoner");
    let mut bots: Vec<Proc> = FLEET.iter().map(|&r| robot(d, &cfg, r)).collect();
    std::thread::sleep(Duration::from_secs(5));
    router.kill();
    std::thread::sleep(Duration::from_secs(2));
    let _router = start_zenohd(port, d, "zenohd2");
    std::thread::sleep(Duration::from_secs(7));
    first.kill();
    std::thread::sleep(Duration::from_secs(2));
    let mut second = start_reasoner(d, &cfg, "reasoner2");
    for p in &mut bots {
        let status = p
            .wait_for(Duration::from_secs(180))
            .unwrap_or_else(|| panic!("{} did not finish in 180 s", p.name));
        let err = std::fs::read_to_string(d.join(format!("{}.err", p.name))).unwrap_or_default();
        assert!(status.success(), "{} failed:\n{err}", p.name);
    }
    // The robots' sessions are closed: their tokens go and the reasoner forgets them.
    let t0 = std::time::Instant::now();
    let log = || std::fs::read_to_string(d.join("reasoner2.err")).unwrap_or_default();
    while log().matches("robot state dropped").count() < FLEET.len() {
        assert!(t0.elapsed() < Duration::from_secs(10), "robots not forgotten:\n{}", log());
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(second.terminate(), "reasoner did not stop cleanly");
    assert!(summary(d, "reasoner2", "robots") >= FLEET.len() as u64);
    assert_eq!(summary(d, "reasoner2", "robots"), summary(d, "reasoner2", "dropped"));
    for (id, ..) in FLEET {
        let m = metrics(&d.join(id));
        assert_eq!(m["done_reason"], "complete", "{id}: {m}");
        assert_eq!(m["paths_rejected"], 0, "{id}: {m}");
        // Lost at the router restart and at the reasoner's kill, each followed by fallback;
        // guided again after the reasoner came back.
        let lost = guidance_events(&m, "reasoner_lost");
        let ev = &m["guidance_events"];
        assert!(lost.len() >= 2, "{id}: {ev}");
        let last = *lost.last().unwrap();
        // On its own guidance after the last loss: it switched to fallback then, or had already
        // (e.g. its target was explored the decision before).
        let events = ev.as_array().unwrap();
        let at = events.iter().rposition(|e| e["event"] == "reasoner_lost").unwrap();
        let switch = |e: &&serde_json::Value| {
            e["event"].as_str().is_some_and(|k| k.starts_with("switch_to_"))
        };
        let after = events[at..].iter().find(switch).map(|e| &e["event"]);
        let before = events[..at].iter().rev().find(switch).map(|e| &e["event"]);
        let fallback = serde_json::json!("switch_to_fallback");
        assert!(after == Some(&fallback) || before == Some(&fallback), "{id}: {ev}");
        assert!(guidance_events(&m, "switch_to_guided").iter().any(|&k| k > last), "{id}: {ev}");
    }
}
