//! L*(s), the oracle's cost-to-go: the length of the known-map route that sees what is still
//! unseen of the observable area (up to the episode's `complete_coverage`) from where the
//! robot stands — the oracle's set cover of what is left and its open tour from the robot
//! ([`Problem::cover`], [`Problem::costs`]), without the drive-and-prune rounds of the full
//! plan. Like the oracle it reads the ground truth, so it lives in the lab: it is a teacher
//! and a yardstick, never an explorer.
//!
//! [`Lookahead`] is the planner that acts on it: among the frontier viewpoints greedy would
//! weigh it takes the one with the least path + L*(after the path) — what a goal choice
//! trained to regress the cost-to-go could at best learn to choose, goal by goal.

use super::Problem;
use fare_agent::belief::{BeliefGrid, CellState};
use fare_agent::config::AgentConfig;
use fare_agent::guidance::goal_choice::{Candidate, GoalMemory, GoalWeights};
use fare_agent::planner::{Choice, Planner};
use fare_agent::world_model::PlanView;
use fare_reasoner::tour::{TourCosts, open_tour};
use fare_sim::{Point2, World};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A goal chosen earlier is kept until another is shorter by this share of its cost (L*
/// comes from a greedy cover and a heuristic tour, so near-equal goals would alternate).
pub const SWITCH_MARGIN: f64 = 0.03;

/// The oracle's remaining route on the ground truth of one world (see the module docs).
#[derive(Clone)]
pub struct CostToGo {
    p: Problem,
    /// Evaluations and their total time, seconds (for the cost report).
    stats: CostProbe,
}

/// Reads how many L* evaluations a [`CostToGo`] made and their mean time, from outside the
/// episode that owns it.
#[derive(Debug, Clone, Default)]
pub struct CostProbe(Arc<Mutex<(u64, f64)>>);

impl CostProbe {
    /// Evaluations so far and their mean time, ms.
    pub fn read(&self) -> (u64, f64) {
        let (n, s) = *self.0.lock().unwrap_or_else(|e| e.into_inner());
        (n, if n == 0 { 0.0 } else { 1e3 * s / n as f64 })
    }

    fn add(&self, seconds: f64) {
        let mut g = self.0.lock().unwrap_or_else(|e| e.into_inner());
        g.0 += 1;
        g.1 += seconds;
    }
}

impl CostToGo {
    /// The problem of `world` under the episode rules of `cfg` (what the oracle plans on).
    pub fn new(world: &World, cfg: &AgentConfig) -> Self {
        Self { p: Problem::new(world, cfg), stats: CostProbe::default() }
    }

    /// The observable cells of the ground truth the robot has seen: those its belief knows.
    pub fn seen_in(&self, belief: &BeliefGrid) -> Vec<bool> {
        let spec = &self.p.spec;
        (0..spec.len())
            .map(|i| {
                self.p.observable[i]
                    && belief.state(belief.spec().cell_at(spec.center(spec.cell_of_index(i))))
                        != CellState::Unknown
            })
            .collect()
    }

    /// Marks what a scan from each of `points` reveals as seen.
    pub fn see_from(&self, seen: &mut [bool], points: impl IntoIterator<Item = Point2>) {
        for at in points {
            for i in self.p.sees(at) {
                seen[i as usize] = true;
            }
        }
    }

    /// L*: the length of the open tour from `at` over a set cover of what `seen` leaves
    /// unseen, metres (0 once `complete_coverage` is seen; large where a cover viewpoint
    /// cannot be reached from `at`).
    pub fn remaining(&self, seen: &[bool], at: Point2) -> f64 {
        let t = Instant::now();
        let cover = self.p.cover(seen, &[]);
        let length = if cover.is_empty() {
            0.0
        } else {
            let from = self.p.spec.index(self.p.spec.cell_at(at)).unwrap_or(0);
            let dists: Vec<_> = cover.iter().map(|&v| self.p.dist_from(v)).collect();
            let costs = TourCosts::new(
                dists.iter().map(|d| f64::from(d[from])).collect(),
                |i, j| f64::from(dists[i][cover[j]]),
                None,
            );
            costs.length(&open_tour(&costs))
        };
        self.stats.add(t.elapsed().as_secs_f64());
        length
    }
}

/// The privileged goal chooser: the candidate frontier viewpoint
/// ([`goal_choice::candidates`]) with the least path length + L*(seen after driving there);
/// heads for it along the shortest path. With `act`, the weights choose instead and the
/// teacher only labels (the states a learned chooser visits: dataset aggregation).
#[derive(Clone)]
pub struct Lookahead {
    ctg: CostToGo,
    memory: GoalMemory,
    act: Option<GoalWeights>,
    labels: Option<Arc<Mutex<Vec<Labelled>>>>,
}

/// One labelled decision: its candidates and each one's path + L*, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Labelled {
    /// The candidates, as the robot's goal choice sees them.
    pub candidates: Vec<Candidate>,
    /// Path length + L* after it, per candidate.
    pub costs: Vec<f64>,
}

