//! `robot-agent train-goal`: the goal choice learnt from the oracle's cost-to-go by dataset
//! aggregation ([`crate::train::goal`]), evaluated as `rl` against `greedy`.
//!
//! Round r labels `--runs` episodes per world kind on seeds `seed-base + r·runs ..` (round 0
//! with the teacher acting, later rounds with the weights of the round before), refits on all
//! the data so far, writes the policy model with those weights (`round_R.fpm`: the base
//! model's network and the new goal weights) and runs `rl` with it and `greedy` on the
//! evaluation seeds. `rounds.csv` has one row per round; `policy.fpm` is the round whose
//! `rl` / `greedy` is lowest on the mean of the world kinds, `best.txt` says which.

use crate::cli::TrainGoalArgs;
use crate::commands::create_out_dir;
use crate::error::{Error, Result};
use crate::oracle::cost_to_go::Labelled;
use crate::planners::LabPlanner;
use crate::train::goal;
use fare_agent::guidance::goal_choice::GoalWeights;
use fare_agent::planner::PlannerKind;
use fare_agent::policy::{PolicyModel, cpu};
use fare_agent::scenario::{Scenario, ScenarioSpec, WorldSource};
use std::fmt::Write as _;

/// One round's results.
#[derive(Debug, Clone, PartialEq)]
pub struct RoundResult {
    /// Round index.
    pub round: usize,
    /// Labelled decisions so far (all rounds).
    pub decisions: usize,
    /// Share of this round's decisions where greedy's weights / the fitted ones pick a
    /// least-cost candidate.
    pub agreement: (f64, f64),
    /// Mean L* evaluation time of the round, ms.
    pub cost_ms: f64,
    /// The fitted weights.
    pub weights: GoalWeights,
    /// `rl` with the weights ÷ `greedy` per world kind on the evaluation seeds (summed
    /// distances).
    pub ratios: Vec<(String, f64)>,
    /// Whether every evaluation episode completed.
    pub complete: bool,
}

fn distance(
    world: &WorldSource,
    planner: LabPlanner,
    model: &std::path::Path,
) -> Result<(f64, bool)> {
    let Scenario { world: w, config } = ScenarioSpec::new(world.clone()).build()?;
    let mut ep = planner.episode(w, &config, Some(model))?;
    let done = ep.run_planned(planner.uses_strategy(), |_| {})?;
    Ok((ep.sim.metrics().distance_m, done == fare_agent::episode::DoneReason::Complete))
}

fn worlds(args: &TrainGoalArgs, seed_base: u64, runs: u64) -> Result<Vec<WorldSource>> {
    let mut out = Vec::new();
    for seed in seed_base..seed_base + runs {
        for kind in &args.worlds {
            out.push(WorldSource::parse(kind, args.size, seed)?);
        }
    }
    Ok(out)
}

/// Refuses arguments that would train nothing or on nonsense numbers, before any work.
fn check(args: &TrainGoalArgs) -> Result<()> {
    let bad = |flag, problem: &str| Err(Error::Argument { flag, problem: problem.into() });
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if args.rounds == 0 {
        return bad("--rounds", "must be at least 1");
    }
    if args.runs == 0 || args.eval_runs == 0 {
        return bad("--runs / --eval-runs", "must be at least 1");
    }
    if args.worlds.is_empty() {
        return bad("--worlds", "name at least one world kind");
    }
    if !positive(args.tau_m) {
        return bad("--tau-m", "must be a positive number of metres");
    }
    if !positive(args.lr) {
        return bad("--lr", "must be a positive number");
    }
    if !(args.l2.is_finite() && args.l2 >= 0.0) {
        return bad("--l2", "must be a number ≥ 0");
    }
    for k in &args.worlds {
        WorldSource::parse(k, args.size, 0)?;
    }
    Ok(())
}

