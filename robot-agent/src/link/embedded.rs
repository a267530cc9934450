//! The reasoner service in-process, on a clone of the robot's Zenoh session: the demo's
//! graphs and paths still go through Zenoh publications, subscriptions and liveliness.

use crate::error::{Error, Result};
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
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(Error::EmbeddedReasoner)?;
        let thread = std::thread::Builder::new()
            .name("embedded-reasoner".into())
            .spawn(move || {
                if let Err(e) = rt.block_on(serve(session, cfg, rx)) {
                    tracing::error!("embedded reasoner stopped: {e}");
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
