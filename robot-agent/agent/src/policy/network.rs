//! The attention network (burn): a graph-masked [`Encoder`] over the local graph, a decoder
//! that attends from the robot's node, and a pointer over the neighbour slots ([`PolicyNet`]).
//! The training's critics reuse the encoder on the same [`Batch`] with more features per node
//! (the lab's `train::critic`).

use super::observation::{FEATURES, MAX_NODES, MAX_SLOTS, Observation};
use burn::nn::attention::{MhaInput, MultiHeadAttention, MultiHeadAttentionConfig};
use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::{log_softmax, relu};
use serde::{Deserialize, Serialize};

/// Logit of a masked slot: far below anything the pointer produces (|u| ≤ 10), so its
/// probability is below e⁻³⁰ of a real slot's ([`Policy::probabilities`](super::Policy::probabilities)
/// reports it as exactly 0), yet not so far that `exp` of it underflows: glibc's `expf` takes a
/// slow error path below about −88, and with −1e8 (and burn's default attention mask of −1e4)
/// that path was a quarter of a training step's time.
const MASKED_LOGIT: f64 = -40.0;
/// Score of a masked attention pair (burn's default is −1e4; see [`MASKED_LOGIT`]).
const MASKED_SCORE: f64 = -40.0;

/// Sizes of the networks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetConfig {
    /// Embedding width.
    pub embed_dim: usize,
    /// Attention heads (must divide `embed_dim`).
    pub heads: usize,
    /// Graph-masked encoder layers (the receptive field in hops).
    pub layers: usize,
}

impl Default for NetConfig {
    fn default() -> Self {
        Self { embed_dim: 32, heads: 4, layers: 2 }
    }
}

impl NetConfig {
    /// Checks the sizes.
    pub fn validate(&self) -> Result<(), String> {
        if self.embed_dim == 0 || self.heads == 0 || self.layers == 0 {
            return Err("embed_dim, heads and layers must be positive".into());
        }
        if !self.embed_dim.is_multiple_of(self.heads) {
            return Err(format!(
                "embed_dim {} is not a multiple of heads {}",
                self.embed_dim, self.heads
            ));
        }
        Ok(())
    }
}

/// A batch of observations as tensors.
#[derive(Debug, Clone)]
pub struct Batch {
    /// `[B, N, F]` node features.
    pub features: Tensor<3>,
    /// `[B, N, N]`, true = masked.
    pub adjacency_mask: Tensor<3, Bool>,
    /// `[B, N]`, true = padding node.
    pub node_mask: Tensor<2, Bool>,
    /// `[B, K]` local index of each slot.
    pub slots: Tensor<2, Int>,
    /// `[B, K]`, true = padding slot.
    pub slot_mask: Tensor<2, Bool>,
}

impl Batch {
    /// Stacks `obs` on `device` (the actor's input).
    pub fn new(obs: &[&Observation], device: &Device) -> Self {
        Self::stack(obs, None, device)
    }

    /// Stacks `obs` with `width` more features per node appended (`extra[i]` holds
    /// `MAX_NODES × width` values for `obs[i]`; missing rows are zeros).
    pub fn with_extra_features(
        obs: &[&Observation],
        extra: &[&[f32]],
        width: usize,
        device: &Device,
    ) -> Self {
        Self::stack(obs, Some((extra, width)), device)
    }

    fn stack(obs: &[&Observation], extra: Option<(&[&[f32]], usize)>, device: &Device) -> Self {
        let b = obs.len();
        let width = FEATURES + extra.map_or(0, |(_, w)| w);
        let mut f = Vec::with_capacity(b * MAX_NODES * width);
        let mut adj = Vec::with_capacity(b * MAX_NODES * MAX_NODES);
        let mut pad = Vec::with_capacity(b * MAX_NODES);
        let mut slots = Vec::with_capacity(b * MAX_SLOTS);
        let mut smask = Vec::with_capacity(b * MAX_SLOTS);
        for (k, o) in obs.iter().enumerate() {
            match extra {
                None => f.extend_from_slice(&o.features),
                Some((p, w)) => {
                    for i in 0..MAX_NODES {
                        f.extend_from_slice(&o.features[i * FEATURES..(i + 1) * FEATURES]);
                        match p[k].get(i * w..(i + 1) * w) {
                            Some(r) => f.extend_from_slice(r),
                            None => f.extend(std::iter::repeat_n(0.0, w)),
                        }
                    }
                }
            }
            adj.extend_from_slice(&o.adjacency_mask);
            pad.extend((0..MAX_NODES).map(|i| i >= o.node_count));
            slots.extend_from_slice(&o.slots);
            smask.extend_from_slice(&o.slot_mask);
        }
        Self {
            features: Tensor::from_data(TensorData::new(f, [b, MAX_NODES, width]), device),
            adjacency_mask: Tensor::from_data(
                TensorData::new(adj, [b, MAX_NODES, MAX_NODES]),
                device,
            ),
            node_mask: Tensor::from_data(TensorData::new(pad, [b, MAX_NODES]), device),
            slots: Tensor::from_data(TensorData::new(slots, [b, MAX_SLOTS]), device),
            slot_mask: Tensor::from_data(TensorData::new(smask, [b, MAX_SLOTS]), device),
        }
    }
}

