//! Step 6 of a decision: which global path, if any, steers the planner, and which viewpoints
//! it points to.
//!
//! [`Guidance`] decides the mode. A reasoner path is used only while (1) the reasoner is alive
//! (Zenoh liveliness), (2) the path is fresh — younger than `stale_ms` and `stale_decisions`
//! ([`freshness`]) — and answers a graph this robot actually published, and (3) its target
//! global node still has unexplored space. Otherwise the robot falls back to local frontier
//! guidance within the same decision. Every switch is logged with its decision index, and
//! decisions are counted per mode. The time a path's age is measured on is passed in by the
//! caller ([`crate::clock`]), never read here.
//!
//! [`guideposts`] turns the decision's [`Steer`] into the frontier viewpoint to head for and
//! the path of guideposts there, which the planners and the policy read.

pub mod freshness;
pub mod goal_choice;
pub mod guideposts;

pub use freshness::{GuidanceConfig, Staleness};
pub use guideposts::{Follow, Guideposts, best_frontier, guided_goal, local_goal};

use crate::communities::{GlobalGraph, GlobalId};
use crate::world_model::Steer;
use fare_protocol::validate::check_path_against_graph;
use fare_protocol::{GlobalGraphMsg, GlobalPathMsg, GuidepostWeights};
use serde::Serialize;
use std::collections::VecDeque;
use std::time::Duration;

/// Where the planner takes its direction from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Following the reasoner's global path.
    Guided,
    /// Local frontier guidance (shortest path to the best frontier node).
    Fallback,
}

/// What happened to the guidance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The reasoner's liveliness token appeared.
    ReasonerAlive,
    /// The reasoner's liveliness token went.
    ReasonerLost,
    /// A usable reasoner path steers the decisions from now on.
    SwitchToGuided,
    /// Local frontier guidance steers the decisions from now on.
    SwitchToFallback,
    /// A path was refused (invalid for the graph it answers, or answering an unknown graph).
    PathRejected,
}

impl EventKind {
    /// The name in logs, recordings and `metrics.json`.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::ReasonerAlive => "reasoner_alive",
            EventKind::ReasonerLost => "reasoner_lost",
            EventKind::SwitchToGuided => "switch_to_guided",
            EventKind::SwitchToFallback => "switch_to_fallback",
            EventKind::PathRejected => "path_rejected",
        }
    }
}

/// Something that happened to the guidance, with the decision it happened in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GuidanceEvent {
    /// Decision index (0-based) during which it happened.
    pub decision: u64,
    /// What happened.
    pub event: EventKind,
    /// Why (for switches and rejections).
    pub reason: String,
}

/// Why no reasoner path steers a decision: the verdict of a fallback decision.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Unusable {
    /// The reasoner's liveliness token is not there.
    #[error("reasoner not alive")]
    ReasonerNotAlive,
    /// No valid path has arrived yet.
    #[error("no path from the reasoner yet")]
    NoPath,
    /// The path is older than the staleness bounds.
    #[error(transparent)]
    Stale(#[from] Staleness),
    /// The path has no node.
    #[error("empty path")]
    EmptyPath,
    /// The path's target global node is not in the current global graph.
    #[error("target global node {0} no longer exists")]
    TargetGone(u32),
    /// The path's target global node has nothing left to explore.
    #[error("target global node {0} is explored")]
    TargetExplored(u32),
}

/// Decision counts per mode and path bookkeeping.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct GuidanceCounters {
    /// Decisions steered by a reasoner path.
    pub guided_steps: u64,
    /// Decisions on local frontier guidance.
    pub fallback_steps: u64,
    /// Changes of mode.
    pub mode_switches: u64,
    /// Valid paths accepted from the reasoner.
    pub paths_received: u64,
    /// Of those, paths the reasoner's LLM chose ([`PathSource::Llm`](fare_protocol::PathSource)).
    pub paths_received_llm: u64,
    /// Paths rejected (invalid for the graph they answer, or answering an unknown graph).
    pub paths_rejected: u64,
}

#[derive(Debug, Clone)]
struct ActivePath {
    msg: GlobalPathMsg,
    /// The decision during which it arrived.
    decision: u64,
    /// When it arrived, on the caller's clock.
    at: Duration,
}

/// The guidance state of one robot.
#[derive(Debug, Clone)]
pub struct Guidance {
    cfg: GuidanceConfig,
    decision: u64,
    mode: Mode,
    alive: bool,
    path: Option<ActivePath>,
    published: VecDeque<GlobalGraphMsg>,
    /// Counters for metrics.
    pub counters: GuidanceCounters,
    /// Everything that happened, in order.
    pub events: Vec<GuidanceEvent>,
}

/// Graphs remembered for checking the paths that answer them.
const PUBLISHED_KEPT: usize = 16;

