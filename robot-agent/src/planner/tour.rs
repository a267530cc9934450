//! Open travelling-salesman tours: from a fixed start through every point, optionally pulled
//! towards a fixed end, on any symmetric cost (path lengths on the viewpoint graph, or straight
//! lines).
//!
//! Construction is nearest neighbour; improvement is 2-opt (reverse a stretch) and Or-opt
//! (move a run of one to three points elsewhere, either way round), each applied only when it
//! makes the tour strictly shorter, until neither helps. Both keep the tour a permutation, so
//! the result is never longer than the construction. Sizes here are tens of points, so every
//! candidate move is scored by recomputing the whole length: simple and obviously right.

/// Costs of an open tour over `n` points.
#[derive(Debug, Clone, PartialEq)]
pub struct TourCosts {
    n: usize,
    from_start: Vec<f64>,
    leg: Vec<f64>,
    to_end: Vec<f64>,
}

impl TourCosts {
    /// `from_start[i]`: cost from the start to point `i`; `leg(i, j)`: cost between points
    /// (assumed symmetric); `to_end[i]`: cost from point `i` to the end (`None`: an open end,
    /// cost 0). Non-finite costs (unreachable) count as a large finite penalty.
    pub fn new(
        from_start: Vec<f64>,
        leg: impl Fn(usize, usize) -> f64,
        to_end: Option<Vec<f64>>,
    ) -> Self {
        let n = from_start.len();
        let clean = |c: f64| if c.is_finite() { c } else { 1e9 };
        let mut m = vec![0.0; n * n];
        for i in 0..n {
            for j in i + 1..n {
                let c = clean(leg(i, j));
                m[i * n + j] = c;
                m[j * n + i] = c;
            }
        }
        let to_end = to_end.map_or_else(|| vec![0.0; n], |e| e.into_iter().map(clean).collect());
        Self { n, from_start: from_start.into_iter().map(clean).collect(), leg: m, to_end }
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

    /// Length of the open tour visiting the points in `order`, start and end included.
    pub fn length(&self, order: &[usize]) -> f64 {
        let (Some(&first), Some(&last)) = (order.first(), order.last()) else { return 0.0 };
        let legs: f64 = order.windows(2).map(|w| self.leg(w[0], w[1])).sum();
        self.from_start[first] + legs + self.to_end[last]
    }
}

/// Nearest-neighbour construction: from the start, always to the closest unvisited point
/// (lowest index on a tie).
pub fn nearest_neighbour(costs: &TourCosts) -> Vec<usize> {
    let mut left: Vec<usize> = (0..costs.len()).collect();
    let mut order: Vec<usize> = Vec::with_capacity(costs.len());
    while !left.is_empty() {
        let cost = |i: usize| order.last().map_or(costs.from_start[i], |&a| costs.leg(a, i));
        let k = (0..left.len())
            .min_by(|&x, &y| cost(left[x]).total_cmp(&cost(left[y])).then(left[x].cmp(&left[y])))
            .unwrap_or(0);
        order.push(left.remove(k));
    }
    order
}

/// 2-opt and Or-opt on `order` until neither shortens it; never returns a longer tour.
pub fn improve(costs: &TourCosts, mut order: Vec<usize>) -> Vec<usize> {
    let n = order.len();
    let mut best = costs.length(&order);
    let mut improved = true;
    while improved {
        improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n {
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
        for run in 1..=3.min(n.saturating_sub(1)) {
            for i in 0..=n - run {
                let mut rest = order.clone();
                let seg: Vec<usize> = rest.drain(i..i + run).collect();
                'moves: for at in 0..=rest.len() {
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

/// `order` (points of `costs`, kept in that order) with every other point inserted where it
/// lengthens the tour least, one at a time in index order: a warm start that keeps an
/// earlier plan's sequence (then [`improve`] it). Indices in `order` that are out of range or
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
    use fare_sim::Point2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn euclid(start: Point2, pts: &[Point2], end: Option<Point2>) -> TourCosts {
        TourCosts::new(
            pts.iter().map(|p| start.distance(*p)).collect(),
            |i, j| pts[i].distance(pts[j]),
            end.map(|e| pts.iter().map(|p| p.distance(e)).collect()),
        )
    }

    #[test]
    fn improvement_untangles_a_crossed_tour() {
        let pts = [
            Point2::new(1.0, 0.0),
            Point2::new(2.0, 1.0),
            Point2::new(2.0, 0.0),
            Point2::new(1.0, 1.0),
        ];
        let c = euclid(Point2::new(0.0, 0.0), &pts, None);
        let crossed = vec![0, 1, 2, 3];
        assert!(c.length(&crossed) > 4.5);
        let order = improve(&c, crossed);
        assert!((c.length(&order) - 4.0).abs() < 1e-9, "{order:?}");
    }

    #[test]
    fn improvement_never_lengthens_and_keeps_a_permutation() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for trial in 0..200 {
            let n = rng.random_range(1..14);
            let pt = |r: &mut ChaCha8Rng| {
                Point2::new(r.random_range(0.0..50.0), r.random_range(0.0..50.0))
            };
            let pts: Vec<Point2> = (0..n).map(|_| pt(&mut rng)).collect();
            let end = if trial % 2 == 0 { Some(pt(&mut rng)) } else { None };
            let c = euclid(pt(&mut rng), &pts, end);
            // From the construction and from an arbitrary (shuffled) order.
            let mut shuffled: Vec<usize> = (0..n).collect();
            shuffled.reverse();
            for start in [nearest_neighbour(&c), shuffled] {
                let before = c.length(&start);
                let after = improve(&c, start);
                assert!(c.length(&after) <= before + 1e-9, "trial {trial}");
                let mut sorted = after.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn the_end_pulls_the_tour_and_empty_is_empty() {
        let pts = [Point2::new(-1.0, 0.0), Point2::new(1.0, 0.0)];
        let o = Point2::new(0.0, 0.0);
        assert_eq!(open_tour(&euclid(o, &pts, Some(Point2::new(10.0, 0.0)))), vec![0, 1]);
        assert_eq!(open_tour(&euclid(o, &pts, Some(Point2::new(-10.0, 0.0)))), vec![1, 0]);
        assert!(open_tour(&euclid(o, &[], None)).is_empty());
    }

    #[test]
    fn a_warm_start_keeps_an_equally_good_earlier_order() {
        // Four points on a square around the start: both directions round are equally long.
        let pts = [
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(-1.0, 1.0),
            Point2::new(-1.0, 0.0),
        ];
        let c = euclid(Point2::new(0.0, 0.0), &pts, None);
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
