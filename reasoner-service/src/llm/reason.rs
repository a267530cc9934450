//! Graph reasoning: ask the LLM for a global path, check it, retry once with the error, and
//! report every call so the caller can count it. The caller publishes the heuristic's path
//! when this gives up; an answer that fails its checks is never returned.

use super::answer::{CheckedPath, check_path, extract_json, path_ids};
use super::client::{Completion, LlmClient};
use super::prompt::{Prompt, path_prompt};
use crate::error::LlmError;
use crate::heuristic::Memory;
use crate::strategy::Strategy;
use fare_protocol::GlobalGraphMsg;

/// The outcome of one graph-reasoning exchange (one or two HTTP calls).
#[derive(Debug, Clone, PartialEq)]
pub struct PathAnswer {
    /// The checked path, or the error of the last attempt.
    pub result: Result<CheckedPath, LlmError>,
    /// Every HTTP call made, in order, with the error that refused its answer (if any).
    pub calls: Vec<(Completion, Option<LlmError>)>,
    /// Bytes of the first prompt.
    pub prompt_bytes: usize,
}

impl PathAnswer {
    /// Whether a retry was sent.
    pub fn retried(&self) -> bool {
        self.calls.len() > 1
    }
}

fn read(c: &Completion, g: &GlobalGraphMsg, join_hops: bool) -> Result<CheckedPath, LlmError> {
    let raw = c.answer.as_ref().map_err(Clone::clone)?;
    let json = extract_json(&raw.content)?;
    let ids = path_ids(&json)?;
    check_path(&ids, g, join_hops)
}

/// Asks for a path on `g`; one retry with the error text when the answer was wrong (not on
/// timeouts, transport or HTTP errors). Both calls share one deadline
/// ([`LlmConfig::deadline`](super::LlmConfig::deadline)).
pub async fn ask_path(
    client: &LlmClient,
    g: &GlobalGraphMsg,
    memory: &Memory,
    strategy: Option<&Strategy>,
) -> PathAnswer {
    let cfg = client.config();
    let prompt: Prompt = path_prompt(g, memory, strategy);
    let mut calls = Vec::new();
    let deadline = Some(client.deadline_from_now());
    let (max_tokens, schema) = (cfg.max_tokens_path, &prompt.schema);
    let first =
        client.chat_before(&prompt.messages, prompt.name, schema, max_tokens, deadline).await;
    let mut result = read(&first, g, cfg.join_hops);
    let content = first.answer.as_ref().map(|a| a.content.clone()).unwrap_or_default();
    calls.push((first, result.as_ref().err().cloned()));
    if let Err(e) = &result
        && e.worth_a_retry()
    {
        let retry = prompt.with_correction(&content, &e.to_string());
        let second = client
            .chat_before(&retry.messages, retry.name, &retry.schema, max_tokens, deadline)
            .await;
        result = read(&second, g, cfg.join_hops);
        calls.push((second, result.as_ref().err().cloned()));
    }
    PathAnswer { result, calls, prompt_bytes: prompt.bytes() }
}
