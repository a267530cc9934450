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
    pending: Vec<Scan>,
    tick: Duration,
    max_steps: u32,
    complete_coverage: f64,
    done: Option<DoneReason>,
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
            pending,
            tick: SIM_DECISION_TICK,
            max_steps: cfg.max_steps,
            complete_coverage: cfg.complete_coverage,
            done: None,
        }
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
            match d.choice {
                None => self.done = Some(DoneReason::NoUtility),
                Some(c) => {
                    let to = self.agent.model.graph.node(c.waypoint).pos;
                    self.pending = self.sim.move_along(&[to])?;
                    self.agent.arrive(c.waypoint);
                    self.trajectory.push(to);
                }
            }
        }
        Ok(self.done)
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
    /// [`InlineReasoner`], its strategy from the world's description (as in bench and
    /// training; the default heuristic for a map file).
    pub fn run_planned(&mut self, on_step: impl FnMut(&Episode)) -> Result<DoneReason> {
        let description = self.sim.world().description();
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