impl Guidance {
    /// Fallback mode, reasoner not (yet) alive.
    pub fn new(cfg: GuidanceConfig) -> Self {
        Self {
            cfg,
            decision: 0,
            mode: Mode::Fallback,
            alive: false,
            path: None,
            published: VecDeque::new(),
            counters: GuidanceCounters::default(),
            events: Vec::new(),
        }
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Whether the reasoner is currently alive.
    pub fn reasoner_alive(&self) -> bool {
        self.alive
    }

    /// The reasoner path accepted last, if any (followed or not), for displays.
    pub fn latest_path(&self) -> Option<&GlobalPathMsg> {
        self.path.as_ref().map(|p| &p.msg)
    }

    /// Index of the decision being made (0-based).
    pub fn decision(&self) -> u64 {
        self.decision
    }

    fn event(&mut self, event: EventKind, reason: String) {
        tracing::info!(decision = self.decision, event = event.name(), %reason, "guidance");
        self.events.push(GuidanceEvent { decision: self.decision, event, reason });
    }

    /// Liveliness of the reasoner changed (or was confirmed).
    pub fn set_reasoner_alive(&mut self, alive: bool) {
        if alive != self.alive {
            self.alive = alive;
            let kind = if alive { EventKind::ReasonerAlive } else { EventKind::ReasonerLost };
            self.event(kind, String::new());
        }
    }

    /// Remembers a graph this robot published, so that paths answering it can be checked.
    pub fn record_published(&mut self, msg: GlobalGraphMsg) {
        self.published.push_back(msg);
        while self.published.len() > PUBLISHED_KEPT {
            self.published.pop_front();
        }
    }

    /// Offers a path from the link, arriving at `now` on the robot's clock: accepted only if
    /// it is valid for the graph it answers.
    pub fn offer_path(&mut self, msg: GlobalPathMsg, now: Duration) {
        let Some(graph) = self.published.iter().find(|g| g.header.seq == msg.graph_seq) else {
            self.counters.paths_rejected += 1;
            self.event(
                EventKind::PathRejected,
                format!("answers graph {} which this robot no longer holds", msg.graph_seq),
            );
            return;
        };
        if let Err(e) = check_path_against_graph(&msg, graph) {
            self.counters.paths_rejected += 1;
            self.event(EventKind::PathRejected, e.to_string());
            return;
        }
        self.counters.paths_received += 1;
        if msg.source == fare_protocol::PathSource::Llm {
            self.counters.paths_received_llm += 1;
        }
        self.path = Some(ActivePath { msg, decision: self.decision, at: now });
    }

    /// How this decision is steered at `now` on the robot's clock: toward the target of a
    /// usable reasoner path with its guidepost weights, else [`Steer::LOCAL`]; decides this
    /// decision's mode (see [`target`](Self::target)).
    pub fn steer(&mut self, global: Option<&GlobalGraph>, now: Duration) -> Steer {
        match self.target(global, now) {
            Some(t) => Steer { target: Some(t), weights: self.path_weights() },
            None => Steer::LOCAL,
        }
    }

    /// The global node to head for at `now` on the robot's clock, if a usable path exists,
    /// deciding this decision's mode.
    pub fn target(&mut self, global: Option<&GlobalGraph>, now: Duration) -> Option<GlobalId> {
        let verdict = self.usable(global, now);
        let want = if verdict.is_ok() { Mode::Guided } else { Mode::Fallback };
        if want != self.mode {
            self.mode = want;
            self.counters.mode_switches += 1;
            let reason = match &verdict {
                Ok(t) => format!("following the reasoner's path to global node {}", t.0),
                Err(r) => r.to_string(),
            };
            let kind = match want {
                Mode::Guided => EventKind::SwitchToGuided,
                Mode::Fallback => EventKind::SwitchToFallback,
            };
            self.event(kind, reason);
        }
        verdict.ok()
    }

    /// The target of the path to follow at `now`, or why there is none.
    pub fn usable(
        &self,
        global: Option<&GlobalGraph>,
        now: Duration,
    ) -> Result<GlobalId, Unusable> {
        if !self.alive {
            return Err(Unusable::ReasonerNotAlive);
        }
        let Some(p) = &self.path else { return Err(Unusable::NoPath) };
        let age = now.saturating_sub(p.at);
        self.cfg.check(age, self.decision - p.decision)?;
        let target = GlobalId(*p.msg.nodes.last().ok_or(Unusable::EmptyPath)?);
        let node = global.and_then(|g| g.node(target)).ok_or(Unusable::TargetGone(target.0))?;
        if node.explored {
            return Err(Unusable::TargetExplored(target.0));
        }
        Ok(target)
    }

    /// The guidepost weights of the last accepted path (meaningful while
    /// [`target`](Self::target) returns a node); the frontier rule before any path.
    pub fn path_weights(&self) -> GuidepostWeights {
        self.path.as_ref().map_or(GuidepostWeights::FRONTIER, |p| p.msg.guideposts)
    }

    /// Counts this decision in the mode [`target`](Self::target) chose (`guided` = a usable
    /// path existed) and moves to the next decision.
    pub fn end_decision(&mut self, guided: bool) {
        if guided {
            self.counters.guided_steps += 1;
        } else {
            self.counters.fallback_steps += 1;
        }
        self.decision += 1;
    }
}
