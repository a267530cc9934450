//! The robot's clock, passed into a decision and never read inside one.
//!
//! Times are [`Duration`]s since the run started. The one rule that depends on time — how old
//! a reasoner path may be before it is no longer followed
//! ([`GuidanceConfig`](crate::guidance::GuidanceConfig)) — gets the time from its caller, so
//! the same inputs give the same decision:
//!
//! - `robot-agent run` on a robot passes [`WallClock::now`], the real time since it started;
//! - an [`Episode`](crate::episode::Episode) in the simulator passes its decision clock:
//!   the simulated robot decides back to back, each decision taking one tick of simulated
//!   time — [`SIM_DECISION_TICK`], or one period of `explore --decision-hz` — so a seed gives
//!   the same run on any machine under any load.
//!
//! Why decisions and not travel time (distance / speed, the episode's reported `time_s`): the
//! staleness bound is about how far the robot's loop has moved on since the reasoner answered,
//! and in the simulator the loop does not wait for the robot to drive. Wall time, which this
//! clock replaces, advanced by one decision's computing time per decision (≈ 1–3 ms on the
//! 2-core machines), so `stale_decisions` always came first; a tick of 1 ms keeps that, while
//! travel time would put 10 s (the default `stale_ms`) within 5–10 decisions of 2 m edges.
//!
//! Wall time is still measured for what is reported — stage timings, message stamps — but
//! never decides anything.

use std::time::{Duration, Instant};

/// Simulated time of one decision in an episode that is not paced to the wall clock: about
/// what a decision costs to compute (the README's tables: 0.9–2.6 ms mean).
pub const SIM_DECISION_TICK: Duration = Duration::from_millis(1);

/// The real clock, for a robot: time since [`WallClock::start`].
#[derive(Debug, Clone, Copy)]
pub struct WallClock {
    started: Instant,
}

impl WallClock {
    /// A clock reading zero now.
    pub fn start() -> Self {
        Self { started: Instant::now() }
    }

    /// Time since the clock started.
    pub fn now(&self) -> Duration {
        self.started.elapsed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wall_clock_moves_forward_and_a_tick_leaves_the_decision_bound_first() {
        let w = WallClock::start();
        let a = w.now();
        assert!(w.now() >= a);
        // With the default bounds (10 s, 60 decisions) a path goes stale by decisions first.
        let g = crate::guidance::GuidanceConfig::default();
        assert!(
            SIM_DECISION_TICK * (g.stale_decisions as u32 + 1) < Duration::from_millis(g.stale_ms)
        );
    }
}
