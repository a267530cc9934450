//! The goal choice learnt from the oracle's cost-to-go: supervised regression of the
//! candidates' costs with dataset aggregation.
//!
//! A round runs episodes in which the privileged teacher
//! ([`crate::oracle::cost_to_go::Lookahead`]) labels every decision: each
//! candidate frontier viewpoint of [`goal_choice::candidates`] gets its path length + L*
//! (the oracle's remaining route after driving there). Round 0 visits the teacher's own
//! states; later rounds the states of the weights learnt so far (the teacher only labels),
//! and the data of every round is kept. [`fit`] then fits [`GoalWeights`] by a softmax over
//! the candidates against a soft-min target of their costs
//! (`p_k ∝ exp(-(c_k - c_min) / τ)`), starting from greedy's weights.
//!
//! [`goal_choice::candidates`]: fare_agent::guidance::goal_choice::candidates

use crate::error::Result;
use crate::oracle::cost_to_go::{Labelled, Lookahead};
use fare_agent::episode::Episode;
use fare_agent::guidance::goal_choice::{FEATURES, GoalWeights};
use fare_agent::scenario::{Scenario, ScenarioSpec, WorldSource};
use std::sync::{Arc, Mutex};

/// What one labelled episode of a round gave.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundEpisode {
    /// The labelled decisions.
    pub labels: Vec<Labelled>,
    /// L* evaluations and their mean time, ms.
    pub cost_evaluations: (u64, f64),
}

/// Runs one episode on `world` with every decision labelled: the teacher acts when `act` is
/// `None`, else the weights.
///
/// # Errors
/// The world's or the episode's.
pub fn episode(world: &WorldSource, act: Option<GoalWeights>) -> Result<RoundEpisode> {
    let Scenario { world: w, config: cfg } = ScenarioSpec::new(world.clone()).build()?;
    let labels = Arc::new(Mutex::new(Vec::new()));
    let planner = Lookahead::new(&w, &cfg).labelling(Arc::clone(&labels), act);
    let cost = planner.cost_probe();
    Episode::new(w, &cfg, Box::new(planner)).run(|_| {})?;
    let labels = std::mem::take(&mut *labels.lock().unwrap_or_else(|e| e.into_inner()));
    Ok(RoundEpisode { labels, cost_evaluations: cost.read() })
}

/// Fits weights to the labelled decisions: full-batch Adam on the mean cross-entropy between
/// the softmax of the scores and the soft-min of the costs at temperature `tau_m` (metres),
/// from `init`, for `iterations` steps of size `lr` on standardised features, with an L2 pull
/// of weight `l2` towards `init` (on the standardised scale: a residual on greedy's choice). Decisions
/// whose costs are all equal, or where fewer than two candidates have a finite cost, carry
/// no preference and are skipped.
pub fn fit(
    data: &[Labelled],
    init: GoalWeights,
    tau_m: f64,
    iterations: usize,
    lr: f64,
    l2: f64,
) -> GoalWeights {
    // Targets and features per decision.
    let mut sets: Vec<(Vec<[f64; FEATURES]>, Vec<f64>)> = Vec::new();
    for d in data {
        let finite: Vec<usize> = (0..d.costs.len()).filter(|&k| d.costs[k].is_finite()).collect();
        if finite.len() < 2 {
            continue;
        }
        let min = finite.iter().map(|&k| d.costs[k]).fold(f64::INFINITY, f64::min);
        let max = finite.iter().map(|&k| d.costs[k]).fold(f64::NEG_INFINITY, f64::max);
        if max - min < 1e-9 {
            continue;
        }
        let feats: Vec<[f64; FEATURES]> =
            finite.iter().map(|&k| d.candidates[k].features.map(f64::from)).collect();
        let mut p: Vec<f64> = finite.iter().map(|&k| (-(d.costs[k] - min) / tau_m).exp()).collect();
        let z: f64 = p.iter().sum();
        p.iter_mut().for_each(|x| *x /= z);
        sets.push((feats, p));
    }
    if sets.is_empty() {
        return init;
    }
    // Feature scales (a per-decision shift cancels in the softmax; scales do not).
    let mut scale = [0.0f64; FEATURES];
    let mut mean = [0.0f64; FEATURES];
    let n: usize = sets.iter().map(|s| s.0.len()).sum();
    for (f, _) in &sets {
        for x in f {
            for j in 0..FEATURES {
                mean[j] += x[j] / n as f64;
            }
        }
    }
    for (f, _) in &sets {
        for x in f {
            for j in 0..FEATURES {
                scale[j] += (x[j] - mean[j]).powi(2) / n as f64;
            }
        }
    }
    let scale = scale.map(|v| if v > 1e-12 { v.sqrt() } else { 1.0 });
    let w0: [f64; FEATURES] = std::array::from_fn(|j| f64::from(init.0[j]) * scale[j]);
    let mut w = w0;
    let (mut m, mut v) = ([0.0f64; FEATURES], [0.0f64; FEATURES]);
    let (b1, b2, eps) = (0.9, 0.999, 1e-8);
    for t in 1..=iterations {
        let mut g = [0.0f64; FEATURES];
        for (f, p) in &sets {
            let s: Vec<f64> = f
                .iter()
                .map(|x| (0..FEATURES).map(|j| w[j] * x[j] / scale[j]).sum::<f64>())
                .collect();
            let top = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = s.iter().map(|x| (x - top).exp()).collect();
            let z: f64 = e.iter().sum();
            for (k, x) in f.iter().enumerate() {
                let diff = e[k] / z - p[k];
                for j in 0..FEATURES {
                    g[j] += diff * x[j] / scale[j] / sets.len() as f64;
                }
            }
        }
        for j in 0..FEATURES {
            g[j] += 2.0 * l2 * (w[j] - w0[j]);
            m[j] = b1 * m[j] + (1.0 - b1) * g[j];
            v[j] = b2 * v[j] + (1.0 - b2) * g[j] * g[j];
            let mh = m[j] / (1.0 - b1.powi(t as i32));
            let vh = v[j] / (1.0 - b2.powi(t as i32));
            w[j] -= lr * mh / (vh.sqrt() + eps);
        }
    }
    GoalWeights(std::array::from_fn(|j| (w[j] / scale[j]) as f32))
}

