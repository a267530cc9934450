//! The LLM reasoner across real processes: zenohd, `reasoner-service --llm-url`, `robot-agent
//! explore --reasoner remote`, and an LLM server — a scripted one in this test process that
//! cycles through every failure an LLM server shows, and the real SmolLM2-135M served by
//! llama-cpp-python (set up by `scripts/test.sh` through `scripts/llm-server.sh`). In every
//! run the exploration completes and the robot never receives an invalid path.

use axum::Router;
use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use fare_e2e::{Proc, binary, client_config, free_port, metrics, start_zenohd};
use serde_json::{Value, json};
use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The graph of a path prompt, read back from its text (robot node, node states, adjacency).
struct PromptGraph {
    robot: u32,
    explored: HashMap<u32, bool>,
    adj: HashMap<u32, Vec<u32>>,
}

fn parse_prompt(user: &str) -> Option<PromptGraph> {
    let robot = user.strip_prefix("Robot at node ")?.split('.').next()?.parse().ok()?;
    let (mut explored, mut adj) = (HashMap::new(), HashMap::new());
    let mut in_adj = false;
    for line in user.lines() {
        if line.starts_with("Adjacency") {
            in_adj = true;
            continue;
        }
        let Some((id, rest)) = line.split_once(": ") else { continue };
        let Ok(id) = id.parse::<u32>() else { continue };
        if in_adj {
            let n: Vec<u32> =
                rest.split(", ").filter_map(|x| x.split('(').next()?.parse().ok()).collect();
            adj.insert(id, n);
        } else {
            explored.insert(id, rest.ends_with("| explored"));
        }
    }
    Some(PromptGraph { robot, explored, adj })
}

impl PromptGraph {
    /// Breadth-first path from the robot to the nearest (in hops) unexplored node.
    fn valid_path(&self) -> Vec<u32> {
        self.path_to_nearest(|u| u != self.robot && self.explored.get(&u) == Some(&false))
    }

    /// A path along edges that ends at an explored node (the robot's own when it is explored),
    /// so only its target is wrong; just the robot's node when nothing is explored yet.
    fn explored_path(&self) -> Vec<u32> {
        self.path_to_nearest(|u| self.explored.get(&u) == Some(&true))
    }

    /// Breadth-first path from the robot to the nearest node (in hops, the robot's own
    /// included) that `goal` accepts; just the robot's node when there is none.
    fn path_to_nearest(&self, goal: impl Fn(u32) -> bool) -> Vec<u32> {
        let mut prev = HashMap::from([(self.robot, self.robot)]);
        let mut q = VecDeque::from([self.robot]);
        while let Some(u) = q.pop_front() {
            if goal(u) {
                let mut p = vec![u];
                while *p.last().unwrap() != self.robot {
                    p.push(prev[p.last().unwrap()]);
                }
                p.reverse();
                return p;
            }
            for &v in self.adj.get(&u).into_iter().flatten() {
                if let std::collections::hash_map::Entry::Vacant(e) = prev.entry(v) {
                    e.insert(u);
                    q.push_back(v);
                }
            }
        }
        vec![self.robot]
    }

    /// An unexplored node not adjacent to the robot (the answer skips the hops between).
    fn far_unexplored(&self) -> Option<u32> {
        let near: HashSet<u32> = self.adj.get(&self.robot).into_iter().flatten().copied().collect();
        self.explored
            .iter()
            .find(|(id, e)| !**e && !near.contains(id) && **id != self.robot)
            .map(|(id, _)| *id)
    }
}

fn chat(content: String, finish: &str) -> Response {
    axum::Json(json!({
        "choices": [{"index": 0, "message": {"role": "assistant", "content": content}, "finish_reason": finish}],
        "usage": {"prompt_tokens": 500, "completion_tokens": 20}
    }))
    .into_response()
}

