//! The secure deployment: a real zenohd with mutual TLS, user/password
//! authentication and access control, its certificates and configs written by
//! `scripts/make-certs.sh` into a temp dir. Who cannot connect at all, what one identity's
//! credentials cannot reach, and an exploration that completes through the secured router.

use fare_e2e::{Proc, binary, free_port, metrics, start_zenohd_config};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::handlers::FifoChannelHandler;
use zenoh::sample::{Sample, SampleKind};

/// Runs `scripts/make-certs.sh DIR ROBOTS…` with the router on `port`.
fn make_certs(dir: &Path, port: u16, robots: &[&str]) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scripts/make-certs.sh");
    let out = Command::new("bash")
        .arg(script)
        .arg(dir)
        .args(robots)
        .env("FARE_TLS_PORT", port.to_string())
        .output()
        .expect("run scripts/make-certs.sh");
    assert!(
        out.status.success(),
        "make-certs.sh failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A temp dir with a test PKI (`pki/`) and the secure zenohd running on it.
struct Secure {
    dir: tempfile::TempDir,
    port: u16,
    _router: Proc,
}

impl Secure {
    fn up(robots: &[&str]) -> Secure {
        let dir = tempfile::tempdir().unwrap();
        let port = free_port();
        let pki = dir.path().join("pki");
        make_certs(&pki, port, robots);
        let router = start_zenohd_config(&pki.join("router.json5"), port, dir.path(), "zenohd");
        Secure { dir, port, _router: router }
    }

    fn pki(&self) -> PathBuf {
        self.dir.path().join("pki")
    }

    /// The config make-certs.sh wrote for identity `name` (`robot-<id>`, `reasoner`, …).
    fn config(&self, name: &str) -> zenoh::Config {
        zenoh::Config::from_file(self.pki().join(format!("{name}.json5"))).unwrap()
    }

    fn open(&self, name: &str) -> zenoh::Session {
        open_within(self.config(name)).unwrap_or_else(|e| panic!("{name} could not connect: {e}"))
    }
}

/// Opens a session, giving up after 20 s (a client that cannot reach its router fails at
/// once with zenoh's client defaults; the limit only keeps a hang from blocking the suite).
fn open_within(cfg: zenoh::Config) -> Result<zenoh::Session, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(zenoh::open(cfg).wait().map_err(|e| e.to_string()));
    });
    rx.recv_timeout(Duration::from_secs(20)).map_err(|_| "zenoh::open hung for 20 s".to_string())?
}

type Sub = zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>;

fn subscribe(s: &zenoh::Session, key: &str) -> Sub {
    s.declare_subscriber(key).wait().unwrap()
}

fn text(s: &Sample) -> String {
    String::from_utf8_lossy(&s.payload().to_bytes()).into_owned()
}

