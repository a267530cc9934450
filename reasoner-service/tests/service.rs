//! The service loop with an LLM behind it, over one in-process Zenoh session: whatever the
//! LLM answers, every path published is valid for the graph it names, heuristic paths keep
//! coming while the LLM is slow, and the sources say who chose each path.

use crate::util::{Reply, Server, graph, path};
use fare_protocol::codec::{decode, encode};
use fare_protocol::{
    EnvironmentMsg, GlobalPathMsg, Header, PathSource, ReasonerStatusMsg, check_path_against_graph,
    keys,
};
use fare_reasoner::llm::LlmConfig;
use fare_reasoner::service::{ServiceConfig, ServiceStats, serve};
use std::time::Duration;
use zenoh::Wait;

fn session() -> zenoh::Session {
    let mut c = zenoh::Config::default();
    for (k, v) in
        [("mode", r#""peer""#), ("scouting/multicast/enabled", "false"), ("listen/endpoints", "[]")]
    {
        c.insert_json5(k, v).unwrap();
    }
    zenoh::open(c).wait().unwrap()
}

struct Run {
    paths: Vec<GlobalPathMsg>,
    statuses: Vec<ReasonerStatusMsg>,
    stats: ServiceStats,
}

/// Serves with an LLM answering `script`; publishes graphs 1..=n of [`graph`] every
/// `every`, optionally a description first; collects what the service published.
async fn run(
    script: Vec<Reply>,
    n: u64,
    every: Duration,
    description: Option<&str>,
    timeout_ms: u64,
) -> Run {
    let server = Server::start(script).await;
    let s = session();
    let cfg = ServiceConfig {
        llm: Some(LlmConfig {
            url: server.url.clone(),
            model: "scripted".into(),
            timeout: Duration::from_millis(timeout_ms),
            ..LlmConfig::default()
        }),
        status_period: Duration::from_millis(100),
        ..ServiceConfig::default()
    };
    let paths = s.declare_subscriber(keys::path("r1")).await.unwrap();
    let statuses = s.declare_subscriber(keys::reasoner_status("r1")).await.unwrap();
    let (tx, rx) = tokio::sync::watch::channel(false);
    let svc = tokio::spawn(serve(s.clone(), cfg, rx));
    tokio::time::sleep(Duration::from_millis(100)).await;
    if let Some(d) = description {
        let env = EnvironmentMsg { header: Header::new("r1", 1, 0), description: d.into() };
        s.put(keys::env("r1"), encode(&env).unwrap()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    for seq in 1..=n {
        s.put(keys::graph("r1"), encode(&graph(seq)).unwrap()).await.unwrap();
        tokio::time::sleep(every).await;
    }
    tokio::time::sleep(Duration::from_millis(timeout_ms + 400)).await;
    tx.send(true).unwrap();
    let stats = tokio::time::timeout(Duration::from_secs(5), svc).await.unwrap().unwrap().unwrap();
    let mut out = Run { paths: Vec::new(), statuses: Vec::new(), stats };
    while let Ok(Some(p)) = paths.try_recv() {
        out.paths.push(decode(&p.payload().to_bytes()).unwrap());
    }
    while let Ok(Some(p)) = statuses.try_recv() {
        out.statuses.push(decode(&p.payload().to_bytes()).unwrap());
    }
    out
}

fn assert_all_valid(r: &Run) {
    assert!(!r.paths.is_empty());
    for p in &r.paths {
        let g = graph(p.graph_seq);
        check_path_against_graph(p, &g)
            .unwrap_or_else(|e| panic!("invalid path published: {e}: {p:?}"));
    }
}

fn count(r: &Run, s: PathSource) -> usize {
    r.paths.iter().filter(|p| p.source == s).count()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn llm_paths_replace_heuristic_ones_when_valid() {
    let r = run(
        vec![Reply::Content(path(&[0, 1, 2, 3, 4]), "stop")],
        3,
        Duration::from_millis(150),
        None,
        800,
    )
    .await;
    assert_all_valid(&r);
    assert!(count(&r, PathSource::Heuristic) >= 3, "a heuristic path per graph");
    assert!(count(&r, PathSource::Llm) >= 1);
    let llm = r.paths.iter().find(|p| p.source == PathSource::Llm).unwrap();
    assert_eq!(llm.nodes, vec![0, 1, 2, 3, 4]);
    assert_eq!(count(&r, PathSource::RuleFallback), 0);
    assert!(r.stats.llm.llm_calls >= 1 && r.stats.llm.llm_valid >= 1);
    let last = r.statuses.last().expect("reasoner status published");
    assert!(last.llm_calls >= 1 && last.paths_llm >= 1 && last.latency_ms_max > 0.0);
    assert!(last.prompt_tokens >= 321);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_of_bad_answer_falls_back_to_the_heuristic() {
    for (name, script) in [
        ("unknown id", vec![Reply::Content(path(&[0, 1, 77]), "stop")]),
        ("explored target", vec![Reply::Content(path(&[0, 1, 5]), "stop")]),
        ("wrong start", vec![Reply::Content(path(&[3, 4]), "stop")]),
        ("truncated", vec![Reply::Content(r#"{"path": [0,"#.into(), "length")]),
        ("http 500", vec![Reply::Status(500, "boom".into())]),
        ("prose only", vec![Reply::Content("Go north.".into(), "stop")]),
    ] {
        let r = run(script, 2, Duration::from_millis(100), None, 800).await;
        assert_all_valid(&r);
        assert_eq!(count(&r, PathSource::Llm), 0, "{name}");
        assert!(count(&r, PathSource::RuleFallback) >= 1, "{name}: {:?}", r.paths);
        assert!(r.stats.llm.rejected.values().sum::<u64>() >= 1, "{name}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hanging_llm_never_blocks_heuristic_paths() {
    // The LLM takes longer than the whole run of graphs: every graph still gets its path.
    let r =
        run(vec![Reply::Hang(Duration::from_secs(30))], 5, Duration::from_millis(100), None, 1200)
            .await;
    assert_all_valid(&r);
    assert!(count(&r, PathSource::Heuristic) >= 5, "{:?}", r.paths);
    assert!(r.stats.llm.llm_timeouts >= 1);
    assert!(count(&r, PathSource::RuleFallback) >= 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_description_is_characterised_and_sets_the_strategy() {
    // The LLM answers the characterisation with nonsense: the rule table is used and named.
    let r = run(
        vec![Reply::Content("{}".into(), "stop")],
        2,
        Duration::from_millis(150),
        Some("indoor warehouse composed of densely arranged box stacks forming narrow aisles"),
        800,
    )
    .await;
    assert_all_valid(&r);
    assert_eq!(r.stats.descriptions, 1);
    assert!(r.paths.iter().all(|p| p.strategy.contains("rules: ")), "{:?}", r.paths[0].strategy);
    assert!(r.stats.llm.rejected.get("schema").copied().unwrap_or(0) >= 2);
}
