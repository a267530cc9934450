//! The robot's side of the Zenoh link: publish the global graph, receive paths, watch the
//! reasoner's liveliness ([`session::Link`]); run the reasoner in-process over the same
//! session for the demo ([`embedded::EmbeddedReasoner`]); or answer in the decision loop
//! without Zenoh, deterministically ([`inline::InlineReasoner`], for bench and training).
//!
//! Keys (robot id in every key, so one reasoner serves many robots; see `fare_protocol::keys`):
//! `fare/<robot>/graph` out, `fare/<robot>/path` in, `fare/<robot>/status` out, liveliness
//! `fare/<robot>/alive/agent` declared and `fare/<robot>/alive/reasoner` watched.

pub mod embedded;
pub mod graph_msg;
pub mod inline;
pub mod session;

pub use embedded::EmbeddedReasoner;
pub use inline::InlineReasoner;
pub use session::Link;

use crate::decision::Agent;

/// Whatever brings reasoner paths to a decision: the Zenoh [`Link`] or the synchronous
/// [`InlineReasoner`].
pub trait GuidanceSource {
    /// Before a decision: hand what arrived to the agent's guidance.
    fn before_decision(&mut self, agent: &mut Agent);

    /// After a decision: send the global graph when it is due (and telemetry).
    fn after_decision(&mut self, agent: &mut Agent, coverage: Option<f64>, pose: fare_sim::Point2);
}

use crate::error::{Error, Result};
use std::path::Path;

/// A Zenoh config from a JSON5 file, or — without one — a peer that listens nowhere and does
/// not scout (everything in one process, as for `--reasoner embedded`).
pub fn zenoh_config(file: Option<&Path>) -> Result<zenoh::Config> {
    match file {
        Some(p) => zenoh::Config::from_file(p)
            .map_err(|e| Error::Link(format!("zenoh config {}: {e}", p.display()))),
        None => {
            let mut c = zenoh::Config::default();
            for (k, v) in [
                ("mode", r#""peer""#),
                ("scouting/multicast/enabled", "false"),
                ("listen/endpoints", "[]"),
            ] {
                c.insert_json5(k, v).map_err(|e| Error::Link(format!("zenoh config {k}: {e}")))?;
            }
            Ok(c)
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_shipped_zenoh_config_parses() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/zenoh");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "json5") {
                super::zenoh_config(Some(&p)).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                n += 1;
            }
        }
        assert!(n >= 6, "only {n} configs found");
        assert!(super::zenoh_config(Some(std::path::Path::new("/nonexistent.json5"))).is_err());
    }
}