/// Cycles through: valid; valid in prose and a think block; unknown id; explored target;
/// truncated; HTTP 500; no answer (past the reasoner's timeout); a non-adjacent hop.
async fn scripted(State(n): State<Arc<AtomicUsize>>, body: String) -> Response {
    let body: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
    let user = body["messages"][1]["content"].as_str().unwrap_or("").to_string();
    let Some(g) = parse_prompt(&user) else {
        // A characterisation or strategy request: answer nonsense, the rules must take over.
        return chat("{\"spatial\": \"big\"}".into(), "stop");
    };
    let p = |ids: Vec<u32>| json!({ "path": ids }).to_string();
    match n.fetch_add(1, Ordering::SeqCst) % 8 {
        0 => chat(p(g.valid_path()), "stop"),
        1 => chat(
            format!("<think>far away</think>Here you go: {} — safe travels", p(g.valid_path())),
            "stop",
        ),
        2 => chat(p(vec![g.robot, 999_999]), "stop"),
        3 => chat(p(g.explored_path()), "stop"),
        4 => chat("{\"path\": [".to_string() + &g.robot.to_string() + ",", "length"),
        5 => (StatusCode::INTERNAL_SERVER_ERROR, "scripted failure").into_response(),
        6 => {
            tokio::time::sleep(Duration::from_secs(20)).await;
            chat(p(g.valid_path()), "stop")
        }
        _ => chat(
            p(match g.far_unexplored() {
                Some(t) => vec![g.robot, t],
                None => g.valid_path(),
            }),
            "stop",
        ),
    }
}

/// Runs the scripted LLM server on a free loopback port in a thread of its own.
fn start_scripted_llm() -> (u16, Arc<AtomicUsize>) {
    let port = free_port();
    let count = Arc::new(AtomicUsize::new(0));
    let state = count.clone();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async move {
            let app = Router::new().route("/v1/chat/completions", post(scripted)).with_state(state);
            let l = tokio::net::TcpListener::bind(("127.0.0.1", port)).await.unwrap();
            let _ = axum::serve(l, app).await;
        });
    });
    let t0 = std::time::Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(t0.elapsed().as_secs() < 10, "scripted LLM server did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    (port, count)
}

/// The reasoner's telemetry line, printed when it stops.
fn telemetry(dir: &Path, name: &str) -> Value {
    let out = std::fs::read_to_string(dir.join(format!("{name}.out"))).unwrap_or_default();
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("reasoner-service telemetry: "))
        .unwrap_or_else(|| panic!("no telemetry line in {name}.out:\n{out}"));
    serde_json::from_str(line).expect("telemetry is JSON")
}

/// zenohd, the reasoner asking `llm_url`, and one exploration; returns (metrics, telemetry).
fn explore_with_llm(
    dir: &Path,
    llm_args: &[&str],
    (world, size): (&str, &str),
    hz: &str,
    description: Option<&str>,
    limit_s: u64,
) -> (Value, Value) {
    let port = free_port();
    let _router = start_zenohd(port, dir, "zenohd");
    let cfg = client_config(dir, port);
    let mut args = vec!["--zenoh-config", cfg.to_str().unwrap()];
    args.extend_from_slice(llm_args);
    let mut reasoner = Proc::start("reasoner", &binary("reasoner-service"), &args, dir);
    reasoner.wait_for_log(dir, "reasoner serving", Duration::from_secs(20));
    let out = dir.join("robot");
    let mut robot_args = vec![
        "explore",
        "--quiet",
        "--world",
        world,
        "--size",
        size,
        "--reasoner",
        "remote",
        "--zenoh-config",
        cfg.to_str().unwrap(),
        "--robot-id",
        "r1",
        "--decision-hz",
        hz,
        "--out",
        out.to_str().unwrap(),
    ];
    if let Some(d) = description {
        robot_args.extend(["--env-description", d]);
    }
    let mut robot = Proc::start("robot", &binary("robot-agent"), &robot_args, dir);
    let status = robot.wait_for(Duration::from_secs(limit_s));
    let err = std::fs::read_to_string(dir.join("robot.err")).unwrap_or_default();
    assert!(status.is_some_and(|s| s.success()), "robot-agent failed or timed out:\n{err}");
    assert!(reasoner.terminate(), "reasoner did not stop cleanly");
    (metrics(&out), telemetry(dir, "reasoner"))
}

