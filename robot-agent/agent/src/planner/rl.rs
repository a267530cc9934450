//! The learned planners: the attention policy picks the next neighbouring viewpoint.
//!
//! - `rl`: guideposts from local frontier guidance only (the policy alone);
//! - `fare`: guideposts from the reasoner's global path and its strategy's weights while
//!   guidance allows it, local frontier guidance otherwise (fast + slow thinking);
//! - the ablations `fare-nopath` (the strategy's guidepost weights, not the path's target)
//!   and `fare-nostrategy` (the path, from a reasoner without the environment's description:
//!   default weights).
//!
//! Acting is greedy (the most probable slot). The [`LoopGuard`] keeps episodes finite: an
//! A-B-A-B loop — the policy's, or the guidance's — makes the robot commit to the best local
//! frontier. Training uses the same planner with sampling on and a [`Trace`] that records
//! every decision.

use super::loop_guard::LoopGuard;
use super::{Choice, Planner};
use crate::guidance::guideposts::{Follow, Guideposts, guideposts};
use crate::policy::deviation::deviation;
use crate::policy::observation::MAX_NODES;
use crate::policy::{Observation, Policy, Privileged, argmax, observe};
use crate::world_model::PlanView;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, Mutex};

/// One decision as training needs it.
#[derive(Debug, Clone)]
pub struct TraceStep {
    /// What the policy saw.
    pub obs: Observation,
    /// The slot taken.
    pub action: usize,
    /// The slot of the guidepost waypoint w_t*, if it is a neighbour.
    pub teacher: Option<usize>,
    /// d_t of the step (0 when there is no guidepost).
    pub deviation: f64,
    /// The critics' ground-truth features of `obs`'s nodes (empty unless the planner was
    /// given [`Privileged`] truth).
    pub privileged: Vec<f32>,
}

/// Where a training run collects decisions.
pub type Trace = Arc<Mutex<Vec<TraceStep>>>;

/// The attention-policy planner.
#[derive(Debug, Clone)]
pub struct RlPlanner {
    policy: Policy,
    follow: Follow,
    strategy: bool,
    sampling: Option<ChaCha8Rng>,
    trace: Option<Trace>,
    teacher_forcing: bool,
    privileged: Option<Privileged>,
    guard: LoopGuard,
}

impl RlPlanner {
    /// A planner acting greedily with `policy` on guideposts that use the reasoner's answer
    /// as `follow` says (`Local`: `rl`; `Path`: `fare`; `Weights`: `fare-nopath`).
    pub fn new(policy: Policy, follow: Follow) -> Self {
        Self {
            policy,
            follow,
            strategy: true,
            sampling: None,
            trace: None,
            teacher_forcing: false,
            privileged: None,
            guard: LoopGuard::default(),
        }
    }

    /// Samples actions from the policy with `rng` and records every decision into `trace`.
    pub fn for_training(mut self, rng: ChaCha8Rng, trace: Trace) -> Self {
        self.sampling = Some(rng);
        self.trace = Some(trace);
        self
    }

    /// Records every decision into `trace` while acting greedily (held-out evaluation).
    pub fn recording(mut self, trace: Trace) -> Self {
        self.trace = Some(trace);
        self
    }

    /// Records the critics' ground-truth features with every traced decision (training only:
    /// they never change the choice).
    pub fn with_privileged(mut self, truth: Privileged) -> Self {
        self.privileged = Some(truth);
        self
    }

    /// Runs with a reasoner that is not told the environment (its default weights): the
    /// `fare-nostrategy` ablation.
    pub fn without_strategy(mut self) -> Self {
        self.strategy = false;
        self
    }

    /// Takes the guidepost waypoint instead of the policy's choice (imitation warm-up).
    pub fn teacher_forcing(mut self, on: bool) -> Self {
        self.teacher_forcing = on;
        self
    }
}

impl Planner for RlPlanner {
    fn name(&self) -> &'static str {
        match (self.follow, self.strategy) {
            (Follow::Local, _) => "rl",
            (Follow::Weights, _) => "fare-nopath",
            (Follow::Path, true) => "fare",
            (Follow::Path, false) => "fare-nostrategy",
        }
    }

    fn follows_reasoner(&self) -> bool {
        self.follow != Follow::Local
    }

    fn uses_strategy(&self) -> bool {
        self.strategy
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let escape = self.guard.escape(view);
        let gp = match escape {
            Some(g) => Guideposts::towards(view, g),
            None => guideposts(view, self.follow),
        };
        // With an escape, the guideposts lead to it, so the path's end is the goal either way.
        let mut goal = *gp.path.last()?;
        let obs = observe(view, &gp.path, self.policy.meta().window_m)?;
        let p = self.policy.probabilities(&obs);
        let mut action = match &mut self.sampling {
            Some(rng) => {
                let x: f32 = rng.random();
                let mut acc = 0.0;
                p.iter()
                    .position(|&q| {
                        acc += q;
                        x < acc
                    })
                    .unwrap_or(p.len().saturating_sub(1))
            }
            None => argmax(&p)?,
        };
        let mut teacher = gp.next().and_then(|n| obs.slot_of(n));
        if let Some(t) = teacher
            && (self.teacher_forcing || escape.is_some())
        {
            action = t;
        }
        if escape.is_none()
            && let Some(g) = self.guard.check(view, obs.slot_nodes[action])
            && let Some(t) = view.paths.first_hop(g).and_then(|n| obs.slot_of(n))
        {
            teacher = Some(t);
            action = t;
            goal = g;
        }
        self.guard.record(view);
        let waypoint = *obs.slot_nodes.get(action)?;
        let d = gp
            .next()
            .map(|g| {
                let node_res = view.graph.stride() as f64 * view.graph.spec().resolution_m;
                deviation(view.graph.node(waypoint).pos, view.graph.node(g).pos, node_res)
            })
            .unwrap_or(0.0);
        if let Some(trace) = &self.trace {
            let privileged = match &mut self.privileged {
                Some(p) => p.features(view, &obs.local_nodes, MAX_NODES),
                None => Vec::new(),
            };
            if let Ok(mut t) = trace.lock() {
                t.push(TraceStep { obs, action, teacher, deviation: d, privileged });
            }
        }
        Some(Choice { waypoint, goal })
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}
