//! The critics of discrete SAC: the policy's graph-masked [`Encoder`] with a Q value per
//! neighbour slot instead of the pointer. A privileged critic reads the ground truth of
//! [`super::privileged`] beside the belief's features; only the actor ships.

use super::privileged::PRIVILEGED_FEATURES;
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use fare_agent::policy::observation::{FEATURES, Observation};
use fare_agent::policy::{Batch, Encoder, NetConfig};

/// The critics' input: `obs` with each node's privileged features appended (`truth[i]` holds
/// `MAX_NODES × PRIVILEGED_FEATURES` values for `obs[i]`).
pub fn critic_batch(obs: &[&Observation], truth: &[&[f32]], device: &Device) -> Batch {
    Batch::with_extra_features(obs, truth, PRIVILEGED_FEATURES, device)
}

/// A critic: Q value of moving to each neighbour slot. A privileged critic reads
/// [`PRIVILEGED_FEATURES`] more per node ([`critic_batch`]).
#[derive(Module, Debug)]
pub struct QNet {
    encoder: Encoder,
    head: Linear,
}

impl QNet {
    /// A freshly initialised critic; `privileged` says whether it reads ground truth.
    pub fn new(cfg: &NetConfig, privileged: bool, device: &Device) -> Self {
        let inputs = FEATURES + if privileged { PRIVILEGED_FEATURES } else { 0 };
        Self {
            encoder: Encoder::new(cfg, inputs, device),
            head: LinearConfig::new(2 * cfg.embed_dim, 1).init(device),
        }
    }

    /// `[B, K]` Q values; padding slots are 0.
    pub fn forward(&self, b: &Batch) -> Tensor<2> {
        let e = self.encoder.forward(b);
        let [batch, k, d] = e.slots.dims();
        let state = e.state.expand([batch, k, d]);
        let q = self.head.forward(Tensor::cat(vec![state, e.slots], 2));
        q.reshape([batch, k]).mask_fill(b.slot_mask.clone(), 0.0)
    }
}
