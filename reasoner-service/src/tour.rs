//! Open tours: the order in which a set of stops is visited from a fixed start, minimising the
//! walk's length plus a lateness term — each stop `s` reached after `T` of walking adds
//! `lateness(s) × T` — so that stops that should come early (lateness > 0) or late
//! (lateness < 0) move there when it costs little (the heuristic reasoner's priorities).
//!
//! Small inputs only (the global graph has tens of nodes): a nearest-neighbour start, then
//! relocating single stops (Or-opt) and reversing segments (2-opt) while either lowers the
//! whole tour's cost, each move checked on the full cost. Deterministic: ties keep the lower
//! index.

/// Most improvement passes (each pass tries every move once; a pass without gain stops early).
const MAX_PASSES: usize = 32;

/// What a tour is planned on: `n` stops, the walk starts at stop 0.
pub struct TourCost<L, P> {
    /// Stops, including the start.
    pub n: usize,
    /// The cost of the leg from one stop to another (finite for every pair used).
    pub leg: L,
    /// Cost per unit of walking before a stop is reached (0 = no preference).
    pub lateness: P,
}

impl<L: Fn(usize, usize) -> f64, P: Fn(usize) -> f64> TourCost<L, P> {
    /// The cost of walking `order` from stop 0: legs plus lateness.
    pub fn of(&self, order: &[usize]) -> f64 {
        let (mut at, mut walked, mut late) = (0, 0.0, 0.0);
        for &s in order {
            walked += (self.leg)(at, s);
            late += (self.lateness)(s) * walked;
            at = s;
        }
        walked + late
    }
}

/// The order of stops `1..n` for a walk starting at stop 0 with the least [`TourCost::of`];
/// `first` forces the first stop after the start. Returns the stops after the start, in order
/// (empty when `n ≤ 1`).
pub fn open_tour<L, P>(c: &TourCost<L, P>, first: Option<usize>) -> Vec<usize>
where
    L: Fn(usize, usize) -> f64,
    P: Fn(usize) -> f64,
{
    let (n, cost) = (c.n, &c.leg);
    if n <= 1 {
        return Vec::new();
    }
    let first = first.filter(|&f| f > 0 && f < n);
    let mut order: Vec<usize> = Vec::with_capacity(n - 1);
    let mut left: Vec<usize> = (1..n).collect();
    let mut at = 0;
    if let Some(f) = first {
        left.retain(|&s| s != f);
        order.push(f);
        at = f;
    }
    while !left.is_empty() {
        // The cheapest next leg; `min_by` keeps the first (lowest index) of equal legs.
        let (i, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| cost(at, *a.1).total_cmp(&cost(at, *b.1)))
            .unwrap_or((0, &left[0]));
        at = left.remove(i);
        order.push(at);
    }
    improve(&mut order, c, usize::from(first.is_some()));
    order
}

/// Or-opt and 2-opt moves on `order[fixed..]` while they lower the cost.
fn improve<L, P>(order: &mut Vec<usize>, c: &TourCost<L, P>, fixed: usize)
where
    L: Fn(usize, usize) -> f64,
    P: Fn(usize) -> f64,
{
    let n = order.len();
    let mut best = c.of(order);
    for _ in 0..MAX_PASSES {
        let mut gained = false;
        // Relocate one stop.
        for i in fixed..n {
            for j in fixed..n {
                if i == j {
                    continue;
                }
                let mut cand = order.clone();
                let s = cand.remove(i);
                cand.insert(j, s);
                let x = c.of(&cand);
                if x + 1e-9 < best {
                    (*order, best, gained) = (cand, x, true);
                }
            }
        }
        // Reverse a segment.
        for i in fixed..n {
            for j in i + 1..n {
                let mut cand = order.clone();
                cand[i..=j].reverse();
                let x = c.of(&cand);
                if x + 1e-9 < best {
                    (*order, best, gained) = (cand, x, true);
                }
            }
        }
        if !gained {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line; a leg's cost is their distance; lateness `late` per stop.
    fn line<'a>(
        xs: &'a [f64],
        late: &'a [f64],
    ) -> TourCost<impl Fn(usize, usize) -> f64 + 'a, impl Fn(usize) -> f64 + 'a> {
        TourCost {
            n: xs.len(),
            leg: move |a: usize, b: usize| (xs[a] - xs[b]).abs(),
            lateness: move |s: usize| late[s],
        }
    }

    #[test]
    fn a_line_is_walked_to_its_near_end_first() {
        // Start at 0 (x = 0); stops at −1 and +5, +6: the short side first, then the long.
        let c = line(&[0.0, -1.0, 5.0, 6.0], &[0.0; 4]);
        let order = open_tour(&c, None);
        assert_eq!(order, vec![1, 2, 3]);
        assert_eq!(c.of(&order), 1.0 + 6.0 + 1.0);
    }

    #[test]
    fn improvement_beats_nearest_neighbour() {
        // Nearest neighbour goes +1 first, then has to cross back over the start to −1.5 and
        // out again to +10; leaving +1 for the way to +10 is cheaper.
        let c = line(&[0.0, 1.0, -1.5, 10.0], &[0.0; 4]);
        let order = open_tour(&c, None);
        assert_eq!(order, vec![2, 1, 3]);
        assert!(c.of(&order) < 1.0 + 2.5 + 11.5);
    }

    #[test]
    fn lateness_moves_a_stop_earlier_or_later() {
        let xs = [0.0, -4.0, 2.0, 3.0];
        assert_eq!(open_tour(&line(&xs, &[0.0; 4]), None), vec![2, 3, 1]);
        // Stop 1 (at −4) in a hurry: first, though the walk is longer.
        assert_eq!(open_tour(&line(&xs, &[0.0, 1.0, 0.0, 0.0]), None), vec![1, 2, 3]);
        // Stop 2 (at +2) reluctant: last, though it lies on the way.
        let late = [0.0, 0.0, -0.9, 0.0];
        assert_eq!(open_tour(&line(&xs, &late), None).last(), Some(&2));
    }

    #[test]
    fn a_forced_first_stop_stays_first_and_tours_are_deterministic() {
        let c = line(&[0.0, 1.0, -1.5, 10.0, 4.0], &[0.0; 5]);
        let order = open_tour(&c, Some(3));
        assert_eq!(order[0], 3);
        assert_eq!(order.len(), 4);
        assert_eq!(open_tour(&c, Some(3)), order);
        assert!(open_tour(&line(&[0.0], &[0.0]), None).is_empty());
    }
}