impl Lookahead {
    /// The teacher for `world` under `cfg`.
    pub fn new(world: &World, cfg: &AgentConfig) -> Self {
        Self {
            ctg: CostToGo::new(world, cfg),
            memory: GoalMemory::default(),
            act: None,
            labels: None,
        }
    }

    /// The same teacher labelling every decision into `labels`, with `act` choosing the goal
    /// when given (the teacher then only labels).
    pub fn labelling(
        mut self,
        labels: Arc<Mutex<Vec<Labelled>>>,
        act: Option<GoalWeights>,
    ) -> Self {
        self.labels = Some(labels);
        self.act = act;
        self
    }

    /// A handle on the count and mean time of its L* evaluations.
    pub fn cost_probe(&self) -> CostProbe {
        self.ctg.stats.clone()
    }

    /// Path + L* per candidate.
    fn costs(&self, view: &PlanView<'_>, seen: &[bool], cands: &[Candidate]) -> Vec<f64> {
        cands
            .iter()
            .map(|c| {
                let Some(path) = view.path_to(c.node) else { return f64::INFINITY };
                let mut after = seen.to_vec();
                self.ctg.see_from(&mut after, path.iter().map(|&n| view.graph.node(n).pos));
                c.distance_m + self.ctg.remaining(&after, view.graph.node(c.node).pos)
            })
            .collect()
    }
}

impl Planner for Lookahead {
    fn name(&self) -> &'static str {
        "oracle-lookahead"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        let kept = self.memory.kept(view);
        let cands = self.memory.candidates(view);
        if cands.is_empty() {
            self.memory.record(view, None);
            return None;
        }
        let costs = self.costs(view, &self.ctg.seen_in(view.belief), &cands);
        let goal = match self.act {
            Some(w) => w.choose(&cands)?,
            None => {
                let margin =
                    |c: &Candidate| if Some(c.node) == kept { 1.0 } else { 1.0 + SWITCH_MARGIN };
                let k = (0..cands.len()).min_by(|&a, &b| {
                    (costs[a] * margin(&cands[a])).total_cmp(&(costs[b] * margin(&cands[b])))
                })?;
                cands[k].node
            }
        };
        if let Some(l) = &self.labels {
            l.lock().unwrap_or_else(|e| e.into_inner()).push(Labelled { candidates: cands, costs });
        }
        self.memory.record(view, Some(goal));
        view.first_hop(goal).map(|waypoint| Choice { waypoint, goal })
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_agent::scenario::{ScenarioSpec, WorldSource};
    use fare_sim::generate::{WorldKind, WorldSize};

    fn small(kind: WorldKind) -> fare_agent::scenario::Scenario {
        let w = WorldSource::Generated { kind, size: WorldSize::Small, seed: 3 };
        ScenarioSpec::new(w).build().unwrap()
    }

    #[test]
    fn the_cost_to_go_is_a_route_from_the_start_and_zero_once_everything_is_seen() {
        let s = small(WorldKind::Indoor);
        let ctg = CostToGo::new(&s.world, &s.config);
        let nothing = vec![false; ctg.p.spec.len()];
        let start = s.world.start;
        let from_start = ctg.remaining(&nothing, start);
        assert!(from_start > 0.0 && from_start < 1e6, "{from_start}");
        // What the start's scan shows is not needed again.
        let mut seen = nothing.clone();
        ctg.see_from(&mut seen, [start]);
        assert!(seen.iter().any(|s| *s));
        // Everything observable seen: nothing left to drive.
        let all = ctg.p.observable.clone();
        assert_eq!(ctg.remaining(&all, start), 0.0);
        let (n, ms) = ctg.stats.read();
        assert_eq!(n, 2);
        assert!(ms >= 0.0);
    }

    #[test]
    fn the_lookahead_completes_and_labels_every_decision() {
        let s = small(WorldKind::Forest);
        let labels = Arc::new(Mutex::new(Vec::new()));
        let planner = Lookahead::new(&s.world, &s.config).labelling(Arc::clone(&labels), None);
        let mut ep = fare_agent::episode::Episode::new(s.world, &s.config, Box::new(planner));
        let done = ep.run(|_| {}).unwrap();
        assert_eq!(done, fare_agent::episode::DoneReason::Complete);
        let labels = labels.lock().unwrap();
        assert!(!labels.is_empty());
        for l in labels.iter() {
            assert_eq!(l.candidates.len(), l.costs.len());
            // Each cost is at least the path to the candidate.
            for (c, cost) in l.candidates.iter().zip(&l.costs) {
                assert!(*cost >= c.distance_m - 1e-9, "{cost} < {}", c.distance_m);
            }
        }
    }
}
