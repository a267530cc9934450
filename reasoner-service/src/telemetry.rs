//! What the reasoner counts per robot: LLM calls, refused answers by reason, retries,
//! timeouts, latency percentiles, token counts and the source of every published path. It is
//! published as a [`ReasonerStatusMsg`] on `fare/<robot>/status/reasoner`, logged, and printed
//! as JSON when the service stops.

use crate::error::LlmError;
use crate::llm::PathAnswer;
use fare_protocol::{Header, PathSource, ReasonerStatusMsg, RejectCount};
use serde::Serialize;
use std::collections::{BTreeMap, VecDeque};

/// Latencies kept for the percentiles (the most recent ones).
const LATENCIES_KEPT: usize = 1024;

/// Counters of one robot (or, summed, of the whole service). The fields shared with
/// [`ReasonerStatusMsg`] mean the same there; [`to_msg`](Self::to_msg) copies them.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Telemetry {
    /// Requests to the LLM, strategy ones and retries counted too.
    pub llm_calls: u64,
    /// Path answers accepted.
    pub llm_valid: u64,
    /// Exchanges that needed their one retry.
    pub llm_retries: u64,
    /// Requests that ran out of time.
    pub llm_timeouts: u64,
    /// Sum of `usage.prompt_tokens` (or Ollama's `prompt_eval_count`).
    pub prompt_tokens: u64,
    /// Sum of `usage.completion_tokens` (or Ollama's `eval_count`).
    pub completion_tokens: u64,
    /// Largest graph-reasoning prompt sent, bytes.
    pub prompt_bytes_max: usize,
    /// Hops of valid answers that were joined by the shortest path.
    pub joined_hops: u64,
    /// Valid LLM paths dropped because the robot's newest graph no longer had their target
    /// unexplored.
    pub llm_stale: u64,
    /// Published paths with source [`PathSource::Llm`].
    pub paths_llm: u64,
    /// Published paths with source [`PathSource::Heuristic`].
    pub paths_heuristic: u64,
    /// Published paths with source [`PathSource::RuleFallback`].
    pub paths_rule_fallback: u64,
    /// Refused or lost answers by reason (every refused attempt, retries included).
    pub rejected: BTreeMap<String, u64>,
    /// Latency percentiles over the last 1024 calls, milliseconds: median,
    pub latency_ms_p50: f64,
    /// 95th percentile,
    pub latency_ms_p95: f64,
    /// and the slowest.
    pub latency_ms_max: f64,
    #[serde(skip)]
    latencies_ms: VecDeque<f64>,
}

/// Answer latencies of the whole service (the most recent 65 536), for the percentiles it
/// prints when it stops.
#[derive(Clone, Default, PartialEq)]
pub struct AnswerLatency {
    ms: VecDeque<f64>,
    /// Answers timed, all of them.
    pub count: u64,
}

impl AnswerLatency {
    const KEPT: usize = 65_536;

    /// Records one answer's latency.
    pub fn record(&mut self, d: std::time::Duration) {
        self.count += 1;
        self.ms.push_back(d.as_secs_f64() * 1e3);
        if self.ms.len() > Self::KEPT {
            self.ms.pop_front();
        }
    }

    /// The nearest-rank `p`-th percentile (0–100) of the latencies kept, milliseconds; 0
    /// before any.
    pub fn percentile_ms(&self, p: f64) -> f64 {
        percentile(&self.ms, p)
    }
}

/// The summary, not the samples (the service logs its stats when it stops).
impl std::fmt::Debug for AnswerLatency {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnswerLatency")
            .field("count", &self.count)
            .field("p50_ms", &self.percentile_ms(50.0))
            .field("p95_ms", &self.percentile_ms(95.0))
            .field("max_ms", &self.percentile_ms(100.0))
            .finish()
    }
}

/// The nearest-rank `p`-th percentile of `values` (0 when empty).
fn percentile(values: &VecDeque<f64>, p: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().collect();
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v.get(rank.clamp(1, v.len().max(1)) - 1).copied().unwrap_or(0.0)
}

