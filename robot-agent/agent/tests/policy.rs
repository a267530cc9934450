//! The attention policy at inference: masking, model files, r_dev, and the learned planners
//! finishing episodes with the shipped weights.

use crate::util::episode;
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::{DoneReason, Episode};
use fare_agent::error::error_line;
use fare_agent::guidance::guideposts::{Follow, guideposts};
use fare_agent::planner::PlannerKind;
use fare_agent::policy::deviation::{deviation, deviation_reward};
use fare_agent::policy::observation::MAX_SLOTS;
use fare_agent::policy::{NetConfig, Observation, Policy, PolicyModel, argmax, cpu, observe};
use fare_agent::world_model::Steer;
use fare_sim::Point2;
use fare_sim::generate::{WorldKind, WorldSize, generate};

fn untrained(seed: u64) -> PolicyModel {
    let dev = cpu();
    dev.seed(seed);
    PolicyModel::untrained(NetConfig { embed_dim: 16, heads: 2, layers: 2 }, 12.0, "test", &dev)
}

/// What the policy sees at each of the first 40 decisions of a greedy episode.
fn observations() -> Vec<Observation> {
    let cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
    let world = generate(WorldKind::Indoor, WorldSize::Small, 3).unwrap();
    let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
    let mut obs = Vec::new();
    for _ in 0..40 {
        if ep.step().unwrap().is_some() {
            break;
        }
        let view = ep.agent.model.view(Steer::LOCAL);
        let gp = guideposts(&view, Follow::Local);
        obs.extend(observe(&view, &gp.path, 12.0));
    }
    obs
}

#[test]
fn masked_neighbours_never_get_probability() {
    let policy = Policy::from_model(untrained(2), cpu());
    let mut obs = observations();
    assert!(obs.len() >= 10);
    for o in &mut obs {
        // Padding slots are masked; additionally mask every other real slot.
        let real = o.slot_count();
        assert!((1..=MAX_SLOTS).contains(&real));
        let p = policy.probabilities(o);
        assert_eq!(p.len(), real);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-4, "{p:?}");
        if real >= 2 {
            for k in (0..real).step_by(2) {
                o.slot_mask[k] = true;
            }
            // `probabilities` reports the real slots; masked ones must be exactly 0.
            let p = policy.probabilities(o);
            for (k, &pk) in p.iter().enumerate().step_by(2) {
                assert_eq!(pk, 0.0, "masked slot {k} got {pk}");
            }
            assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-4);
        }
    }
}

#[test]
fn model_file_round_trip_gives_the_same_actions() {
    let model = untrained(3);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.fpm");
    model.save(&path).unwrap();
    let a = Policy::from_model(model, cpu());
    let b = Policy::from_file(&path).unwrap();
    for o in observations() {
        let (pa, pb) = (a.probabilities(&o), b.probabilities(&o));
        assert_eq!(argmax(&pa), argmax(&pb));
        for (x, y) in pa.iter().zip(&pb) {
            assert!((x - y).abs() < 1e-6);
        }
    }
}

#[test]
fn missing_or_corrupt_model_files_are_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.fpm");
    let e = Policy::from_file(&missing).unwrap_err();
    let e = error_line(&e);
    assert!(e.contains("nope.fpm"), "{e}");

    let garbage = dir.path().join("garbage.fpm");
    std::fs::write(&garbage, b"hello, not a model").unwrap();
    let e = Policy::from_file(&garbage).unwrap_err();
    let e = error_line(&e);
    assert!(e.contains("garbage.fpm") && e.contains("magic"), "{e}");

    // A real model with its weights cut short.
    let bytes = untrained(4).to_bytes().unwrap();
    let cut = dir.path().join("cut.fpm");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = Policy::from_file(&cut).unwrap_err();
    let e = error_line(&e);
    assert!(e.contains("cut.fpm") && e.contains("weights"), "{e}");

    // Weights of another network size.
    let mut other = untrained(5);
    other.meta.net = NetConfig { embed_dim: 32, heads: 2, layers: 2 };
    let wrong = dir.path().join("wrong.fpm");
    std::fs::write(&wrong, other.to_bytes().unwrap()).unwrap();
    let e = Policy::from_file(&wrong).unwrap_err();
    let e = error_line(&e);
    assert!(e.contains("wrong.fpm"), "{e}");

    // The CLI path: a learned planner with a bad model file fails to build, naming it.
    let e = PlannerKind::Fare.build_with(&Default::default(), Some(&garbage)).unwrap_err();
    let e = error_line(&e);
    assert!(e.contains("garbage.fpm"), "{e}");
}

#[test]
fn deviation_reward_is_zero_on_the_guidepost_and_minus_one_at_d_one() {
    assert_eq!(deviation_reward(0.0), 0.0);
    assert!((deviation_reward(1.0) + 1.0).abs() < 1e-12);
    assert!(deviation_reward(0.5) < 0.0 && deviation_reward(0.5) > -1.0);
    // d = 1 is 4 Δnode √2 away: two opposite corners of the 5 × 5 neighbourhood.
    let r = 1.2;
    let a = Point2::new(-2.0 * r, -2.0 * r);
    let b = Point2::new(2.0 * r, 2.0 * r);
    assert!((deviation(a, b, r) - 1.0).abs() < 1e-12);
    assert_eq!(deviation(a, a, r), 0.0);
}

#[test]
fn the_shipped_policy_finishes_episodes_in_both_modes() {
    for (kind, planner) in [
        (WorldKind::Indoor, PlannerKind::Rl),
        (WorldKind::Warehouse, PlannerKind::Fare),
        (WorldKind::Forest, PlannerKind::Rl),
    ] {
        let mut ep = episode(kind, WorldSize::Small, 11, planner);
        let done = ep.run_planned(true, |_| {}).unwrap();
        assert_eq!(done, DoneReason::Complete, "{kind:?} {planner}");
        if planner == PlannerKind::Fare {
            assert!(ep.agent.guidance.counters.guided_steps > 0);
        }
    }
}
