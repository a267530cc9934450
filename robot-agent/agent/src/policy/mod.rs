//! The fast-thinking policy (paper §"Fast-Thinking Module"): an attention network over the
//! local informative graph that picks the next neighbouring viewpoint, steered by guideposts.
//!
//! - [`observation`]: the local graph as fixed-size arrays (features, edge mask, slots), the
//!   guidepost flag g_i on the path the guidance points along
//!   ([`crate::guidance::guideposts`]);
//! - [`deviation`]: how far a move strays from the guidepost waypoint (d_t, r_dev);
//! - [`network`]: the burn network (encoder and policy pointer);
//! - [`model`]: the model file (metadata + burnpack weights) and the shipped weights.
//!
//! Inference runs on burn's `flex` CPU backend by default.

pub mod deviation;
pub mod model;
pub mod network;
pub mod observation;

pub use model::{ModelMeta, PolicyModel};
pub use network::{Batch, Encoder, NetConfig, PolicyNet};
pub use observation::{Observation, observe};

use crate::error::Result;
use burn::prelude::*;
use std::path::Path;

/// The device inference runs on: burn's pure-Rust CPU backend.
pub fn cpu() -> Device {
    Device::flex()
}

/// A loaded policy, ready to act.
#[derive(Debug, Clone)]
pub struct Policy {
    model: PolicyModel,
    device: Device,
}

impl Policy {
    /// The shipped policy on the CPU.
    pub fn shipped() -> Result<Self> {
        let device = cpu();
        Ok(Self { model: PolicyModel::shipped(&device)?, device })
    }

    /// A policy from a model file on the CPU.
    pub fn from_file(path: &Path) -> Result<Self> {
        let device = cpu();
        Ok(Self { model: PolicyModel::load(path, &device)?, device })
    }

    /// Wraps a model already on `device`.
    pub fn from_model(model: PolicyModel, device: Device) -> Self {
        Self { model, device }
    }

    /// The model's metadata.
    pub fn meta(&self) -> &ModelMeta {
        &self.model.meta
    }

    /// Probabilities of the observation's real slots (they sum to 1; masked slots are 0).
    pub fn probabilities(&self, obs: &Observation) -> Vec<f32> {
        let batch = Batch::new(&[obs], &self.device);
        let logp = self.model.net.forward(&batch);
        let v: Vec<f32> = logp.exp().into_data().try_to_vec::<f32>().unwrap_or_default();
        // The network leaves masked slots below e⁻³⁰ of the others; make them exactly 0.
        let mut p: Vec<f32> = v
            .into_iter()
            .zip(&obs.slot_mask)
            .take(obs.slot_count())
            .map(|(x, &masked)| if masked { 0.0 } else { x })
            .collect();
        let sum: f32 = p.iter().sum();
        if sum > 0.0 {
            p.iter_mut().for_each(|x| *x /= sum);
        }
        p
    }
}

/// The index of the largest value (the first on ties), `None` when empty.
pub fn argmax(p: &[f32]) -> Option<usize> {
    p.iter()
        .enumerate()
        .fold(None, |best: Option<(usize, f32)>, (i, &x)| match best {
            Some((_, b)) if b >= x => best,
            _ => Some((i, x)),
        })
        .map(|(i, _)| i)
}
