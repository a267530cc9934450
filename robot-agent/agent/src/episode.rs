//! A whole exploration in the in-process simulator: decide, move, sense, until done.
//!
//! Done means ≥ `complete_coverage` of the observable free area is known (`complete`: see
//! [`fare_sim::simulator`] — what can be seen from where the robot's footprint can go), no
//! reachable node has utility (`no_utility`), or the decision cap was hit (`step_cap`, a
//! failure). The same loop serves `explore`, `graph`, the benchmarks and training.
//!
//! The episode's clock is simulated: [`Episode::now`] counts decisions, one tick each
//! ([`SIM_DECISION_TICK`](crate::clock::SIM_DECISION_TICK), or the period it is
//! [`paced`](Episode::paced) to), and it is what decisions and guidance sources get as `now`
//! (see [`crate::clock`]), so a seed gives the same run on any machine under any load.

use crate::clock::SIM_DECISION_TICK;
use crate::config::AgentConfig;
use crate::decision::{Agent, StageTimings};
use crate::error::Result;
use crate::link::{GuidanceSource, InlineReasoner};
use crate::planner::Planner;
use fare_sim::{Point2, Scan, Simulator, World};
use serde::Serialize;
use std::collections::HashSet;
use std::fmt;
use std::time::Duration;

/// Why an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DoneReason {
    /// The explored fraction reached the target.
    Complete,
    /// No reachable node had utility left.
    NoUtility,
    /// The decision cap was reached first.
    StepCap,
}

impl DoneReason {
    /// The name written to metrics.
    pub fn name(self) -> &'static str {
        match self {
            DoneReason::Complete => "complete",
            DoneReason::NoUtility => "no_utility",
            DoneReason::StepCap => "step_cap",
        }
    }
}

/// A route of straight moves planned outside the viewpoint graph, which an episode drives
/// one point per decision in place of the chosen waypoint ([`Episode::driven_by`]). The lab's
/// known-map limit is one: a route planned on the ground truth, which no robot has.
pub trait Route: Send + fmt::Debug {
    /// The next point to move to; `None` once the route is driven (the episode then ends
    /// `no_utility`).
    fn next_point(&mut self) -> Option<Point2>;

    /// A boxed copy (an episode is cloned with its route).
    fn clone_box(&self) -> Box<dyn Route>;
}

impl Clone for Box<dyn Route> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// A running episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// Ground truth and the robot's body.
    pub sim: Simulator,
    /// The robot's mind.
    pub agent: Agent,
    /// Positions visited, starting with the start pose, metres.
    pub trajectory: Vec<Point2>,
    /// Timings of every decision made.
    pub decisions: Vec<StageTimings>,
    /// Backtracking: distance travelled along edges (either way) that the robot had already
    /// travelled, metres — the quantity the global path is meant to cut.
    pub retraced_m: f64,
    travelled: HashSet<(EdgeEnd, EdgeEnd)>,
    pending: Vec<Scan>,
    tick: Duration,
    max_steps: u32,
    complete_coverage: f64,
    done: Option<DoneReason>,
    route: Option<Box<dyn Route>>,
}

impl Episode {
    /// Places the robot at the world's start and takes the first scan.
    pub fn new(world: World, cfg: &AgentConfig, planner: Box<dyn Planner>) -> Self {
        let start = world.start;
        let spec = world.grid.spec;
        let mut sim = Simulator::new(world, cfg.sim);
        let pending = vec![sim.scan()];
        Self {
            sim,
            agent: Agent::new(spec, start, cfg, planner),
            trajectory: vec![start],
            decisions: Vec::new(),
            retraced_m: 0.0,
            travelled: HashSet::new(),
            pending,
            tick: SIM_DECISION_TICK,
            max_steps: cfg.max_steps,
            complete_coverage: cfg.complete_coverage,
            done: None,
            route: None,
        }
    }

    /// Drives `route` instead of the planner's waypoints: each decision still runs (and is
    /// timed), and the robot moves to the route's next point.
    pub fn driven_by(mut self, route: Box<dyn Route>) -> Self {
        self.route = Some(route);
        self
    }

    /// Scans taken since the last decision (what the next decision will integrate).
    pub fn pending_scans(&self) -> &[Scan] {
        &self.pending
    }

    /// Why the episode ended, once it has.
    pub fn done(&self) -> Option<DoneReason> {
        self.done
    }

    /// Counts each decision as `period` of simulated time (for an episode paced to the wall
    /// clock, e.g. `explore --decision-hz`) instead of [`SIM_DECISION_TICK`].
    pub fn paced(mut self, period: Duration) -> Self {
        self.tick = period;
        self
    }

    /// The episode's clock: one tick per decision made so far.
    pub fn now(&self) -> Duration {
        self.tick.saturating_mul(self.decisions.len().try_into().unwrap_or(u32::MAX))
    }