/// Collects what `sub` receives until a payload equals `last` (or 10 s pass), then what
/// arrives in a further 300 ms.
fn received_until(sub: &Sub, last: &str) -> Vec<String> {
    let mut got = Vec::new();
    let t0 = Instant::now();
    while !got.iter().any(|g| g == last) && t0.elapsed() < Duration::from_secs(10) {
        if let Ok(Some(s)) = sub.recv_timeout(Duration::from_millis(100)) {
            got.push(text(&s));
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    while let Ok(Some(s)) = sub.try_recv() {
        got.push(text(&s));
    }
    got
}

/// Everything `sub` has received by now, as `key=payload`.
fn drained(sub: &Sub) -> Vec<String> {
    let mut got = Vec::new();
    while let Ok(Some(s)) = sub.try_recv() {
        got.push(format!("{}={}", s.key_expr(), text(&s)));
    }
    got
}

/// Puts `rounds` rounds of `(session, key, payload prefix)`, payloads `prefix-<round>`.
fn publish(puts: &[(&zenoh::Session, &str, &str)], rounds: usize) {
    for i in 0..rounds {
        for (s, key, prefix) in puts {
            s.put(*key, format!("{prefix}-{i}")).wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(25));
    }
}

#[test]
fn clients_without_a_valid_certificate_or_password_are_refused() {
    let net = Secure::up(&["r1"]);
    let other = net.dir.path().join("other-pki");
    make_certs(&other, net.port, &["r1"]);
    let q = |p: PathBuf| format!("{:?}", p.to_str().unwrap());
    let tls = "transport/link/tls";
    let cases: Vec<(&str, Vec<(String, String)>)> = vec![
        (
            "no client certificate",
            vec![
                (format!("{tls}/enable_mtls"), "false".into()),
                (format!("{tls}/connect_certificate"), "null".into()),
                (format!("{tls}/connect_private_key"), "null".into()),
            ],
        ),
        (
            "a client certificate from another CA",
            vec![
                (format!("{tls}/connect_certificate"), q(other.join("robot-r1.pem"))),
                (format!("{tls}/connect_private_key"), q(other.join("robot-r1.key"))),
            ],
        ),
        (
            "trust in another CA only (the router's certificate is not accepted)",
            vec![(format!("{tls}/root_ca_certificate"), q(other.join("ca.pem")))],
        ),
        (
            "a wrong password",
            vec![("transport/auth/usrpwd/password".into(), r#""not-the-password""#.into())],
        ),
        (
            "another CA's password for the same user",
            vec![("transport/auth/usrpwd/password".into(), {
                let users = std::fs::read_to_string(other.join("users.txt")).unwrap();
                let line = users.lines().find(|l| l.starts_with("robot-r1:")).unwrap();
                format!("{:?}", &line["robot-r1:".len()..])
            })],
        ),
        ("an unknown user", vec![("transport/auth/usrpwd/user".into(), r#""robot-r9""#.into())]),
        (
            "no user and password",
            vec![
                ("transport/auth/usrpwd/user".into(), "null".into()),
                ("transport/auth/usrpwd/password".into(), "null".into()),
            ],
        ),
        (
            "plain TCP",
            vec![("connect/endpoints".into(), format!(r#"["tcp/127.0.0.1:{}"]"#, net.port))],
        ),
    ];
    // The unchanged config connects, before and after: each refusal is the change it makes.
    net.open("robot-r1").close().wait().unwrap();
    for (what, changes) in cases {
        let mut cfg = net.config("robot-r1");
        for (k, v) in &changes {
            cfg.insert_json5(k, v).unwrap_or_else(|e| panic!("{what}: {k} = {v}: {e}"));
        }
        if let Ok(s) = open_within(cfg) {
            s.close().wait().unwrap();
            panic!("a client with {what} was let in");
        }
    }
    net.open("robot-r1").close().wait().unwrap();
}

#[test]
fn a_robots_credentials_cannot_steer_or_watch_another_robot() {
    let net = Secure::up(&["alpha", "beta"]);
    // beta's agent and hardware adapter (both beta's identity), alpha forging from one
    // session and listening from another, the reasoner as the legitimate path publisher.
    let (beta, beta_hw) = (net.open("robot-beta"), net.open("robot-beta"));
    let (alpha, alpha_spy) = (net.open("robot-alpha"), net.open("robot-alpha"));
    let reasoner = net.open("reasoner");
    let paths = subscribe(&beta, "fare/beta/path");
    let waypoints = subscribe(&beta_hw, "fare/beta/waypoint");
    let spy_path = subscribe(&alpha_spy, "fare/beta/path");
    let spy_all = subscribe(&alpha_spy, "fare/**");
    std::thread::sleep(Duration::from_millis(500));
    publish(
        &[
            (&alpha, "fare/beta/path", "forged-path"),
            (&alpha, "fare/beta/waypoint", "forged-waypoint"),
            (&reasoner, "fare/beta/path", "path"),
            (&beta, "fare/beta/waypoint", "waypoint"),
        ],
        40,
    );
    let got_paths = received_until(&paths, "path-39");
    let got_waypoints = received_until(&waypoints, "waypoint-39");
    assert!(got_paths.iter().any(|p| p == "path-39"), "beta got no path: {got_paths:?}");
    assert!(got_waypoints.iter().any(|w| w == "waypoint-39"), "no waypoint: {got_waypoints:?}");
    assert!(!got_paths.iter().any(|p| p.starts_with("forged")), "{got_paths:?}");
    assert!(!got_waypoints.iter().any(|w| w.starts_with("forged")), "{got_waypoints:?}");
    let spied: Vec<String> = [drained(&spy_path), drained(&spy_all)].concat();
    assert!(spied.is_empty(), "alpha's credentials read: {spied:?}");

    // Liveliness: alpha cannot pose as beta's reasoner (which would keep beta on forged
    // guidance) nor as beta's agent; the genuine tokens are seen.
    let reasoner_seen = beta
        .liveliness()
        .declare_subscriber("fare/beta/alive/reasoner")
        .history(true)
        .wait()
        .unwrap();
    let agents_seen = reasoner
        .liveliness()
        .declare_subscriber("fare/*/alive/agent")
        .history(true)
        .wait()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let _fake_reasoner =
        alpha.liveliness().declare_token("fare/beta/alive/reasoner").wait().unwrap();
    let _fake_agent = alpha.liveliness().declare_token("fare/beta/alive/agent").wait().unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let early = (reasoner_seen.try_recv().unwrap(), agents_seen.try_recv().unwrap());
    assert!(early.0.is_none() && early.1.is_none(), "alpha's tokens were seen: {early:?}");
    let _real_reasoner =
        reasoner.liveliness().declare_token("fare/beta/alive/reasoner").wait().unwrap();
    let _real_agent = beta.liveliness().declare_token("fare/beta/alive/agent").wait().unwrap();
    for (sub, key) in
        [(&reasoner_seen, "fare/beta/alive/reasoner"), (&agents_seen, "fare/beta/alive/agent")]
    {
        let s = sub.recv_timeout(Duration::from_secs(10)).unwrap().expect("the genuine token");
        assert_eq!((s.key_expr().as_str(), s.kind()), (key, SampleKind::Put));
    }
    for s in [beta, beta_hw, alpha, alpha_spy, reasoner] {
        s.close().wait().unwrap();
    }
}

#[test]
fn the_reasoner_and_an_operator_reach_only_their_keys() {
    let net = Secure::up(&["r1"]);
    let (robot, hw) = (net.open("robot-r1"), net.open("robot-r1"));
    let (reasoner, operator) = (net.open("reasoner"), net.open("operator"));
    let envs = subscribe(&reasoner, "fare/*/env");
    let paths = subscribe(&robot, "fare/r1/path");
    let waypoints = subscribe(&hw, "fare/r1/waypoint");
    let statuses = subscribe(&operator, "fare/*/status");
    let graphs = subscribe(&operator, "fare/*/graph");
    std::thread::sleep(Duration::from_millis(500));
    publish(
        &[
            (&operator, "fare/r1/env", "env"),
            (&operator, "fare/r1/path", "forged-path"),
            (&operator, "fare/r1/waypoint", "forged-waypoint"),
            (&reasoner, "fare/r1/waypoint", "forged-waypoint"),
            (&reasoner, "fare/r1/path", "path"),
            (&robot, "fare/r1/status", "status"),
            (&robot, "fare/r1/graph", "graph"),
            (&robot, "fare/r1/waypoint", "waypoint"),
        ],
        20,
    );
    assert!(received_until(&envs, "env-19").iter().any(|e| e == "env-19"));
    assert!(received_until(&statuses, "status-19").iter().any(|s| s == "status-19"));
    let got_paths = received_until(&paths, "path-19");
    let got_waypoints = received_until(&waypoints, "waypoint-19");
    assert!(got_paths.iter().any(|p| p == "path-19"), "{got_paths:?}");
    assert!(got_waypoints.iter().any(|w| w == "waypoint-19"), "{got_waypoints:?}");
    let forged: Vec<&String> =
        got_paths.iter().chain(&got_waypoints).filter(|p| p.starts_with("forged")).collect();
    assert!(forged.is_empty(), "delivered: {forged:?}");
    assert_eq!(drained(&graphs), Vec::<String>::new(), "the operator read a graph");
    for s in [robot, hw, reasoner, operator] {
        s.close().wait().unwrap();
    }
}

#[test]
fn exploration_completes_through_the_secured_router() {
    let net = Secure::up(&["r1"]);
    let (d, pki) = (net.dir.path(), net.pki());
    let cfg = |name: &str| pki.join(format!("{name}.json5")).to_str().unwrap().to_string();
    // --connect takes a tls/ endpoint (the same router, stated on the command line).
    let endpoint = format!("tls/127.0.0.1:{}", net.port);
    let mut reasoner = Proc::start(
        "reasoner",
        &binary("reasoner-service"),
        &["--zenoh-config", &cfg("reasoner"), "--connect", &endpoint],
        d,
    );
    reasoner.wait_for_log(d, "reasoner serving", Duration::from_secs(20));
    let out = d.join("r1");
    let mut robot = Proc::start(
        "r1",
        &binary("robot-agent"),
        &[
            "explore",
            "--quiet",
            "--world",
            "warehouse",
            "--reasoner",
            "remote",
            "--robot-id",
            "r1",
            "--decision-hz",
            "300",
            "--zenoh-config",
            &cfg("robot-r1"),
            "--out",
            out.to_str().unwrap(),
        ],
        d,
    );
    let status = robot.wait_for(Duration::from_secs(240)).expect("the robot finished in 240 s");
    let log = |n: &str| std::fs::read_to_string(d.join(format!("{n}.err"))).unwrap_or_default();
    assert!(status.success(), "robot-agent failed:\n{}", log("r1"));
    assert!(reasoner.terminate(), "the reasoner did not stop cleanly:\n{}", log("reasoner"));
    let m = metrics(&out);
    assert_eq!(m["done_reason"], "complete", "{m}");
    assert!(m["guided_steps"].as_u64().unwrap() > 0, "no guided step: {m}");
    assert!(m["paths_received"].as_u64().unwrap() > 0, "{m}");
    assert_eq!(m["paths_rejected"], 0, "{m}");
    assert_eq!(m["link_bad_messages"], 0, "{m}");
}
