//! Discrete soft actor-critic (Christodoulou 2019, as in ARiADNE's driver): twin critics with
//! hard-copied targets, a policy over the neighbour slots, automatic entropy temperature
//! aiming at a fraction of log |A| over the valid neighbours — and the imitation loss, alone
//! in the warm-up and as a decaying auxiliary term after it. The critics may be privileged
//! (cao2024deep): they read the ground-truth features of [`crate::train::privileged`] that
//! the actor never sees.

use super::config::SacConfig;
use super::critic::{QNet, critic_batch};
use super::replay::Transition;
use crate::error::{Error, Result};
use burn::grad_clipping::GradientClippingConfig;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use fare_agent::policy::{Batch, ModelMeta, NetConfig, PolicyModel, PolicyNet};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Losses of one gradient step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Mean of the two critics' MSE.
    pub q_loss: f64,
    /// Policy loss Σπ(α logπ − min Q).
    pub policy_loss: f64,
    /// Mean policy entropy over the batch.
    pub entropy: f64,
    /// Imitation cross-entropy (warm-up steps, and SAC steps with an auxiliary weight).
    pub imitation_loss: f64,
}

/// Scalar state saved with a checkpoint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LearnerState {
    /// log α.
    pub log_alpha: f64,
    /// Gradient steps so far.
    pub updates: u64,
    /// Episodes so far.
    pub episodes: u64,
}

/// The networks and their optimisers.
pub struct Learner {
    /// The policy.
    pub policy: PolicyNet,
    q1: QNet,
    q2: QNet,
    q1_target: QNet,
    q2_target: QNet,
    opt_policy: ModuleOptimizer,
    opt_q1: ModuleOptimizer,
    opt_q2: ModuleOptimizer,
    /// Counters and the temperature.
    pub state: LearnerState,
    net: NetConfig,
    privileged: bool,
    device: Device,
}

/// A batch as the actor reads it (the belief only) and as the critics do (with the ground
/// truth when they are privileged).
struct Batches {
    actor: Batch,
    next_actor: Batch,
    critic: Batch,
    next_critic: Batch,
}

fn adam(clip: f32) -> ModuleOptimizer {
    AdamConfig::new().with_grad_clipping(Some(GradientClippingConfig::Norm(clip))).init()
}

fn scalar(t: Tensor<1>) -> f64 {
    t.into_scalar::<f32>() as f64
}

fn ck_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Checkpoint { path: path.into(), source: e.to_string().into() }
}

impl Learner {
    /// Fresh networks on `device` (an autodiff device).
    pub fn new(net: NetConfig, sac: &SacConfig, device: Device) -> Self {
        let q1 = QNet::new(&net, sac.privileged_critic, &device);
        let q2 = QNet::new(&net, sac.privileged_critic, &device);
        Self {
            policy: PolicyNet::new(&net, &device),
            q1_target: q1.clone(),
            q2_target: q2.clone(),
            q1,
            q2,
            opt_policy: adam(sac.clip_policy),
            opt_q1: adam(sac.clip_q),
            opt_q2: adam(sac.clip_q),
            state: LearnerState { log_alpha: sac.init_log_alpha, updates: 0, episodes: 0 },
            net,
            privileged: sac.privileged_critic,
            device,
        }
    }

    /// The policy as a model file (weights without autodiff).
    pub fn model(&self, meta: ModelMeta) -> PolicyModel {
        PolicyModel { net: self.policy.valid(), meta }
    }

    /// The device training runs on.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// `batch` as the actor and the critics read it.
    fn batches(&self, batch: &[&Transition]) -> Batches {
        let obs: Vec<_> = batch.iter().map(|t| t.obs.as_ref()).collect();
        let next: Vec<_> = batch.iter().map(|t| t.next.as_ref()).collect();
        let (actor, next_actor) = (Batch::new(&obs, &self.device), Batch::new(&next, &self.device));
        if !self.privileged {
            return Batches {
                critic: actor.clone(),
                next_critic: next_actor.clone(),
                actor,
                next_actor,
            };
        }
        let truth: Vec<&[f32]> = batch.iter().map(|t| t.privileged.as_ref()).collect();
        let next_truth: Vec<&[f32]> = batch.iter().map(|t| t.next_privileged.as_ref()).collect();
        Batches {
            critic: critic_batch(&obs, &truth, &self.device),
            next_critic: critic_batch(&next, &next_truth, &self.device),
            actor,
            next_actor,
        }
    }

    /// One SAC step on `batch`: critics, policy (with the imitation cross-entropy weighted by
    /// `imitation_weight`, 0 for none), temperature, and the target copy when due.
    pub fn sac_step(
        &mut self,
        batch: &[&Transition],
        cfg: &SacConfig,
        imitation_weight: f64,
    ) -> StepStats {
        let b = self.batches(batch);
        let q_loss = self.critic_step(&b, batch, cfg);
        let (policy_loss, entropy, imitation_loss) =
            self.actor_step(&b, batch, cfg, imitation_weight);
        self.count_update(cfg);
        StepStats { q_loss, policy_loss, entropy, imitation_loss }
    }