/// Runs `robot-agent train-goal`.
///
/// # Errors
/// A world, model or episode that fails; an output that cannot be written.
pub fn run(args: &TrainGoalArgs) -> Result<Vec<RoundResult>> {
    check(args)?;
    create_out_dir(&args.out)?;
    let dev = cpu();
    let base = match &args.model {
        Some(p) => PolicyModel::load(p, &dev)?,
        None => PolicyModel::shipped(&dev)?,
    };
    let threads = args.jobs.unwrap_or_else(crate::parallel::cores);
    let eval = worlds(args, args.eval_seed_base, args.eval_runs)?;
    let mut data: Vec<Labelled> = Vec::new();
    let mut act: Option<GoalWeights> = None;
    let mut results = Vec::new();
    let mut csv = String::from("round,decisions,agreement_greedy,agreement_fit,cost_ms,weights");
    for k in &args.worlds {
        let _ = write!(csv, ",{k}_rl_over_greedy");
    }
    csv.push_str(",complete\n");
    for round in 0..args.rounds {
        let seeds = worlds(args, args.seed_base + round as u64 * args.runs, args.runs)?;
        let eps = crate::parallel::map_in_order(&seeds, threads, |w| goal::episode(w, act));
        let eps = eps.into_iter().collect::<Result<Vec<_>>>()?;
        let (n, ms) = eps.iter().fold((0u64, 0.0), |(n, t), e| {
            (n + e.cost_evaluations.0, t + e.cost_evaluations.1 * e.cost_evaluations.0 as f64)
        });
        let start = data.len();
        data.extend(eps.into_iter().flat_map(|e| e.labels));
        let w =
            goal::fit(&data, GoalWeights::GREEDY, args.tau_m, args.iterations, args.lr, args.l2);
        let fresh = &data[start..];
        let agreement =
            (goal::agreement(fresh, &GoalWeights::GREEDY).0, goal::agreement(fresh, &w).0);
        let mut model = base.clone();
        model.meta.goal = Some(w);
        model.meta.note = format!("{} + robot-agent train-goal round {round}", base.meta.note);
        let path = args.out.join(format!("round_{round}.fpm"));
        model.save(&path)?;
        let runs = crate::parallel::map_in_order(&eval, threads, |wsrc| {
            let rl = distance(wsrc, LabPlanner::Explorer(PlannerKind::Rl), &path)?;
            let g = distance(wsrc, LabPlanner::Explorer(PlannerKind::Greedy), &path)?;
            Ok::<_, Error>((wsrc.to_string(), rl, g))
        });
        let runs = runs.into_iter().collect::<Result<Vec<_>>>()?;
        let ratios: Vec<(String, f64)> = args
            .worlds
            .iter()
            .map(|k| {
                let (a, b) = runs
                    .iter()
                    .filter(|r| &r.0 == k)
                    .fold((0.0, 0.0), |(a, b), r| (a + r.1.0, b + r.2.0));
                (k.clone(), a / b.max(1e-9))
            })
            .collect();
        let complete = runs.iter().all(|r| r.1.1 && r.2.1);
        let r = RoundResult {
            round,
            decisions: data.len(),
            agreement,
            cost_ms: if n == 0 { 0.0 } else { ms / n as f64 },
            weights: w,
            ratios,
            complete,
        };
        let ws: Vec<String> = w.0.iter().map(|x| format!("{x:.4}")).collect();
        let _ = write!(
            csv,
            "{},{},{:.4},{:.4},{:.2},{}",
            round,
            r.decisions,
            agreement.0,
            agreement.1,
            r.cost_ms,
            ws.join(" ")
        );
        for (_, x) in &r.ratios {
            let _ = write!(csv, ",{x:.4}");
        }
        let _ = writeln!(csv, ",{}", r.complete);
        std::fs::write(args.out.join("rounds.csv"), &csv)
            .map_err(|e| Error::write(args.out.join("rounds.csv"), e))?;
        tracing::info!(round, decisions = r.decisions, ratios = ?r.ratios, "goal round done");
        act = Some(w);
        results.push(r);
    }
    let mean =
        |r: &RoundResult| r.ratios.iter().map(|x| x.1).sum::<f64>() / r.ratios.len().max(1) as f64;
    if let Some(best) = results.iter().min_by(|a, b| mean(a).total_cmp(&mean(b))) {
        let from = args.out.join(format!("round_{}.fpm", best.round));
        let to = args.out.join("policy.fpm");
        std::fs::copy(&from, &to).map_err(|e| Error::write(&to, e))?;
        let text =
            format!("round {} rl/greedy mean {:.4} {:?}\n", best.round, mean(best), best.ratios);
        std::fs::write(args.out.join("best.txt"), text)
            .map_err(|e| Error::write(args.out.join("best.txt"), e))?;
    }
    Ok(results)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_sim::generate::WorldSize;

    #[test]
    fn nonsense_arguments_are_refused_before_any_work() {
        use clap::Parser;
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let parse = |extra: &[&str]| {
            let mut a = vec!["robot-agent", "train-goal", "--out", out.to_str().unwrap()];
            a.extend_from_slice(extra);
            match crate::cli::Cli::parse_from(a).command {
                crate::cli::Command::TrainGoal(t) => t,
                _ => unreachable!(),
            }
        };
        for (extra, flag) in [
            (&["--rounds", "0"][..], "--rounds"),
            (&["--tau-m", "0"][..], "--tau-m"),
            (&["--lr=-1"][..], "--lr"),
            (&["--l2=-0.5"][..], "--l2"),
            (&["--runs", "0"][..], "--runs"),
            (&["--worlds", "moon"][..], "moon"),
        ] {
            let e = run(&parse(extra)).unwrap_err().to_string();
            assert!(e.contains(flag), "{extra:?}: {e}");
            assert!(!out.exists(), "{extra:?} wrote its output folder");
        }
    }

    /// The goal choice a model carries steers `rl`: greedy's weights drive `rl`'s route
    /// without them (the candidates hold greedy's goal), other weights another route.
    #[test]
    fn a_model_s_goal_weights_steer_rl() {
        let dir = tempfile::tempdir().unwrap();
        let dev = cpu();
        let base = PolicyModel::shipped(&dev).unwrap();
        let save = |w: Option<GoalWeights>, name: &str| {
            let mut m = base.clone();
            m.meta.goal = w;
            let p = dir.path().join(name);
            m.save(&p).unwrap();
            p
        };
        let plain = save(None, "plain.fpm");
        let greedy = save(Some(GoalWeights::GREEDY), "greedy.fpm");
        let nearest =
            save(Some(GoalWeights([0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])), "near.fpm");
        let rl = LabPlanner::Explorer(PlannerKind::Rl);
        let world = WorldSource::parse("indoor", WorldSize::Small, 2).unwrap();
        let (a, a_done) = distance(&world, rl, &plain).unwrap();
        let (b, b_done) = distance(&world, rl, &greedy).unwrap();
        let (c, _) = distance(&world, rl, &nearest).unwrap();
        assert!(a_done && b_done);
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        assert!((a - c).abs() > 1e-6, "nearest-first weights drove the same {a} m");
        // A model file with a non-finite weight (JSON writes it as null) is refused on load.
        let mut bad = base.clone();
        bad.meta.goal = Some(GoalWeights([f32::NAN; 9]));
        let p = dir.path().join("bad.fpm");
        bad.save(&p).unwrap();
        let e = PolicyModel::load(&p, &dev).unwrap_err();
        let mut chain = e.to_string();
        let mut src = std::error::Error::source(&e);
        while let Some(s) = src {
            chain += &format!(": {s}");
            src = s.source();
        }
        assert!(chain.contains("bad.fpm") && chain.contains("f32"), "{chain}");
    }
}
