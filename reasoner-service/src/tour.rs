//! Open tours: the order in which a set of points is visited from a fixed start, optionally
//! towards a fixed end, on any symmetric cost — path lengths on the viewpoint graph or the
//! global graph, straight lines — the one solver of the reasoner's tour over global nodes,
//! the TARE-like planner's local and global tours and the known-map limit's route.
//!
//! The cost of an order is the walk (start → points → end, `to_end` 0 for an open end) plus,
//! where [`TourCosts::with_lateness`] set it, a lateness term: each point `p` reached after
//! `T` of walking adds `lateness(p) × T`, so that points that should come early
//! (lateness > 0) or late (lateness < 0) move there when it costs little (the heuristic
//! reasoner's priorities).
//!
//! Construction is nearest neighbour (optionally from a forced first point); improvement is
//! 2-opt (reverse a stretch) and Or-opt (move a run of one to three points elsewhere, either
//! way round), each applied only when it makes the whole cost strictly lower, until neither
//! helps. Both keep the tour a permutation, so the result never costs more than the
//! construction. Sizes here are tens to a few hundred points, so every candidate move is
//! scored by recomputing the whole cost: simple and obviously right. Deterministic: ties keep
//! the lower index.

/// Costs of an open tour over `n` points.
#[derive(Debug, Clone, PartialEq)]
pub struct TourCosts {
    n: usize,
    from_start: Vec<f64>,
    leg: Vec<f64>,
    to_end: Vec<f64>,
    lateness: Option<Vec<f64>>,
}

/// What an unreachable leg costs: large, but finite, so a tour that needs one is still a
/// tour (and any tour without one is cheaper).
const UNREACHABLE: f64 = 1e9;

impl TourCosts {
    /// `from_start[i]`: cost from the start to point `i`; `leg(i, j)`: cost between points
    /// (assumed symmetric: read for `i < j`); `to_end[i]`: cost from point `i` to the end
    /// (`None`: an open end, cost 0). Non-finite costs (unreachable) count as a large finite
    /// penalty.
    pub fn new(
        from_start: Vec<f64>,
        leg: impl Fn(usize, usize) -> f64,
        to_end: Option<Vec<f64>>,
    ) -> Self {
        let n = from_start.len();
        let clean = |c: f64| if c.is_finite() { c } else { UNREACHABLE };
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for j in i + 1..n {
                let c = clean(leg(i, j));
                m[i * n + j] = c;
                m[j * n + i] = c;
            }
        }
        let to_end = to_end.map_or_else(|| vec![0.0; n], |e| e.into_iter().map(clean).collect());
        Self {
            n,
            from_start: from_start.into_iter().map(clean).collect(),
            leg: m,
            to_end,
            lateness: None,
        }
    }

    /// The same costs with `lateness[i]` per unit of walking before point `i` is reached
    /// (0 = no preference; a missing entry is 0).
    pub fn with_lateness(mut self, lateness: Vec<f64>) -> Self {
        self.lateness = Some(lateness);
        self
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Cost between points `i` and `j`.
    pub fn leg(&self, i: usize, j: usize) -> f64 {
        self.leg[i * self.n + j]
    }

    /// Cost from the start to point `i`.
    pub fn from_start(&self, i: usize) -> f64 {
        self.from_start[i]
    }

    /// Cost of visiting the points in `order`: the walk from the start through them to the
    /// end, plus the lateness term.
    pub fn length(&self, order: &[usize]) -> f64 {
        let (Some(&first), Some(&last)) = (order.first(), order.last()) else { return 0.0 };
        let Some(late) = &self.lateness else {
            let legs: f64 = order.windows(2).map(|w| self.leg(w[0], w[1])).sum();
            return self.from_start[first] + legs + self.to_end[last];
        };
        let (mut walked, mut penalty, mut at) = (0.0, 0.0, None);
        for &p in order {
            walked += at.map_or(self.from_start[p], |a| self.leg(a, p));
            penalty += late.get(p).copied().unwrap_or(0.0) * walked;
            at = Some(p);
        }
        walked + self.to_end[last] + penalty
    }
}

/// Nearest-neighbour construction: from the start, always to the closest unvisited point
/// (lowest index on a tie).
pub fn nearest_neighbour(costs: &TourCosts) -> Vec<usize> {
    nearest_neighbour_after(costs, Vec::new())
}

/// Nearest neighbour continued from `order` (its points kept first, in that order).
fn nearest_neighbour_after(costs: &TourCosts, mut order: Vec<usize>) -> Vec<usize> {
    let mut left: Vec<usize> = (0..costs.len()).filter(|p| !order.contains(p)).collect();
    while !left.is_empty() {
        let cost = |i: usize| order.last().map_or(costs.from_start[i], |&a| costs.leg(a, i));
        let k = (0..left.len())
            .min_by(|&x, &y| cost(left[x]).total_cmp(&cost(left[y])).then(left[x].cmp(&left[y])))
            .unwrap_or(0);
        order.push(left.remove(k));
    }
    order
}

