//! The reasoner as an operator runs it: `reasoner-service --metrics-listen` scraped by
//! Prometheus's own Python parsers while robots (Zenoh sessions of this test) send it graphs
//! and a scripted LLM answers; `/healthz` and systemd's readiness and watchdog notifications
//! (a notify socket of this test standing in for systemd); a clear refusal of an unusable
//! listen address; and the systemd unit files of `deploy/systemd/`, checked by
//! `systemd-analyze verify` against the built binaries and shown in `docs/deployment.md`.

use axum::Router;
use axum::extract::State;
use axum::routing::post;
use fare_e2e::{
    Proc, binary, free_port, http_get, metrics_url, python, reasoner_summary, start_reasoner_with,
};
use fare_protocol::codec::encode;
use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header, keys};
use serde_json::{Value, json};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use zenoh::Wait;

/// A corridor 0 – 1 – 2 – 3, the robot at 0, 0 and 1 explored.
fn graph(robot: &str, seq: u64) -> GlobalGraphMsg {
    let node = |id: u32| GraphNode {
        id,
        x: f64::from(id) * 5.0,
        y: 0.0,
        utility: if id < 2 { 0 } else { 10 },
        explored: id < 2,
        members: 3,
    };
    GlobalGraphMsg {
        header: Header::new(robot, seq, 0),
        robot_node: 0,
        nodes: (0..4).map(node).collect(),
        edges: (1..4).map(|b| GraphEdge { a: b - 1, b, cost_m: 5.0 }).collect(),
    }
}

/// An LLM server that always answers a path through a node the graph does not have (so
/// every exchange is a refusal, its retry, and the heuristic's rule-fallback path), reporting
/// 321 prompt and 12 completion tokens; the requests it answered.
fn start_wrong_llm() -> (u16, Arc<AtomicUsize>) {
    async fn answer(State(n): State<Arc<AtomicUsize>>) -> axum::Json<Value> {
        n.fetch_add(1, Ordering::SeqCst);
        axum::Json(json!({
            "choices": [{"index": 0, "finish_reason": "stop",
                         "message": {"role": "assistant", "content": "{\"path\": [0, 99]}"}}],
            "usage": {"prompt_tokens": 321, "completion_tokens": 12}
        }))
    }
    let port = free_port();
    let count = Arc::new(AtomicUsize::new(0));
    let state = count.clone();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        rt.block_on(async move {
            let app = Router::new().route("/v1/chat/completions", post(answer)).with_state(state);
            let l = tokio::net::TcpListener::bind(("127.0.0.1", port)).await.unwrap();
            let _ = axum::serve(l, app).await;
        });
    });
    let t0 = std::time::Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(t0.elapsed() < Duration::from_secs(10), "scripted LLM server did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    (port, count)
}

/// A peer session connecting to the reasoner listening on `port`.
fn robots_session(port: u16) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", r#""peer""#.to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("listen/endpoints", "[]".into()),
        ("connect/endpoints", format!(r#"["tcp/127.0.0.1:{port}"]"#)),
    ] {
        c.insert_json5(k, &v).unwrap();
    }
    zenoh::open(c).wait().unwrap()
}

/// `url` scraped and parsed by prometheus_client (`tests/python/prom_scrape.py`).
fn scrape(url: &str, openmetrics: bool) -> (String, HashMap<String, String>, HashMap<String, f64>) {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/prom_scrape.py");
    let mut args = vec![script, url];
    if openmetrics {
        args.push("--openmetrics");
    }
    let run = python(&args);
    assert!(run.ok(), "prom_scrape.py {url} failed:\n{}", run.stderr());
    let v: Value = serde_json::from_str(&run.stdout()).expect("prom_scrape.py prints JSON");
    let types = v["types"].as_object().unwrap();
    let samples = v["samples"].as_object().unwrap();
    (
        v["content_type"].as_str().unwrap().to_string(),
        types.iter().map(|(k, t)| (k.clone(), t.as_str().unwrap().to_string())).collect(),
        samples.iter().map(|(k, x)| (k.clone(), x.as_f64().unwrap())).collect(),
    )
}

