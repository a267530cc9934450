//! A scripted OpenAI-compatible server (axum, in-process on a free loopback port) and graph
//! fixtures.

use axum::Router;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header};
use serde_json::{Value, json};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;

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
