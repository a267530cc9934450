//! Characterisation and strategy for a description: two LLM calls (characterise, then choose
//! the strategy from the characteristics), each checked against its schema, each falling back
//! to the deterministic rules when it fails. The result says which was used. The two calls
//! share one deadline ([`LlmConfig::deadline`](super::LlmConfig::deadline)): when the first
//! used it up, the second is not sent.

use super::answer::extract_json;
use super::client::LlmClient;
use super::prompt::{characterisation_prompt, strategy_prompt};
use crate::error::LlmError;
use crate::strategy::{GeneratedStrategy, Origin, keywords, rules};
use serde::de::DeserializeOwned;
use std::time::Instant;

/// Asks `client` for one schema-constrained value, by `deadline`.
async fn ask<T: DeserializeOwned>(
    client: &LlmClient,
    p: &super::prompt::Prompt,
    deadline: Instant,
) -> Result<T, LlmError> {
    let max_tokens = client.config().max_tokens_strategy;
    let c = client.chat_before(&p.messages, p.name, &p.schema, max_tokens, Some(deadline)).await;
    let raw = c.answer?;
    let v = extract_json(&raw.content)?;
    serde_json::from_value(v).map_err(|e| LlmError::Schema(e.to_string()))
}

/// The characterisation and strategy of `description`: the LLM's when `client` is given and
/// answers validly, else keywords and the rule table. The errors met on the way are returned
/// for logging and counting.
pub async fn generate(
    client: Option<&LlmClient>,
    description: &str,
) -> (GeneratedStrategy, Vec<LlmError>) {
    let mut g = GeneratedStrategy::from_rules(description);
    let mut errors = Vec::new();
    let Some(client) = client else { return (g, errors) };
    let deadline = client.deadline_from_now();
    match ask(client, &characterisation_prompt(description), deadline).await {
        Ok(c) => {
            g.characterisation = c;
            g.characterisation_source = Origin::Llm;
        }
        Err(e) => {
            g.characterisation = keywords::characterise(description);
            errors.push(e);
        }
    }
    match ask(client, &strategy_prompt(description, &g.characterisation), deadline).await {
        Ok(s) => {
            g.strategy = s;
            g.strategy_source = Origin::Llm;
        }
        Err(e) => {
            g.strategy = rules::strategy_for(&g.characterisation);
            errors.push(e);
        }
    }
    (g, errors)
}
