//! `oracle`: the known-map limit every planner is measured against. **It is no explorer**: it
//! is handed the whole ground-truth map before the episode starts, which no robot has.
//!
//! From the map it plans, once, a route that sees everything the episode asks to be seen,
//! under the rules every planner lives by (the same sensor, range and line of sight —
//! [`fare_sim::lidar`]'s beams —, the same footprint, the same observable area,
//! [`fare_sim::simulator::target_area`]):
//!
//! 1. **viewpoints** by a greedy set cover of the observable cells: candidates on a lattice of
//!    reachable cells ([`CANDIDATE_SPACING_M`]; every reachable cell if the lattice cannot
//!    reach the target), each seeing exactly what a scan from it reveals; the cover stops at
//!    the episode's `complete_coverage` (the stop rule), counting the start's scan as seen;
//! 2. **tour** from the start by path length ([`fare_agent::planner::tour`]: nearest neighbour, 2-opt,
//!    Or-opt), on path lengths over the reachable cells (8-connected Dijkstra, a diagonal
//!    step past a corner through either side, as the simulator lets every planner move),
//!    legs drawn straight where the footprint fits (string pulling);
//! 3. **prune and repeat**: the route is driven in a copy of the simulator; viewpoints whose
//!    own scan adds nothing that the rest of the route does not also see, and viewpoints
//!    after the point where the episode would end, are dropped, the cover is topped up with
//!    what the drive missed, and the rest re-toured, for [`ROUNDS`] rounds; the route that
//!    completes in the shortest distance is kept;
//! 4. **drop**: single viewpoints are taken off that route while the driven route still
//!    completes and gets shorter ([`DROP_PASSES`]).
//!
//! The episode then drives that route ([`Route`]) like any other: one straight segment per
//! decision, at most the longest viewpoint-graph edge (2√2 lattice steps) long, measured,
//! stopped (complete, decision cap) and scored by the same episode code as every planner,
//! while its decisions run the [`Hold`] planner, which never looks at the [`PlanView`]. The
//! ground truth reaches it only through [`Oracle::plan`], which `bench` and `explore` call
//! with the scenario's world ([`crate::planners::LabPlanner::episode`]); it lives in the lab,
//! so no planner of the robot's crate can see it.

use fare_agent::config::AgentConfig;
use fare_agent::episode::Route;
use fare_agent::planner::{Choice, Planner};
use fare_agent::world_model::PlanView;
use fare_reasoner::tour::{TourCosts, improve, open_tour};
use fare_sim::grid::first_blocking;
use fare_sim::lidar::cast_scan;
use fare_sim::{CellIndex, GridSpec, Point2, Simulator, World};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::sync::Arc;

pub mod cost_to_go;

/// Spacing of the candidate viewpoints, metres (rounded to whole cells, at least one).
pub const CANDIDATE_SPACING_M: f64 = 0.8;

/// Rounds of drive, prune, top up and re-tour after the first tour.
pub const ROUNDS: usize = 4;

/// Passes of the last step, dropping single viewpoints while the driven route gets shorter.
pub const DROP_PASSES: usize = 2;

/// What the plan looked like (for tests and logs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanStats {
    /// Viewpoints on the kept route.
    pub viewpoints: usize,
    /// Straight moves on the kept route (decisions it takes at most).
    pub moves: usize,
    /// Distance the kept route takes to end the episode in the planning simulator, metres.
    pub distance_m: f64,
    /// Whether the kept route reaches `complete_coverage` within the decision cap.
    pub completes: bool,
}

/// The known-map limit (see the module docs): a planned route, driven one move per decision.
#[derive(Debug, Clone)]
pub struct Oracle {
    moves: VecDeque<Point2>,
    stats: PlanStats,
}

