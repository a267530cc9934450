//! Greedy set cover: TARE's viewpoint selection. Each candidate viewpoint covers a set of
//! frontier points; repeatedly take the candidate that covers the most points not yet covered
//! (the classic ln n-approximation) until every point some candidate covers is covered — or,
//! as TARE's minimum-new-points rule has it, until no candidate adds enough.

/// Indices of the chosen sets, in the order they were picked. `sets[i]` lists the element
/// indices set `i` covers (each below `universe`); a set is picked only while it covers at
/// least `min_gain` (≥ 1) elements the earlier picks did not; `tie(i)` breaks equal gains
/// (lower first, then lower index). With `min_gain` 1, every element that lies in any set
/// ends up covered.
pub fn greedy_set_cover(
    sets: &[Vec<usize>],
    universe: usize,
    min_gain: usize,
    tie: impl Fn(usize) -> f64,
) -> Vec<usize> {
    let mut covered = vec![false; universe];
    let mut taken = vec![false; sets.len()];
    let mut picks = Vec::new();
    loop {
        let gain = |i: usize| sets[i].iter().filter(|&&e| !covered[e]).count();
        let best = (0..sets.len()).filter(|&i| !taken[i]).map(|i| (i, gain(i))).max_by(|a, b| {
            a.1.cmp(&b.1).then_with(|| tie(b.0).total_cmp(&tie(a.0))).then(b.0.cmp(&a.0))
        });
        match best {
            Some((i, g)) if g >= min_gain.max(1) => {
                taken[i] = true;
                picks.push(i);
                for &e in &sets[i] {
                    covered[e] = true;
                }
            }
            _ => return picks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn covers_every_coverable_element_without_useless_picks() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..300 {
            let universe = rng.random_range(1..60);
            let sets: Vec<Vec<usize>> = (0..rng.random_range(0..20))
                .map(|_| {
                    (0..rng.random_range(0..10)).map(|_| rng.random_range(0..universe)).collect()
                })
                .collect();
            let picks = greedy_set_cover(&sets, universe, 1, |i| i as f64);
            let mut covered = vec![false; universe];
            for &p in &picks {
                let fresh = sets[p].iter().filter(|&&e| !covered[e]).count();
                assert!(fresh > 0, "pick {p} added nothing");
                sets[p].iter().for_each(|&e| covered[e] = true);
            }
            for s in &sets {
                assert!(s.iter().all(|&e| covered[e]));
            }
        }
    }

    #[test]
    fn takes_the_big_set_first_and_breaks_ties_by_cost() {
        let sets = vec![vec![0, 1], vec![0, 1, 2, 3], vec![2, 3], vec![4], vec![4]];
        // Set 4 is cheaper than set 3 for the same single element.
        assert_eq!(greedy_set_cover(&sets, 5, 1, |i| if i == 4 { 0.0 } else { 1.0 }), vec![1, 4]);
        // Only sets adding at least two new elements are worth a stop.
        assert_eq!(greedy_set_cover(&sets, 5, 2, |_| 0.0), vec![1]);
    }
}