/// 2-opt and Or-opt on `order` until neither lowers its cost; never returns a costlier tour.
pub fn improve(costs: &TourCosts, order: Vec<usize>) -> Vec<usize> {
    improve_after(costs, order, 0)
}

/// [`improve`] moving only `order[fixed..]`: the first `fixed` points stay where they are.
pub fn improve_after(costs: &TourCosts, mut order: Vec<usize>, fixed: usize) -> Vec<usize> {
    let n = order.len();
    let fixed = fixed.min(n);
    let mut best = costs.length(&order);
    let mut improved = true;
    while improved {
        improved = false;
        // 2-opt: reverse order[i..=j].
        for i in fixed..n {
            for j in i + 1..n {
                order[i..=j].reverse();
                let l = costs.length(&order);
                if l + 1e-9 < best {
                    best = l;
                    improved = true;
                } else {
                    order[i..=j].reverse();
                }
            }
        }
        // Or-opt: move a run of 1–3 points to another position, forwards or reversed.
        for run in 1..=3.min((n - fixed).saturating_sub(1)) {
            for i in fixed..=n - run {
                let mut rest = order.clone();
                let seg: Vec<usize> = rest.drain(i..i + run).collect();
                'moves: for at in fixed..=rest.len() {
                    if at == i {
                        continue;
                    }
                    for reversed in [false, true] {
                        let mut cand = rest.clone();
                        let mut s = seg.clone();
                        if reversed {
                            s.reverse();
                        }
                        cand.splice(at..at, s);
                        let l = costs.length(&cand);
                        if l + 1e-9 < best {
                            best = l;
                            order = cand;
                            improved = true;
                            break 'moves;
                        }
                    }
                }
            }
        }
    }
    order
}

/// A good open tour: [`nearest_neighbour`], then [`improve`].
pub fn open_tour(costs: &TourCosts) -> Vec<usize> {
    improve(costs, nearest_neighbour(costs))
}

/// A good open tour whose first point is `first` (ignored when out of range).
pub fn open_tour_from(costs: &TourCosts, first: Option<usize>) -> Vec<usize> {
    match first.filter(|&f| f < costs.len()) {
        Some(f) => improve_after(costs, nearest_neighbour_after(costs, vec![f]), 1),
        None => open_tour(costs),
    }
}