/// The sample `key`, which must be there.
fn at(samples: &HashMap<String, f64>, key: &str) -> f64 {
    *samples.get(key).unwrap_or_else(|| {
        let mut keys: Vec<_> = samples.keys().collect();
        keys.sort();
        panic!("no sample {key}; samples: {keys:#?}")
    })
}

#[test]
fn metrics_read_by_prometheus_parsers_count_what_the_robots_sent() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (llm_port, llm_requests) = start_wrong_llm();
    let port = free_port();
    let cfg = d.join("reasoner.toml");
    std::fs::write(&cfg, "max_robots = 2\n").unwrap();
    let (listen, llm) = (format!("tcp/127.0.0.1:{port}"), format!("http://127.0.0.1:{llm_port}"));
    let args = [
        ["--mode", "peer"],
        ["--listen", &listen],
        ["--config", cfg.to_str().unwrap()],
        ["--metrics-listen", "127.0.0.1:0"],
        ["--llm-url", &llm],
        ["--model", "scripted"],
    ]
    .concat();
    let mut reasoner = start_reasoner_with(d, "reasoner", &args, &[]);
    let url = metrics_url(d, "reasoner");
    let s = robots_session(port);
    let _tokens: Vec<_> = ["r1", "r2"]
        .iter()
        .map(|id| s.liveliness().declare_token(keys::agent_alive(id)).wait().unwrap())
        .collect();
    std::thread::sleep(Duration::from_millis(500));
    // What the robots send: 3 graphs each from r1 and r2, 3 from a robot beyond max_robots
    // (refused), a payload that does not decode and a graph under another robot's key.
    for seq in 1..=3 {
        for id in ["r1", "r2", "extra"] {
            s.put(keys::graph(id), encode(&graph(id, seq)).unwrap()).wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(400));
    }
    s.put(keys::graph("r1"), vec![0xff_u8; 7]).wait().unwrap();
    s.put(keys::graph("r1"), encode(&graph("r2", 9)).unwrap()).wait().unwrap();
    // Until the LLM has been quiet for a second (every exchange answered).
    let mut last = usize::MAX;
    while llm_requests.load(Ordering::SeqCst) != last {
        last = llm_requests.load(Ordering::SeqCst);
        std::thread::sleep(Duration::from_secs(1));
    }
    let (content_type, types, m) = scrape(&format!("{url}/metrics"), false);
    assert!(content_type.starts_with("text/plain; version=0.0.4"), "{content_type}");
    let build = format!(
        "fare_reasoner_build_info{{protocol=\"{}\",version=\"{}\"}}",
        fare_protocol::PROTOCOL_VERSION,
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(at(&m, &build), 1.0);
    assert_eq!(at(&m, "fare_reasoner_robots"), 2.0);
    assert!(at(&m, "process_resident_memory_bytes") > 1e6);
    assert_eq!(at(&m, "fare_reasoner_robots_served_total"), 2.0);
    assert_eq!(at(&m, "fare_reasoner_robots_refused_total"), 3.0);
    assert_eq!(at(&m, "fare_reasoner_robots_dropped_total{reason=\"error\"}"), 0.0);
    assert_eq!(at(&m, "fare_reasoner_graphs_received_total"), 9.0);
    let rejected = |r: &str| {
        at(&m, &format!("fare_reasoner_payloads_rejected_total{{reason=\"{r}\",topic=\"graph\"}}"))
    };
    assert_eq!((rejected("malformed"), rejected("robot_id_mismatch")), (1.0, 1.0));
    let paths =
        |src: &str| at(&m, &format!("fare_reasoner_paths_published_total{{source=\"{src}\"}}"));
    assert_eq!((paths("heuristic"), paths("llm")), (6.0, 0.0));
    assert_eq!(at(&m, "fare_reasoner_heuristic_answer_duration_seconds_count"), 6.0);
    assert_eq!(at(&m, "fare_reasoner_heuristic_answer_duration_seconds_bucket{le=\"+Inf\"}"), 6.0);
    assert_eq!(types["fare_reasoner_heuristic_answer_duration_seconds"], "histogram");
    // The LLM: every request the server answered is counted, each refused (an unknown node),
    // each exchange one request and its retry, then the heuristic's rule-fallback path.
    let requests = llm_requests.load(Ordering::SeqCst) as f64;
    let exchanges = at(&m, "fare_reasoner_llm_retries_total");
    assert!((2.0..=6.0).contains(&exchanges), "{exchanges} exchanges for 6 graphs");
    assert_eq!(at(&m, "fare_reasoner_llm_requests_total{kind=\"path\"}"), requests);
    assert_eq!(requests, 2.0 * exchanges);
    assert_eq!(at(&m, "fare_reasoner_llm_answers_rejected_total{reason=\"unknown_id\"}"), requests);
    assert_eq!(at(&m, "fare_reasoner_llm_answers_valid_total"), 0.0);
    assert_eq!(at(&m, "fare_reasoner_llm_timeouts_total"), 0.0);
    assert_eq!(paths("rule_fallback"), exchanges);
    assert_eq!(at(&m, "fare_reasoner_llm_tokens_total{kind=\"prompt\"}"), 321.0 * requests);
    assert_eq!(at(&m, "fare_reasoner_llm_tokens_total{kind=\"completion\"}"), 12.0 * requests);
    assert_eq!(at(&m, "fare_reasoner_llm_request_duration_seconds_count"), requests);
    assert_eq!(at(&m, "fare_reasoner_llm_answer_duration_seconds_count"), exchanges);
    // OpenMetrics, asked for as Prometheus asks, says the same.
    let (om_type, om_types, om) = scrape(&format!("{url}/metrics"), true);
    assert!(om_type.starts_with("application/openmetrics-text"), "{om_type}");
    assert_eq!(om_types["fare_reasoner_graphs_received"], "counter");
    assert_eq!(om_types["fare_reasoner_build"], "info");
    // (the process's resident memory moves between two scrapes; the service's counters do not)
    for (key, v) in m.iter().filter(|(k, _)| !k.starts_with("process_")) {
        assert_eq!(om.get(key), Some(v), "{key} differs between the two formats");
    }
    assert!(at(&om, "process_resident_memory_bytes") > 1e6);
    // The stop summary agrees.
    assert!(reasoner.terminate(), "reasoner did not stop cleanly");
    assert_eq!(reasoner_summary(d, "reasoner", "graphs") as f64, 9.0);
    assert_eq!(reasoner_summary(d, "reasoner", "paths") as f64, 6.0 + exchanges);
    assert_eq!(reasoner_summary(d, "reasoner", "rejected") as f64, 2.0);
}

