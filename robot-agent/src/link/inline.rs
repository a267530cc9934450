//! The reasoner in the decision loop itself, without Zenoh: the same graph schedule as the
//! link, the same heuristic answer as the reasoner service, the same guidance checks — but
//! synchronous, so a seed gives the same run every time. Bench and training use it for the
//! planners that follow the reasoner; `explore --reasoner inline` offers it too.

use super::GuidanceSource;
use super::graph_msg::GraphSchedule;
use crate::decision::Agent;
use fare_reasoner::heuristic::Memory;
use fare_reasoner::service::{ServiceConfig, answer};
use fare_reasoner::strategy::GeneratedStrategy;
use fare_reasoner::strategy::weights::weights_for;

/// A deterministic in-process reasoner for one robot.
#[derive(Debug, Clone)]
pub struct InlineReasoner {
    cfg: ServiceConfig,
    memory: Memory,
    schedule: GraphSchedule,
    seq: u64,
}

impl InlineReasoner {
    /// A reasoner answering with `cfg`.
    pub fn new(cfg: ServiceConfig) -> Self {
        Self { cfg, memory: Memory::default(), schedule: GraphSchedule::new("robot"), seq: 0 }
    }

    /// A reasoner with the default configuration, its weights (global and guidepost) set by
    /// the rule-table strategy for `description` when there is one: what the reasoner service
    /// does on an environment message, without an LLM.
    pub fn for_environment(description: Option<&str>) -> Self {
        let mut cfg = ServiceConfig::default();
        if let Some(d) = description {
            let g = GeneratedStrategy::from_rules(d);
            cfg.weights = weights_for(&g.strategy);
            cfg.strategy = g.name();
        }
        Self::new(cfg)
    }
}

impl GuidanceSource for InlineReasoner {
    fn before_decision(&mut self, agent: &mut Agent) {
        if !agent.guidance.reasoner_alive() {
            agent.guidance.set_reasoner_alive(true);
        }
    }

    fn after_decision(
        &mut self,
        agent: &mut Agent,
        _coverage: Option<f64>,
        _pose: fare_sim::Point2,
    ) {
        let decision = agent.guidance.decision();
        let Some(g) = agent.global.current() else { return };
        let Some(msg) = self.schedule.due(g, agent.global.refreshes(), decision, 0) else { return };
        agent.guidance.record_published(msg.clone());
        self.seq += 1;
        if let Some(path) = answer(&msg, &self.memory, &self.cfg, self.seq) {
            self.memory.record(msg.robot_node, &path.nodes);
            agent.guidance.offer_path(path);
        }
    }
}
