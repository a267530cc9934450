//! The slow-thinking side of FARE: it subscribes to robots' global belief graphs and answers
//! with global paths.
//!
//! - [`heuristic`]: the built-in reasoner (strategy-conditioned ordering of unexplored global
//!   nodes, shortest path to the first), the default when no LLM is configured;
//! - [`service`]: the Zenoh loop serving many robots (`fare/*/graph` in, `fare/<robot>/path`
//!   out, liveliness `fare/<robot>/alive/reasoner`);
//! - [`strategy`]: environment characterisation and exploration strategy (the paper's
//!   schema), the deterministic rule table, and the heuristic weights a strategy sets;
//! - [`llm`]: the OpenAI-compatible LLM client, its server dialects, prompts, answer checks,
//!   graph reasoning with retry, and strategy generation;
//! - [`telemetry`]: LLM calls, refusals by reason, latencies, path sources;
//! - [`error`]: [`LlmError`](error::LlmError), why an LLM answer was lost or refused;
//! - [`config`]: the service's configuration file and the Zenoh session it opens.
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod config;
pub mod error;
pub mod heuristic;
pub mod llm;
pub mod service;
pub mod strategy;
pub mod telemetry;

/// The protocol version this service speaks.
pub fn protocol_version() -> u16 {
    fare_protocol::PROTOCOL_VERSION
}
