//! The policy's training: rollouts with the critics' ground truth, SAC steps, the
//! temperature, a short training run with its held-out evaluation, the training command, and
//! the shipped weights' provenance.

use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::policy::observation::MAX_NODES;
use fare_agent::policy::{NetConfig, Policy, PolicyModel, cpu};
use fare_lab::train::config::{RewardConfig, RewardKind, SacConfig};
use fare_lab::train::privileged::PRIVILEGED_FEATURES;
use fare_lab::train::rollout::{Acting, Rollout, rollout};
use fare_lab::train::sac::Learner;
use fare_lab::train::{TrainConfig, TrainOptions, train};
use fare_sim::generate::{WorldKind, WorldSize, generate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn small_net() -> NetConfig {
    NetConfig { embed_dim: 16, heads: 2, layers: 2 }
}

fn untrained(seed: u64) -> PolicyModel {
    let dev = cpu();
    dev.seed(seed);
    PolicyModel::untrained(small_net(), 12.0, "test", &dev)
}

fn reward() -> RewardConfig {
    RewardConfig {
        kind: RewardKind::Frontier,
        distance_scale: 10.0,
        frontier_scale: 50.0,
        dev_weight: 0.5,
        completion_bonus: 20.0,
    }
}

fn sac() -> SacConfig {
    let cfg = TrainConfig::parse(fare_lab::train::EMBEDDED_CONFIG, "embedded").unwrap();
    SacConfig { batch: 32, min_buffer: 32, ..cfg.sac }
}

/// A teacher-driven episode on the small `world_seed` world of `kind` (untrained policy from
/// `model_seed`, rollout rng from `rng_seed`).
fn teacher_rollout(kind: WorldKind, world_seed: u64, model_seed: u64, rng_seed: u64) -> Rollout {
    let world = generate(kind, WorldSize::Small, world_seed).unwrap();
    let cfg = AgentConfig::embedded(ConfigBase::from(kind)).unwrap();
    let policy = Policy::from_model(untrained(model_seed), cpu());
    let rng = ChaCha8Rng::seed_from_u64(rng_seed);
    rollout(world, &cfg, policy, false, Acting::Teacher, rng, &reward(), true).unwrap()
}

/// The cost-to-go reward is potential-based: an episode's rewards sum to minus its distance
/// plus what L* fell by, all over the distance scale (no deviation weight, no bonus here).
#[test]
fn the_cost_to_go_reward_sums_to_the_distance_net_of_the_oracle_s_remaining_route() {
    let world = generate(WorldKind::Indoor, WorldSize::Small, 4).unwrap();
    let cfg = AgentConfig::embedded(ConfigBase::from(WorldKind::Indoor)).unwrap();
    let policy = Policy::from_model(untrained(3), cpu());
    let rng = ChaCha8Rng::seed_from_u64(5);
    let reward = RewardConfig {
        kind: RewardKind::CostToGo,
        dev_weight: 0.0,
        completion_bonus: 0.0,
        ..reward()
    };
    let r = rollout(world, &cfg, policy, false, Acting::Teacher, rng, &reward, false).unwrap();
    let (start, end) = r.cost_to_go_m.expect("L* at the start and the end");
    assert!(start > 0.0 && end < start, "L* {start} -> {end}");
    let expected = -(r.distance_m + end - start) / reward.distance_scale;
    assert!((r.ret - expected).abs() < 1e-6, "return {} against {expected}", r.ret);
    // Moves that take more off L* than they drive are rewarded, others penalised.
    assert!(r.transitions.iter().any(|t| t.reward > 0.0));
    assert!(r.transitions.iter().any(|t| t.reward < 0.0));
    let plain = teacher_rollout(WorldKind::Indoor, 4, 3, 5);
    assert!(plain.cost_to_go_m.is_none());
}

#[test]
fn a_short_training_run_lowers_the_critic_loss() {
    let r = teacher_rollout(WorldKind::Forest, 5, 6, 2);
    assert!(r.transitions.len() >= 32);
    let dev = cpu().autodiff();
    dev.seed(9);
    let sac = sac();
    let mut learner = Learner::new(small_net(), &sac, dev);
    let batch: Vec<_> = r.transitions.iter().take(64).collect();
    let first = learner.sac_step(&batch, &sac, 0.0).q_loss;
    let mut last = first;
    // 80 steps on this batch lower the loss by 17 % (7.38 -> 6.13).
    for _ in 0..80 {
        last = learner.sac_step(&batch, &sac, 0.0).q_loss;
    }
    assert!(first.is_finite() && last.is_finite());
    assert!(last < 0.9 * first, "critic loss {first} -> {last}");
}

#[test]
fn the_critics_see_unseen_ground_truth_that_shrinks_as_the_map_is_explored() {
    let r = teacher_rollout(WorldKind::Indoor, 4, 1, 3);
    let (first, last) = (r.transitions.first().unwrap(), r.transitions.last().unwrap());
    for t in [first, last] {
        assert_eq!(t.privileged.len(), MAX_NODES * PRIVILEGED_FEATURES);
        // Padding rows stay zero.
        let pad = &t.privileged[t.obs.node_count * PRIVILEGED_FEATURES..];
        assert!(pad.iter().all(|&x| x == 0.0));
    }
    // The whole map's unseen share (the same on every node row) falls from the start to the
    // end of a completed episode, and something is still hidden near the start.
    let share = |t: &fare_lab::train::replay::Transition| t.privileged[1];
    assert!(share(first) > 0.3 && share(last) < 0.1, "{} -> {}", share(first), share(last));
    let near_start: f32 =
        (0..first.obs.node_count).map(|i| first.privileged[i * PRIVILEGED_FEATURES]).sum();
    assert!(near_start > 0.0);
    // The actor's input is the belief alone: a rollout without the truth sees the same.
    let world = generate(WorldKind::Indoor, WorldSize::Small, 4).unwrap();
    let cfg = AgentConfig::embedded(ConfigBase::from(WorldKind::Indoor)).unwrap();
    let policy = Policy::from_model(untrained(1), cpu());
    let rng = ChaCha8Rng::seed_from_u64(3);
    let plain =
        rollout(world, &cfg, policy, false, Acting::Teacher, rng, &reward(), false).unwrap();
    assert_eq!(plain.transitions.len(), r.transitions.len());
    assert_eq!(plain.transitions[5].obs, r.transitions[5].obs);
    assert!(plain.transitions[5].privileged.is_empty());
}

#[test]
fn the_temperature_rises_when_the_policy_is_surer_than_its_entropy_target() {
    let r = teacher_rollout(WorldKind::Forest, 5, 6, 2);
    let batch: Vec<_> = r.transitions.iter().take(64).collect();
    let dev = cpu().autodiff();
    dev.seed(9);
    let sac = SacConfig { entropy_fraction: 0.3, lr_alpha: 0.01, ..sac() };
    let mut learner = Learner::new(small_net(), &sac, dev);
    // Imitation alone collapses the policy onto the teacher...
    let mut h = f64::INFINITY;
    for _ in 0..60 {
        h = learner.imitation_step(&batch, 0.01, &sac).entropy;
    }
    assert!(h < 0.1, "entropy after imitation {h}");
    // ...and SAC's temperature then climbs until the entropy is back at its target.
    let before = learner.state.log_alpha;
    for _ in 0..10 {
        learner.sac_step(&batch, &sac, 0.0);
    }
    assert!(learner.state.log_alpha > before + 0.05, "{before} -> {}", learner.state.log_alpha);
}

/// The embedded training config shrunk for a test: small networks on 24 × 20 m worlds,
/// `imitation` warm-up and 2 SAC episodes of `updates` gradient steps each, no evaluation.
fn tiny_training(imitation: u64, updates: u64) -> TrainConfig {
    let mut cfg = TrainConfig::parse(fare_lab::train::EMBEDDED_CONFIG, "embedded").unwrap();
    cfg.net = small_net();
    cfg.worlds.sizes = vec!["24x20".into()];
    cfg.imitation.episodes = imitation;
    cfg.imitation.updates_per_episode = updates;
    cfg.sac.episodes = 2;
    cfg.sac.min_buffer = 10;
    cfg.sac.batch = 8;
    cfg.sac.max_updates_per_episode = updates;
    cfg.eval.every = 0;
    cfg
}

#[test]
fn training_evaluates_on_held_out_worlds_in_parallel_and_keeps_the_best() {
    let mut cfg = tiny_training(2, 2);
    cfg.sac.workers = 2;
    cfg.eval.every = 2;
    cfg.eval.kinds = vec!["warehouse".into()];
    cfg.eval.size = "24x20".into();
    cfg.eval.seeds = vec![901];
    let dir = tempfile::tempdir().unwrap();
    let opts = TrainOptions {
        out: dir.path().to_path_buf(),
        maps: None,
        max_episodes: None,
        quiet: true,
        config_name: "test".into(),
    };
    let logs = train(&cfg, &opts).unwrap();
    assert_eq!(logs.iter().map(|l| l.episode).collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    let csv = std::fs::read_to_string(dir.path().join("train.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |row: &str, name: &str| -> String {
        let i = header.iter().position(|h| *h == name).unwrap();
        row.split(',').nth(i).unwrap().to_string()
    };
    let evals: Vec<&str> = csv.lines().filter(|l| col(l, "phase") == "eval").collect();
    assert_eq!(evals.len(), 2, "{csv}");
    for e in &evals {
        let greedy: f64 = col(e, "eval_greedy_m").parse().unwrap();
        let rl: f64 = col(e, "eval_rl_m").parse().unwrap();
        assert!(greedy > 1.0 && rl > 1.0, "{e}");
    }
    assert!(dir.path().join("learning_curve.png").exists());
    // The first evaluation comes at the end of the warm-up (episode 2 here) and is kept when
    // its episodes completed; a later one replaces it only when it travelled no more than
    // the teachers in either mode and scored better.
    assert_eq!(col(evals[0], "episode"), "2", "{csv}");
    let complete = |e: &&str| col(e, "done_reason") == "complete";
    // The rule (`eval_eligible`, per world kind) on this one-world set: complete, and no
    // longer than either teacher.
    let eligible = |e: &&str| col(e, "eval_eligible") == "true";
    for e in &evals {
        let m = |name| col(e, name).parse::<f64>().unwrap();
        let no_longer = m("eval_rl_m") <= m("eval_greedy_m") + 1e-3
            && m("eval_fare_m") <= m("eval_guided_m") + 1e-3;
        assert_eq!(eligible(e), complete(e) && no_longer, "{e}");
    }
    let kept = dir.path().join("best.fpm").exists();
    assert!(dir.path().join("warmup.fpm").exists(), "the warm-up's policy is always kept");
    assert_eq!(kept, complete(&evals[0]) || eligible(&evals[1]), "{csv}");
    if kept {
        let best = Policy::from_file(&dir.path().join("best.fpm")).unwrap();
        let note = std::fs::read_to_string(dir.path().join("best.txt")).unwrap();
        let episode: u64 = note.lines().nth(1).unwrap().parse().unwrap();
        assert!(best.meta().episodes <= episode, "{note}");
        let score = |e: &str| col(e, "eval_score").parse::<f64>().unwrap();
        let second_wins =
            eligible(&evals[1]) && (!complete(&evals[0]) || score(evals[1]) < score(evals[0]));
        assert_eq!(episode, if second_wins { 4 } else { 2 }, "{csv}");
    }
    // An evaluation seed among the training seeds is refused.
    let base = fare_lab::train::EMBEDDED_CONFIG;
    let e = TrainConfig::parse(
        &base.replace("seeds = [901, 902, 903, 904, 905, 906]", "seeds = [901, 1003]"),
        "t.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("eval.seeds") && e.contains("1003"), "{e}");
}

#[test]
fn train_command_writes_its_outputs_and_resumes() {
    let mut cfg = tiny_training(1, 3);
    cfg.sac.checkpoint_every = 1;
    let dir = tempfile::tempdir().unwrap();
    let opts = |max| TrainOptions {
        out: dir.path().to_path_buf(),
        maps: None,
        max_episodes: max,
        quiet: true,
        config_name: "test".into(),
    };
    let logs = train(&cfg, &opts(Some(2))).unwrap();
    assert_eq!(logs.len(), 2);
    assert_eq!(logs[0].phase, "imitation");
    let logs = train(&cfg, &opts(None)).unwrap();
    assert_eq!(logs.iter().map(|l| l.episode).collect::<Vec<_>>(), vec![2]);
    let csv = std::fs::read_to_string(dir.path().join("train.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(dir.path().join("learning_curve.png").exists());
    let p = Policy::from_file(&dir.path().join("policy.fpm")).unwrap();
    assert_eq!(p.meta().episodes, 3);
    assert!(Path::new(&dir.path().join("checkpoint/state.json")).exists());
}

#[test]
fn bad_training_configs_are_rejected_with_the_key() {
    let base = fare_lab::train::EMBEDDED_CONFIG;
    let e = TrainConfig::parse(&base.replace("gamma = 0.97", "gamma = 1.5"), "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.toml") && e.contains("gamma"), "{e}");
    let e = TrainConfig::parse(&base.replace("heads = 4", "heads = 5"), "t.toml").unwrap_err();
    assert!(e.to_string().contains("heads"), "{e}");
    let e = TrainConfig::parse(&base.replace("\"forest\"", "\"moon\""), "t.toml").unwrap_err();
    assert!(e.to_string().contains("moon"), "{e}");
    let e =
        TrainConfig::parse(&base.replace("kind = \"frontier\"", "kind = \"curiosity\""), "t.toml")
            .unwrap_err();
    assert!(e.to_string().contains("curiosity"), "{e}");
    assert!(TrainConfig::parse("seed = 1", "t.toml").is_err());
}

#[test]
fn the_shipped_policy_comes_from_the_shipped_training_config() {
    // models/policy.fpm is `best.fpm` of `robot-agent train --config configs/train.toml`:
    // the network and window it was trained with are the committed config's.
    let cfg = TrainConfig::parse(fare_lab::train::EMBEDDED_CONFIG, "embedded").unwrap();
    let meta = Policy::shipped().unwrap().meta().clone();
    assert_eq!(meta.note, "robot-agent train --config configs/train.toml");
    assert_eq!((meta.net, meta.window_m), (cfg.net, cfg.window_m));
    let total = cfg.imitation.episodes + cfg.sac.episodes;
    assert!(meta.episodes >= cfg.imitation.episodes && meta.episodes <= total, "{meta:?}");
}