fn assert_only_valid_paths_and_complete(m: &Value) {
    assert_eq!(m["done_reason"], "complete", "{m}");
    assert_eq!(
        m["paths_rejected"], 0,
        "the robot received an invalid path: {}",
        m["guidance_events"]
    );
    assert_eq!(m["link_bad_messages"], 0);
    assert!(m["paths_received"].as_u64().unwrap() > 0);
}

#[test]
fn scripted_llm_failures_never_reach_the_robot() {
    let dir = tempfile::tempdir().unwrap();
    let (llm_port, requests) = start_scripted_llm();
    let url = format!("http://127.0.0.1:{llm_port}");
    let (m, t) = explore_with_llm(
        dir.path(),
        &["--llm-url", &url, "--model", "scripted", "--llm-timeout-s", "1.5"],
        ("warehouse", "medium"),
        "25",
        Some("indoor warehouse composed of densely arranged box stacks forming narrow aisles"),
        300,
    );
    eprintln!(
        "scripted LLM run: {} requests, metrics {m}\ntelemetry {t}",
        requests.load(Ordering::SeqCst)
    );
    assert_only_valid_paths_and_complete(&m);
    assert!(m["paths_received_llm"].as_u64().unwrap() > 0, "no LLM path reached the robot: {m}");
    assert!(requests.load(Ordering::SeqCst) >= 8, "the script did not come round");
    let rejected = &t["rejected"];
    for reason in ["unknown_id", "explored_target", "truncated", "http_error", "timeout", "schema"]
    {
        assert!(rejected[reason].as_u64().unwrap_or(0) > 0, "no {reason} counted: {t}");
    }
    assert!(t["joined_hops"].as_u64().unwrap() > 0, "{t}");
    assert!(
        t["paths_rule_fallback"].as_u64().unwrap() > 0 && t["llm_retries"].as_u64().unwrap() > 0
    );
}

/// `$FARE_LLM_PYTHON` and `$FARE_LLM_GGUF`, set by `scripts/test.sh`.
fn real_llm_env() -> (String, String) {
    let get = |k: &str| {
        std::env::var(k).unwrap_or_else(|_| {
            panic!(
                "{k} is not set: the real-LLM test needs llama-cpp-python and the SmolLM2 GGUF; \
                 run ./scripts/test.sh, or eval \"$(scripts/llm-server.sh setup)\" and export \
                 FARE_LLM_PYTHON and FARE_LLM_GGUF"
            )
        })
    };
    (get("FARE_LLM_PYTHON"), get("FARE_LLM_GGUF"))
}

