//! What an operator asks a running service, over HTTP (`/healthz`, `/metrics`) on an
//! in-process listener: health follows the Zenoh session, and the counters follow what the
//! robots sent.

use crate::util::{Bench, graph};
use fare_protocol::codec::encode;
use fare_protocol::keys;
use fare_reasoner::http::serve_http;
use fare_reasoner::service::{Monitor, ServiceConfig};
use std::time::Duration;
use tokio::sync::watch;

/// Serves `monitor` on a free loopback port; its base URL and the stop sender.
async fn listen(monitor: &Monitor) -> (String, watch::Sender<bool>) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    let (tx, rx) = watch::channel(false);
    tokio::spawn(serve_http(listener, monitor.metrics.clone(), monitor.health.clone(), rx));
    (url, tx)
}

/// GET `url`: status and body.
async fn get(url: &str) -> (u16, String) {
    let r = reqwest::get(url).await.unwrap();
    (r.status().as_u16(), r.text().await.unwrap())
}

/// The value of the sample line `name{labels}` in a Prometheus text body.
fn sample(body: &str, series: &str) -> f64 {
    body.lines()
        .find_map(|l| l.strip_prefix(series)?.strip_prefix(' ')?.parse().ok())
        .unwrap_or_else(|| panic!("no {series} in:\n{body}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthz_is_200_while_serving_and_503_once_the_zenoh_session_is_closed() {
    let monitor = Monitor::default();
    let (url, _stop) = listen(&monitor).await;
    let (b, _tokens) = Bench::start_monitored(ServiceConfig::default(), &["r1"], monitor).await;
    b.send_graph("r1", 1).await;
    b.wait_served(&["r1"]).await;
    let (status, body) = get(&format!("{url}/healthz")).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(body, "ok: serving 1 robots; zenoh: 0 routers, 1 peers\n");
    b.service.close().await.unwrap();
    let (status, body) = get(&format!("{url}/healthz")).await;
    assert_eq!(status, 503, "{body}");
    assert!(body.starts_with("unavailable: ") && body.contains("Zenoh session"), "{body}");
    assert_eq!(get(&format!("{url}/nothing")).await.0, 404);
    let stats = b.stop().await;
    assert_eq!(stats.paths, 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_count_what_the_robots_sent() {
    let monitor = Monitor::default();
    let (url, _stop) = listen(&monitor).await;
    let cfg = ServiceConfig { max_robots: 2, ..ServiceConfig::default() };
    let (b, _tokens) = Bench::start_monitored(cfg, &["r1", "r2"], monitor).await;
    for seq in 1..=3 {
        for id in ["r1", "r2", "extra"] {
            b.send_graph(id, seq).await;
        }
    }
    b.robots.put(keys::graph("r1"), vec![1u8, 2, 3]).await.unwrap();
    let mut wrong = graph(4);
    wrong.header.robot_id = "r2".into();
    b.robots.put(keys::graph("r1"), encode(&wrong).unwrap()).await.unwrap();
    b.wait_served(&["r1", "r2"]).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    let (status, m) = get(&format!("{url}/metrics")).await;
    assert_eq!(status, 200);
    assert_eq!(sample(&m, "fare_reasoner_graphs_received_total"), 9.0, "{m}");
    assert_eq!(sample(&m, "fare_reasoner_paths_published_total{source=\"heuristic\"}"), 6.0);
    assert_eq!(sample(&m, "fare_reasoner_heuristic_answer_duration_seconds_count"), 6.0);
    assert_eq!(sample(&m, "fare_reasoner_robots_refused_total"), 3.0);
    assert_eq!(sample(&m, "fare_reasoner_robots"), 2.0);
    assert_eq!(sample(&m, "fare_reasoner_robots_served_total"), 2.0);
    let rejected = "fare_reasoner_payloads_rejected_total";
    assert_eq!(sample(&m, &format!("{rejected}{{topic=\"graph\",reason=\"malformed\"}}")), 1.0);
    assert_eq!(
        sample(&m, &format!("{rejected}{{topic=\"graph\",reason=\"robot_id_mismatch\"}}")),
        1.0
    );
    let stats = b.stop().await;
    assert_eq!((stats.graphs, stats.paths, stats.rejected), (9, 6, 2), "{stats:?}");
}
