//! Greedy set cover: TARE's viewpoint selection. Each candidate viewpoint covers a set of
//! frontier points; repeatedly take a candidate that covers many points not yet covered (the
//! classic ln n-approximation) until every point some candidate covers is covered — or, as
//! TARE's minimum-new-points rule has it, until no candidate adds enough.
//!
//! As in TARE (`SelectViewPoint`), the pick may be randomised: uniformly among the
//! `top_k` candidates with the largest marginal gain, so several covers can be drawn and the
//! one with the shortest tour kept; `top_k` 1 is the deterministic greedy. Viewpoints kept
//! from the previous plan (TARE's reused viewpoints) are taken first, each only while it still
//! adds enough.

use rand::Rng;

/// How [`set_cover`] picks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverRule {
    /// A set is picked only while it covers at least this many (≥ 1) elements the earlier
    /// picks did not.
    pub min_gain: usize,
    /// Each pick is drawn uniformly among this many (≥ 1) best sets by marginal gain.
    pub top_k: usize,
}

/// Indices of the chosen sets, in the order they were picked. `sets[i]` lists the element
/// indices set `i` covers (each below `universe`). First the sets of `reuse`, in that order,
/// each if it still adds `rule.min_gain`; then greedy picks by [`CoverRule`], ranked by
/// marginal gain, then `tie(i)` (lower first), then lower index. With `min_gain` 1 every
/// element that lies in any set ends up covered.
pub fn set_cover(
    sets: &[Vec<usize>],
    universe: usize,
    rule: CoverRule,
    reuse: &[usize],
    tie: impl Fn(usize) -> f64,
    rng: &mut impl Rng,
) -> Vec<usize> {
    let min_gain = rule.min_gain.max(1);
    let mut covered = vec![false; universe];
    let mut picks = Vec::new();
    let take = |i: usize, covered: &mut [bool], picks: &mut Vec<usize>| {
        picks.push(i);
        for &e in &sets[i] {
            covered[e] = true;
        }
    };
    let gain = |i: usize, covered: &[bool]| sets[i].iter().filter(|&&e| !covered[e]).count();
    for &i in reuse {
        if i < sets.len() && !picks.contains(&i) && gain(i, &covered) >= min_gain {
            take(i, &mut covered, &mut picks);
        }
    }
    loop {
        let mut ranked: Vec<(usize, usize)> = (0..sets.len())
            .filter(|&i| !picks.contains(&i))
            .map(|i| (i, gain(i, &covered)))
            .filter(|&(_, g)| g >= min_gain)
            .collect();
        if ranked.is_empty() {
            return picks;
        }
        ranked
            .sort_by(|a, b| b.1.cmp(&a.1).then(tie(a.0).total_cmp(&tie(b.0))).then(a.0.cmp(&b.0)));
        let k = rule.top_k.clamp(1, ranked.len());
        let at = if k == 1 { 0 } else { rng.random_range(0..k) };
        take(ranked[at].0, &mut covered, &mut picks);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const GREEDY: CoverRule = CoverRule { min_gain: 1, top_k: 1 };

    fn random_sets(rng: &mut ChaCha8Rng) -> (Vec<Vec<usize>>, usize) {
        let universe = rng.random_range(1..60);
        let sets = (0..rng.random_range(0..20))
            .map(|_| (0..rng.random_range(0..10)).map(|_| rng.random_range(0..universe)).collect())
            .collect();
        (sets, universe)
    }

    #[test]
    fn covers_every_coverable_element_without_useless_picks() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for trial in 0..300 {
            let (sets, universe) = random_sets(&mut rng);
            let rule = CoverRule { min_gain: 1, top_k: 1 + trial % 3 };
            let reuse: Vec<usize> = (0..sets.len()).filter(|i| i % 4 == 1).collect();
            let picks = set_cover(&sets, universe, rule, &reuse, |i| i as f64, &mut rng);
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
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let sets = vec![vec![0, 1], vec![0, 1, 2, 3], vec![2, 3], vec![4], vec![4]];
        // Set 4 is cheaper than set 3 for the same single element.
        let tie = |i: usize| if i == 4 { 0.0 } else { 1.0 };
        assert_eq!(set_cover(&sets, 5, GREEDY, &[], tie, &mut rng), vec![1, 4]);
        // Only sets adding at least two new elements are worth a stop.
        let two = CoverRule { min_gain: 2, top_k: 1 };
        assert_eq!(set_cover(&sets, 5, two, &[], |_| 0.0, &mut rng), vec![1]);
    }

    #[test]
    fn reused_sets_come_first_while_they_still_add_enough() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let sets = vec![vec![0, 1], vec![0, 1, 2, 3], vec![2, 3], vec![3]];
        // 0 and 2 are reused (together they cover what 1 would); 3 then adds nothing.
        assert_eq!(set_cover(&sets, 4, GREEDY, &[0, 2, 3], |_| 0.0, &mut rng), vec![0, 2]);
        // With a minimum of 2, a reused set that adds only one is not kept (and the greedy
        // goes on with the lowest index among the equal gains left).
        let two = CoverRule { min_gain: 2, top_k: 1 };
        assert_eq!(set_cover(&sets, 4, two, &[3, 0], |_| 0.0, &mut rng), vec![0, 1]);
    }

    #[test]
    fn randomised_covers_are_deterministic_per_seed_and_vary_between_seeds() {
        let mut gen_rng = ChaCha8Rng::seed_from_u64(11);
        let sets: Vec<Vec<usize>> =
            (0..30).map(|_| (0..6).map(|_| gen_rng.random_range(0..80)).collect()).collect();
        let rule = CoverRule { min_gain: 1, top_k: 3 };
        let draw = |seed: u64| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..5).map(|_| set_cover(&sets, 80, rule, &[], |_| 0.0, &mut rng)).collect::<Vec<_>>()
        };
        assert_eq!(draw(4), draw(4));
        let covers = draw(4);
        assert!(covers.iter().any(|c| *c != covers[0]), "top-3 draws must differ sometimes");
        let greedy = set_cover(&sets, 80, GREEDY, &[], |_| 0.0, &mut ChaCha8Rng::seed_from_u64(4));
        assert_ne!(covers, vec![greedy; 5]);
    }
}
