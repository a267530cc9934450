//! The policy planner as training drives it: the same two halves of a decision as `rl` and
//! `fare` ([`RlPlanner::propose`] and [`RlPlanner::commit`]), with the slot sampled from the
//! policy (or the teacher's taken, in the imitation warm-up) and every decision recorded,
//! with the critics' ground truth, into a [`Trace`].

use super::privileged::Privileged;
use fare_agent::planner::rl::RlPlanner;
use fare_agent::planner::{Choice, Planner};
use fare_agent::policy::observation::MAX_NODES;
use fare_agent::policy::{Observation, argmax};
use fare_agent::world_model::PlanView;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, Mutex};

/// One decision as training needs it.
#[derive(Debug, Clone)]
pub struct TraceStep {
    /// What the policy saw.
    pub obs: Observation,
    /// The slot taken.
    pub action: usize,
    /// The slot of the guidepost waypoint w_t*, if it is a neighbour.
    pub teacher: Option<usize>,
    /// d_t of the step (0 when there is no guidepost).
    pub deviation: f64,
    /// The critics' ground-truth features of `obs`'s nodes (empty unless the planner was
    /// given [`Privileged`] truth).
    pub privileged: Vec<f32>,
}

/// Where a training run collects decisions.
pub type Trace = Arc<Mutex<Vec<TraceStep>>>;

/// [`RlPlanner`] with training's choices around it.
#[derive(Debug, Clone)]
pub struct TrainingPlanner {
    rl: RlPlanner,
    sampling: Option<ChaCha8Rng>,
    trace: Trace,
    teacher_forcing: bool,
    privileged: Option<Privileged>,
}

impl TrainingPlanner {
    /// Acts greedily like `rl`, recording every decision into `trace` (held-out evaluation).
    pub fn recording(rl: RlPlanner, trace: Trace) -> Self {
        Self { rl, sampling: None, trace, teacher_forcing: false, privileged: None }
    }

    /// Samples slots from the policy with `rng`, recording every decision into `trace`.
    pub fn sampling(rl: RlPlanner, rng: ChaCha8Rng, trace: Trace) -> Self {
        Self { sampling: Some(rng), ..Self::recording(rl, trace) }
    }

    /// Takes the guidepost waypoint instead of the policy's choice (imitation warm-up).
    pub fn teacher_forcing(mut self, on: bool) -> Self {
        self.teacher_forcing = on;
        self
    }

    /// Records the critics' ground-truth features with every decision (they never change the
    /// choice).
    pub fn with_privileged(mut self, truth: Privileged) -> Self {
        self.privileged = Some(truth);
        self
    }
}

/// A slot drawn with probabilities `p` (the last one when rounding leaves `x` beyond the sum).
fn sample(p: &[f32], rng: &mut ChaCha8Rng) -> usize {
    let x: f32 = rng.random();
    let mut acc = 0.0;
    p.iter()
        .position(|&q| {
            acc += q;
            x < acc
        })
        .unwrap_or(p.len().saturating_sub(1))
}

impl Planner for TrainingPlanner {
    fn name(&self) -> &'static str {
        self.rl.name()
    }

    fn follows_reasoner(&self) -> bool {
        self.rl.follows_reasoner()
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let p = self.rl.propose(view)?;
        let action = match &mut self.sampling {
            Some(rng) => sample(&p.probabilities, rng),
            None => argmax(&p.probabilities)?,
        };
        let c = self.rl.commit(view, &p, action, self.teacher_forcing)?;
        let privileged = match &mut self.privileged {
            Some(truth) => truth.features(view, &p.obs.local_nodes, MAX_NODES),
            None => Vec::new(),
        };
        if let Ok(mut t) = self.trace.lock() {
            t.push(TraceStep {
                obs: p.obs,
                action: c.action,
                teacher: c.teacher,
                deviation: c.deviation,
                privileged,
            });
        }
        Some(c.choice)
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}
