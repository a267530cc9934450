//! Goals that fail, on a real robot: Nav2 aborts a goal, or the robot is stuck, and nothing
//! says so on `/goal_pose`. [`GoalWatch`] follows progress towards the goal the robot was
//! sent, by the robot's own clock (the pose's stamp): after `progress_timeout` without getting
//! closer it gives the goal's viewpoint up for `give_up_for` (the run closes the node in the
//! graph, so no path leads through it), as explore_lite blacklists a goal after its
//! `progress_timeout` (30 s).

use crate::graph::NodeId;
use fare_sim::Point2;
use serde::Serialize;
use std::time::Duration;

/// Getting this much closer to the goal counts as progress, metres.
pub const MIN_PROGRESS_M: f64 = 0.1;

/// How goal progress is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalRules {
    /// Give a goal up after this long without progress (explore_lite's default: 30 s).
    pub progress_timeout: Duration,
    /// How long a given-up goal's viewpoint stays closed.
    pub give_up_for: Duration,
}

impl Default for GoalRules {
    fn default() -> Self {
        Self { progress_timeout: Duration::from_secs(30), give_up_for: Duration::from_secs(120) }
    }
}

/// What the watch did, for `metrics.json`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct GoalCounters {
    /// Goals given up after the progress timeout.
    pub given_up: u64,
    /// Waypoints refused before they were sent: no free pixel of the latest grid with the
    /// body's clearance near them.
    pub not_clear: u64,
    /// Closed viewpoints opened again when their time was up.
    pub reopened: u64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Watched {
    node: NodeId,
    goal: Point2,
    best_m: f64,
    since: Duration,
}

/// Follows progress towards the current goal and remembers the viewpoints given up.
#[derive(Debug, Clone, Default)]
pub struct GoalWatch {
    rules: GoalRules,
    current: Option<Watched>,
    closed: Vec<(NodeId, Duration)>,
    /// What was given up, refused and reopened so far.
    pub counters: GoalCounters,
}

impl GoalWatch {
    /// A watch that judges goals by `rules`.
    pub fn new(rules: GoalRules) -> Self {
        Self { rules, ..Self::default() }
    }

    /// The robot stands at `here` at robot time `now`: returns the goal's node when no
    /// progress was made towards it for the timeout (the watch forgets it and counts it as
    /// given up, closed until `now + give_up_for`).
    pub fn stalled(&mut self, here: Point2, now: Duration) -> Option<NodeId> {
        let w = self.current.as_mut()?;
        let d = here.distance(w.goal);
        if d + MIN_PROGRESS_M <= w.best_m {
            (w.best_m, w.since) = (d, now);
            return None;
        }
        if now.saturating_sub(w.since) < self.rules.progress_timeout {
            return None;
        }
        let node = w.node;
        self.current = None;
        self.counters.given_up += 1;
        self.close(node, now);
        Some(node)
    }

    /// A waypoint at `node` was refused before it was sent (not clear): closed like a goal
    /// given up.
    pub fn not_clear(&mut self, node: NodeId, now: Duration) {
        self.counters.not_clear += 1;
        self.close(node, now);
    }

    fn close(&mut self, node: NodeId, now: Duration) {
        self.closed.retain(|c| c.0 != node);
        self.closed.push((node, now + self.rules.give_up_for));
    }

    /// The robot at `here` was sent to `goal` (viewpoint `node`) at `now`: a new goal starts
    /// its timer; the same one keeps it.
    pub fn sent(&mut self, node: NodeId, goal: Point2, here: Point2, now: Duration) {
        if self.current.is_some_and(|w| w.node == node) {
            return;
        }
        self.current = Some(Watched { node, goal, best_m: here.distance(goal), since: now });
    }

    /// No goal is out (the robot was told to stay).
    pub fn clear(&mut self) {
        self.current = None;
    }

    /// Closed viewpoints whose time is up at `now` (each once; the caller reopens them).
    pub fn expired(&mut self, now: Duration) -> Vec<NodeId> {
        let (done, keep): (Vec<_>, Vec<_>) = self.closed.iter().partition(|c| c.1 <= now);
        self.closed = keep;
        self.counters.reopened += done.len() as u64;
        done.into_iter().map(|c| c.0).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: fn(u64) -> Duration = Duration::from_secs;

    #[test]
    fn a_goal_without_progress_is_given_up_after_the_timeout_and_reopened_later() {
        let rules = GoalRules { progress_timeout: S(30), give_up_for: S(60) };
        let mut w = GoalWatch::new(rules);
        let (here, goal) = (Point2::new(0.0, 0.0), Point2::new(2.0, 0.0));
        w.sent(NodeId(7), goal, here, S(0));
        assert_eq!(w.stalled(here, S(29)), None);
        // Progress restarts the timer.
        let closer = Point2::new(0.5, 0.0);
        assert_eq!(w.stalled(closer, S(29)), None);
        w.sent(NodeId(7), goal, closer, S(29));
        assert_eq!(w.stalled(Point2::new(0.55, 0.0), S(58)), None);
        assert_eq!(w.stalled(closer, S(59)), Some(NodeId(7)));
        assert_eq!(w.counters.given_up, 1);
        assert_eq!(w.stalled(closer, S(200)), None, "given up once");
        assert!(w.expired(S(118)).is_empty());
        assert_eq!(w.expired(S(119)), vec![NodeId(7)]);
        assert_eq!(w.counters.reopened, 1);
    }

    #[test]
    fn a_new_goal_starts_its_own_timer() {
        let mut w = GoalWatch::new(GoalRules::default());
        let here = Point2::new(0.0, 0.0);
        w.sent(NodeId(1), Point2::new(1.0, 0.0), here, S(0));
        w.sent(NodeId(2), Point2::new(0.0, 1.0), here, S(25));
        assert_eq!(w.stalled(here, S(40)), None);
        assert_eq!(w.stalled(here, S(55)), Some(NodeId(2)));
    }
}