impl Oracle {
    /// Plans the route on the ground truth `world` under the episode rules of `cfg` (sensor,
    /// footprint, `complete_coverage`, decision cap, viewpoint spacing).
    pub fn plan(world: &World, cfg: &AgentConfig) -> Self {
        let p = Problem::new(world, cfg);
        let mut viewpoints = p.cover(&p.start_seen(), &[]);
        let mut best: Option<(Vec<usize>, Drive)> = None;
        for round in 0..=ROUNDS {
            let order = p.tour(&viewpoints);
            viewpoints = order.iter().map(|&k| viewpoints[k]).collect();
            let drive = p.drive(&viewpoints);
            let next = p.revise(&viewpoints, &drive);
            if best.as_ref().is_none_or(|(_, b)| drive.better_than(b)) {
                best = Some((viewpoints[..drive.viewpoints].to_vec(), drive));
            }
            if round == ROUNDS || next == viewpoints {
                break;
            }
            viewpoints = next;
        }
        let (order, best) = best.unwrap_or_default();
        let best = p.drop_viewpoints(order, best);
        let stats = PlanStats {
            viewpoints: best.viewpoints,
            moves: best.moves.len(),
            distance_m: best.distance_m,
            completes: best.completes,
        };
        tracing::debug!(?stats, "oracle route planned");
        Self { moves: best.moves.into(), stats }
    }

    /// What the plan looked like.
    pub fn stats(&self) -> PlanStats {
        self.stats
    }
}

impl Route for Oracle {
    fn next_point(&mut self) -> Option<Point2> {
        self.moves.pop_front()
    }

    fn clone_box(&self) -> Box<dyn Route> {
        Box::new(self.clone())
    }
}

/// The oracle's decisions: it stays on the robot's node (the episode drives the [`Oracle`]'s
/// route, which ends the episode when it is driven).
#[derive(Debug, Clone, Copy, Default)]
pub struct Hold;

impl Planner for Hold {
    fn name(&self) -> &'static str {
        "oracle"
    }

    fn choose(&mut self, view: &PlanView<'_>) -> Option<Choice> {
        Some(Choice { waypoint: view.robot, goal: view.robot })
    }

    fn clone_box(&self) -> Box<dyn Planner> {
        Box::new(*self)
    }
}

/// The planning problem: the ground truth, the target area and the rules.
#[derive(Clone)]
struct Problem {
    sim: Simulator,
    spec: GridSpec,
    reachable: Vec<bool>,
    observable: Vec<bool>,
    /// Observable cells that must be seen (the episode's `complete_coverage`).
    need: usize,
    start: Point2,
    complete: f64,
    max_steps: u32,
    /// The longest move per decision, metres.
    max_move_m: f64,
    /// Candidate viewpoints (cell indices) and what each one's scan reveals, sorted.
    candidates: Vec<(usize, Vec<u32>)>,
    /// Whether `candidates` holds every reachable cell yet.
    all_candidates: std::cell::Cell<bool>,
    extra: std::cell::RefCell<Vec<(usize, Vec<u32>)>>,
    /// Path lengths to every cell, per viewpoint cell (filled as needed; shared, not copied,
    /// with every caller).
    dist: std::cell::RefCell<HashMap<usize, Arc<[f32]>>>,
    /// Legs by (where they start: a cell, or `usize::MAX` for the start; viewpoint cell).
    legs: std::cell::RefCell<HashMap<(usize, usize), Vec<Point2>>>,
    /// The pool entries that see each cell, for gains kept up to date (see [`Seers`]).
    seers: std::cell::RefCell<Option<Arc<Seers>>>,
}

/// For every cell, the candidate-pool entries whose scan sees it (compressed rows): when a
/// cell becomes seen, exactly these entries' gains drop by one.
#[derive(Debug)]
struct Seers {
    pool_len: usize,
    /// Row starts per cell (one more than cells).
    start: Vec<u32>,
    by: Vec<u32>,
}

impl Seers {
    fn of(&self, cell: usize) -> &[u32] {
        &self.by[self.start[cell] as usize..self.start[cell + 1] as usize]
    }
}

/// The robot in the planning simulator, between legs.
#[derive(Debug, Clone)]
struct Driver {
    sim: Simulator,
    pos: Point2,
}

