//! [`Health`]: whether the service is serving, for `GET /healthz` and systemd's watchdog.
//!
//! Healthy means two things at once: the Zenoh session is open, and the serve loop turns —
//! it marks every turn, and turns at least once a second even with no robot (a heartbeat
//! tick), so a loop stuck on one message for longer than [`STALL_AFTER`] is unhealthy. Being
//! connected to a router is reported but not required: a client session keeps retrying its
//! router, and restarting the service would not bring the router back.

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A serve loop that has not turned for this long is reported stalled.
pub const STALL_AFTER: Duration = Duration::from_secs(10);

#[derive(Debug)]
enum Phase {
    /// Not serving yet (subscribers being declared).
    Starting,
    /// Serving on this session; the loop last turned at `last_turn`.
    Serving { session: zenoh::Session, last_turn: Instant, robots: usize },
    /// The serve loop ended, for this reason.
    Stopped(String),
}

/// The service's health, shared (`Arc`) between the serve loop and whoever asks.
#[derive(Debug)]
pub struct Health {
    phase: Mutex<Phase>,
}

impl Default for Health {
    fn default() -> Self {
        Self::new()
    }
}

impl Health {
    /// Starting: unhealthy until the serve loop runs.
    pub fn new() -> Self {
        Self { phase: Mutex::new(Phase::Starting) }
    }

    fn set(&self, phase: Phase) {
        // A poisoned lock only means a panic elsewhere while holding it: the phase is whole.
        *self.phase.lock().unwrap_or_else(|p| p.into_inner()) = phase;
    }

    /// The serve loop runs on `session`.
    pub fn serving(&self, session: zenoh::Session) {
        self.set(Phase::Serving { session, last_turn: Instant::now(), robots: 0 });
    }

    /// The serve loop turned, tracking `robots`.
    pub fn turned(&self, robots: usize) {
        let mut p = self.phase.lock().unwrap_or_else(|p| p.into_inner());
        if let Phase::Serving { last_turn, robots: r, .. } = &mut *p {
            *last_turn = Instant::now();
            *r = robots;
        }
    }

    /// The serve loop ended (`why`: shut down, session closed, …).
    pub fn stopped(&self, why: impl Into<String>) {
        self.set(Phase::Stopped(why.into()));
    }

    /// `Ok` with a one-line summary while healthy, else `Err` with the reason.
    ///
    /// # Errors
    /// Not serving yet, stopped, the Zenoh session closed, or the loop stalled.
    pub fn check(&self) -> Result<String, String> {
        let p = self.phase.lock().unwrap_or_else(|p| p.into_inner());
        match &*p {
            Phase::Starting => Err("starting: not serving yet".into()),
            Phase::Stopped(why) => Err(format!("not serving: {why}")),
            Phase::Serving { session, .. } if session.is_closed() => {
                Err("the Zenoh session is closed".into())
            }
            Phase::Serving { last_turn, .. } if last_turn.elapsed() > STALL_AFTER => Err(format!(
                "the serve loop has not turned for {:.1} s",
                last_turn.elapsed().as_secs_f64()
            )),
            Phase::Serving { robots, .. } => Ok(format!("serving {robots} robots")),
        }
    }

    /// The session served on, while serving.
    pub fn session(&self) -> Option<zenoh::Session> {
        match &*self.phase.lock().unwrap_or_else(|p| p.into_inner()) {
            Phase::Serving { session, .. } => Some(session.clone()),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use zenoh::Wait;

    #[test]
    fn health_follows_the_phase_the_session_and_the_loops_turns() {
        let h = Health::new();
        assert_eq!(h.check(), Err("starting: not serving yet".into()));
        let mut c = zenoh::Config::default();
        c.insert_json5("scouting/multicast/enabled", "false").unwrap();
        c.insert_json5("listen/endpoints", "[]").unwrap();
        let session = zenoh::open(c).wait().unwrap();
        h.serving(session.clone());
        h.turned(3);
        assert_eq!(h.check(), Ok("serving 3 robots".into()));
        let long_ago = Instant::now().checked_sub(STALL_AFTER + Duration::from_secs(1)).unwrap();
        if let Phase::Serving { last_turn, .. } = &mut *h.phase.lock().unwrap() {
            *last_turn = long_ago;
        }
        let stalled = h.check().unwrap_err();
        assert!(stalled.starts_with("the serve loop has not turned for 11."), "{stalled}");
        h.turned(3);
        assert!(h.check().is_ok());
        session.close().wait().unwrap();
        assert_eq!(h.check(), Err("the Zenoh session is closed".into()));
        h.stopped("shut down");
        assert_eq!(h.check(), Err("not serving: shut down".into()));
        assert!(h.session().is_none());
    }
}