#[test]
fn healthz_and_systemd_notifications_follow_the_service() {
    use std::os::unix::net::UnixDatagram;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let socket = d.join("notify.sock");
    let systemd = UnixDatagram::bind(&socket).unwrap();
    systemd.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let listen = format!("tcp/127.0.0.1:{}", free_port());
    let args = ["--mode", "peer", "--listen", &listen, "--metrics-listen", "127.0.0.1:0"];
    let env = [("NOTIFY_SOCKET", socket.to_str().unwrap()), ("WATCHDOG_USEC", "400000")];
    let mut reasoner = start_reasoner_with(d, "reasoner", &args, &env);
    let mut buf = [0u8; 512];
    let mut next = || {
        let n = systemd.recv(&mut buf).expect("a notification within 10 s");
        String::from_utf8_lossy(&buf[..n]).into_owned()
    };
    let ready = next();
    assert!(ready.lines().any(|l| l == "READY=1"), "{ready}");
    assert!(ready.contains("STATUS=serving 0 robots"), "{ready}");
    // A 400 ms watchdog: keep-alives every 200 ms.
    let t0 = std::time::Instant::now();
    for _ in 0..3 {
        let m = next();
        assert!(m.lines().any(|l| l == "WATCHDOG=1"), "{m}");
    }
    assert!(t0.elapsed() < Duration::from_secs(2), "3 keep-alives took {:?}", t0.elapsed());
    let url = metrics_url(d, "reasoner");
    let (status, body) = http_get(&format!("{url}/healthz"));
    assert_eq!((status, body.as_str()), (200, "ok: serving 0 robots; zenoh: 0 routers, 0 peers\n"));
    let (status, body) = http_get(&format!("{url}/metrics"));
    assert!(status == 200 && body.contains("# TYPE fare_reasoner_robots gauge"), "{body}");
    assert!(reasoner.terminate(), "reasoner did not stop cleanly");
    let mut stopping = false;
    while let Ok(n) = systemd.recv(&mut buf) {
        if String::from_utf8_lossy(&buf[..n]).lines().any(|l| l == "STOPPING=1") {
            stopping = true;
            break;
        }
    }
    assert!(stopping, "no STOPPING=1");
}

