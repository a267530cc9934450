//! The reasoner in the decision loop itself, without Zenoh: the same graph schedule as the
//! link, the same heuristic answer as the reasoner service (its pure core,
//! [`fare_reasoner::reply::answer`]), the same guidance checks — but synchronous, so a seed
//! gives the same run every time. Bench and training use it for the planners that follow the
//! reasoner; `explore --reasoner inline` offers it too.

use super::GuidanceSource;
use super::graph_msg::GraphSchedule;
use crate::decision::Agent;
use fare_reasoner::heuristic::{DEFAULT_STRATEGY, HeuristicWeights, Memory};
use fare_reasoner::reply::answer;
use fare_reasoner::strategy::GeneratedStrategy;
use fare_reasoner::strategy::weights::weights_for;
use std::time::Duration;

/// A deterministic in-process reasoner for one robot.
#[derive(Debug, Clone)]
pub struct InlineReasoner {
    strategy: String,
    weights: HeuristicWeights,
    memory: Memory,
    schedule: GraphSchedule,
    seq: u64,
}

impl InlineReasoner {
    /// A reasoner answering with `weights`, naming `strategy` in its paths.
    pub fn new(strategy: impl Into<String>, weights: HeuristicWeights) -> Self {
        Self {
            strategy: strategy.into(),
            weights,
            memory: Memory::default(),
            schedule: GraphSchedule::new("robot"),
            seq: 0,
        }
    }

    /// A reasoner with the service's default weights, or — when there is a description —
    /// the weights (global and guidepost) of the rule-table strategy for it: what the reasoner
    /// service does on an environment message, without an LLM.
    pub fn for_environment(description: Option<&str>) -> Self {
        match description {
            Some(d) => {
                let g = GeneratedStrategy::from_rules(d);
                Self::new(g.name(), weights_for(&g.strategy))
            }
            None => Self::new(DEFAULT_STRATEGY, HeuristicWeights::default()),
        }
    }
}

impl GuidanceSource for InlineReasoner {
    fn before_decision(&mut self, agent: &mut Agent, _now: Duration) {
        if !agent.guidance.reasoner_alive() {
            agent.guidance.set_reasoner_alive(true);
        }
    }

    fn after_decision(
        &mut self,
        agent: &mut Agent,
        _coverage: Option<f64>,
        _pose: fare_sim::Point2,
        now: Duration,
    ) {
        let decision = agent.guidance.decision();
        let global = &agent.model.global;
        let Some(g) = global.current() else { return };
        // In-process messages carry stamp 0: they never cross a wire, and a stamp read from
        // the machine's clock would make two runs differ.
        let Some(msg) = self.schedule.due(g, global.refreshes(), decision, 0) else { return };
        agent.guidance.record_published(msg.clone());
        self.seq += 1;
        if let Some(path) = answer(&msg, &self.memory, &self.weights, &self.strategy, self.seq, 0) {
            self.memory.record(msg.robot_node, &path.nodes);
            agent.guidance.offer_path(path, now);
        }
    }
}