/// `order` (points of `costs`, kept in that order) with every other point inserted where it
/// raises the cost least, one at a time in index order: a warm start that keeps an earlier
/// plan's sequence (then [`improve`] it). Indices in `order` that are out of range or
/// repeated are dropped.
pub fn insert_cheapest(costs: &TourCosts, order: &[usize]) -> Vec<usize> {
    let mut tour: Vec<usize> = Vec::with_capacity(costs.len());
    for &i in order {
        if i < costs.len() && !tour.contains(&i) {
            tour.push(i);
        }
    }
    for p in 0..costs.len() {
        if tour.contains(&p) {
            continue;
        }
        let best = (0..=tour.len())
            .map(|at| {
                let mut cand = tour.clone();
                cand.insert(at, p);
                (at, costs.length(&cand))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
            .map_or(0, |b| b.0);
        tour.insert(best, p);
    }
    tour
}

#[cfg(test)]
mod tests {
    use super::*;

    type P = (f64, f64);

    fn dist(a: P, b: P) -> f64 {
        (a.0 - b.0).hypot(a.1 - b.1)
    }

    fn euclid(start: P, pts: &[P], end: Option<P>) -> TourCosts {
        TourCosts::new(
            pts.iter().map(|&p| dist(start, p)).collect(),
            |i, j| dist(pts[i], pts[j]),
            end.map(|e| pts.iter().map(|&p| dist(p, e)).collect()),
        )
    }

    /// Points on a line from a start at 0, with lateness `late` per point.
    fn line(xs: &[f64], late: &[f64]) -> TourCosts {
        let pts: Vec<P> = xs.iter().map(|&x| (x, 0.0)).collect();
        euclid((0.0, 0.0), &pts, None).with_lateness(late.to_vec())
    }

    /// A small deterministic generator (SplitMix64) for the random trials.
    struct Mix(u64);

    impl Mix {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            (z ^ (z >> 31)) as f64 / u64::MAX as f64
        }
    }

    #[test]
    fn improvement_untangles_a_crossed_tour() {
        let pts = [(1.0, 0.0), (2.0, 1.0), (2.0, 0.0), (1.0, 1.0)];
        let c = euclid((0.0, 0.0), &pts, None);
        let crossed = vec![0, 1, 2, 3];
        assert!(c.length(&crossed) > 4.5);
        let order = improve(&c, crossed);
        assert!((c.length(&order) - 4.0).abs() < 1e-9, "{order:?}");
    }

    #[test]
    fn improvement_never_raises_the_cost_and_keeps_a_permutation() {
        let mut rng = Mix(7);
        for trial in 0..200 {
            let n = 1 + (rng.unit() * 13.0) as usize;
            let mut pt = || (rng.unit() * 50.0, rng.unit() * 50.0);
            let pts: Vec<P> = (0..n).map(|_| pt()).collect();
            let end = if trial % 2 == 0 { Some(pt()) } else { None };
            let start = pt();
            let mut c = euclid(start, &pts, end);
            if trial % 3 == 0 {
                c = c.with_lateness((0..n).map(|i| (i as f64 % 3.0 - 1.0) * 0.5).collect());
            }
            let mut shuffled: Vec<usize> = (0..n).collect();
            shuffled.reverse();
            for first in [nearest_neighbour(&c), shuffled] {
                let before = c.length(&first);
                let after = improve(&c, first);
                assert!(c.length(&after) <= before + 1e-9, "trial {trial}");
                let mut sorted = after.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn the_end_pulls_the_tour_and_empty_is_empty() {
        let pts = [(-1.0, 0.0), (1.0, 0.0)];
        let o = (0.0, 0.0);
        assert_eq!(open_tour(&euclid(o, &pts, Some((10.0, 0.0)))), vec![0, 1]);
        assert_eq!(open_tour(&euclid(o, &pts, Some((-10.0, 0.0)))), vec![1, 0]);
        assert!(open_tour(&euclid(o, &[], None)).is_empty());
        assert!(open_tour_from(&euclid(o, &[], None), Some(0)).is_empty());
    }

    #[test]
    fn a_line_is_walked_to_its_near_end_first() {
        let c = line(&[-1.0, 5.0, 6.0], &[0.0; 3]);
        let order = open_tour(&c);
        assert_eq!(order, vec![0, 1, 2]);
        assert_eq!(c.length(&order), 1.0 + 6.0 + 1.0);
    }

    #[test]
    fn lateness_moves_a_point_earlier_or_later() {
        let xs = [-4.0, 2.0, 3.0];
        assert_eq!(open_tour(&line(&xs, &[0.0; 3])), vec![1, 2, 0]);
        // The point at −4 in a hurry: first, though the walk is longer.
        assert_eq!(open_tour(&line(&xs, &[1.0, 0.0, 0.0])), vec![0, 1, 2]);
        // The point at +2 reluctant: last, though it lies on the way.
        assert_eq!(open_tour(&line(&xs, &[0.0, -0.9, 0.0])).last(), Some(&1));
    }

    #[test]
    fn a_forced_first_point_stays_first_and_tours_are_deterministic() {
        let c = line(&[1.0, -1.5, 10.0, 4.0], &[0.0; 4]);
        let order = open_tour_from(&c, Some(2));
        assert_eq!(order[0], 2);
        assert_eq!(order.len(), 4);
        assert_eq!(open_tour_from(&c, Some(2)), order);
        assert_eq!(open_tour_from(&c, Some(9)), open_tour(&c), "out of range: not forced");
    }

    #[test]
    fn a_warm_start_keeps_an_equally_good_earlier_order() {
        // Four points on a square around the start: both directions round are equally long.
        let pts = [(1.0, 0.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, 0.0)];
        let c = euclid((0.0, 0.0), &pts, None);
        let fresh = open_tour(&c);
        let reversed: Vec<usize> = fresh.iter().rev().copied().collect();
        assert!((c.length(&fresh) - c.length(&reversed)).abs() < 1e-9);
        assert_ne!(fresh, reversed);
        let warm = |order: &[usize]| improve(&c, insert_cheapest(&c, order));
        assert_eq!(warm(&reversed), reversed, "the earlier order is kept");
        assert_eq!(warm(&fresh), fresh);
        // A point left out of the earlier order is inserted where it costs least.
        let three: Vec<usize> = reversed.iter().copied().filter(|&i| i != reversed[1]).collect();
        assert_eq!(insert_cheapest(&c, &three), reversed);
        // A worse earlier order does not survive improvement.
        let bad = vec![0, 2, 1, 3];
        let got = warm(&bad);
        assert!(c.length(&got) < c.length(&bad) - 1e-9);
    }

    #[test]
    fn unreachable_legs_are_avoided_not_fatal() {
        // Points 0 and 1 are not connected to each other; the tour must go 0 → 2 → 1.
        let c = TourCosts::new(
            vec![1.0, 5.0, 3.0],
            |i, j| if (i, j) == (0, 1) || (i, j) == (1, 0) { f64::INFINITY } else { 2.0 },
            None,
        );
        assert_eq!(open_tour(&c), vec![0, 2, 1]);
    }
}