    /// One imitation step: cross-entropy of the guidepost slot (transitions without one are
    /// skipped); the critics learn from the same batch with the SAC target.
    pub fn imitation_step(&mut self, batch: &[&Transition], lr: f64, cfg: &SacConfig) -> StepStats {
        let with: Vec<&Transition> =
            batch.iter().copied().filter(|t| t.teacher.is_some()).collect();
        if with.is_empty() {
            return StepStats::default();
        }
        let n = with.len();
        let obs: Vec<_> = with.iter().map(|t| t.obs.as_ref()).collect();
        let taught = Batch::new(&obs, &self.device);
        let teacher: Vec<i64> = with.iter().map(|t| t.teacher.unwrap_or(0) as i64).collect();
        let teacher = Tensor::<2, Int>::from_data(TensorData::new(teacher, [n, 1]), &self.device);
        let logp = self.policy.forward(&taught);
        let entropy = -scalar((logp.clone().exp() * logp.clone()).sum_dim(1).mean());
        let loss = logp.gather(1, teacher).mean().neg();
        let imitation_loss = scalar(loss.clone());
        let g = GradientsParams::from_grads(loss.backward(), &self.policy);
        self.policy = self.opt_policy.step(lr, self.policy.clone(), g);
        let b = self.batches(batch);
        let q_loss = self.critic_step(&b, batch, cfg);
        self.count_update(cfg);
        StepStats { q_loss, policy_loss: 0.0, entropy, imitation_loss }
    }

    fn count_update(&mut self, cfg: &SacConfig) {
        self.state.updates += 1;
        if self.state.updates.is_multiple_of(cfg.target_every) {
            self.q1_target = self.q1.clone();
            self.q2_target = self.q2.clone();
        }
    }

    /// Critic step: both critics regress r + γ(1−d) Σ_a' π(a')(min Q_targ(a') − α log π(a')).
    /// `b` holds `batch`'s observations and next observations. Returns the mean of the two
    /// losses.
    fn critic_step(&mut self, b: &Batches, batch: &[&Transition], cfg: &SacConfig) -> f64 {
        let n = batch.len();
        let dev = &self.device;
        let alpha = self.state.log_alpha.exp();
        let actions: Vec<i64> = batch.iter().map(|t| t.action as i64).collect();
        let actions = Tensor::<2, Int>::from_data(TensorData::new(actions, [n, 1]), dev);
        let rewards: Vec<f32> = batch.iter().map(|t| t.reward).collect();
        let rewards = Tensor::<2>::from_data(TensorData::new(rewards, [n, 1]), dev);
        let notdone: Vec<f32> = batch.iter().map(|t| if t.done { 0.0 } else { 1.0 }).collect();
        let notdone = Tensor::<2>::from_data(TensorData::new(notdone, [n, 1]), dev);

        let nb = &b.next_critic;
        let next_logp = self.policy.forward(&b.next_actor).detach();
        let next_q = self.q1_target.forward(nb).min_pair(self.q2_target.forward(nb)).detach();
        let v = (next_logp.clone().exp() * (next_q - next_logp.mul_scalar(alpha))).sum_dim(1);
        let y = (rewards + notdone * v.mul_scalar(cfg.gamma)).detach();

        let q1 = self.q1.forward(&b.critic).gather(1, actions.clone());
        let l1 = (q1 - y.clone()).square().mean();
        let q2 = self.q2.forward(&b.critic).gather(1, actions);
        let l2 = (q2 - y).square().mean();
        let q_loss = (scalar(l1.clone()) + scalar(l2.clone())) / 2.0;
        let g1 = GradientsParams::from_grads(l1.backward(), &self.q1);
        self.q1 = self.opt_q1.step(cfg.lr_q, self.q1.clone(), g1);
        let g2 = GradientsParams::from_grads(l2.backward(), &self.q2);
        self.q2 = self.opt_q2.step(cfg.lr_q, self.q2.clone(), g2);
        q_loss
    }

