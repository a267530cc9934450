//! The robot's side of the Zenoh link: publish the global graph, receive paths, watch the
//! reasoner's liveliness ([`session::Link`]); run the reasoner in-process over the same
//! session for the demo (`embedded::EmbeddedReasoner`, cargo feature `embedded-reasoner`); or
//! answer in the decision loop without Zenoh, deterministically ([`inline::InlineReasoner`],
//! the reasoner's pure core, for bench and training).
//!
//! Keys (robot id in every key, so one reasoner serves many robots; see `fare_protocol::keys`):
//! `fare/<robot>/graph` out, `fare/<robot>/path` in, `fare/<robot>/status` out, liveliness
//! `fare/<robot>/alive/agent` declared and `fare/<robot>/alive/reasoner` watched.

#[cfg(feature = "embedded-reasoner")]
pub mod embedded;
pub mod graph_msg;
pub mod inline;
pub mod session;

#[cfg(feature = "embedded-reasoner")]
pub use embedded::EmbeddedReasoner;
pub use inline::InlineReasoner;
pub use session::{Link, LinkStats};

use crate::decision::Agent;
use crate::error::{Error, Result};
use std::path::Path;
use std::time::Duration;
use zenoh::Wait;

/// Whatever brings reasoner paths to a decision: the Zenoh [`Link`] or the synchronous
/// [`InlineReasoner`]. `now` is the time on the robot's clock (see [`crate::clock`]): what
/// arrives is stamped with it, so a path's age is measured on the same clock as decisions.
pub trait GuidanceSource {
    /// Before a decision: hand what arrived to the agent's guidance.
    fn before_decision(&mut self, agent: &mut Agent, now: Duration);

    /// After a decision: send the global graph when it is due (and telemetry).
    fn after_decision(
        &mut self,
        agent: &mut Agent,
        coverage: Option<f64>,
        pose: fare_sim::Point2,
        now: Duration,
    );
}

/// Largest Zenoh session config file, bytes.
pub const MAX_ZENOH_CONFIG_BYTES: u64 = fare_protocol::input::MIB;

/// A Zenoh config from a JSON5 file (read as every file a user names is, capped at
/// [`MAX_ZENOH_CONFIG_BYTES`]), or — without one — a peer that listens nowhere and does not
/// scout (everything in one process, as for `--reasoner embedded`).
pub fn zenoh_config(file: Option<&Path>) -> Result<zenoh::Config> {
    match file {
        Some(p) => {
            let text = fare_protocol::input::read_text(p, MAX_ZENOH_CONFIG_BYTES)?;
            let yaml = p.extension().is_some_and(|e| e == "yaml" || e == "yml");
            // Zenoh reads YAML only from a path; the check above has vetted that path.
            let parsed =
                if yaml { zenoh::Config::from_file(p) } else { zenoh::Config::from_json5(&text) };
            parsed.map_err(|source| Error::ZenohConfig { what: p.display().to_string(), source })
        }
        None => {
            let mut c = zenoh::Config::default();
            for (k, v) in [
                ("mode", r#""peer""#),
                ("scouting/multicast/enabled", "false"),
                ("listen/endpoints", "[]"),
            ] {
                c.insert_json5(k, v)
                    .map_err(|source| Error::ZenohConfig { what: k.to_string(), source })?;
            }
            Ok(c)
        }
    }
}

/// Opens a Zenoh session on `cfg`.
pub fn open_session(cfg: zenoh::Config) -> Result<zenoh::Session> {
    zenoh::open(cfg).wait().map_err(|source| Error::Zenoh { action: "opening the session", source })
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
        // issue 19: a device is refused before it is opened, not read forever
        let e = super::zenoh_config(Some(std::path::Path::new("/dev/zero"))).unwrap_err();
        assert!(e.to_string().contains("/dev/zero: not a regular file"), "{e}");
    }
}
