//! The slow-thinking side of FARE: it subscribes to robots' global belief graphs and answers
//! with global paths.
//!
//! The pure core, always built (no Zenoh, no async runtime, no HTTP), is what the robot agent
//! runs inline in its own decision loop:
//!
//! - [`heuristic`]: the built-in reasoner (strategy-conditioned tour over the unexplored global
//!   nodes, shortest path to its first stop) and the episode [`Memory`](heuristic::Memory);
//! - [`strategy`]: environment characterisation and exploration strategy (the paper's
//!   schema), the deterministic rule table, and the heuristic weights a strategy sets;
//! - [`tour`]: open tours over a few stops (the order the heuristic finishes them in);
//! - [`reply`]: a path as a checked path message — the heuristic's whole answer to a graph;
//! - [`error`]: [`Error`] (a bad config, a Zenoh failure) and
//!   [`LlmError`](error::LlmError), why an LLM answer was lost or refused.
//!
//! The service around it (cargo feature `service`, on by default; the `reasoner-service`
//! binary needs it):
//!
//! - [`service`]: the Zenoh loop serving many robots (`fare/*/graph` in, `fare/<robot>/path`
//!   out, liveliness `fare/<robot>/alive/reasoner`);
//! - [`fleet`]: the robots served, bounded, kept for a grace period when their liveliness
//!   token goes, forgotten when idle without one;
//! - [`llm`]: the OpenAI-compatible LLM client, its server dialects, prompts, answer checks,
//!   graph reasoning with retry, and strategy generation;
//! - [`telemetry`]: LLM calls, refusals by reason, latencies, path sources, per robot;
//! - [`metrics`]: the service-wide counters and histograms of a Prometheus scrape;
//! - [`health`]: whether the Zenoh session is open and the serve loop turns;
//! - [`http`]: the operator's endpoint, `GET /healthz` and `GET /metrics`;
//! - [`notify`]: systemd readiness, watchdog and status (`sd_notify`);
//! - [`config`]: the service's configuration file and the Zenoh session it opens.
//!
//! ```
//! use fare_protocol::{GlobalGraphMsg, GraphEdge, GraphNode, Header};
//! use fare_reasoner::heuristic::{HeuristicWeights, Memory};
//! let node = |id, explored| GraphNode { id, x: id as f64, y: 0.0, utility: 5, explored, members: 1 };
//! let graph = GlobalGraphMsg {
//!     header: Header::new("r1", 1, 0),
//!     robot_node: 0,
//!     nodes: vec![node(0, true), node(1, true), node(2, false)],
//!     edges: vec![GraphEdge { a: 0, b: 1, cost_m: 1.0 }, GraphEdge { a: 1, b: 2, cost_m: 1.0 }],
//! };
//! let w = HeuristicWeights::default();
//! let path = fare_reasoner::reply::answer(&graph, &Memory::default(), &w, "default", 1, 0).unwrap();
//! assert_eq!(path.nodes, vec![0, 1, 2]);
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

#[cfg(feature = "service")]
pub mod config;
pub mod error;
#[cfg(feature = "service")]
pub mod fleet;
#[cfg(feature = "service")]
pub mod health;
pub mod heuristic;
#[cfg(feature = "service")]
pub mod http;
#[cfg(feature = "service")]
pub mod llm;
#[cfg(feature = "service")]
pub mod metrics;
#[cfg(feature = "service")]
pub mod notify;
pub mod reply;
#[cfg(feature = "service")]
pub mod service;
pub mod strategy;
#[cfg(feature = "service")]
pub mod telemetry;
pub mod tour;

pub use error::{Error, Result};

/// The protocol version this service speaks.
pub fn protocol_version() -> u16 {
    fare_protocol::PROTOCOL_VERSION
}
