//! The learned planners: the attention policy picks the next neighbouring viewpoint.
//!
//! - `rl`: guideposts from local frontier guidance only (the policy alone);
//! - `fare`: guideposts from the reasoner's global path and its strategy's weights while
//!   guidance allows it, local frontier guidance otherwise (fast + slow thinking);
//! - the ablations `fare-nopath` (the strategy's guidepost weights, not the path's target)
//!   and `fare-nostrategy` (the path, from a reasoner without the environment's description:
//!   default weights).
//!
//! A model that carries goal weights (`ModelMeta::goal`, from `robot-agent train-goal`) sets
//! the guideposts' goal by the learned goal choice ([`crate::guidance::goal_choice`]) instead
//! of the guidance's own; the shipped model carries none.
//!
//! Acting is greedy (the most probable slot). The [`LoopGuard`] keeps episodes finite: an
//! A-B-A-B loop — the policy's, or the guidance's — makes the robot commit to the best local
//! frontier. A decision is two halves, [`RlPlanner::propose`] (guideposts, observation,
//! probabilities) and [`RlPlanner::commit`] (the slot taken, checked by the guard), so that a
//! training planner can pick the slot its own way between them and still decide by the same
//! rules.

use super::loop_guard::LoopGuard;
use super::{Choice, Planner};
use crate::graph::NodeId;
use crate::guidance::goal_choice::GoalMemory;
use crate::guidance::guideposts::{Follow, Guideposts, guideposts};
use crate::policy::deviation::deviation;
use crate::policy::{Observation, Policy, argmax, observe};
use crate::world_model::PlanView;

/// The first half of a decision: what the policy sees and what it would do.
#[derive(Debug, Clone)]
pub struct Proposal {
    /// The guideposts the observation flags (towards the loop guard's escape, if any).
    pub guideposts: Guideposts,
    /// What the policy sees.
    pub obs: Observation,
    /// The policy's probabilities of the observation's real slots.
    pub probabilities: Vec<f32>,
    /// The slot of the guidepost waypoint w_t*, if it is a neighbour.
    pub teacher: Option<usize>,
    /// The loop guard's escape goal, when it has taken over this decision.
    escape: Option<NodeId>,
}

/// The second half of a decision: the slot taken and where it leads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Committed {
    /// The choice.
    pub choice: Choice,
    /// The slot taken (after the guard's corrections).
    pub action: usize,
    /// The slot of the waypoint the guideposts (or the guard) pointed to, if a neighbour.
    pub teacher: Option<usize>,
    /// d_t of the move: how far it strays from the guidepost waypoint (0 without one).
    pub deviation: f64,
}

/// The attention-policy planner.
#[derive(Debug, Clone)]
pub struct RlPlanner {
    policy: Policy,
    follow: Follow,
    strategy: bool,
    guard: LoopGuard,
    /// The learned goal choice's memory.
    memory: GoalMemory,
}

impl RlPlanner {
    /// A planner acting greedily with `policy` on guideposts that use the reasoner's answer
    /// as `follow` says (`Local`: `rl`; `Path`: `fare`; `Weights`: `fare-nopath`).
    pub fn new(policy: Policy, follow: Follow) -> Self {
        Self {
            policy,
            follow,
            strategy: true,
            guard: LoopGuard::default(),
            memory: GoalMemory::default(),
        }
    }

    /// Named as the run with a reasoner that is not told the environment (its default
    /// weights): the `fare-nostrategy` ablation.
    pub fn without_strategy(mut self) -> Self {
        self.strategy = false;
        self
    }

    /// The policy it acts with.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// How much of the reasoner's answer its guideposts use.
    pub fn follow(&self) -> Follow {
        self.follow
    }

    /// Guideposts (or the guard's escape), observation and the policy's probabilities;
    /// `None` when nothing is worth visiting or the robot has no neighbour.
    pub fn propose(&mut self, view: &PlanView<'_>) -> Option<Proposal> {
        let escape = self.guard.escape(view);
        let gp = match (escape, self.policy.meta().goal) {
            (Some(g), _) => Guideposts::towards(view, g),
            (None, None) => guideposts(view, self.follow),
            (None, Some(w)) => {
                // The learned goal choice, on the view as much of the guidance as the planner
                // follows sees it.
                let goal = w.choose(&self.memory.candidates(&self.follow.apply(view)))?;
                self.memory.record(view, Some(goal));
                Guideposts::towards(view, goal)
            }
        };
        gp.path.last()?;
        let obs = observe(view, &gp.path, self.policy.meta().window_m)?;
        let probabilities = self.policy.probabilities(&obs);
        let teacher = gp.next().and_then(|n| obs.slot_of(n));
        Some(Proposal { guideposts: gp, obs, probabilities, teacher, escape })
    }

    /// Takes slot `action` of `p` (or the teacher's when `force_teacher`, and always while the
    /// guard's escape is on), lets the guard break a loop, and records the move with the
    /// guard. `None` when the slot is out of range.
    pub fn commit(
        &mut self,
        view: &PlanView<'_>,
        p: &Proposal,
        mut action: usize,
        force_teacher: bool,
    ) -> Option<Committed> {
        // With an escape, the guideposts lead to it, so the path's end is the goal either way.
        let mut goal = *p.guideposts.path.last()?;
        let mut teacher = p.teacher;
        if let Some(t) = teacher
            && (force_teacher || p.escape.is_some())
        {
            action = t;
        }
        if p.escape.is_none()
            && let Some(g) = self.guard.check(view, *p.obs.slot_nodes.get(action)?)
            && let Some(t) = view.first_hop(g).and_then(|n| p.obs.slot_of(n))
        {
            teacher = Some(t);
            action = t;
            goal = g;
        }
        self.guard.record(view);
        let waypoint = *p.obs.slot_nodes.get(action)?;
        let d = p
            .guideposts
            .next()
            .map(|g| {
                let node_res = view.graph.stride() as f64 * view.graph.spec().resolution_m;
                deviation(view.graph.node(waypoint).pos, view.graph.node(g).pos, node_res)
            })
            .unwrap_or(0.0);
        Some(Committed { choice: Choice { waypoint, goal }, action, teacher, deviation: d })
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

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let p = self.propose(view)?;
        let action = argmax(&p.probabilities)?;
        self.commit(view, &p, action, false).map(|c| c.choice)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}