impl Telemetry {
    fn call(&mut self, c: &crate::llm::Completion, error: Option<&LlmError>) {
        self.llm_calls += 1;
        let ms = c.latency.as_secs_f64() * 1e3;
        self.latencies_ms.push_back(ms);
        if let Ok(a) = &c.answer {
            self.prompt_tokens += a.prompt_tokens.unwrap_or(0);
            self.completion_tokens += a.completion_tokens.unwrap_or(0);
        }
        if let Some(e) = error {
            self.reject(e);
        }
        self.refresh_latencies();
    }

    fn refresh_latencies(&mut self) {
        while self.latencies_ms.len() > LATENCIES_KEPT {
            self.latencies_ms.pop_front();
        }
        self.latency_ms_p50 = percentile(&self.latencies_ms, 50.0);
        self.latency_ms_p95 = percentile(&self.latencies_ms, 95.0);
        self.latency_ms_max = percentile(&self.latencies_ms, 100.0);
    }

    /// Counts a refused or lost answer.
    pub fn reject(&mut self, e: &LlmError) {
        *self.rejected.entry(e.reason().to_string()).or_default() += 1;
        if matches!(e, LlmError::Timeout { .. }) {
            self.llm_timeouts += 1;
        }
    }

    /// Counts a strategy request that was answered (errors are counted with [`reject`](Self::reject)).
    pub fn strategy_call(&mut self) {
        self.llm_calls += 1;
    }

    /// Counts a graph-reasoning exchange.
    pub fn record_answer(&mut self, a: &PathAnswer) {
        for (c, e) in &a.calls {
            self.call(c, e.as_ref());
        }
        if a.retried() {
            self.llm_retries += 1;
        }
        self.prompt_bytes_max = self.prompt_bytes_max.max(a.prompt_bytes);
        if let Ok(p) = &a.result {
            self.llm_valid += 1;
            self.joined_hops += p.joined_hops as u64;
        }
    }

    /// Counts a published path.
    pub fn published(&mut self, source: PathSource) {
        match source {
            PathSource::Llm => self.paths_llm += 1,
            PathSource::Heuristic => self.paths_heuristic += 1,
            PathSource::RuleFallback => self.paths_rule_fallback += 1,
        }
    }

    /// Adds `o`'s counters to these (latencies included).
    pub fn merge(&mut self, o: &Telemetry) {
        self.llm_calls += o.llm_calls;
        self.llm_valid += o.llm_valid;
        self.llm_retries += o.llm_retries;
        self.llm_timeouts += o.llm_timeouts;
        self.prompt_tokens += o.prompt_tokens;
        self.completion_tokens += o.completion_tokens;
        self.prompt_bytes_max = self.prompt_bytes_max.max(o.prompt_bytes_max);
        self.joined_hops += o.joined_hops;
        self.llm_stale += o.llm_stale;
        self.paths_llm += o.paths_llm;
        self.paths_heuristic += o.paths_heuristic;
        self.paths_rule_fallback += o.paths_rule_fallback;
        for (k, v) in &o.rejected {
            *self.rejected.entry(k.clone()).or_default() += v;
        }
        self.latencies_ms.extend(o.latencies_ms.iter().copied());
        self.refresh_latencies();
    }

    /// The status message for robot `header.robot_id`.
    pub fn to_msg(&self, header: Header, strategy: &str) -> ReasonerStatusMsg {
        let mut end = strategy.len().min(fare_protocol::validate::MAX_STATUS_STRATEGY_BYTES);
        while !strategy.is_char_boundary(end) {
            end -= 1;
        }
        let strategy = strategy[..end].to_string();
        ReasonerStatusMsg {
            header,
            llm_calls: self.llm_calls,
            llm_valid: self.llm_valid,
            llm_retries: self.llm_retries,
            llm_timeouts: self.llm_timeouts,
            prompt_tokens: self.prompt_tokens,
            completion_tokens: self.completion_tokens,
            paths_llm: self.paths_llm,
            paths_heuristic: self.paths_heuristic,
            paths_rule_fallback: self.paths_rule_fallback,
            latency_ms_p50: self.latency_ms_p50,
            latency_ms_p95: self.latency_ms_p95,
            latency_ms_max: self.latency_ms_max,
            rejected: self
                .rejected
                .iter()
                .take(fare_protocol::validate::MAX_REJECT_REASONS)
                .map(|(reason, &count)| RejectCount { reason: reason.clone(), count })
                .collect(),
            strategy,
        }
    }
}
