//! L*(s), the oracle's cost-to-go: the length of the known-map route that sees what is still
//! unseen of the observable area (up to the episode's `complete_coverage`) from where the
//! robot stands — the oracle's set cover of what is left and its open tour from the robot
//! (the oracle's `Problem::cover` and `Problem::costs`), without the drive-and-prune rounds
//! of the full plan. Like the oracle it reads the ground truth, so it lives in the lab: it is
//! a teacher and a yardstick, never an explorer.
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
use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A goal chosen earlier is kept until another is shorter by this share of its cost (L*
/// comes from a greedy cover and a heuristic tour, so near-equal goals would alternate).
pub const SWITCH_MARGIN: f64 = 0.03;

/// The oracle's remaining route on the ground truth of one world (see the module docs).
///
/// Incremental: it keeps the gains of the cover's candidate pool (what each viewpoint would
/// still see) for a base seen set ([`rebase`](Self::rebase), once per decision) and brings
/// them to any other seen set through the cells in which the two differ — what one move's
/// scans revealed, what a candidate's path would reveal — instead of recounting every
/// viewpoint's scan; what a scan from a point reveals is kept per point. The cover and tour
/// are the same as from scratch.
#[derive(Clone)]
pub struct CostToGo {
    p: Problem,
    /// The base seen set and its pool gains.
    base: RefCell<Option<(Vec<bool>, Vec<u32>)>>,
    /// What a scan from each point reveals, by the point's bits (paths run through the same
    /// viewpoints decision after decision).
    scans: RefCell<ScanCache>,
    /// Evaluations and their total time, seconds (for the cost report).
    stats: CostProbe,
}

/// What a scan reveals (observable cells, sorted) by the bits of the point it was taken at.
type ScanCache = HashMap<(u64, u64), Arc<[u32]>>;

/// A base further than this share of the grid's cells from a seen set is recounted rather
/// than updated.
const REBASE_SHARE: f64 = 0.1;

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
        Self {
            p: Problem::new(world, cfg),
            base: RefCell::default(),
            scans: RefCell::default(),
            stats: CostProbe::default(),
        }
    }

    /// The pool gains of `seen`: the base's, updated through the cells in which they differ,
    /// or counted afresh when there is no usable base.
    fn gains(&self, seen: &[bool]) -> Vec<u32> {
        let base = self.base.borrow();
        let pool = self.p.pool_len();
        let usable = base.as_ref().filter(|(w, g)| w.len() == seen.len() && g.len() == pool);
        let Some((was, gains)) = usable else { return self.p.pool_gains(seen) };
        let changed: Vec<usize> = (0..seen.len()).filter(|&i| seen[i] != was[i]).collect();
        if changed.len() as f64 > REBASE_SHARE * seen.len() as f64 {
            return self.p.pool_gains(seen);
        }
        let seers = self.p.seers();
        let mut out = gains.clone();
        for i in changed {
            for &k in seers.of(i) {
                // Seen now and not in the base: one cell less to gain; the other way, one more.
                let g = &mut out[k as usize];
                *g = if seen[i] { *g - 1 } else { *g + 1 };
            }
        }
        out
    }

    /// Makes `seen` the base the next evaluations update from (once per decision, with the
    /// belief's seen set: the first call counts from scratch, later ones update the last base
    /// by what changed since).
    pub fn rebase(&self, seen: &[bool]) {
        let gains = self.gains(seen);
        *self.base.borrow_mut() = Some((seen.to_vec(), gains));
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
            let key = (at.x.to_bits(), at.y.to_bits());
            let cached = self.scans.borrow().get(&key).cloned();
            let cells = cached.unwrap_or_else(|| {
                let v: Arc<[u32]> = self.p.sees(at).into();
                self.scans.borrow_mut().insert(key, Arc::clone(&v));
                v
            });
            for &i in cells.iter() {
                seen[i as usize] = true;
            }
        }
    }

    /// L*: the length of the open tour from `at` over a set cover of what `seen` leaves
    /// unseen, metres (0 once `complete_coverage` is seen; large where a cover viewpoint
    /// cannot be reached from `at`).
    pub fn remaining(&self, seen: &[bool], at: Point2) -> f64 {
        let t = Instant::now();
        let cover = self.p.cover_from_gains(seen, self.gains(seen));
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
/// ([`candidates`](fare_agent::guidance::goal_choice::candidates)) with the least path length
/// plus L*(seen after driving there); heads for it along the shortest path. With `act`, the
/// weights choose instead and the teacher only labels (the states a learned chooser visits:
/// dataset aggregation).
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
        let seen = self.ctg.seen_in(view.belief);
        self.ctg.rebase(&seen);
        let costs = self.costs(view, &seen, &cands);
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
    fn the_incremental_cost_to_go_is_the_one_counted_from_scratch() {
        let s = small(WorldKind::Warehouse);
        let inc = CostToGo::new(&s.world, &s.config);
        let start = s.world.start;
        let mut seen = vec![false; inc.p.spec.len()];
        inc.see_from(&mut seen, [start]);
        inc.rebase(&seen);
        // Walk on through reachable lattice viewpoints; every evaluation, updated from the
        // last base, matches a fresh cost-to-go's count.
        let first = inc.p.spec.index(inc.p.spec.cell_at(start)).unwrap();
        let stops: Vec<Point2> = inc
            .p
            .candidates
            .iter()
            .filter(|(c, _)| *c >= first)
            .take(8)
            .map(|(c, _)| inc.p.spec.center(inc.p.spec.cell_of_index(*c)))
            .collect();
        assert!(stops.len() >= 4);
        let mut updated = 0;
        for w in stops.windows(2) {
            let mut after = seen.clone();
            inc.see_from(&mut after, [w[0], w[1]]);
            let changed = (0..after.len()).filter(|&i| after[i] != seen[i]).count();
            updated += usize::from(changed as f64 <= REBASE_SHARE * after.len() as f64);
            assert_eq!(inc.gains(&after), inc.p.pool_gains(&after));
            let fresh = CostToGo::new(&s.world, &s.config);
            assert_eq!(inc.remaining(&after, w[1]), fresh.remaining(&after, w[1]));
            // The robot drives on: the base follows.
            inc.see_from(&mut seen, [w[0]]);
            inc.rebase(&seen);
        }
        assert!(updated > 0, "no evaluation was an update of its base");
        // Going back to less seen (a base ahead of the query) counts up again.
        let mut less = vec![false; inc.p.spec.len()];
        inc.see_from(&mut less, [start]);
        assert_eq!(inc.gains(&less), inc.p.pool_gains(&less));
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