    /// Policy step Σ_a π(a)(α log π(a) − min Q(a)) + w·CE(teacher) on `b`, `batch`'s
    /// observations, and the temperature update; returns the policy loss, the mean entropy
    /// and the imitation cross-entropy (over the transitions with a teacher slot).
    fn actor_step(
        &mut self,
        b: &Batches,
        batch: &[&Transition],
        cfg: &SacConfig,
        imitation_weight: f64,
    ) -> (f64, f64, f64) {
        let n = batch.len();
        let dev = &self.device;
        let alpha = self.state.log_alpha.exp();
        let logp = self.policy.forward(&b.actor);
        let p = logp.clone().exp();
        let q = self.q1.forward(&b.critic).min_pair(self.q2.forward(&b.critic)).detach();
        let entropy = -scalar((p.clone() * logp.clone()).sum_dim(1).mean());
        let soft = (p * (logp.clone().mul_scalar(alpha) - q)).sum_dim(1).mean();
        let policy_loss = scalar(soft.clone());
        let taught = batch.iter().filter(|t| t.teacher.is_some()).count();
        let teacher: Vec<i64> = batch.iter().map(|t| t.teacher.unwrap_or(0) as i64).collect();
        let teacher = Tensor::<2, Int>::from_data(TensorData::new(teacher, [n, 1]), dev);
        let has: Vec<f32> =
            batch.iter().map(|t| f32::from(u8::from(t.teacher.is_some()))).collect();
        let has = Tensor::<2>::from_data(TensorData::new(has, [n, 1]), dev);
        let ce = (logp.gather(1, teacher) * has).sum().neg().div_scalar(taught.max(1) as f64);
        let imitation_loss = scalar(ce.clone());
        let pl = if imitation_weight > 0.0 && taught > 0 {
            soft + ce.mul_scalar(imitation_weight)
        } else {
            soft
        };
        let gp = GradientsParams::from_grads(pl.backward(), &self.policy);
        self.policy = self.opt_policy.step(cfg.lr_policy, self.policy.clone(), gp);
        // d/d log α of −log α (Σπ log π + H̄) is H − H̄.
        let slots = batch.iter().map(|t| t.obs.slot_count().max(2) as f64).sum::<f64>() / n as f64;
        let target = cfg.entropy_fraction * slots.ln();
        self.state.log_alpha -= cfg.lr_alpha * (entropy - target);
        self.state.log_alpha = self.state.log_alpha.clamp(-12.0, 2.0);
        (policy_loss, entropy, imitation_loss)
    }

    /// Writes networks, optimisers and counters under `dir`.
    pub fn save(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| ck_err(dir, e))?;
        let f = |n: &str| dir.join(n);
        self.policy.clone().save_file(f("policy.bpk")).map_err(|e| ck_err(&f("policy.bpk"), e))?;
        self.q1.clone().save_file(f("q1.bpk")).map_err(|e| ck_err(&f("q1.bpk"), e))?;
        self.q2.clone().save_file(f("q2.bpk")).map_err(|e| ck_err(&f("q2.bpk"), e))?;
        self.opt_policy.save(f("opt_policy.bpk")).map_err(|e| ck_err(&f("opt_policy.bpk"), e))?;
        self.opt_q1.save(f("opt_q1.bpk")).map_err(|e| ck_err(&f("opt_q1.bpk"), e))?;
        self.opt_q2.save(f("opt_q2.bpk")).map_err(|e| ck_err(&f("opt_q2.bpk"), e))?;
        let state = serde_json::to_string_pretty(&(self.state, self.net, self.privileged))
            .map_err(|e| ck_err(dir, e))?;
        std::fs::write(f("state.json"), state).map_err(|e| ck_err(&f("state.json"), e))
    }

    /// Restores a checkpoint written by [`save`](Self::save); the networks must have the
    /// sizes in `net`.
    pub fn load(dir: &Path, net: NetConfig, sac: &SacConfig, device: Device) -> Result<Self> {
        let f = |n: &str| dir.join(n);
        let text =
            std::fs::read_to_string(f("state.json")).map_err(|e| ck_err(&f("state.json"), e))?;
        let (state, saved_net, privileged): (LearnerState, NetConfig, bool) =
            serde_json::from_str(&text).map_err(|e| ck_err(&f("state.json"), e))?;
        if saved_net != net || privileged != sac.privileged_critic {
            return Err(ck_err(
                dir,
                format!(
                    "networks {saved_net:?} (privileged critic: {privileged}) differ from the \
                     config's {net:?} (privileged critic: {})",
                    sac.privileged_critic
                ),
            ));
        }
        let mut l = Self::new(net, sac, device);
        l.policy =
            l.policy.try_load_file(f("policy.bpk")).map_err(|e| ck_err(&f("policy.bpk"), e))?;
        l.q1 = l.q1.try_load_file(f("q1.bpk")).map_err(|e| ck_err(&f("q1.bpk"), e))?;
        l.q2 = l.q2.try_load_file(f("q2.bpk")).map_err(|e| ck_err(&f("q2.bpk"), e))?;
        l.q1_target = l.q1.clone();
        l.q2_target = l.q2.clone();
        l.opt_policy = adam(sac.clip_policy)
            .load(f("opt_policy.bpk"))
            .map_err(|e| ck_err(&f("opt_policy.bpk"), e))?;
        l.opt_q1 =
            adam(sac.clip_q).load(f("opt_q1.bpk")).map_err(|e| ck_err(&f("opt_q1.bpk"), e))?;
        l.opt_q2 =
            adam(sac.clip_q).load(f("opt_q2.bpk")).map_err(|e| ck_err(&f("opt_q2.bpk"), e))?;
        l.state = state;
        Ok(l)
    }
}
