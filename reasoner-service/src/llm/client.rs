//! [`LlmClient`]: one OpenAI-compatible endpoint over HTTP(S), shared by every robot.
//!
//! reqwest with rustls (no OpenSSL). Every request has a connect timeout and a total timeout,
//! and [`LlmClient::chat_before`] also an overall deadline, shared by the calls of one
//! exchange (a question and its retry, a characterisation and its strategy), so an endpoint
//! that accepts and never answers costs one deadline, not one timeout per call. A request
//! always sets `max_tokens`, and waits for a slot of the endpoint's semaphore first, so that
//! many robots sharing one server (one Jetson, one GPU) queue instead of piling up; the slot
//! is held until the HTTP exchange is over, even when the caller stops waiting for it. The API
//! key, if any, comes from the environment variable the config names and is sent as a bearer
//! token.

use super::LlmConfig;
use super::dialect::RawAnswer;
use crate::error::{Error, LlmError};
use serde_json::Value;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::Semaphore;

/// The outcome of one HTTP call.
#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    /// From sending the request to having the whole body (queueing for a slot excluded).
    pub latency: Duration,
    /// Bytes of the prompt messages sent.
    pub prompt_bytes: usize,
    /// The answer, or why there is none.
    pub answer: Result<RawAnswer, LlmError>,
}

/// The error of a request that got no answer within `limit`.
fn timeout(limit: Duration) -> LlmError {
    LlmError::Timeout { timeout_ms: limit.as_millis() as u64 }
}

/// A client of one LLM endpoint; cheap to clone (clones share the connection pool and the
/// concurrency limit).
#[derive(Debug, Clone)]
pub struct LlmClient {
    http: reqwest::Client,
    cfg: Arc<LlmConfig>,
    endpoint: String,
    slots: Arc<Semaphore>,
    api_key: Option<String>,
}

impl LlmClient {
    /// A client for `cfg`.
    ///
    /// # Errors
    /// [`Error::ConfigValue`] when the URL is not http(s) or there is no model name,
    /// [`Error::HttpClient`] when the HTTP client cannot be built.
    pub fn new(cfg: LlmConfig) -> Result<Self, Error> {
        cfg.check("LLM config")?;
        let http = reqwest::Client::builder()
            .connect_timeout(cfg.connect_timeout)
            .timeout(cfg.timeout)
            .build()
            .map_err(Error::HttpClient)?;
        let api_key = std::env::var(&cfg.api_key_env).ok().filter(|k| !k.is_empty());
        Ok(Self {
            http,
            endpoint: cfg.dialect.endpoint(&cfg.url),
            slots: Arc::new(Semaphore::new(cfg.max_concurrent.max(1))),
            api_key,
            cfg: Arc::new(cfg),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LlmConfig {
        &self.cfg
    }

    /// The URL requests go to.
    pub fn endpoint(&self) -> &str {
        &self.endpoint
    }

    /// Sends one chat request (`messages` as (role, content)) constrained by `schema`, under
    /// the per-request timeout alone.
    pub async fn chat(
        &self,
        messages: &[(String, String)],
        name: &str,
        schema: &Value,
        max_tokens: u32,
    ) -> Completion {
        self.chat_before(messages, name, schema, max_tokens, None).await
    }

    /// The instant by which an exchange starting now must be over ([`LlmConfig::deadline`]).
    pub fn deadline_from_now(&self) -> Instant {
        Instant::now() + self.cfg.deadline
    }

    /// As [`chat`](Self::chat), and over by `deadline` too: the request gets the per-request
    /// timeout or the time left, whichever is shorter, and none is sent when no time is left.
    pub async fn chat_before(
        &self,
        messages: &[(String, String)],
        name: &str,
        schema: &Value,
        max_tokens: u32,
        deadline: Option<Instant>,
    ) -> Completion {
        let prompt_bytes = messages.iter().map(|(_, c)| c.len()).sum();
        let body = self.cfg.dialect.body(
            &self.cfg.model,
            messages,
            name,
            schema,
            max_tokens,
            self.cfg.temperature,
        );
        // A closed semaphore cannot happen (it is never closed); treat it as a transport error.
        let Ok(slot) = self.slots.clone().acquire_owned().await else {
            return Completion {
                latency: Duration::ZERO,
                prompt_bytes,
                answer: Err(LlmError::Transport("endpoint closed".into())),
            };
        };
        let t0 = Instant::now();
        let limit = match deadline {
            Some(d) => self.cfg.timeout.min(d.saturating_duration_since(t0)),
            None => self.cfg.timeout,
        };
        if limit.is_zero() {
            let timeout_ms = self.cfg.deadline.as_millis() as u64;
            return Completion {
                latency: Duration::ZERO,
                prompt_bytes,
                answer: Err(LlmError::Timeout { timeout_ms }),
            };
        }
        // The request runs in its own task, which holds the slot until the exchange is over:
        // a caller that gives up (a robot gone, a newer graph) drops only its wait, so the
        // server never has more than `max_concurrent` of our requests open. reqwest's own
        // timeout covers the request; this one guards the whole exchange.
        let guard = limit + Duration::from_millis(250);
        let this = self.clone();
        let exchange = tokio::spawn(async move {
            let answer =
                match tokio::time::timeout(guard, this.send(&body, max_tokens, limit)).await {
                    Ok(a) => a,
                    Err(_) => Err(timeout(limit)),
                };
            drop(slot);
            answer
        });
        let answer = exchange
            .await
            .unwrap_or_else(|e| Err(LlmError::Transport(format!("request task failed: {e}"))));
        Completion { latency: t0.elapsed(), prompt_bytes, answer }
    }

    async fn send(
        &self,
        body: &Value,
        max_tokens: u32,
        limit: Duration,
    ) -> Result<RawAnswer, LlmError> {
        let mut req = self.http.post(&self.endpoint).json(body).timeout(limit);
        if let Some(key) = &self.api_key {
            req = req.bearer_auth(key);
        }
        let classify = |e: reqwest::Error| {
            if e.is_timeout() { timeout(limit) } else { LlmError::Transport(e.to_string()) }
        };
        let resp = req.send().await.map_err(classify)?;
        let status = resp.status();
        let text = resp.text().await.map_err(classify)?;
        if !status.is_success() {
            let mut end = text.len().min(300);
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            return Err(LlmError::Http { status: status.as_u16(), body: text[..end].to_string() });
        }
        let json: Value = serde_json::from_str(&text)
            .map_err(|e| LlmError::BadResponse(format!("body is not JSON: {e}")))?;
        let raw = self.cfg.dialect.parse(&json)?;
        if raw.truncated {
            return Err(LlmError::Truncated { max_tokens });
        }
        Ok(raw)
    }
}
