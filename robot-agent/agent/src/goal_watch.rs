//! Goals that fail, on a real robot: Nav2 aborts a goal, or the robot is stuck, and nothing
//! says so on `/goal_pose`. [`GoalWatch`] follows progress towards the planner's goal (the
//! viewpoint it heads for, by graph path length from the robot), by the robot's own clock (the
//! pose's stamp): after `progress_timeout` without getting closer it gives the goal and the
//! step that did not happen up for `give_up_for` (the run closes both nodes in the graph, so no
//! path leads through them), as explore_lite blacklists a goal after its `progress_timeout`
//! (30 s).

use crate::graph::NodeId;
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
    goal: NodeId,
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

    /// The planner heads for `goal` through `waypoint`, `dist_m` away along the graph, at
    /// robot time `now`. Returns whether the goal is given up: no progress towards it for the
    /// timeout. Then it is counted, and `goal` and `waypoint` (the step that did not happen)
    /// are closed until `now + give_up_for`. A new goal starts its own timer.
    pub fn given_up(&mut self, goal: NodeId, waypoint: NodeId, dist_m: f64, now: Duration) -> bool {
        let w = match &mut self.current {
            Some(w) if w.goal == goal => w,
            _ => {
                self.current = Some(Watched { goal, best_m: dist_m, since: now });
                return false;
            }
        };
        if dist_m + MIN_PROGRESS_M <= w.best_m {
            (w.best_m, w.since) = (dist_m, now);
            return false;
        }
        if now.saturating_sub(w.since) < self.rules.progress_timeout {
            return false;
        }
        self.current = None;
        self.counters.given_up += 1;
        self.close(goal, now);
        self.close(waypoint, now);
        true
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
        let (goal, step) = (NodeId(7), NodeId(3));
        assert!(!w.given_up(goal, step, 10.0, S(0)));
        assert!(!w.given_up(goal, step, 10.0, S(29)));
        // Progress restarts the timer; less than 0.1 m is not progress.
        assert!(!w.given_up(goal, step, 9.0, S(29)));
        assert!(!w.given_up(goal, NodeId(4), 8.95, S(58)));
        assert!(w.given_up(goal, NodeId(4), 9.0, S(59)));
        assert_eq!(w.counters.given_up, 1);
        assert!(!w.given_up(goal, step, 9.0, S(60)), "watched afresh");
        assert!(w.expired(S(118)).is_empty());
        let mut back = w.expired(S(119));
        back.sort();
        assert_eq!(back, vec![NodeId(4), NodeId(7)]);
        assert_eq!(w.counters.reopened, 2);
    }

    #[test]
    fn a_new_goal_starts_its_own_timer() {
        let mut w = GoalWatch::new(GoalRules::default());
        assert!(!w.given_up(NodeId(1), NodeId(9), 5.0, S(0)));
        assert!(!w.given_up(NodeId(2), NodeId(9), 5.0, S(25)));
        assert!(!w.given_up(NodeId(2), NodeId(9), 5.0, S(40)));
        assert!(w.given_up(NodeId(2), NodeId(9), 5.0, S(55)));
    }
}