    /// One decision and the move it chose. Returns the reason once the episode is over.
    pub fn step(&mut self) -> Result<Option<DoneReason>> {
        if self.done.is_some() {
            return Ok(self.done);
        }
        if self.sim.coverage() >= self.complete_coverage {
            self.done = Some(DoneReason::Complete);
        } else if self.sim.metrics().steps >= self.max_steps {
            self.done = Some(DoneReason::StepCap);
        } else {
            let d = self.agent.decide(&self.pending, self.now());
            self.decisions.push(d.timings);
            // An explorer moves to a neighbouring viewpoint; a route, to its next point.
            let next = match (d.choice, &mut self.route) {
                (None, _) => None,
                (Some(c), None) => Some((self.agent.model.graph.node(c.waypoint).pos, Some(c))),
                (Some(_), Some(r)) => r.next_point().map(|p| (p, None)),
            };
            match next {
                None => self.done = Some(DoneReason::NoUtility),
                Some((to, choice)) => {
                    let from = self.sim.pose();
                    self.pending = self.sim.move_along(&[to])?;
                    match choice {
                        Some(c) => self.agent.arrive(c.waypoint),
                        None => self.agent.relocate(to),
                    }
                    self.trajectory.push(to);
                    self.record_move(from, to);
                }
            }
        }
        Ok(self.done)
    }

    /// Adds the move `from → to` to the travelled edges, counting it as retraced when the
    /// same edge was travelled before in either direction.
    fn record_move(&mut self, from: Point2, to: Point2) {
        let (a, b) = (EdgeEnd::of(from), EdgeEnd::of(to));
        if a == b {
            return;
        }
        if !self.travelled.insert((a.min(b), a.max(b))) {
            self.retraced_m += from.distance(to);
        }
    }

    /// The share of the distance travelled that was retraced, 0–1 (0 before any motion).
    pub fn retraced_share(&self) -> f64 {
        let d = self.sim.metrics().distance_m;
        if d > 0.0 { self.retraced_m / d } else { 0.0 }
    }

    /// One step with a source of reasoner paths around the decision (see
    /// [`GuidanceSource`]: the Zenoh link or the inline reasoner).
    pub fn step_linked(&mut self, link: &mut dyn GuidanceSource) -> Result<Option<DoneReason>> {
        let now = self.now();
        link.before_decision(&mut self.agent, now);
        let before = self.decisions.len();
        let r = self.step()?;
        if self.decisions.len() > before {
            let (coverage, pose, now) = (self.sim.coverage(), self.sim.pose(), self.now());
            link.after_decision(&mut self.agent, Some(coverage), pose, now);
        }
        Ok(r)
    }

    /// Steps until done, calling `on_step` after every step.
    pub fn run(&mut self, on_step: impl FnMut(&Episode)) -> Result<DoneReason> {
        self.run_with(None, on_step)
    }

    /// Steps until done; a planner that follows the reasoner gets the deterministic
    /// [`InlineReasoner`], its strategy from the world's description when `tell_environment`
    /// (as in bench and training; the default heuristic for a map file, or when not told: the
    /// `fare-nostrategy` ablation, see [`PlannerKind::uses_strategy`](crate::planner::PlannerKind::uses_strategy)).
    pub fn run_planned(
        &mut self,
        tell_environment: bool,
        on_step: impl FnMut(&Episode),
    ) -> Result<DoneReason> {
        let description = self.sim.world().description().filter(|_| tell_environment);
        let mut inline =
            self.agent.follows_reasoner().then(|| InlineReasoner::for_environment(description));
        self.run_with(inline.as_mut().map(|r| r as &mut dyn GuidanceSource), on_step)
    }

    /// Steps until done with an optional source of reasoner paths, calling `on_step` after
    /// every step.
    pub fn run_with(
        &mut self,
        mut source: Option<&mut dyn GuidanceSource>,
        mut on_step: impl FnMut(&Episode),
    ) -> Result<DoneReason> {
        loop {
            let r = match source.as_deref_mut() {
                Some(s) => self.step_linked(s)?,
                None => self.step()?,
            };
            on_step(self);
            if let Some(r) = r {
                return Ok(r);
            }
        }
    }
}

/// An end of a travelled edge: a position rounded to the millimetre, so that the same viewpoint
/// reached twice gives the same key (moves go between viewpoints, never to arbitrary points).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
struct EdgeEnd(i64, i64);

impl EdgeEnd {
    fn of(p: Point2) -> Self {
        Self((p.x * 1e3).round() as i64, (p.y * 1e3).round() as i64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::explored_episode;

    #[test]
    fn an_edge_travelled_again_either_way_counts_as_retraced() {
        let mut ep = explored_episode("indoor", 0).ep;
        let (a, b, c) = (Point2::new(1.0, 1.0), Point2::new(1.8, 1.0), Point2::new(1.8, 1.8));
        ep.record_move(a, b);
        ep.record_move(b, c);
        assert_eq!(ep.retraced_m, 0.0);
        ep.record_move(c, b);
        assert!((ep.retraced_m - 0.8).abs() < 1e-12);
        ep.record_move(b, a);
        ep.record_move(a, b);
        assert!((ep.retraced_m - 2.4).abs() < 1e-12);
        ep.record_move(b, b);
        assert!((ep.retraced_m - 2.4).abs() < 1e-12);
    }

    #[test]
    fn retraced_distance_is_part_of_the_distance_travelled() {
        let mut ep = explored_episode("indoor", 0).ep;
        let done = ep.run(|_| {}).unwrap();
        assert_eq!(done, DoneReason::Complete);
        let d = ep.sim.metrics().distance_m;
        assert!(ep.retraced_m > 0.0 && ep.retraced_m < d, "{} of {d}", ep.retraced_m);
        assert!((ep.retraced_share() - ep.retraced_m / d).abs() < 1e-12);
    }
}
