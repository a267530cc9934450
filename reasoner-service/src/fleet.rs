//! [`Fleet`]: the robots a reasoner serves, bounded, and forgotten when they go.
//!
//! A robot is tracked from its first graph. A robot without a live liveliness token
//! (`fare/<robot>/alive/agent`) is forgotten after `idle` without a message: one that never
//! declared a token (an old agent, a script, an id spammer), and one whose token went — its
//! `idle` starts again when the token goes, a grace period in which a robot hidden by a
//! router restart comes back with its state. At most `max` robots are tracked at once; a robot
//! beyond that is refused, except that a robot with a live token takes the place of the
//! longest-idle robot without one, so token-less traffic (robots in their grace period
//! included) cannot lock real robots out. Tokens of robots not served yet are remembered too,
//! at most `2 × max` of them.
//!
//! Only bookkeeping lives here (no Zenoh, no clock of its own: `now` is passed in); the
//! service owns the state `S` and releases what it holds when an entry is removed.

use std::collections::{HashMap, HashSet};
use std::time::{Duration, Instant};

/// What [`Fleet::room_for`] decided for a robot not tracked yet.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Room {
    /// There is room: insert it.
    Free,
    /// Full, but this token-less robot has been idle longest: remove it, then insert.
    Evict(String),
    /// Full: refuse the robot.
    Full,
}

struct Tracked<S> {
    state: S,
    last_seen: Instant,
}

/// The tracked robots, robot id → `S`.
pub struct Fleet<S> {
    robots: HashMap<String, Tracked<S>>,
    alive: HashSet<String>,
    max: usize,
    idle: Duration,
}

impl<S> Fleet<S> {
    /// An empty fleet of at most `max` robots (at least 1); token-less robots are forgotten
    /// after `idle` without a message.
    pub fn new(max: usize, idle: Duration) -> Self {
        Self { robots: HashMap::new(), alive: HashSet::new(), max: max.max(1), idle }
    }

    /// Robots tracked now.
    pub fn len(&self) -> usize {
        self.robots.len()
    }

    /// Whether no robot is tracked.
    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }

    /// Whether `robot` is tracked.
    pub fn contains(&self, robot: &str) -> bool {
        self.robots.contains_key(robot)
    }

    /// The state of `robot`, if tracked.
    pub fn get_mut(&mut self, robot: &str) -> Option<&mut S> {
        self.robots.get_mut(robot).map(|t| &mut t.state)
    }

    /// Every tracked robot and its state.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (&String, &mut S)> {
        self.robots.iter_mut().map(|(k, t)| (k, &mut t.state))
    }

    /// Every tracked robot's state.
    pub fn values(&self) -> impl Iterator<Item = &S> {
        self.robots.values().map(|t| &t.state)
    }

    /// Notes a message from `robot` at `now` (its idle time starts again).
    pub fn touch(&mut self, robot: &str, now: Instant) {
        if let Some(t) = self.robots.get_mut(robot) {
            t.last_seen = now;
        }
    }

    /// Whether an untracked `robot` may be inserted now, see [`Room`].
    pub fn room_for(&self, robot: &str) -> Room {
        if self.robots.len() < self.max {
            return Room::Free;
        }
        if !self.alive.contains(robot) {
            return Room::Full;
        }
        self.robots
            .iter()
            .filter(|(id, _)| !self.alive.contains(id.as_str()))
            .min_by_key(|(_, t)| t.last_seen)
            .map_or(Room::Full, |(id, _)| Room::Evict(id.clone()))
    }

    /// Tracks `robot` with `state`, seen at `now` (replacing any state it had). The caller
    /// checked [`room_for`](Self::room_for).
    pub fn insert(&mut self, robot: String, state: S, now: Instant) {
        self.robots.insert(robot, Tracked { state, last_seen: now });
    }

    /// Forgets `robot`; its state, for the caller to release.
    pub fn remove(&mut self, robot: &str) -> Option<S> {
        self.robots.remove(robot).map(|t| t.state)
    }

    /// Records that `robot`'s liveliness token was declared; `false` (not recorded) when
    /// `2 × max` tokens are remembered already.
    pub fn token_declared(&mut self, robot: &str) -> bool {
        if self.alive.contains(robot) {
            return true;
        }
        if self.alive.len() >= 2 * self.max {
            return false;
        }
        self.alive.insert(robot.to_string());
        true
    }

    /// Records that `robot`'s liveliness token went at `now`: a tracked robot's idle time
    /// starts again (its grace period); whether it is tracked.
    pub fn token_undeclared(&mut self, robot: &str, now: Instant) -> bool {
        self.alive.remove(robot);
        self.robots.get_mut(robot).map(|t| t.last_seen = now).is_some()
    }

    /// Whether `robot`'s liveliness token is live.
    pub fn has_token(&self, robot: &str) -> bool {
        self.alive.contains(robot)
    }

    /// Tracked robots without a token that sent nothing for longer than `idle` before `now`.
    pub fn idle(&self, now: Instant) -> Vec<String> {
        self.robots
            .iter()
            .filter(|(id, t)| {
                !self.alive.contains(id.as_str()) && now.duration_since(t.last_seen) > self.idle
            })
            .map(|(id, _)| id.clone())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_fleet_refuses_unless_a_token_holder_can_take_an_idle_place() {
        let t0 = Instant::now();
        let mut f: Fleet<u32> = Fleet::new(2, Duration::from_secs(10));
        assert_eq!(f.room_for("a"), Room::Free);
        f.insert("a".into(), 1, t0);
        f.insert("b".into(), 2, t0 + Duration::from_secs(1));
        assert_eq!(f.room_for("c"), Room::Full, "no token: refused");
        assert!(f.token_declared("c"));
        assert_eq!(f.room_for("c"), Room::Evict("a".into()), "a is the longest idle");
        f.touch("a", t0 + Duration::from_secs(2));
        assert_eq!(f.room_for("c"), Room::Evict("b".into()));
        assert!(f.token_declared("a") && f.token_declared("b"));
        assert_eq!(f.room_for("c"), Room::Full, "token holders are never evicted");
        assert_eq!(f.remove("a"), Some(1));
        assert_eq!((f.len(), f.room_for("c")), (1, Room::Free));
    }

    #[test]
    fn only_token_less_robots_go_idle_and_tokens_are_bounded() {
        let t0 = Instant::now();
        let mut f: Fleet<()> = Fleet::new(2, Duration::from_secs(5));
        f.insert("a".into(), (), t0);
        f.insert("b".into(), (), t0);
        assert!(f.token_declared("b"));
        assert!(f.idle(t0 + Duration::from_secs(5)).is_empty(), "not idle for longer than 5 s");
        assert_eq!(f.idle(t0 + Duration::from_secs(6)), vec!["a".to_string()]);
        assert!(f.token_undeclared("b", t0 + Duration::from_secs(3)));
        assert_eq!(f.idle(t0 + Duration::from_secs(6)), vec!["a".to_string()], "b's grace: 5 s");
        assert_eq!(f.idle(t0 + Duration::from_secs(9)).len(), 2);
        assert!(!f.token_undeclared("untracked", t0));
        for id in ["p", "q", "r", "s"] {
            assert!(f.token_declared(id));
        }
        assert!(!f.token_declared("t"), "at most 2 × max tokens are remembered");
        assert!(f.token_declared("p") && f.has_token("p") && !f.has_token("t"));
    }
}
