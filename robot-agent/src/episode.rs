//! A whole exploration in the in-process simulator: decide, move, sense, until done.
//!
//! Done means ≥ `complete_coverage` of the reachable free area is known (`complete`), no
//! reachable node has utility (`no_utility`), or the decision cap was hit (`step_cap`, a
//! failure). The same loop serves `explore`, `graph` and the benchmarks.

use crate::config::AgentConfig;
use crate::decision::{Agent, StageTimings};
use crate::error::Result;
use crate::link::{GuidanceSource, InlineReasoner};
use crate::planner::Planner;
use fare_sim::{Point2, Scan, Simulator, World};
use serde::Serialize;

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
            let d = self.agent.decide(&self.pending);
            self.decisions.push(d.timings);
            match d.choice {
                None => self.done = Some(DoneReason::NoUtility),
                Some(c) => {
                    let to = self.agent.graph.node(c.waypoint).pos;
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
        link.before_decision(&mut self.agent);
        let before = self.decisions.len();
        let r = self.step()?;
        if self.decisions.len() > before {
            link.after_decision(&mut self.agent, Some(self.sim.coverage()), self.sim.pose());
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
