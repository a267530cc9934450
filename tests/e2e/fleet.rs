//! Many robots, one reasoner, across real processes on loopback: eight `robot-agent explore
//! --reasoner remote` (different ids, worlds and seeds) share one `reasoner-service` through
//! one zenohd. The router is restarted mid-run: the reasoner keeps every robot's episode
//! memory through it (the same visited nodes after as before). Then the reasoner is killed
//! and restarted; every robot falls back each time, resumes guided exploration, and
//! completes. Publishing to one robot fails throughout (an injected fault): the other seven
//! are served as if it did not, and it completes on its own guidance. The reasoner that
//! served them to the end forgets every robot once it has left.

use fare_e2e::{
    Proc, client_config, free_port, guidance_events, metrics, reasoner_summary, remote_explorer,
    start_reasoner_with, start_zenohd,
};
use std::path::Path;
use std::time::{Duration, Instant};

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

/// Every path the reasoners publish to this robot fails.
const FAULTY: &str = "wa3";

fn robot(dir: &Path, cfg: &Path, (id, world, seed, hz): (&str, &str, &str, &str)) -> Proc {
    remote_explorer(dir, cfg, id, world, hz, &["--size", "small", "--seed", seed])
}

/// A reasoner through `cfg`, robots kept 15 s after their token goes, publishing to
/// [`FAULTY`] failing.
fn reasoner(dir: &Path, cfg: &Path, name: &str) -> Proc {
    let service = dir.join("reasoner.toml");
    std::fs::write(&service, "robot_idle_s = 15.0\n").unwrap();
    let args = [
        "--zenoh-config",
        cfg.to_str().unwrap(),
        "--config",
        service.to_str().unwrap(),
        "--inject-publish-fault",
        FAULTY,
    ];
    start_reasoner_with(dir, name, &args, &[])
}

/// `name.err` without terminal colours, one log record per line.
fn log(dir: &Path, name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(format!("{name}.err"))).unwrap_or_default();
    let mut plain = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\x1b' {
            // CSI: ESC [ parameters final-letter
            for c in chars.by_ref() {
                if c.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            plain.push(c);
        }
    }
    plain.lines().map(String::from).collect()
}

/// Whether the log record `line` is about robot `id`.
fn about(line: &str, id: &str) -> bool {
    line.split_whitespace().any(|w| w == format!("robot={id}"))
}

/// The `visited={…}` field of a log record.
fn visited(line: &str) -> &str {
    let start = line.find("visited={").unwrap_or_else(|| panic!("no visited in {line}"));
    let end = line[start..].find('}').unwrap() + start + 1;
    &line[start + "visited=".len()..end]
}

#[test]
fn eight_robots_share_one_reasoner_through_router_and_reasoner_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let port = free_port();
    let mut router = start_zenohd(port, d, "zenohd");
    let cfg = client_config(d, port);
    let mut first = reasoner(d, &cfg, "reasoner");
    let mut bots: Vec<Proc> = FLEET.iter().map(|&r| robot(d, &cfg, r)).collect();
    let served = FLEET.iter().map(|r| r.0).filter(|&id| id != FAULTY).collect::<Vec<_>>();
    std::thread::sleep(Duration::from_secs(5));
    router.kill();
    std::thread::sleep(Duration::from_secs(2));
    let _router = start_zenohd(port, d, "zenohd2");
    // Every served robot reconnects and is heard from again, with its state.
    let t0 = Instant::now();
    let back = |id: &str| {
        log(d, "reasoner").iter().any(|l| about(l, id) && l.contains("robot back within its grace"))
    };
    while !served.iter().all(|id| back(id)) {
        assert!(t0.elapsed() < Duration::from_secs(20), "not all back:\n{:#?}", log(d, "reasoner"));
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(7).saturating_sub(t0.elapsed()));
    first.kill();
    std::thread::sleep(Duration::from_secs(2));
    let mut second = reasoner(d, &cfg, "reasoner2");
    for p in &mut bots {
        let status = p
            .wait_for(Duration::from_secs(180))
            .unwrap_or_else(|| panic!("{} did not finish in 180 s", p.name));
        let err = std::fs::read_to_string(d.join(format!("{}.err", p.name))).unwrap_or_default();
        assert!(status.success(), "{} failed:\n{err}", p.name);
    }
    // Through the router restart the first reasoner kept each robot's memory: the visited
    // nodes when its token went are those it had when it was heard from again, and it was
    // never served afresh.
    let first_log = log(d, "reasoner");
    for id in &served {
        let lines: Vec<&String> = first_log.iter().filter(|l| about(l, id)).collect();
        let went =
            lines.iter().position(|l| l.contains("liveliness token went")).unwrap_or_else(|| {
                panic!("{id}: its token never went at the router restart:\n{lines:#?}")
            });
        let back = lines[went..]
            .iter()
            .position(|l| l.contains("robot back within its grace period"))
            .map(|i| i + went)
            .unwrap_or_else(|| panic!("{id} never came back:\n{lines:#?}"));
        let before = visited(lines[went]);
        assert_ne!(before, "{}", "{id}: nothing visited before the router restart");
        assert_eq!(before, visited(lines[back]), "{id}: memory changed:\n{lines:#?}");
        let afresh = lines[went..].iter().find(|l| l.contains("serving a new robot"));
        assert!(afresh.is_none(), "{id} was served afresh: {afresh:?}");
    }
    // The robots' sessions are closed: their tokens go, and past the grace period the
    // reasoner forgets them.
    let t0 = Instant::now();
    let gone = |id: &str| {
        log(d, "reasoner2")
            .iter()
            .any(|l| about(l, id) && l.contains("robot state dropped: its liveliness token went"))
    };
    while !served.iter().all(|id| gone(id)) {
        assert!(
            t0.elapsed() < Duration::from_secs(40),
            "robots not forgotten:\n{:#?}",
            log(d, "reasoner2")
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(second.terminate(), "reasoner did not stop cleanly");
    assert!(reasoner_summary(d, "reasoner2", "robots") >= FLEET.len() as u64);
    assert_eq!(
        reasoner_summary(d, "reasoner2", "robots"),
        reasoner_summary(d, "reasoner2", "dropped")
    );
    // Every graph of the faulty robot failed to be answered, counted and logged; only its
    // state was ever dropped for it.
    for name in ["reasoner", "reasoner2"] {
        let errors: Vec<String> =
            log(d, name).into_iter().filter(|l| l.contains("serving one robot failed")).collect();
        assert!(!errors.is_empty(), "{name}: no robot error");
        assert!(
            errors.iter().all(|l| about(l, FAULTY) && l.contains("injected fault")),
            "{errors:#?}"
        );
    }
    assert!(reasoner_summary(d, "reasoner2", "robot errors") >= 1);
    for (id, ..) in FLEET {
        let m = metrics(&d.join(id));
        assert_eq!(m["done_reason"], "complete", "{id}: {m}");
        assert_eq!(m["paths_rejected"], 0, "{id}: {m}");
        if id == FAULTY {
            assert_eq!(m["paths_received"], 0, "{id}: {m}");
            continue;
        }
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
