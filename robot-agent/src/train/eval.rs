//! Held-out evaluation while training runs: the policy acting greedily (argmax) in both
//! modes on worlds that training never sees, against the greedy and guided planners on the
//! same worlds.
//!
//! The score of a checkpoint is the mean over worlds of `rl / greedy` and `fare / guided`
//! (distance ratios, 1.0 = as long as the teacher); a checkpoint counts only when every one
//! of its episodes completed and it travels no more than its teacher in either mode on any
//! world kind of the set ([`EvalResult::eligible`]). The evaluation at the end of the warm-up (the
//! imitated teachers) is kept first; a later checkpoint replaces it as `best.fpm` only when
//! it is eligible and scores better, so SAC never ships a policy the evaluation found longer
//! than its teachers.
//!
//! The set's episodes run on one thread per core: the rollout threads wait for the learner
//! while it evaluates.

use super::config::EvalConfig;
use super::planner::{Trace, TrainingPlanner};
use crate::error::Result;
use fare_agent::episode::{DoneReason, Episode};
use fare_agent::guidance::Follow;
use fare_agent::planner::rl::RlPlanner;
use fare_agent::planner::{Planner, PlannerKind};
use fare_agent::policy::{Policy, PolicyModel};
use fare_agent::scenario::{Scenario, ScenarioSpec, WorldSource};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Makes the planner of one evaluation episode (with a trace to record its decisions into).
type MakePlanner<'a> = dyn Fn(&Scenario, Trace) -> Result<Box<dyn Planner>> + Sync + 'a;

/// The held-out worlds.
#[derive(Debug, Clone)]
pub struct EvalSet {
    worlds: Vec<WorldSource>,
}

/// One planner's episodes on the set.
#[derive(Debug, Clone, PartialEq)]
pub struct Runs {
    /// Distance per world, metres.
    pub distance_m: Vec<f64>,
    /// Whether every episode completed.
    pub complete: bool,
    /// Decisions over all episodes.
    pub decisions: usize,
    /// Mean d_t over the decisions (0 for planners without a policy).
    pub mean_deviation: f64,
}

impl Runs {
    /// Mean distance, metres.
    pub fn mean_m(&self) -> f64 {
        self.distance_m.iter().sum::<f64>() / self.distance_m.len().max(1) as f64
    }
}

/// One episode of [`EvalSet::run`].
struct OneRun {
    complete: bool,
    distance_m: f64,
    decisions: usize,
    /// Sum of d_t over the traced decisions, and their number.
    deviation: f64,
    traced: usize,
}

/// The teachers' runs, made once per training invocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Baselines {
    /// `greedy` (the `rl` mode's guidepost teacher).
    pub greedy: Runs,
    /// `guided` (the `fare` mode's guidepost teacher).
    pub guided: Runs,
}

/// One evaluation of the policy.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalResult {
    /// The policy with local guidance.
    pub rl: Runs,
    /// The policy with the inline reasoner's path.
    pub fare: Runs,
    /// Mean of `rl / greedy` and `fare / guided` over the worlds; `None` when an episode
    /// did not complete.
    pub score: Option<f64>,
    /// Every episode completed, and on every world kind of the set (and on its map files)
    /// `rl` travelled no more than `greedy` and `fare` no more than `guided`: the checkpoint
    /// may replace the best.
    pub eligible: bool,
}

impl EvalSet {
    /// Generated worlds of `cfg.kinds × cfg.seeds` at `cfg.size`, then `maps`.
    pub fn new(cfg: &EvalConfig, maps: &[PathBuf]) -> Result<Self> {
        let size = cfg.size.parse()?;
        let mut worlds = Vec::new();
        for k in &cfg.kinds {
            let kind = k.parse()?;
            worlds.extend(cfg.seeds.iter().map(|&seed| WorldSource::Generated {
                kind,
                size,
                seed,
            }));
        }
        worlds.extend(maps.iter().cloned().map(WorldSource::MapFile));
        Ok(Self { worlds })
    }

    /// Whether the set has no world.
    pub fn is_empty(&self) -> bool {
        self.worlds.is_empty()
    }

