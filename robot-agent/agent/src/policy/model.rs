//! The policy model file: a small header (magic, JSON metadata, the SHA-256 of the weights)
//! followed by the burnpack record of the policy network's weights.
//!
//! ```text
//! b"FAREPOL2" | u32 LE metadata length | metadata JSON | SHA-256 of the burnpack bytes (32) | burnpack bytes
//! ```
//!
//! The checksum is checked before the weights are decoded: a flipped byte in a tensor would
//! otherwise load and steer the robot with wrong weights. (`FAREPOL1` files, from before the
//! checksum, are refused with a message saying so.)
//!
//! The shipped model (`models/policy.fpm`, the output of `robot-agent train` with
//! `configs/train.toml`) is embedded in the binary; `--model FILE` loads another one.

use super::network::{NetConfig, PolicyNet};
use crate::error::{BoxError, Error, Result};
use crate::guidance::goal_choice::GoalWeights;
use burn::module::Module;
use burn::prelude::*;
use burn::store::ModuleRecord;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"FAREPOL2";
/// The magic of the format before the checksum.
const MAGIC_V1: &[u8; 8] = b"FAREPOL1";
/// Metadata larger than this is not a model file of ours.
const MAX_META: usize = 64 * 1024;
/// Bytes of the weights' checksum.
const DIGEST_LEN: usize = 32;
/// Largest model file `--model` may name, bytes (the shipped one is about 110 KB).
pub const MAX_MODEL_BYTES: u64 = 256 * fare_protocol::input::MIB;

/// The shipped model file.
pub const SHIPPED: &[u8] = include_bytes!("../../../../models/policy.fpm");

/// What a model file says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    /// Network sizes the weights belong to.
    pub net: NetConfig,
    /// Window half-size the observation positions were normalised by, metres.
    pub window_m: f64,
    /// Episodes of training behind the weights.
    pub episodes: u64,
    /// Gradient steps behind the weights.
    pub updates: u64,
    /// A free-form note (the command and config that produced it).
    pub note: String,
    /// The learned goal choice the guideposts head for (`train`'s goal stage, from the
    /// oracle's cost-to-go); `None` (and in files from before it): the guidance's own goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<GoalWeights>,
}

/// A policy network with the metadata it was saved with.
#[derive(Debug, Clone)]
pub struct PolicyModel {
    /// The weights.
    pub net: PolicyNet,
    /// Its metadata.
    pub meta: ModelMeta,
}

fn err(path: &Path, source: impl Into<BoxError>) -> Error {
    Error::Model { path: path.to_path_buf(), source: source.into() }
}

impl PolicyModel {
    /// A freshly initialised policy of size `net` on `device` for observations windowed at
    /// `window_m`, noted as `note` (no training behind it yet).
    pub fn untrained(net: NetConfig, window_m: f64, note: &str, device: &Device) -> Self {
        Self {
            net: PolicyNet::new(&net, device),
            meta: ModelMeta {
                net,
                window_m,
                episodes: 0,
                updates: 0,
                note: note.into(),
                goal: None,
            },
        }
    }

