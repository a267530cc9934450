//! Many robots, one service, over two in-process Zenoh peers on loopback (the service's and
//! the robots'): robots are forgotten when idle without a liveliness token, their token gone
//! past its grace period or never declared; one back within the grace period keeps its state;
//! the number served is bounded; a failure serving one robot drops only that robot; LLM
//! requests stay within `max_concurrent` over all robots; a departed robot's LLM request
//! never turns into a path.

use crate::util::{Bench, Reply, Server};
use fare_protocol::codec::encode;
use fare_protocol::{EnvironmentMsg, Header, keys};
use fare_reasoner::llm::LlmConfig;
use fare_reasoner::service::ServiceConfig;
use std::time::Duration;

const EIGHT: [&str; 8] = ["r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8"];

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn robots_are_forgotten_when_their_tokens_go_or_they_idle_without_one() {
    let cfg = ServiceConfig {
        robot_idle: Duration::from_millis(400),
        status_period: Duration::from_millis(100),
        ..ServiceConfig::default()
    };
    // r1–r4 were alive before the service started, r5–r8 come after.
    let (b, mut tokens) = Bench::start(cfg, &EIGHT[..4]).await;
    for id in &EIGHT[4..] {
        tokens.push(b.robots.liveliness().declare_token(keys::agent_alive(id)).await.unwrap());
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    for seq in 1..=2 {
        for id in EIGHT {
            b.send_graph(id, seq).await;
        }
    }
    b.send_graph("ghost", 1).await;
    let mut all = EIGHT.to_vec();
    all.push("ghost");
    b.wait_served(&all).await;
    // The ghost never declared a token: it goes after 400 ms; the others stay, though silent.
    tokio::time::sleep(Duration::from_millis(900)).await;
    b.wait_served(&EIGHT).await;
    // Their tokens go: each is kept for its 400 ms grace period, then forgotten.
    drop(tokens);
    b.wait_served(&[]).await;
    // A robot that comes back is served again, with a new reasoner token.
    let _back = b.robots.liveliness().declare_token(keys::agent_alive("r3")).await.unwrap();
    b.send_graph("r3", 9).await;
    b.wait_served(&["r3"]).await;
    let stats = b.stop().await;
    assert_eq!((stats.robots, stats.robots_dropped, stats.robots_peak), (10, 9, 9), "{stats:?}");
    assert_eq!(stats.robots_refused, 0);
    assert!(stats.heuristic_latency.count >= 17, "{stats:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn at_most_max_robots_are_served_and_token_holders_take_idle_places() {
    let cfg = ServiceConfig { max_robots: 3, ..ServiceConfig::default() };
    let (b, _) = Bench::start(cfg, &[]).await;
    for id in ["t1", "t2", "t3", "t4", "t5"] {
        b.send_graph(id, 1).await;
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
    b.wait_served(&["t1", "t2", "t3"]).await;
    let _token = b.robots.liveliness().declare_token(keys::agent_alive("real")).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    b.send_graph("real", 1).await;
    // t1 has been idle longest of the token-less robots.
    b.wait_served(&["real", "t2", "t3"]).await;
    let stats = b.stop().await;
    assert_eq!((stats.robots_refused, stats.robots_dropped, stats.robots_peak), (2, 1, 3));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn descriptions_are_cached_up_to_four_per_robot_allowed() {
    let cfg = ServiceConfig { max_robots: 1, ..ServiceConfig::default() };
    let (b, _) = Bench::start(cfg, &[]).await;
    b.send_graph("r1", 1).await;
    for i in 0..6 {
        let d = format!("indoor office floor number {i}");
        let env = EnvironmentMsg { header: Header::new("r1", i + 1, 0), description: d };
        b.robots.put(keys::env("r1"), encode(&env).unwrap()).await.unwrap();
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let stats = b.stop().await;
    assert_eq!((stats.descriptions, stats.descriptions_uncached), (4, 2), "{stats:?}");
}

fn llm(url: &str, max_concurrent: usize) -> LlmConfig {
    LlmConfig {
        url: url.into(),
        model: "scripted".into(),
        timeout: Duration::from_secs(5),
        max_concurrent,
        ..LlmConfig::default()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn llm_requests_stay_within_max_concurrent_over_all_robots() {
    let server = Server::start(vec![Reply::Hang(Duration::from_millis(200))]).await;
    let cfg = ServiceConfig { llm: Some(llm(&server.url, 2)), ..ServiceConfig::default() };
    let (b, _tokens) = Bench::start(cfg, &EIGHT).await;
    for seq in 1..=3 {
        for id in EIGHT {
            b.send_graph(id, seq).await;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Every robot's request is answered in turn: 8 robots × (1 + its retry) at 2 at a time.
    let t0 = std::time::Instant::now();
    while server.requests() < 16 {
        assert!(t0.elapsed() < Duration::from_secs(15), "{} requests", server.requests());
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let stats = b.stop().await;
    let max = server.seen.lock().unwrap().max_in_flight;
    assert_eq!(max, 2, "8 robots asking, at most 2 requests in flight at once");
    // Counted on their answers (requests cut short at the stop are not).
    assert!(stats.llm.llm_calls >= 8, "{stats:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_departed_robots_llm_request_never_becomes_a_path() {
    let server = Server::start(vec![Reply::Hang(Duration::from_millis(1500))]).await;
    let cfg = ServiceConfig {
        llm: Some(llm(&server.url, 1)),
        robot_idle: Duration::from_millis(300),
        ..ServiceConfig::default()
    };
    let (b, tokens) = Bench::start(cfg, &["r1"]).await;
    let paths = b.robots.declare_subscriber(keys::path("r1")).await.unwrap();
    b.send_graph("r1", 1).await;
    let t0 = std::time::Instant::now();
    while server.requests() < 1 {
        assert!(t0.elapsed() < Duration::from_secs(5), "no LLM request");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    assert!(paths.recv_async().await.is_ok(), "the heuristic path of the graph");
    drop(tokens);
    b.wait_served(&[]).await;
    // Had the request not been cancelled, its (refused) answer would have been replaced by a
    // rule-fallback path within the next 1.5 s.
    tokio::time::sleep(Duration::from_millis(2500)).await;
    assert!(paths.try_recv().unwrap().is_none(), "a path for a robot that left");
    let stats = b.stop().await;
    assert_eq!((stats.robots_dropped, server.requests()), (1, 1), "{stats:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_back_within_its_grace_period_keeps_its_state() {
    let cfg = ServiceConfig { robot_idle: Duration::from_millis(1500), ..ServiceConfig::default() };
    let (b, mut tokens) = Bench::start(cfg, &["r1", "r2"]).await;
    b.send_graph("r1", 1).await;
    b.send_graph("r2", 1).await;
    b.wait_served(&["r1", "r2"]).await;
    // Both tokens go (as at a router restart); r1's comes back 300 ms later, r2's never.
    tokens.clear();
    tokio::time::sleep(Duration::from_millis(300)).await;
    b.wait_served(&["r1", "r2"]).await;
    let _back = b.robots.liveliness().declare_token(keys::agent_alive("r1")).await.unwrap();
    b.send_graph("r1", 2).await;
    tokio::time::sleep(Duration::from_millis(2000)).await;
    b.wait_served(&["r1"]).await;
    let stats = b.stop().await;
    // r1 was served once, not again: its state (episode memory) was the same all along.
    assert_eq!((stats.robots, stats.robots_resumed, stats.robots_dropped), (2, 1, 1), "{stats:?}");
    assert_eq!(stats.paths, 3, "{stats:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_failure_serving_one_robot_drops_only_that_robot() {
    let cfg = ServiceConfig { fault_robot: Some("bad".into()), ..ServiceConfig::default() };
    let (b, _tokens) = Bench::start(cfg, &["r1", "bad", "r2"]).await;
    let paths = b.robots.declare_subscriber("fare/*/path").await.unwrap();
    for seq in 1..=3 {
        for id in ["r1", "bad", "r2"] {
            b.send_graph(id, seq).await;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    b.wait_served(&["r1", "r2"]).await;
    let mut got = Vec::new();
    while let Ok(Some(p)) = paths.try_recv() {
        got.push(keys::robot_of(p.key_expr().as_str()).unwrap().to_string());
    }
    got.sort();
    assert_eq!(got, ["r1", "r1", "r1", "r2", "r2", "r2"]);
    let stats = b.stop().await;
    // Every graph of "bad" failed to be answered, and started it afresh.
    assert_eq!((stats.robot_errors, stats.robots_dropped, stats.robots), (3, 3, 5), "{stats:?}");
    assert_eq!(stats.paths, 6, "{stats:?}");
}

/// The "Visited nodes: […]" list of every path prompt the LLM server received, in order.
fn visited_in_prompts(server: &Server) -> Vec<String> {
    let seen = server.seen.lock().unwrap();
    let texts = seen.bodies.iter().map(|b| b.to_string());
    texts
        .filter_map(|t| {
            let start = t.find("Visited nodes: [")? + "Visited nodes: ".len();
            Some(t[start..start + t[start..].find(']')? + 1].to_string())
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restarted_agent_back_within_the_grace_period_starts_a_new_episode() {
    let server = Server::start(vec![Reply::Content(crate::util::path(&[0, 1, 2]), "stop")]).await;
    let cfg = ServiceConfig { llm: Some(llm(&server.url, 1)), ..ServiceConfig::default() };
    let (b, mut tokens) = Bench::start(cfg, &["r1"]).await;
    let put = |seq: u64, robot_node: u32| {
        let mut g = crate::util::graph(seq);
        g.robot_node = robot_node;
        b.robots.put(keys::graph("r1"), encode(&g).unwrap())
    };
    put(1, 0).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(2, 1).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    // The agent restarts: its token goes and comes back, its graphs are numbered from 1 again.
    tokens.clear();
    tokio::time::sleep(Duration::from_millis(200)).await;
    let _again = b.robots.liveliness().declare_token(keys::agent_alive("r1")).await.unwrap();
    put(1, 0).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let stats = b.stop().await;
    let visited = visited_in_prompts(&server);
    assert_eq!(visited.first().map(String::as_str), Some("[0]"), "{visited:?}");
    assert!(visited.iter().any(|v| v == "[1, 0]"), "the second graph's prompt: {visited:?}");
    assert_eq!(visited.last().map(String::as_str), Some("[0]"), "memory not reset: {visited:?}");
    assert_eq!((stats.robots, stats.robots_resumed), (1, 1), "{stats:?}");
}
