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

/// Whether this build runs the reasoner service in-process (cargo feature
/// `embedded-reasoner`).
pub const EMBEDDED_REASONER: bool = cfg!(feature = "embedded-reasoner");

/// A running in-process reasoner; it stops when dropped. Opaque, so that code around the run
/// needs no feature gate of its own.
pub struct EmbeddedHandle {
    #[cfg(feature = "embedded-reasoner")]
    _reasoner: EmbeddedReasoner,
}

impl std::fmt::Debug for EmbeddedHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("EmbeddedHandle")
    }
}

/// Starts the reasoner service with its defaults on `session` in this process.
///
/// # Errors
/// [`Error::NoEmbeddedReasoner`] in a build without it; [`Error::EmbeddedReasoner`] when its
/// runtime or thread cannot start.
pub fn start_embedded_reasoner(session: zenoh::Session) -> Result<EmbeddedHandle> {
    #[cfg(feature = "embedded-reasoner")]
    {
        Ok(EmbeddedHandle { _reasoner: EmbeddedReasoner::start_default(session)? })
    }
    #[cfg(not(feature = "embedded-reasoner"))]
    {
        drop(session);
        Err(Error::NoEmbeddedReasoner)
    }
}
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

/// A Zenoh config from a JSON5 file (read as every file a user names is), or — without one —
/// a peer that listens nowhere and does not scout (everything in one process, as for
/// `--reasoner embedded`): [`fare_protocol::session::zenoh_config`], the one loader of every
/// process.
pub fn zenoh_config(file: Option<&Path>) -> Result<zenoh::Config> {
    Ok(fare_protocol::session::zenoh_config(file, &Default::default())?)
}

/// Opens a Zenoh session on `cfg`.
pub fn open_session(cfg: zenoh::Config) -> Result<zenoh::Session> {
    zenoh::open(cfg).wait().map_err(|source| Error::Zenoh { action: "opening the session", source })
}