    /// Encodes the model.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let meta = serde_json::to_vec(&self.meta).map_err(|e| err(Path::new("<memory>"), e))?;
        let record = self
            .net
            .clone()
            .into_record()
            .into_bytes()
            .map_err(|e| err(Path::new("<memory>"), format!("weights: {e}")))?;
        let mut out = Vec::with_capacity(12 + meta.len() + DIGEST_LEN + record.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&(meta.len() as u32).to_le_bytes());
        out.extend_from_slice(&meta);
        out.extend_from_slice(&Sha256::digest(&*record));
        out.extend_from_slice(&record);
        Ok(out)
    }

    /// Decodes a model from `bytes`; `path` names the source in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path, device: &Device) -> Result<Self> {
        if bytes.len() >= 8 && &bytes[..8] == MAGIC_V1 {
            return Err(err(
                path,
                "an old FAREPOL1 model without a checksum of its weights: save it again with this version (robot-agent train writes FAREPOL2)",
            ));
        }
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(err(path, "not a FARE policy model (bad magic; expected FAREPOL2)"));
        }
        let len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize;
        if len > MAX_META || 12 + len + DIGEST_LEN > bytes.len() {
            return Err(err(path, format!("truncated or corrupt header (metadata {len} bytes)")));
        }
        let meta: ModelMeta =
            serde_json::from_slice(&bytes[12..12 + len]).map_err(|e| err(path, e))?;
        meta.net.validate().map_err(|e| err(path, e))?;
        if meta.goal.is_some_and(|g| !g.is_finite()) {
            return Err(err(path, "goal weights must be finite numbers"));
        }
        if !(meta.window_m.is_finite() && meta.window_m > 0.0) {
            return Err(err(path, format!("window_m {} must be positive", meta.window_m)));
        }
        let (digest, weights) = bytes[12 + len..].split_at(DIGEST_LEN);
        if Sha256::digest(weights).as_slice() != digest {
            return Err(err(path, "weights do not match their checksum (the file is corrupt)"));
        }
        let record =
            ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(weights.to_vec()))
                .map_err(|e| err(path, format!("weights: {e}")))?;
        // A record that does not match the network's shapes is refused by the loader; burn
        // panics on some malformed buffers instead of returning an error, so catch that too.
        let skeleton = PolicyNet::new(&meta.net, device);
        let loaded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            skeleton.try_load_record(record)
        }))
        .map_err(|_| err(path, "weights: corrupt record"))?
        .map_err(|e| err(path, format!("weights do not fit the network in the metadata: {e}")))?;
        Ok(Self { net: loaded, meta })
    }

    /// Writes the model to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes()?;
        std::fs::write(path, bytes).map_err(|e| Error::write(path, e))
    }

    /// Reads a model from `path`.
    pub fn load(path: &Path, device: &Device) -> Result<Self> {
        // A missing, special or oversized file: the reader's error names it.
        let bytes = fare_protocol::input::read_bytes(path, MAX_MODEL_BYTES)?;
        Self::from_bytes(&bytes, path, device)
    }

    /// The model shipped in the binary.
    pub fn shipped(device: &Device) -> Result<Self> {
        Self::from_bytes(SHIPPED, &PathBuf::from("<embedded models/policy.fpm>"), device)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::cpu;

    /// one flipped byte anywhere in the weights is refused, not loaded.
    #[test]
    fn corrupted_weights_are_refused() {
        let dev = cpu();
        let good = SHIPPED.to_vec();
        let p = Path::new("m.fpm");
        PolicyModel::from_bytes(&good, p, &dev).unwrap();
        let len = u32::from_le_bytes([good[8], good[9], good[10], good[11]]) as usize;
        let weights = 12 + len + DIGEST_LEN;
        for at in [weights, weights + (good.len() - weights) / 2, good.len() - 1] {
            let mut bad = good.clone();
            bad[at] ^= 0x10;
            let e = crate::error::error_line(&PolicyModel::from_bytes(&bad, p, &dev).unwrap_err());
            assert!(e.contains("m.fpm") && e.contains("do not match their checksum"), "{e}");
        }
        let mut v1 = good.clone();
        v1[..8].copy_from_slice(MAGIC_V1);
        let e = crate::error::error_line(&PolicyModel::from_bytes(&v1, p, &dev).unwrap_err());
        assert!(e.contains("old FAREPOL1 model"), "{e}");
        let e = PolicyModel::from_bytes(&good[..weights - 1], p, &dev).unwrap_err();
        let e = crate::error::error_line(&e);
        assert!(e.contains("truncated or corrupt header"), "{e}");
    }

    /// The shipped file is what saving its model gives back, byte for byte.
    #[test]
    fn saving_the_shipped_model_gives_the_shipped_file() {
        let m = PolicyModel::shipped(&cpu()).unwrap();
        assert!(m.to_bytes().unwrap() == SHIPPED);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_not_read_as_a_model() {
        let e = PolicyModel::load(Path::new("/dev/zero"), &cpu()).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}