/// Starts llama-cpp-python's server on a free loopback port and waits until it serves.
fn start_llama_cpp_python(dir: &Path) -> (Proc, u16) {
    let (python, gguf) = real_llm_env();
    let port = free_port();
    let port_s = port.to_string();
    let p = Proc::start(
        "llm",
        Path::new(&python),
        &[
            "-m",
            "llama_cpp.server",
            "--model",
            &gguf,
            "--host",
            "127.0.0.1",
            "--port",
            &port_s,
            "--n_ctx",
            "4096",
            "--n_threads",
            "2",
            "--model_alias",
            "smollm2",
        ],
        dir,
    );
    let t0 = std::time::Instant::now();
    loop {
        use std::io::{Read, Write};
        if let Ok(mut s) = std::net::TcpStream::connect(("127.0.0.1", port)) {
            let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
            let _ = write!(
                s,
                "GET /v1/models HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"
            );
            let mut text = String::new();
            let _ = s.read_to_string(&mut text);
            if text.starts_with("HTTP/1.1 200") {
                break;
            }
        }
        let log = std::fs::read_to_string(dir.join("llm.err")).unwrap_or_default();
        assert!(
            t0.elapsed().as_secs() < 120,
            "llama-cpp-python did not serve within 120 s:\n{log}"
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    (p, port)
}

#[test]
fn real_smollm2_through_llama_cpp_python_guides_an_exploration() {
    let dir = tempfile::tempdir().unwrap();
    let (mut llm, port) = start_llama_cpp_python(dir.path());
    let url = format!("http://127.0.0.1:{port}");
    for dialect in ["llama-cpp-python", "openai"] {
        let d = dir.path().join(dialect);
        std::fs::create_dir_all(&d).unwrap();
        let (m, t) = explore_with_llm(
            &d,
            &[
                "--llm-url",
                &url,
                "--model",
                "smollm2",
                "--dialect",
                dialect,
                "--llm-timeout-s",
                "60",
                "--max-tokens",
                "96",
            ],
            ("indoor", "small"),
            // Slow enough that SmolLM2 on two (shared) CPU cores answers a few times per run:
            // at 10 Hz a small indoor run lasted about 15 s, and under load (or with the
            // longer prompt that carries the heuristic's tour) no answer came back in time.
            "4",
            // Without a description: a strategy answer takes SmolLM2 a minute or more here
            // and would hold the endpoint's one slot (`reasoner-service characterize` covers
            // strategy generation against a real model).
            None,
            400,
        );
        assert_only_valid_paths_and_complete(&m);
        let calls = t["llm_calls"].as_u64().unwrap();
        assert!(calls > 0, "{dialect}: no LLM call: {t}");
        let lost: u64 =
            t["rejected"].as_object().unwrap().values().map(|v| v.as_u64().unwrap()).sum();
        assert!(t["llm_valid"].as_u64().unwrap() + lost > 0);
        if dialect == "openai" {
            // llama-cpp-python refuses response_format json_schema with HTTP 500: every
            // answer is lost, and the heuristic guides the whole run.
            assert!(t["rejected"]["http_error"].as_u64().unwrap_or(0) > 0, "{t}");
            assert_eq!(m["paths_received_llm"], 0);
        }
        eprintln!(
            "real LLM ({dialect}): llm paths {} of {}, telemetry {t}",
            m["paths_received_llm"], m["paths_received"]
        );
    }
    llm.kill();
}

/// The global graph of a `robot-agent graph` export: the message the robot publishes.
fn graph_msg(export: &Value) -> fare_protocol::GlobalGraphMsg {
    serde_json::from_value(export["global_graph"].clone()).expect("graph.json holds the message")
}

#[test]
fn path_prompts_stay_small_on_every_world_and_size() {
    use fare_reasoner::heuristic::Memory;
    use fare_reasoner::llm::prompt::path_prompt;
    use fare_reasoner::strategy::GeneratedStrategy;
    let dir = tempfile::tempdir().unwrap();
    let mut report = Vec::new();
    for world in ["indoor", "forest", "warehouse"] {
        for size in ["medium", "large"] {
            let out = dir.path().join(format!("{world}-{size}"));
            let run = fare_e2e::robot_agent(
                &[
                    "graph",
                    "--world",
                    world,
                    "--size",
                    size,
                    "--steps",
                    "400",
                    "--out",
                    out.to_str().unwrap(),
                ],
                dir.path(),
            );
            assert!(run.ok(), "{}", run.stderr());
            let export: Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("graph.json")).unwrap())
                    .unwrap();
            let g = graph_msg(&export);
            let mut memory = Memory::default();
            for n in g.nodes.iter().filter(|n| n.explored).take(30) {
                memory.record(n.id, &[g.robot_node, n.id]);
            }
            let s = GeneratedStrategy::from_rules(world).strategy;
            let p = path_prompt(&g, &memory, Some(&s));
            report.push(format!(
                "{world} {size}: {} global nodes, {} prompt bytes",
                g.nodes.len(),
                p.bytes()
            ));
            assert!(p.bytes() < 6 * 1024, "{world} {size}: {} bytes", p.bytes());
        }
    }
    eprintln!("path prompt sizes:\n{}", report.join("\n"));
}
