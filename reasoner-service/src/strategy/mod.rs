//! Environment-conditioned strategy (the FARE paper's "Environment Conditioned Strategy
//! Generation"): a description of the environment → a [`Characterisation`] → a [`Strategy`]
//! → the [`HeuristicWeights`](crate::heuristic::HeuristicWeights) and the prompt text the
//! reasoners work with.
//!
//! - [`types`]: the paper's three groups of characteristics and four strategy axes, each
//!   field an enumerated value (the JSON the LLM must produce, snake_case);
//! - [`keywords`]: a deterministic characterisation from words of the description, used when
//!   no LLM answers;
//! - [`rules`]: the deterministic rule table, characteristics → strategy;
//! - [`weights`]: what a strategy changes in the heuristic reasoner.
//!
//! `llm::generate` (with the `service` feature) asks the LLM for both and falls back to these rules;
//! [`StrategyCache`] keeps one result per description.

pub mod keywords;
pub mod rules;
pub mod types;
pub mod weights;

pub use types::{Characterisation, Strategy};

use serde::Serialize;
use std::collections::HashMap;
use std::sync::Arc;

/// Who produced a characterisation or a strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The LLM's answer, checked against the schema.
    Llm,
    /// Keyword analysis of the description (characterisation only).
    Keywords,
    /// The deterministic rule table (strategy only).
    Rules,
}

/// A characterisation and the strategy drawn from it, with where each came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeneratedStrategy {
    /// The environment description it was made for.
    pub description: String,
    /// The environment's characteristics.
    pub characterisation: Characterisation,
    /// Who produced `characterisation`.
    pub characterisation_source: Origin,
    /// The exploration strategy.
    pub strategy: Strategy,
    /// Who produced `strategy`.
    pub strategy_source: Origin,
}

impl GeneratedStrategy {
    /// The deterministic answer: keyword characterisation, then the rule table.
    pub fn from_rules(description: &str) -> Self {
        let characterisation = keywords::characterise(description);
        Self {
            description: description.to_string(),
            strategy: rules::strategy_for(&characterisation),
            characterisation,
            characterisation_source: Origin::Keywords,
            strategy_source: Origin::Rules,
        }
    }

    /// A short name for logs and the path's `strategy` field, e.g. `rules: boundary_first…`.
    pub fn name(&self) -> String {
        let who = match self.strategy_source {
            Origin::Llm => "llm",
            _ => "rules",
        };
        let s = &self.strategy;
        format!(
            "{who}: {} / {} / {} / {}",
            types::label(&s.spatial.coverage_strategy),
            types::label(&s.spatial.depth_strategy),
            types::label(&s.efficiency.backtrack_tolerance),
            types::label(&s.safety.dead_end_handling)
        )
    }
}

/// One [`GeneratedStrategy`] per description, shared by every robot that sends it.
#[derive(Debug, Default)]
pub struct StrategyCache {
    entries: HashMap<String, Arc<GeneratedStrategy>>,
}

impl StrategyCache {
    /// The cached strategy for `description`, if any.
    pub fn get(&self, description: &str) -> Option<Arc<GeneratedStrategy>> {
        self.entries.get(description).cloned()
    }

    /// Stores `g` under its description; an LLM answer replaces a rule-table one, never the
    /// reverse. Returns the entry now cached.
    pub fn put(&mut self, g: GeneratedStrategy) -> Arc<GeneratedStrategy> {
        let key = g.description.clone();
        match self.entries.get(&key) {
            Some(old) if old.strategy_source == Origin::Llm && g.strategy_source != Origin::Llm => {
                old.clone()
            }
            _ => {
                let g = Arc::new(g);
                self.entries.insert(key, g.clone());
                g
            }
        }
    }

    /// Descriptions cached.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cache_keeps_an_llm_answer_over_a_later_rule_answer() {
        let mut c = StrategyCache::default();
        let rules = GeneratedStrategy::from_rules("a forest");
        let mut llm = rules.clone();
        llm.strategy_source = Origin::Llm;
        c.put(rules.clone());
        assert_eq!(c.get("a forest").unwrap().strategy_source, Origin::Rules);
        c.put(llm);
        assert_eq!(c.put(rules).strategy_source, Origin::Llm);
        assert_eq!(c.len(), 1);
        assert!(c.get("an office").is_none());
    }
}
