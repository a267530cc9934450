//! Many robots, one service, over two in-process Zenoh peers on loopback (the service's and
//! the robots'): robots are forgotten when their liveliness tokens go or, without a token,
//! when idle; the number served is bounded; LLM requests stay within `max_concurrent` over
//! all robots; a departed robot's LLM request never turns into a path.

use crate::util::{Reply, Server, graph};
use fare_protocol::codec::encode;
use fare_protocol::{EnvironmentMsg, GlobalGraphMsg, Header, keys};
use fare_reasoner::llm::LlmConfig;
use fare_reasoner::service::{ServiceConfig, ServiceStats, serve};
use std::collections::BTreeSet;
use std::time::Duration;
use tokio::sync::watch;
use tokio::task::JoinHandle;
use zenoh::Wait;

/// A peer session on loopback: listening on `port`, or connecting to it.
fn peer(listen: Option<u16>, connect: Option<u16>) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    let ep = |p: Option<u16>| p.map_or("[]".to_string(), |p| format!(r#"["tcp/127.0.0.1:{p}"]"#));
    for (k, v) in [
        ("mode", r#""peer""#.to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("listen/endpoints", ep(listen)),
        ("connect/endpoints", ep(connect)),
    ] {
        c.insert_json5(k, &v).unwrap();
    }
    zenoh::open(c).wait().unwrap()
}

struct Bench {
    robots: zenoh::Session,
    stop: watch::Sender<bool>,
    svc: JoinHandle<fare_reasoner::Result<ServiceStats>>,
}

impl Bench {
    /// The service on one peer, the robots' peer connected to it, and `tokens` declared
    /// before the service starts (its history must find them).
    async fn start(
        cfg: ServiceConfig,
        tokens: &[&str],
    ) -> (Bench, Vec<zenoh::liveliness::LivelinessToken>) {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let service = peer(Some(port), None);
        let robots = peer(None, Some(port));
        let mut held = Vec::new();
        for id in tokens {
            held.push(robots.liveliness().declare_token(keys::agent_alive(id)).await.unwrap());
        }
        tokio::time::sleep(Duration::from_millis(300)).await;
        let (stop, rx) = watch::channel(false);
        let svc = tokio::spawn(serve(service, cfg, rx));
        tokio::time::sleep(Duration::from_millis(300)).await;
        (Bench { robots, stop, svc }, held)
    }

    async fn send_graph(&self, id: &str, seq: u64) {
        let mut g: GlobalGraphMsg = graph(seq);
        g.header.robot_id = id.into();
        self.robots.put(keys::graph(id), encode(&g).unwrap()).await.unwrap();
    }

    /// Robots whose reasoner token `fare/<robot>/alive/reasoner` is live now.
    async fn served(&self) -> BTreeSet<String> {
        let replies = self.robots.liveliness().get("fare/*/alive/reasoner").await.unwrap();
        let mut out = BTreeSet::new();
        while let Ok(r) = replies.recv_async().await {
            if let Ok(s) = r.result() {
                out.insert(keys::robot_of(s.key_expr().as_str()).unwrap().to_string());
            }
        }
        out
    }

    /// Waits (at most 5 s) until exactly `want` are served.
    async fn wait_served(&self, want: &[&str]) {
        let want: BTreeSet<String> = want.iter().map(|s| s.to_string()).collect();
        let t0 = std::time::Instant::now();
        loop {
            let now = self.served().await;
            if now == want {
                return;
            }
            assert!(t0.elapsed() < Duration::from_secs(5), "served {now:?}, want {want:?}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    async fn stop(self) -> ServiceStats {
        self.stop.send(true).unwrap();
        tokio::time::timeout(Duration::from_secs(5), self.svc).await.unwrap().unwrap().unwrap()
    }
}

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
    let server = Server::start(vec![Reply::Hang(Duration::from_millis(800))]).await;
    let cfg = ServiceConfig { llm: Some(llm(&server.url, 1)), ..ServiceConfig::default() };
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
    // rule-fallback path within the next 800 ms.
    tokio::time::sleep(Duration::from_millis(1500)).await;
    assert!(paths.try_recv().unwrap().is_none(), "a path for a robot that left");
    let stats = b.stop().await;
    assert_eq!((stats.robots_dropped, server.requests()), (1, 1), "{stats:?}");
}
