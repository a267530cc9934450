//! The LLM side of the reasoner: an OpenAI-compatible client and the two things FARE asks of
//! the model.
//!
//! - [`client`]: [`LlmClient`], one HTTP endpoint (reqwest, rustls), connect and total
//!   timeouts, bounded concurrency shared by every robot, API key from the environment;
//! - [`dialect`]: the request and response shapes of each server family ([`Dialect`]);
//! - [`prompt`]: the prompts and JSON schemas (graph reasoning, characterisation, strategy),
//!   bounded in size however large the map grows;
//! - [`answer`]: cleaning (`<think>` blocks, prose, code fences) and checking an answer
//!   against the graph it is for;
//! - [`reason`]: graph reasoning — ask, check, one retry with the error, else give up (the
//!   caller then uses the heuristic);
//! - [`generate`]: characterisation and strategy for a description, falling back to the rule
//!   table.

pub mod answer;
pub mod client;
pub mod dialect;
pub mod generate;
pub mod prompt;
pub mod reason;

pub use client::{Completion, LlmClient};
pub use dialect::Dialect;
pub use generate::generate;
pub use reason::{PathAnswer, ask_path};

use crate::error::Error;
use std::time::Duration;

/// How to reach and use one LLM endpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct LlmConfig {
    /// Base URL of the server, e.g. `http://127.0.0.1:8000` (a trailing `/v1` is accepted).
    pub url: String,
    /// Model name as the server knows it (e.g. `Qwen/Qwen3-14B`, `qwen3:14b`).
    pub model: String,
    /// Request/response shape.
    pub dialect: Dialect,
    /// Environment variable holding the API key (sent as a bearer token when set).
    pub api_key_env: String,
    /// Limit on establishing the TCP (and TLS) connection.
    pub connect_timeout: Duration,
    /// Limit on one whole request, from sending to the last byte of the answer.
    pub timeout: Duration,
    /// Limit on one whole exchange — a path question and its retry, or a characterisation and
    /// the strategy that follows — however many requests it takes.
    pub deadline: Duration,
    /// `max_tokens` of a graph-reasoning answer.
    pub max_tokens_path: u32,
    /// `max_tokens` of a characterisation or strategy answer.
    pub max_tokens_strategy: u32,
    /// Sampling temperature.
    pub temperature: f64,
    /// Requests in flight at once on this endpoint, over all robots (≥ 1).
    pub max_concurrent: usize,
    /// Whether two consecutive path nodes that are not adjacent may be joined by the shortest
    /// path between them (the LLM picks waypoints, Dijkstra walks them); off = refused.
    pub join_hops: bool,
    /// Least time between two graph-reasoning requests for one robot (0 = as soon as the
    /// previous answer is in).
    pub min_interval: Duration,
}

impl LlmConfig {
    /// Checks what a client needs: an http(s) URL with a host and a model name; `origin` (a
    /// file, or `command line`) names where they came from in the error.
    ///
    /// # Errors
    /// [`Error::ConfigValue`] naming `llm.url` or `llm.model`.
    pub fn check(&self, origin: &str) -> Result<(), Error> {
        let bad = |key: &str, problem: String| Error::ConfigValue {
            origin: origin.to_string(),
            key: key.to_string(),
            problem,
        };
        if !(self.url.starts_with("http://") || self.url.starts_with("https://")) {
            return Err(bad(
                "llm.url",
                format!("must start with http:// or https://, got {:?}", self.url),
            ));
        }
        if !reqwest::Url::parse(&self.url)
            .is_ok_and(|u| u.host_str().is_some_and(|h| !h.is_empty()))
        {
            return Err(bad(
                "llm.url",
                format!(
                    "must be a URL with a host, e.g. http://127.0.0.1:8000, got {:?}",
                    self.url
                ),
            ));
        }
        if self.model.is_empty() {
            return Err(bad(
                "llm.model",
                "is missing: an LLM url needs a model name (llm.model or --model)".into(),
            ));
        }
        Ok(())
    }
}

impl Default for LlmConfig {
    fn default() -> Self {
        Self {
            url: String::new(),
            model: String::new(),
            dialect: Dialect::OpenAi,
            api_key_env: "FARE_LLM_API_KEY".into(),
            connect_timeout: Duration::from_secs(3),
            timeout: Duration::from_secs(45),
            deadline: Duration::from_secs(60),
            max_tokens_path: 160,
            max_tokens_strategy: 400,
            temperature: 0.2,
            max_concurrent: 1,
            join_hops: true,
            min_interval: Duration::ZERO,
        }
    }
}
