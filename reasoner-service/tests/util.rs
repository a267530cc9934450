//! A scripted OpenAI-compatible server (axum, in-process on a free loopback port), graph
//! fixtures, and a [`Bench`]: the service on one Zenoh peer, robots on another.

use axum::Router;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use fare_protocol::codec::encode;
use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header, keys};
use fare_reasoner::service::{Monitor, ServiceConfig, ServiceStats, serve_with};
use serde_json::{Value, json};
use std::collections::{BTreeSet, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::watch;
use tokio::task::JoinHandle;
use zenoh::Wait;

/// One scripted reply.
#[derive(Debug, Clone)]
pub enum Reply {
    /// 200 with this message content and finish reason.
    Content(String, &'static str),
    /// This status and body.
    Status(u16, String),
    /// Wait this long, then answer `{"path": []}` (for timeouts).
    Hang(Duration),
    /// 200 with an Ollama native body.
    Ollama(String),
}

/// What the server saw.
#[derive(Debug, Default)]
pub struct Seen {
    /// Request bodies, in order.
    pub bodies: Vec<Value>,
    /// Paths requested.
    pub paths: Vec<String>,
    /// Authorization headers.
    pub auth: Vec<Option<String>>,
    /// Requests in flight now, and the most at once.
    pub in_flight: usize,
    /// Most requests in flight at once.
    pub max_in_flight: usize,
}

#[derive(Clone)]
struct Shared {
    script: Arc<Mutex<VecDeque<Reply>>>,
    seen: Arc<Mutex<Seen>>,
}

/// A running scripted server; the last reply repeats when the script runs out.
pub struct Server {
    /// Base URL, `http://127.0.0.1:PORT`.
    pub url: String,
    /// What it saw.
    pub seen: Arc<Mutex<Seen>>,
}

async fn reply(
    State(s): State<Shared>,
    headers: HeaderMap,
    uri: axum::http::Uri,
    body: String,
) -> Response {
    let body: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
    let r = {
        let mut q = s.script.lock().unwrap();
        if q.len() > 1 { q.pop_front().unwrap() } else { q.front().cloned().unwrap() }
    };
    {
        let mut seen = s.seen.lock().unwrap();
        seen.bodies.push(body);
        seen.paths.push(uri.path().to_string());
        seen.auth
            .push(headers.get("authorization").and_then(|v| v.to_str().ok()).map(String::from));
        seen.in_flight += 1;
        seen.max_in_flight = seen.max_in_flight.max(seen.in_flight);
    }
    let out = match r {
        Reply::Content(content, finish) => {
            tokio::time::sleep(Duration::from_millis(30)).await;
            axum::Json(json!({
                "choices": [{"index": 0, "message": {"role": "assistant", "content": content},
                             "finish_reason": finish}],
                "usage": {"prompt_tokens": 321, "completion_tokens": 12}
            }))
            .into_response()
        }
        Reply::Status(code, body) => (StatusCode::from_u16(code).unwrap(), body).into_response(),
        Reply::Hang(d) => {
            tokio::time::sleep(d).await;
            axum::Json(json!({"choices": [{"message": {"content": "{\"path\": []}"}, "finish_reason": "stop"}]}))
                .into_response()
        }
        Reply::Ollama(content) => axum::Json(json!({
            "message": {"role": "assistant", "content": content}, "done": true,
            "done_reason": "stop", "prompt_eval_count": 100, "eval_count": 9
        }))
        .into_response(),
    };
    s.seen.lock().unwrap().in_flight -= 1;
    out
}

impl Server {
    /// Starts a server answering with `script`, in order.
    pub async fn start(script: Vec<Reply>) -> Server {
        let shared = Shared {
            script: Arc::new(Mutex::new(script.into())),
            seen: Arc::new(Mutex::new(Seen::default())),
        };
        let seen = shared.seen.clone();
        let app = Router::new()
            .route("/v1/chat/completions", post(reply))
            .route("/api/chat", post(reply))
            .with_state(shared);
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let url = format!("http://{}", listener.local_addr().unwrap());
        tokio::spawn(async move {
            let _ = axum::serve(listener, app).await;
        });
        Server { url, seen }
    }

    /// Requests received.
    pub fn requests(&self) -> usize {
        self.seen.lock().unwrap().bodies.len()
    }
}

/// A path answer's content.
pub fn path(ids: &[u32]) -> String {
    json!({ "path": ids }).to_string()
}

/// 0 – 1 – 2 – 3 – 4 along x, 5 m apart, with a branch 1 – 5; the robot at 0; 0, 1 and 5
/// explored.
pub fn graph(seq: u64) -> GlobalGraphMsg {
    let node = |id: u32, x: f64, y: f64, explored: bool| GraphNode {
        id,
        x,
        y,
        utility: if explored { 0 } else { 10 + id },
        explored,
        members: 3,
    };
    GlobalGraphMsg {
        header: Header::new("r1", seq, 1_767_225_600_000),
        robot_node: 0,
        nodes: vec![
            node(0, 0.0, 0.0, true),
            node(1, 5.0, 0.0, true),
            node(2, 10.0, 0.0, false),
            node(3, 15.0, 0.0, false),
            node(4, 20.0, 0.0, false),
            node(5, 5.0, 5.0, true),
        ],
        edges: vec![
            GraphEdge { a: 0, b: 1, cost_m: 5.0 },
            GraphEdge { a: 1, b: 2, cost_m: 5.0 },
            GraphEdge { a: 2, b: 3, cost_m: 5.0 },
            GraphEdge { a: 3, b: 4, cost_m: 5.0 },
            GraphEdge { a: 1, b: 5, cost_m: 5.0 },
        ],
    }
}

/// A peer session on loopback: listening on `port`, or connecting to it.
pub fn peer(listen: Option<u16>, connect: Option<u16>) -> zenoh::Session {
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

/// The service on one peer, the robots on another connected to it.
pub struct Bench {
    /// The robots' session.
    pub robots: zenoh::Session,
    /// The service's session.
    pub service: zenoh::Session,
    stop: watch::Sender<bool>,
    svc: JoinHandle<fare_reasoner::Result<ServiceStats>>,
}

impl Bench {
    /// The service on one peer, the robots' peer connected to it, and `tokens` declared
    /// before the service starts (its history must find them).
    pub async fn start(
        cfg: ServiceConfig,
        tokens: &[&str],
    ) -> (Bench, Vec<zenoh::liveliness::LivelinessToken>) {
        Self::start_monitored(cfg, tokens, Monitor::default()).await
    }

    /// As [`start`](Self::start), the service reporting to `monitor`.
    pub async fn start_monitored(
        cfg: ServiceConfig,
        tokens: &[&str],
        monitor: Monitor,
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
        let svc = tokio::spawn(serve_with(service.clone(), cfg, rx, monitor));
        tokio::time::sleep(Duration::from_millis(300)).await;
        (Bench { robots, service, stop, svc }, held)
    }

    /// Publishes [`graph`]`(seq)` as robot `id`'s.
    pub async fn send_graph(&self, id: &str, seq: u64) {
        let mut g: GlobalGraphMsg = graph(seq);
        g.header.robot_id = id.into();
        self.robots.put(keys::graph(id), encode(&g).unwrap()).await.unwrap();
    }

    /// Robots whose reasoner token `fare/<robot>/alive/reasoner` is live now.
    pub async fn served(&self) -> BTreeSet<String> {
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
    pub async fn wait_served(&self, want: &[&str]) {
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

    /// Stops the service; its stats.
    pub async fn stop(self) -> ServiceStats {
        // The service may have stopped already (its session closed).
        let _ = self.stop.send(true);
        tokio::time::timeout(Duration::from_secs(5), self.svc).await.unwrap().unwrap().unwrap()
    }
}
