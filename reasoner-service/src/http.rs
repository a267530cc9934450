//! The operator's HTTP endpoint (`--metrics-listen ADDR`, off by default): what a Prometheus
//! scrape, a load balancer or a person with `curl` asks the service.
//!
//! - `GET /healthz`: `200 ok: serving N robots; zenoh: R routers, P peers` while
//!   [`Health::check`] passes, else `503 unavailable: <reason>`;
//! - `GET /metrics`: [`Metrics`] in the Prometheus text format 0.0.4, or as OpenMetrics text
//!   when the request's `Accept` names `application/openmetrics-text` (as Prometheus does).
//!
//! Plain HTTP/1.1 with no authentication: bind it to loopback (the unit file's
//! `127.0.0.1:9464`) or a management network, never to where robots or the internet reach.

use crate::health::Health;
use crate::metrics::{Metrics, OPENMETRICS_CONTENT_TYPE, PROMETHEUS_CONTENT_TYPE};
use axum::Router;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use std::sync::Arc;
use tokio::sync::watch;

#[derive(Clone)]
struct Shared {
    metrics: Arc<Metrics>,
    health: Arc<Health>,
}

async fn healthz(State(s): State<Shared>) -> Response {
    let text = |status, body: String| {
        (status, [(header::CONTENT_TYPE, "text/plain; charset=utf-8")], body + "\n").into_response()
    };
    match s.health.check() {
        Ok(summary) => {
            let (mut routers, mut peers) = (0, 0);
            if let Some(session) = s.health.session() {
                let info = session.info();
                routers = info.routers_zid().await.count();
                peers = info.peers_zid().await.count();
            }
            text(StatusCode::OK, format!("ok: {summary}; zenoh: {routers} routers, {peers} peers"))
        }
        Err(reason) => text(StatusCode::SERVICE_UNAVAILABLE, format!("unavailable: {reason}")),
    }
}

async fn metrics(State(s): State<Shared>, headers: HeaderMap) -> Response {
    let openmetrics = headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .any(|v| v.contains("application/openmetrics-text"));
    let (body, content_type) = if openmetrics {
        (s.metrics.encode_openmetrics(), OPENMETRICS_CONTENT_TYPE)
    } else {
        (s.metrics.encode_prometheus(), PROMETHEUS_CONTENT_TYPE)
    };
    ([(header::CONTENT_TYPE, content_type)], body).into_response()
}

/// Serves `/healthz` and `/metrics` on `listener` until `shutdown` turns true (or its
/// sender is dropped).
///
/// # Errors
/// The listener failed while accepting connections.
pub async fn serve_http(
    listener: tokio::net::TcpListener,
    metrics: Arc<Metrics>,
    health: Arc<Health>,
    mut shutdown: watch::Receiver<bool>,
) -> std::io::Result<()> {
    let app = Router::new()
        .route("/healthz", get(healthz))
        .route("/metrics", get(self::metrics))
        .with_state(Shared { metrics, health });
    axum::serve(listener, app)
        .with_graceful_shutdown(async move {
            while !*shutdown.borrow_and_update() {
                if shutdown.changed().await.is_err() {
                    break;
                }
            }
        })
        .await
}