/// A route driven in the planning simulator.
#[derive(Debug, Clone, Default)]
struct Drive {
    /// The moves up to the end of the episode.
    moves: Vec<Point2>,
    /// Viewpoints of the route whose leg was started before the episode ended.
    viewpoints: usize,
    distance_m: f64,
    completes: bool,
    /// Every scan of the drive, with the route index of the viewpoint it was taken at, if it
    /// was a viewpoint's own scan (on arrival).
    scans: Vec<(Option<usize>, fare_sim::Scan)>,
}

impl Drive {
    fn better_than(&self, other: &Drive) -> bool {
        (self.completes, Reverse(ordered(self.distance_m)))
            > (other.completes, Reverse(ordered(other.distance_m)))
    }
}

/// How many of the cells `v` (indices) `seen` does not hold.
fn unseen(v: &[u32], seen: &[bool]) -> usize {
    v.iter().filter(|&&i| !seen[i as usize]).count()
}

/// A non-negative finite length as an orderable key.
fn ordered(x: f64) -> u64 {
    x.max(0.0).to_bits()
}

impl Problem {
    fn new(world: &World, cfg: &AgentConfig) -> Self {
        let sim = Simulator::new(world.clone(), cfg.sim);
        let spec = world.grid.spec;
        let reachable = sim.reachable().to_vec();
        let observable = sim.observable().to_vec();
        let count = observable.iter().filter(|o| **o).count();
        let need = (cfg.complete_coverage * count as f64).ceil() as usize;
        let stride = (CANDIDATE_SPACING_M / spec.resolution_m).round().max(1.0) as i64;
        let mut p = Self {
            sim,
            spec,
            reachable,
            observable,
            need: need.min(count),
            start: world.start,
            complete: cfg.complete_coverage,
            max_steps: cfg.max_steps,
            max_move_m: 2.0 * std::f64::consts::SQRT_2 * cfg.node_resolution_m,
            candidates: Vec::new(),
            all_candidates: std::cell::Cell::new(false),
            extra: Default::default(),
            dist: Default::default(),
            legs: Default::default(),
            seers: Default::default(),
        };
        p.candidates = (0..spec.len())
            .filter(|&i| {
                let c = spec.cell_of_index(i);
                p.reachable[i] && c.x % stride == 0 && c.y % stride == 0
            })
            .map(|i| (i, p.sees(spec.center(spec.cell_of_index(i)))))
            .collect();
        p
    }

    /// The observable cells a scan from `at` reveals, sorted.
    fn sees(&self, at: Point2) -> Vec<u32> {
        let scan = cast_scan(&self.sim.world().grid, at, &self.sim.config().body.lidar);
        self.revealed(&scan)
    }