/// One pre-norm transformer layer whose attention follows the graph's edges.
#[derive(Module, Debug)]
pub struct EncoderLayer {
    attn: MultiHeadAttention,
    norm1: LayerNorm,
    ff1: Linear,
    ff2: Linear,
    norm2: LayerNorm,
}

impl EncoderLayer {
    fn new(cfg: &NetConfig, device: &Device) -> Self {
        let d = cfg.embed_dim;
        Self {
            attn: MultiHeadAttentionConfig::new(d, cfg.heads)
                .with_dropout(0.0)
                .with_min_float(MASKED_SCORE)
                .init(device),
            norm1: LayerNormConfig::new(d).init(device),
            ff1: LinearConfig::new(d, 2 * d).init(device),
            ff2: LinearConfig::new(2 * d, d).init(device),
            norm2: LayerNormConfig::new(d).init(device),
        }
    }

    fn forward(&self, x: Tensor<3>, mask: Tensor<3, Bool>) -> Tensor<3> {
        let h = self.norm1.forward(x.clone());
        let x = x + self.attn.forward(MhaInput::self_attn(h).mask_attn(mask)).context;
        let h = self.norm2.forward(x.clone());
        x + self.ff2.forward(relu(self.ff1.forward(h)))
    }
}

/// Embedding, graph-masked encoder and the decoder from the robot's node.
#[derive(Module, Debug)]
pub struct Encoder {
    embed: Linear,
    layers: Vec<EncoderLayer>,
    norm: LayerNorm,
    decoder: MultiHeadAttention,
    merge: Linear,
}

/// What the encoder gives the heads.
#[derive(Debug)]
pub struct Encoded {
    /// `[B, 1, d]` decoded state of the robot's node.
    pub state: Tensor<3>,
    /// `[B, K, d]` embeddings of the slot nodes.
    pub slots: Tensor<3>,
}

impl Encoder {
    /// An encoder of nodes with `inputs` features each.
    pub fn new(cfg: &NetConfig, inputs: usize, device: &Device) -> Self {
        let d = cfg.embed_dim;
        Self {
            embed: LinearConfig::new(inputs, d).init(device),
            layers: (0..cfg.layers).map(|_| EncoderLayer::new(cfg, device)).collect(),
            norm: LayerNormConfig::new(d).init(device),
            decoder: MultiHeadAttentionConfig::new(d, cfg.heads)
                .with_dropout(0.0)
                .with_min_float(MASKED_SCORE)
                .init(device),
            merge: LinearConfig::new(2 * d, d).init(device),
        }
    }

    /// The robot's decoded state and the slot nodes' embeddings of batch `b`.
    pub fn forward(&self, b: &Batch) -> Encoded {
        let mut h = self.embed.forward(b.features.clone());
        for layer in &self.layers {
            h = layer.forward(h, b.adjacency_mask.clone());
        }
        let h = self.norm.forward(h);
        let [batch, _, d] = h.dims();
        let current = h.clone().slice([0..batch, 0..1, 0..d]);
        let decoded = self
            .decoder
            .forward(
                MhaInput::new(current.clone(), h.clone(), h.clone()).mask_pad(b.node_mask.clone()),
            )
            .context;
        let state = self.merge.forward(Tensor::cat(vec![decoded, current], 2));
        let [_, k] = b.slots.dims();
        let idx = b.slots.clone().unsqueeze_dim::<3>(2).expand([batch, k, d]);
        let slots = h.gather(1, idx);
        Encoded { state, slots }
    }
}

/// The policy: a pointer from the robot's decoded state over its neighbour slots.
#[derive(Module, Debug)]
pub struct PolicyNet {
    encoder: Encoder,
    query: Linear,
    key: Linear,
}

impl PolicyNet {
    /// A freshly initialised policy.
    pub fn new(cfg: &NetConfig, device: &Device) -> Self {
        let d = cfg.embed_dim;
        Self {
            encoder: Encoder::new(cfg, FEATURES, device),
            query: LinearConfig::new(d, d).with_bias(false).init(device),
            key: LinearConfig::new(d, d).with_bias(false).init(device),
        }
    }

    /// `[B, K]` log-probabilities of the slots; padding slots get ≈ −1e8 (probability 0).
    pub fn forward(&self, b: &Batch) -> Tensor<2> {
        let e = self.encoder.forward(b);
        let [batch, k, d] = e.slots.dims();
        let q = self.query.forward(e.state);
        let key = self.key.forward(e.slots);
        let u = q.matmul(key.swap_dims(1, 2)).div_scalar((d as f64).sqrt()).tanh().mul_scalar(10.0);
        let u = u.reshape([batch, k]).mask_fill(b.slot_mask.clone(), MASKED_LOGIT);
        log_softmax(u, 1)
    }
}
