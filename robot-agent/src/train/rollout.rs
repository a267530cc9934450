//! One training episode: the ordinary [`Episode`] loop with the policy planner sampling and
//! recording, then the recorded decisions turned into rewarded transitions.

use super::config::{RewardConfig, RewardKind};
use super::planner::{Trace, TrainingPlanner};
use super::privileged::Privileged;
use super::replay::Transition;
use crate::error::{Error, Result};
use crate::oracle::cost_to_go::CostToGo;
use fare_agent::config::AgentConfig;
use fare_agent::episode::{DoneReason, Episode};
use fare_agent::guidance::Follow;
use fare_agent::planner::rl::RlPlanner;
use fare_agent::policy::Policy;
use fare_agent::policy::deviation::deviation_reward;
use fare_sim::World;
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;
use std::sync::{Arc, Mutex};

/// How the episode's actions are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Acting {
    /// Sample from the policy (SAC).
    Policy,
    /// Take the guidepost waypoint w_t* (imitation warm-up); the policy's slot when there is
    /// none.
    Teacher,
}

/// What one episode gave.
#[derive(Debug, Clone)]
pub struct Rollout {
    /// Rewarded transitions in order.
    pub transitions: Vec<Transition>,
    /// Sum of rewards.
    pub ret: f64,
    /// Distance travelled, metres.
    pub distance_m: f64,
    /// Mean d_t over decisions.
    pub mean_deviation: f64,
    /// Why the episode ended.
    pub done: DoneReason,
    /// Decisions made.
    pub decisions: usize,
    /// With the cost-to-go reward, L* at the start and after the last rewarded decision,
    /// metres.
    pub cost_to_go_m: Option<(f64, f64)>,
}

/// What the episode looked like after one step.
struct AfterStep {
    /// The frontier points (cells) the belief then had.
    frontier: HashSet<(i64, i64)>,
    /// Distance so far, metres.
    distance_m: f64,
    /// L*, metres (0 unless the cost-to-go rewards).
    l_star_m: f64,
}

/// Runs one episode on `world` and returns its transitions; with `privileged`, every
/// transition carries the critics' ground-truth features ([`Privileged`]).
#[allow(clippy::too_many_arguments)]
pub fn rollout(
    world: World,
    cfg: &AgentConfig,
    policy: Policy,
    follow_reasoner: bool,
    acting: Acting,
    rng: ChaCha8Rng,
    reward: &RewardConfig,
    privileged: bool,
) -> Result<Rollout> {
    let trace: Trace = Arc::new(Mutex::new(Vec::new()));
    // The same guideposts as the `fare` and `rl` planners (one definition, `guidance`).
    let follow = if follow_reasoner { Follow::Path } else { Follow::Local };
    let mut planner = TrainingPlanner::sampling(RlPlanner::new(policy, follow), rng, trace.clone())
        .teacher_forcing(acting == Acting::Teacher);
    if privileged {
        planner = planner.with_privileged(Privileged::new(&world, cfg.utility_range_m));
    }
    // The oracle's remaining route, when it is what rewards progress.
    let ctg = (reward.kind == RewardKind::CostToGo).then(|| CostToGo::new(&world, cfg));
    let remaining = |e: &Episode| {
        ctg.as_ref().map_or(0.0, |c| {
            let model = &e.agent.model;
            let seen = c.seen_in(&model.belief);
            c.rebase(&seen);
            c.remaining(&seen, model.graph.node(model.robot()).pos)
        })
    };
    let mut ep = Episode::new(world, cfg, Box::new(planner));
    let start_remaining = remaining(&ep);
    let mut after: Vec<AfterStep> = Vec::new();
    let done = ep.run_planned(true, |e| {
        let frontier = e.agent.model.frontiers.points().map(|c| (c.x, c.y)).collect();
        after.push(AfterStep {
            frontier,
            distance_m: e.sim.metrics().distance_m,
            l_star_m: remaining(e),
        });
    })?;
    let steps = std::mem::take(&mut *trace.lock().map_err(|_| Error::TracePoisoned)?);
    let distance_m = ep.sim.metrics().distance_m;
    // `after[t]` follows decision t (the last entry may follow no decision when the episode
    // ended by coverage). A transition t is rewarded with the distance of its move and, as
    // progress, the frontier points that decision t saw and decision t+1 no longer does, or
    // the fall of L* over the move.
    let obs: Vec<Arc<_>> = steps.iter().map(|s| Arc::new(s.obs.clone())).collect();
    let truth: Vec<Arc<[f32]>> = steps.iter().map(|s| Arc::from(s.privileged.as_slice())).collect();
    let mut transitions = Vec::with_capacity(steps.len());
    let mut ret = 0.0;
    let (mut prev_dist, mut prev_remaining) = (0.0, start_remaining);
    for (t, s) in steps.iter().enumerate() {
        let Some(AfterStep { frontier: seen, distance_m: dist, l_star_m: left }) = after.get(t)
        else {
            break;
        };
        let last = t + 1 == steps.len();
        let finished = last && done == DoneReason::Complete;
        let progress = match reward.kind {
            RewardKind::Frontier => {
                let observed =
                    after.get(t + 1).map_or(0, |next| seen.difference(&next.frontier).count());
                observed as f64 / reward.frontier_scale
            }
            // The potential L*: what the move took off the oracle's remaining route.
            RewardKind::CostToGo => -(left - prev_remaining) / reward.distance_scale,
        };
        let mut r = -(dist - prev_dist) / reward.distance_scale
            + progress
            + reward.dev_weight * deviation_reward(s.deviation);
        if finished {
            r += reward.completion_bonus;
        }
        prev_dist = *dist;
        prev_remaining = *left;
        ret += r;
        if last && !matches!(done, DoneReason::Complete | DoneReason::NoUtility) {
            break; // cut by the step cap: no terminal transition
        }
        transitions.push(Transition {
            obs: obs[t].clone(),
            action: s.action,
            teacher: s.teacher,
            reward: r as f32,
            next: obs.get(t + 1).unwrap_or(&obs[t]).clone(),
            privileged: truth[t].clone(),
            next_privileged: truth.get(t + 1).unwrap_or(&truth[t]).clone(),
            done: last,
        });
    }
    let mean_deviation = steps.iter().map(|s| s.deviation).sum::<f64>() / steps.len().max(1) as f64;
    let cost_to_go_m = ctg.is_some().then_some((start_remaining, prev_remaining));
    Ok(Rollout {
        transitions,
        ret,
        distance_m,
        mean_deviation,
        done,
        decisions: steps.len(),
        cost_to_go_m,
    })
}