    fn revealed(&self, scan: &fare_sim::Scan) -> Vec<u32> {
        let mut v: Vec<u32> = scan
            .beams
            .iter()
            .flat_map(|b| b.revealed_cells(&self.spec, scan.origin))
            .filter_map(|(c, _)| self.spec.index(c))
            .filter(|&i| self.observable[i])
            .map(|i| i as u32)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Observable cells the first scan (at the start) reveals.
    fn start_seen(&self) -> Vec<bool> {
        let mut seen = vec![false; self.spec.len()];
        for i in self.sees(self.start) {
            seen[i as usize] = true;
        }
        seen
    }

    /// `keep` plus a greedy set cover (lazy gains) of what `seen` and `keep` leave unseen,
    /// until `need` observable cells are seen; falls back to every reachable cell as a
    /// candidate when the lattice runs out.
    fn cover(&self, seen: &[bool], keep: &[usize]) -> Vec<usize> {
        self.cover_with(seen, keep, None)
    }

    /// [`cover`](Self::cover) with no `keep`, starting from `gains`: what each entry of the
    /// candidate pool would add to `seen` (as [`pool_gains`](Self::pool_gains) counts
    /// them), kept up to date elsewhere instead of counted from scratch. The same cover.
    fn cover_from_gains(&self, seen: &[bool], gains: Vec<u32>) -> Vec<usize> {
        self.cover_with(seen, &[], Some(gains))
    }

    /// The size of the candidate pool the cover draws from: the lattice, then the cells
    /// added when it ran out.
    fn pool_len(&self) -> usize {
        self.candidates.len() + self.extra.borrow().len()
    }

    /// What each pool entry's scan would add to `seen`.
    fn pool_gains(&self, seen: &[bool]) -> Vec<u32> {
        let extra = self.extra.borrow();
        self.candidates.iter().chain(extra.iter()).map(|(_, v)| unseen(v, seen) as u32).collect()
    }

    /// The pool entries that see each cell (built once per pool; rebuilt when it grew).
    fn seers(&self) -> Arc<Seers> {
        if let Some(s) = self.seers.borrow().as_ref().filter(|s| s.pool_len == self.pool_len()) {
            return Arc::clone(s);
        }
        let extra = self.extra.borrow();
        let pool: Vec<&Vec<u32>> =
            self.candidates.iter().chain(extra.iter()).map(|x| &x.1).collect();
        let mut start = vec![0u32; self.spec.len() + 1];
        for v in &pool {
            for &i in v.iter() {
                start[i as usize + 1] += 1;
            }
        }
        for i in 0..self.spec.len() {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut by = vec![0u32; *start.last().unwrap_or(&0) as usize];
        for (k, v) in pool.iter().enumerate() {
            for &i in v.iter() {
                by[fill[i as usize] as usize] = k as u32;
                fill[i as usize] += 1;
            }
        }
        let s = Arc::new(Seers { pool_len: pool.len(), start, by });
        *self.seers.borrow_mut() = Some(Arc::clone(&s));
        s
    }

    fn cover_with(&self, seen: &[bool], keep: &[usize], mut gains: Option<Vec<u32>>) -> Vec<usize> {
        let mut covered = seen.to_vec();
        let mut have = covered.iter().filter(|c| **c).count();
        let mut chosen: Vec<usize> = keep.to_vec();
        let vis_of = |cell: usize| -> Vec<u32> {
            self.candidates
                .iter()
                .chain(self.extra.borrow().iter())
                .find(|(c, _)| *c == cell)
                .map_or_else(
                    || self.sees(self.spec.center(self.spec.cell_of_index(cell))),
                    |x| x.1.clone(),
                )
        };
        for &k in keep {
            for i in vis_of(k) {
                if !std::mem::replace(&mut covered[i as usize], true) {
                    have += 1;
                }
            }
        }
        for pass in 0..2 {
            if have >= self.need {
                break;
            }
            if pass == 1 {
                self.add_all_candidates();
            }
            let extra = self.extra.borrow();
            let pool: Vec<&(usize, Vec<u32>)> =
                self.candidates.iter().chain(extra.iter()).collect();
            // The gains given are those of `seen`, so only of the first pass without `keep`.
            let known = if pass == 0 && keep.is_empty() { gains.take() } else { None }
                .filter(|g| g.len() == pool.len());
            let kept_exact = known.is_some();
            let start = known.unwrap_or_else(|| self.pool_gains(&covered));
            let mut heap: BinaryHeap<(usize, Reverse<usize>)> = start
                .iter()
                .enumerate()
                .filter(|(_, g)| **g > 0)
                .map(|(k, &g)| (g as usize, Reverse(k)))
                .collect();
            // With gains given, they are kept exact as cells get covered (each covered cell
            // takes one off the viewpoints that see it), so a popped entry is checked in O(1);
            // otherwise a popped entry is recounted (lazy gains).
            let mut live = kept_exact.then(|| (start, self.seers()));
            while have < self.need {
                let Some((g, Reverse(k))) = heap.pop() else { break };
                let now = match &live {
                    Some((l, _)) => l[k] as usize,
                    None => unseen(&pool[k].1, &covered),
                };
                if now == 0 {
                    continue;
                }
                if now < g && heap.peek().is_some_and(|&(top, _)| top > now) {
                    heap.push((now, Reverse(k)));
                    continue;
                }
                for &i in &pool[k].1 {
                    if !std::mem::replace(&mut covered[i as usize], true)
                        && let Some((l, seers)) = &mut live
                    {
                        for &x in seers.of(i as usize) {
                            l[x as usize] -= 1;
                        }
                    }
                }
                have += now;
                chosen.push(pool[k].0);
            }
        }
        chosen
    }

    /// Adds every reachable cell not on the lattice as a candidate (once).
    fn add_all_candidates(&self) {
        if self.all_candidates.replace(true) {
            return;
        }
        let on_lattice: std::collections::HashSet<usize> =
            self.candidates.iter().map(|(c, _)| *c).collect();
        let more: Vec<(usize, Vec<u32>)> = (0..self.spec.len())
            .filter(|i| self.reachable[*i] && !on_lattice.contains(i))
            .map(|i| (i, self.sees(self.spec.center(self.spec.cell_of_index(i)))))
            .collect();
        self.extra.borrow_mut().extend(more);
    }

    /// The reachable 8-neighbours of cell `i` and the step to each, metres: a diagonal step
    /// only where one of the two orthogonal neighbours is reachable (the simulator's motion
    /// rule, [`first_blocking`]).
    fn steps(&self, i: usize) -> impl Iterator<Item = (usize, f32)> + '_ {
        let w = self.spec.width as i64;
        let (x, y) = ((i as i64) % w, (i as i64) / w);
        let ok =
            move |cx, cy| self.spec.index(CellIndex::new(cx, cy)).filter(|&k| self.reachable[k]);
        let res = self.spec.resolution_m as f32;
        [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]
            .into_iter()
            .filter_map(move |(dx, dy)| {
                let n = ok(x + dx, y + dy)?;
                let diag = dx != 0 && dy != 0;
                if diag && ok(x + dx, y).is_none() && ok(x, y + dy).is_none() {
                    return None;
                }
                Some((n, if diag { std::f32::consts::SQRT_2 * res } else { res }))
            })
    }

    /// Path lengths from `cell` to every cell over reachable cells, metres (infinite where
    /// unreachable), along [`steps`](Self::steps).
    fn dist_from(&self, cell: usize) -> Arc<[f32]> {
        if let Some(d) = self.dist.borrow().get(&cell) {
            return Arc::clone(d);
        }
        let mut d = vec![f32::INFINITY; self.spec.len()];
        let mut heap = BinaryHeap::new();
        d[cell] = 0.0;
        heap.push(Reverse((0u32, cell)));
        while let Some(Reverse((bits, i))) = heap.pop() {
            let di = f32::from_bits(bits);
            if di > d[i] {
                continue;
            }
            for (n, step) in self.steps(i) {
                let nd = di + step;
                if nd < d[n] {
                    d[n] = nd;
                    heap.push(Reverse((nd.to_bits(), n)));
                }
            }
        }
        let d: Arc<[f32]> = d.into();
        self.dist.borrow_mut().insert(cell, Arc::clone(&d));
        d
    }

    fn start_cell(&self) -> usize {
        self.spec.index(self.spec.cell_at(self.start)).unwrap_or(0)
    }

    /// An open tour of `viewpoints` from the start by path length (indices into it).
    fn tour(&self, viewpoints: &[usize]) -> Vec<usize> {
        open_tour(&self.costs(viewpoints))
    }

    /// Path lengths between `viewpoints` and from the start, for a tour.
    fn costs(&self, viewpoints: &[usize]) -> TourCosts {
        let dists: Vec<Arc<[f32]>> = viewpoints.iter().map(|&v| self.dist_from(v)).collect();
        let from_start = dists.iter().map(|d| d[self.start_cell()] as f64).collect();
        TourCosts::new(from_start, |i, j| dists[i][viewpoints[j]] as f64, None)
    }

    /// Whether the straight segment `a`–`b` stays on reachable cells (a corner passed through
    /// either side, the simulator's rule for motion).
    fn clear(&self, a: Point2, b: Point2) -> bool {
        first_blocking(&self.spec, a, b, |c| self.spec.index(c).is_some_and(|i| self.reachable[i]))
            .is_none()
    }

    /// The shortest path from `from` to the centre of cell `to` over reachable cells, pulled
    /// straight where the footprint fits: the points after `from`.
    fn leg(&self, from: Point2, to: usize) -> Vec<Point2> {
        // Legs start at the start or on a viewpoint's centre: one key per starting point.
        let key = if from == self.start {
            usize::MAX
        } else {
            self.spec.index(self.spec.cell_at(from)).unwrap_or(usize::MAX - 1)
        };
        if let Some(l) = self.legs.borrow().get(&(key, to)) {
            return l.clone();
        }
        let l = self.pulled_path(from, to);
        self.legs.borrow_mut().insert((key, to), l.clone());
        l
    }

    fn pulled_path(&self, from: Point2, to: usize) -> Vec<Point2> {
        let d = self.dist_from(to);
        let mut cells = vec![];
        let mut at = self.spec.index(self.spec.cell_at(from)).unwrap_or(to);
        if !d[at].is_finite() {
            return vec![];
        }
        // Walk down the distance field towards `to`.
        while at != to {
            let next = self
                .steps(at)
                .map(|(n, step)| (d[n] + step, n))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            match next {
                Some((_, n)) if d[n] < d[at] => at = n,
                _ => break,
            }
            cells.push(at);
        }
        let pts: Vec<Point2> =
            cells.iter().map(|&i| self.spec.center(self.spec.cell_of_index(i))).collect();
        // String pulling: from each anchor, straight to the last point still in sight and
        // within one move, so every move ends on a cell centre (a move split in the middle
        // could stop on the corner it passes, beside an occupied cell).
        let mut out = Vec::new();
        let mut anchor = from;
        // A step between cell centres is always clear; from elsewhere in the first cell (the
        // start) a diagonal step may clip the side it passes, so go by the cell's centre.
        let centre = self.spec.center(self.spec.cell_at(from));
        if pts.first().is_some_and(|&p| !self.clear(from, p)) && centre != from {
            out.push(centre);
            anchor = centre;
        }
        let mut k = 0;
        while k < pts.len() {
            let mut j = k;
            while j + 1 < pts.len()
                && anchor.distance(pts[j + 1]) <= self.max_move_m
                && self.clear(anchor, pts[j + 1])
            {
                j += 1;
            }
            out.push(pts[j]);
            anchor = pts[j];
            k = j + 1;
        }
        out
    }

    /// Whether the episode is over for the robot in `sim` (the episode's stop rules).
    fn done(&self, sim: &Simulator) -> bool {
        sim.coverage() >= self.complete || sim.metrics().steps >= self.max_steps
    }

    /// Drives the leg from `at` to viewpoint cell `v` as the episode will: one straight move
    /// per decision, none once it is over. Calls `on_move` with each move and its scans;
    /// returns whether the leg was driven to its end.
    fn drive_leg(
        &self,
        at: &mut Driver,
        v: usize,
        mut on_move: impl FnMut(Point2, Vec<fare_sim::Scan>),
    ) -> bool {
        for p in self.leg(at.pos, v) {
            let pieces = (at.pos.distance(p) / self.max_move_m).ceil().max(1.0) as usize;
            let from = at.pos;
            for s in 1..=pieces {
                if self.done(&at.sim) {
                    return false;
                }
                let q = if s == pieces { p } else { from.lerp(p, s as f64 / pieces as f64) };
                let Ok(scans) = at.sim.move_along(&[q]) else { return false };
                on_move(q, scans);
            }
            at.pos = p;
        }
        true
    }

    /// Drives the route through `viewpoints` (in order) in a copy of the simulator, as the
    /// episode will: a scan at the start, one straight move per decision, stopping at
    /// `complete_coverage` or the decision cap.
    fn drive(&self, viewpoints: &[usize]) -> Drive {
        let mut at = Driver { sim: self.sim.clone(), pos: self.start };
        let mut scans: Vec<(Option<usize>, fare_sim::Scan)> = vec![(None, at.sim.scan())];
        let mut out = Drive::default();
        for (k, &v) in viewpoints.iter().enumerate() {
            if self.done(&at.sim) {
                break;
            }
            // Counted once its leg starts: the episode may end on the way there.
            out.viewpoints = k + 1;
            let before = scans.len();
            let arrived = self.drive_leg(&mut at, v, |q, taken| {
                out.moves.push(q);
                scans.extend(taken.into_iter().map(|s| (None, s)));
            });
            // The leg's last scan is taken on the viewpoint: its own.
            if arrived
                && scans.len() > before
                && let Some(last) = scans.last_mut()
            {
                last.0 = Some(k);
            }
            if !arrived {
                break;
            }
        }
        out.completes = at.sim.coverage() >= self.complete;
        out.distance_m = at.sim.metrics().distance_m;
        out.scans = scans;
        out
    }

    /// Drives on from `at` through `rest`: whether that completes, the distance at the end,
    /// and how many legs were started. With `checkpoints`, pushes there the state at the start
    /// of each leg started.
    fn drive_on(
        &self,
        mut at: Driver,
        rest: &[usize],
        mut checkpoints: Option<&mut Vec<Driver>>,
    ) -> (bool, f64, usize) {
        let mut started = 0;
        for &v in rest {
            if self.done(&at.sim) {
                break;
            }
            if let Some(c) = checkpoints.as_deref_mut() {
                c.push(at.clone());
            }
            started += 1;
            if !self.drive_leg(&mut at, v, |_, _| {}) {
                break;
            }
        }
        (at.sim.coverage() >= self.complete, at.sim.metrics().distance_m, started)
    }

    /// The robot at the start, after the episode's first scan.
    fn at_start(&self) -> Driver {
        let mut sim = self.sim.clone();
        sim.scan();
        Driver { sim, pos: self.start }
    }

    /// Local search on what is measured: drops one viewpoint of the route at a time (the
    /// latest first) and keeps the drop when the driven route still completes and is
    /// shorter; after each pass that dropped any, the tour is improved again (2-opt, Or-opt
    /// from the current order). At most [`DROP_PASSES`] passes. A candidate is driven on
    /// from the state at the start of the dropped viewpoint's leg, where it first differs
    /// (the route before it is the same, and the simulator deterministic).
    fn drop_viewpoints(&self, mut order: Vec<usize>, best: Drive) -> Drive {
        if !best.completes {
            return best;
        }
        // checkpoints[k]: the robot at the start of the leg to order[k].
        let mut checkpoints = Vec::new();
        let (_, mut distance_m, started) =
            self.drive_on(self.at_start(), &order, Some(&mut checkpoints));
        order.truncate(started);
        for _ in 0..DROP_PASSES {
            let mut dropped = false;
            let mut k = order.len();
            while k > 0 {
                k -= 1;
                let Some(at) = checkpoints.get(k) else { continue };
                let (completes, d, _) = self.drive_on(at.clone(), &order[k + 1..], None);
                if completes && d + 1e-9 < distance_m {
                    order.remove(k);
                    // Legs before k are unchanged; record the new ones from k on.
                    checkpoints.truncate(k + 1);
                    let Some(at) = checkpoints.pop() else { break };
                    let (_, d, started) = self.drive_on(at, &order[k..], Some(&mut checkpoints));
                    order.truncate(k + started);
                    distance_m = d;
                    dropped = true;
                    k = k.min(order.len());
                }
            }
            if !dropped {
                break;
            }
            let costs = self.costs(&order);
            let again: Vec<usize> =
                improve(&costs, (0..order.len()).collect()).into_iter().map(|i| order[i]).collect();
            let (completes, d, _) = self.drive_on(self.at_start(), &again, None);
            if completes && d + 1e-9 < distance_m {
                order = again;
                checkpoints.clear();
                let (_, d, started) =
                    self.drive_on(self.at_start(), &order, Some(&mut checkpoints));
                order.truncate(started);
                distance_m = d;
            }
        }
        self.drive(&order)
    }

    /// The next round's viewpoints: the drive's without those not reached before the episode
    /// ended and those whose own scan saw nothing that another scan of the drive did not also
    /// see (dropped one at a time, later first, each drop taking its scan's sightings off the
    /// count, so two that only see each other's cells do not both go), topped up by a cover of
    /// what is then left unseen when the drive did not complete.
    fn revise(&self, viewpoints: &[usize], drive: &Drive) -> Vec<usize> {
        // How many scans revealed each observable cell; what each viewpoint's own scan did.
        let mut times = vec![0u16; self.spec.len()];
        let mut own: Vec<Option<Vec<u32>>> = vec![None; viewpoints.len()];
        for (k, scan) in &drive.scans {
            let cells = self.revealed(scan);
            for &i in &cells {
                times[i as usize] = times[i as usize].saturating_add(1);
            }
            if let Some(k) = k {
                own[*k] = Some(cells);
            }
        }
        let mut keep = vec![false; viewpoints.len()];
        for k in (0..viewpoints.len()).rev() {
            let Some(own) = &own[k] else { continue };
            if own.iter().all(|&i| times[i as usize] >= 2) {
                for &i in own {
                    times[i as usize] -= 1;
                }
            } else {
                keep[k] = true;
            }
        }
        let kept: Vec<usize> =
            viewpoints.iter().zip(&keep).filter(|(_, k)| **k).map(|(&v, _)| v).collect();
        if drive.completes {
            return kept;
        }
        let seen: Vec<bool> = times.iter().map(|&t| t > 0).collect();
        self.cover(&seen, &kept)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::LabPlanner;
    use fare_agent::episode::DoneReason;
    use fare_agent::planner::PlannerKind;
    use fare_agent::scenario::{ScenarioSpec, WorldSource};
    use fare_sim::generate::WorldSize;

    /// Runs `planner` on `world` as bench does; returns the episode's end and distance.
    fn run(world: &WorldSource, planner: LabPlanner) -> (DoneReason, f64, Option<PlanStats>) {
        let s = ScenarioSpec::new(world.clone()).build().unwrap();
        let stats =
            (planner == LabPlanner::Oracle).then(|| Oracle::plan(&s.world, &s.config).stats());
        let mut ep = planner.episode(s.world, &s.config, None).unwrap();
        let done = ep.run_planned(planner.uses_strategy(), |_| {}).unwrap();
        (done, ep.sim.metrics().distance_m, stats)
    }

    fn oracle_beats_greedy(world: WorldSource) {
        let (done, d, stats) = run(&world, LabPlanner::Oracle);
        let stats = stats.unwrap();
        assert_eq!(done, DoneReason::Complete, "{world}: {stats:?}");
        assert!(stats.completes, "{world}: {stats:?}");
        // The episode drives exactly the planned route, by the same simulator code.
        assert!((d - stats.distance_m).abs() < 1e-6, "{world}: {d} vs {stats:?}");
        let (g_done, g, _) = run(&world, LabPlanner::Explorer(PlannerKind::Greedy));
        assert_eq!(g_done, DoneReason::Complete);
        assert!(d <= g, "{world}: oracle {d:.1} m, greedy {g:.1} m");
    }

    #[test]
    fn the_oracle_completes_small_worlds_no_longer_than_greedy() {
        for kind in ["indoor", "forest", "warehouse"] {
            oracle_beats_greedy(WorldSource::parse(kind, WorldSize::Small, 1).unwrap());
        }
    }

    #[test]
    fn the_oracle_completes_a_real_map_no_longer_than_greedy() {
        let map = concat!(env!("CARGO_MANIFEST_DIR"), "/../maps/real/stata_basement/map.yaml");
        oracle_beats_greedy(WorldSource::MapFile(map.into()));
    }

    /// Medium indoor seed 4: a long straight move split in the middle stopped exactly on the
    /// corner it passed, inside an occupied cell, and the planned route ended at 7.7 %.
    #[test]
    fn the_oracle_completes_where_a_split_move_stopped_on_a_corner() {
        oracle_beats_greedy(WorldSource::parse("indoor", WorldSize::Medium, 4).unwrap());
    }
}