    /// Runs a fresh planner from `make` on every world, the worlds spread over one thread
    /// per core; the runs are listed in the set's order.
    fn run(&self, make: &MakePlanner<'_>) -> Result<Runs> {
        let done = crate::parallel::map_in_order(&self.worlds, crate::parallel::cores(), |w| {
            Self::episode(w, make)
        });
        let mut runs =
            Runs { distance_m: Vec::new(), complete: true, decisions: 0, mean_deviation: 0.0 };
        let (mut deviation, mut traced) = (0.0, 0usize);
        for r in done {
            let e = r?;
            runs.complete &= e.complete;
            runs.distance_m.push(e.distance_m);
            runs.decisions += e.decisions;
            deviation += e.deviation;
            traced += e.traced;
        }
        runs.mean_deviation = deviation / traced.max(1) as f64;
        Ok(runs)
    }

    /// One episode of a planner from `make` on `w`.
    fn episode(w: &WorldSource, make: &MakePlanner<'_>) -> Result<OneRun> {
        let s = ScenarioSpec::new(w.clone()).build()?;
        let trace: Trace = Arc::new(Mutex::new(Vec::new()));
        let planner = make(&s, trace.clone())?;
        let mut ep = Episode::new(s.world, &s.config, planner);
        let done = ep.run_planned(true, |_| {})?;
        let (deviation, traced) = match trace.lock() {
            Ok(t) => (t.iter().map(|s| s.deviation).sum::<f64>(), t.len()),
            Err(_) => (0.0, 0),
        };
        Ok(OneRun {
            complete: done == DoneReason::Complete,
            distance_m: ep.sim.metrics().distance_m,
            decisions: ep.decisions.len(),
            deviation,
            traced,
        })
    }

    /// Whether `runs` travelled no more than `teacher` in total on every group of the set's
    /// worlds (each generated kind, and the map files together).
    fn no_longer_per_group(&self, runs: &Runs, teacher: &Runs) -> bool {
        let group = |w: &WorldSource| match w {
            WorldSource::Generated { kind, .. } => kind.to_string(),
            WorldSource::MapFile(_) => "maps".to_string(),
        };
        let mut totals = std::collections::BTreeMap::<String, (f64, f64)>::new();
        for ((w, a), b) in self.worlds.iter().zip(&runs.distance_m).zip(&teacher.distance_m) {
            let t = totals.entry(group(w)).or_default();
            t.0 += a;
            t.1 += b;
        }
        totals.values().all(|(a, b)| *a <= *b + 1e-6)
    }

    /// The greedy and guided planners on the set.
    pub fn baselines(&self) -> Result<Baselines> {
        let teacher = |kind: PlannerKind| {
            move |s: &Scenario, _: Trace| Ok(kind.build_with(&s.config.planner, None)?)
        };
        Ok(Baselines {
            greedy: self.run(&teacher(PlannerKind::Greedy))?,
            guided: self.run(&teacher(PlannerKind::Guided))?,
        })
    }

    /// The policy of `model` (whose weights are on `device`) acting greedily in both modes,
    /// scored against `base`.
    pub fn evaluate(
        &self,
        model: &PolicyModel,
        device: &burn::prelude::Device,
        base: &Baselines,
    ) -> Result<EvalResult> {
        let make = |follow: Follow| {
            let model = model.clone();
            let device = device.clone();
            move |_: &Scenario, trace: Trace| -> Result<Box<dyn Planner>> {
                let policy = Policy::from_model(model.clone(), device.clone());
                Ok(Box::new(TrainingPlanner::recording(RlPlanner::new(policy, follow), trace)))
            }
        };
        let rl = self.run(&make(Follow::Local))?;
        let fare = self.run(&make(Follow::Path))?;
        let complete = rl.complete && fare.complete;
        let ratios = |a: &Runs, b: &Runs| {
            a.distance_m.iter().zip(&b.distance_m).map(|(x, y)| x / y.max(1e-9)).collect::<Vec<_>>()
        };
        let mut all = ratios(&rl, &base.greedy);
        all.extend(ratios(&fare, &base.guided));
        let score = complete.then(|| all.iter().sum::<f64>() / all.len().max(1) as f64);
        let eligible = complete
            && self.no_longer_per_group(&rl, &base.greedy)
            && self.no_longer_per_group(&fare, &base.guided);
        Ok(EvalResult { rl, fare, score, eligible })
    }
}
