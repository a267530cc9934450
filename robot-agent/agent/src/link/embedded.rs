//! The reasoner service in-process, on a clone of the robot's Zenoh session: the demo's
//! graphs and paths still go through Zenoh publications, subscriptions and liveliness.

use crate::error::{Error, Result};
use fare_protocol::error::error_line;
use fare_reasoner::service::{ServiceConfig, serve};
use std::thread::JoinHandle;
use tokio::sync::watch;

/// A running in-process reasoner; stops when dropped.
pub struct EmbeddedReasoner {
    stop: watch::Sender<bool>,
    thread: Option<JoinHandle<()>>,
}

impl EmbeddedReasoner {
    /// Starts the reasoner service with its defaults (the heuristic, no LLM) on `session`.
    pub fn start_default(session: zenoh::Session) -> Result<Self> {
        Self::start(session, ServiceConfig::default())
    }

    /// Starts the reasoner service on `session` in a thread of its own.
    pub fn start(session: zenoh::Session, cfg: ServiceConfig) -> Result<Self> {
        let (stop, rx) = watch::channel(false);
        // Zenoh refuses to be dropped inside a current-thread runtime (it panics there), and
        // `serve` drops its session when it returns: one worker thread, multi-thread kind.
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .map_err(Error::EmbeddedReasoner)?;
        let thread = std::thread::Builder::new()
            .name("embedded-reasoner".into())
            .spawn(move || {
                if let Err(e) = rt.block_on(serve(session, cfg, rx)) {
                    tracing::error!("embedded reasoner stopped: {}", error_line(&e));
                }
            })
            .map_err(Error::EmbeddedReasoner)?;
        Ok(Self { stop, thread: Some(thread) })
    }
}

impl Drop for EmbeddedReasoner {
    fn drop(&mut self) {
        let _ = self.stop.send(true);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// stopping at once (as a failed start of the run after it does) ends the
    /// thread cleanly; it used to panic when the session was dropped in its runtime.
    #[test]
    fn a_reasoner_stopped_at_once_does_not_panic() {
        let session = crate::link::open_session(crate::link::zenoh_config(None).unwrap()).unwrap();
        let mut r = EmbeddedReasoner::start_default(session).unwrap();
        // The reasoner's clone is the last one now: it is dropped inside its runtime.
        let _ = r.stop.send(true);
        let joined = r.thread.take().unwrap().join();
        assert!(joined.is_ok(), "the embedded reasoner's thread panicked");
    }
}