/// The share of labelled decisions where `w` picks a candidate of least cost, and the mean
/// extra cost of its pick over the least, metres (how well it imitates the teacher).
pub fn agreement(data: &[Labelled], w: &GoalWeights) -> (f64, f64) {
    let (mut hit, mut extra, mut n) = (0usize, 0.0, 0usize);
    for d in data {
        let Some(pick) = w.choose(&d.candidates) else { continue };
        let Some(k) = d.candidates.iter().position(|c| c.node == pick) else { continue };
        let min = d.costs.iter().copied().fold(f64::INFINITY, f64::min);
        if !min.is_finite() || !d.costs[k].is_finite() {
            continue;
        }
        n += 1;
        hit += usize::from(d.costs[k] <= min + 1e-9);
        extra += d.costs[k] - min;
    }
    if n == 0 { (0.0, 0.0) } else { (hit as f64 / n as f64, extra / n as f64) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_agent::graph::NodeId;
    use fare_agent::guidance::goal_choice::Candidate;

    /// Decisions where the cheapest candidate is the one with the largest feature 3 (and not
    /// greedy's, feature 0): the fit has to move weight to feature 3.
    fn labelled(n: usize) -> Vec<Labelled> {
        (0..n)
            .map(|i| {
                let candidates: Vec<Candidate> = (0..4)
                    .map(|k| {
                        let mut f = [0.0f32; FEATURES];
                        f[0] = ((k + i) % 4) as f32;
                        f[3] = ((k * 7 + i * 3) % 5) as f32;
                        Candidate {
                            node: NodeId(k as u32),
                            distance_m: 1.0 + k as f64,
                            features: f,
                        }
                    })
                    .collect();
                let costs =
                    candidates.iter().map(|c| 50.0 - 10.0 * f64::from(c.features[3])).collect();
                Labelled { candidates, costs }
            })
            .collect()
    }

    #[test]
    fn the_fit_learns_what_the_costs_prefer_and_the_pull_keeps_it_near_greedy() {
        let data = labelled(200);
        let (greedy_hit, greedy_extra) = agreement(&data, &GoalWeights::GREEDY);
        let w = fit(&data, GoalWeights::GREEDY, 2.0, 300, 0.05, 0.0);
        let (hit, extra) = agreement(&data, &w);
        assert!(hit > 0.95 && hit > greedy_hit, "{hit} vs greedy {greedy_hit}");
        assert!(extra < greedy_extra);
        assert!(w.0[3] > w.0[0].abs(), "{w:?}");
        let pulled = fit(&data, GoalWeights::GREEDY, 2.0, 300, 0.05, 100.0);
        assert!((pulled.0[0] - 1.0).abs() < (w.0[0] - 1.0).abs() + 1e-6, "{pulled:?}");
        assert!(pulled.0[3].abs() < w.0[3].abs());
    }

    #[test]
    fn decisions_without_a_preference_leave_the_weights_as_they_are() {
        let mut data = labelled(5);
        for d in &mut data {
            d.costs.iter_mut().for_each(|c| *c = 10.0);
        }
        assert_eq!(fit(&data, GoalWeights::GREEDY, 2.0, 100, 0.05, 0.0), GoalWeights::GREEDY);
    }
}