#[test]
fn an_unusable_metrics_listen_address_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let mut p = Proc::start("reasoner", &binary("reasoner-service"), args, dir.path());
        let status = p.wait_for(Duration::from_secs(20)).expect("it exits at once");
        let err = std::fs::read_to_string(dir.path().join("reasoner.err")).unwrap();
        (status.code(), err)
    };
    let (code, err) = run(&["--metrics-listen", "localhost"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("invalid value 'localhost' for '--metrics-listen <ADDR>'"), "{err}");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let (code, err) = run(&["--mode", "peer", "--metrics-listen", &addr]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&format!("error: --metrics-listen {addr}: ")), "{err}");
    assert!(!err.contains("reasoner serving"), "{err}");
}

/// The `--flags` of a unit file's `ExecStart=` (continuation lines included).
fn exec_flags(unit: &str) -> Vec<String> {
    let start = unit.find("\nExecStart=").expect("an ExecStart= line");
    let mut flags = Vec::new();
    for line in unit[start + 1..].lines() {
        flags.extend(line.split_whitespace().filter(|w| w.starts_with("--")).map(String::from));
        if !line.ends_with('\\') {
            break;
        }
    }
    flags
}

#[test]
fn the_unit_files_pass_systemd_analyze_verify_and_the_docs_show_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let docs = std::fs::read_to_string(root.join("docs/deployment.md")).unwrap();
    let units: [(&str, &str, &[&str]); 2] = [
        ("fare-reasoner.service", "reasoner-service", &[][..]),
        ("fare-agent.service", "fare-agent", &[][..]),
    ];
    for (unit, bin, sub) in units {
        let text = std::fs::read_to_string(root.join("deploy/systemd").join(unit)).unwrap();
        assert!(docs.contains(&text), "docs/deployment.md does not show {unit} as it is");
        // Every flag the unit passes is one the binary has.
        let help =
            std::process::Command::new(binary(bin)).args(sub).arg("--help").output().unwrap();
        let help = String::from_utf8_lossy(&help.stdout);
        for flag in exec_flags(&text) {
            assert!(help.contains(&format!("{flag} ")), "{unit}: {bin} has no {flag}:\n{help}");
        }
        for key in
            ["Restart=on-failure", "NoNewPrivileges=yes", "ProtectSystem=strict", "LoadCredential="]
        {
            assert!(text.contains(key), "{unit} lacks {key}");
        }
    }
    let Some(analyze) = ["/usr/bin/systemd-analyze", "/bin/systemd-analyze"]
        .into_iter()
        .map(Path::new)
        .find(|p| p.exists())
    else {
        eprintln!("SKIPPED: systemd-analyze verify: no systemd-analyze on this machine");
        return;
    };
    // verify checks that ExecStart's program exists: the built binaries stand in for the
    // installed ones. A typo'd key or bad value is reported on stderr with exit status 0, so
    // any output fails the check (and a deliberately broken copy shows that it would).
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for (unit, bin, _) in units {
        let text = std::fs::read_to_string(root.join("deploy/systemd").join(unit)).unwrap();
        let text = text.replace(&format!("/usr/local/bin/{bin}"), binary(bin).to_str().unwrap());
        let path = dir.path().join(unit);
        std::fs::write(&path, &text).unwrap();
        files.push(path);
        let broken = dir.path().join(format!("broken-{unit}"));
        std::fs::write(&broken, text.replace("Restart=on-failure", "Restart=sometimes")).unwrap();
        let out = std::process::Command::new(analyze)
            .args(["verify", "--man=no"])
            .arg(&broken)
            .output()
            .unwrap();
        assert!(!out.stderr.is_empty(), "systemd-analyze verify let a bad Restart= through");
    }
    let out = std::process::Command::new(analyze)
        .args(["verify", "--man=no"])
        .args(&files)
        .output()
        .unwrap();
    let report =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success() && report.trim().is_empty(), "systemd-analyze verify:\n{report}");
}
