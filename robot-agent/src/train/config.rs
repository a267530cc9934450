//! The training configuration (`configs/train.toml`): every key is required, so a run is
//! fully described by its file.

use crate::error::{Error, Result};
use fare_agent::Error as AgentError;
use fare_agent::policy::NetConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The training config shipped with the binary (`configs/train.toml`).
pub const EMBEDDED_CONFIG: &str = include_str!("../../../configs/train.toml");

/// Everything a training run needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of network initialisation, world choice and action sampling.
    pub seed: u64,
    /// Which worlds episodes run on.
    pub worlds: WorldsConfig,
    /// Network sizes.
    pub net: NetConfig,
    /// Window half-size that normalises positions in the observation, metres.
    pub window_m: f64,
    /// Imitation warm-up before SAC.
    pub imitation: ImitationConfig,
    /// Discrete soft actor-critic.
    pub sac: SacConfig,
    /// Reward terms.
    pub reward: RewardConfig,
    /// Evaluation on held-out worlds while training runs.
    pub eval: EvalConfig,
}

/// Held-out evaluation every `every` episodes: the policy acting greedily (argmax) in both
/// modes (`rl`: local guidance, `fare`: the inline reasoner's path) on generated worlds of
/// `kinds` × `seeds` at `size` — never training seeds — and on the last `maps` files of
/// `--maps`, which training then leaves out. The greedy and guided planners run once on the
/// same worlds as the baselines; the checkpoint with the best score is kept as `best.fpm`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalConfig {
    /// Evaluate every this many episodes (0 = never).
    pub every: u64,
    /// World kinds.
    pub kinds: Vec<String>,
    /// World size (`small`, `medium`, `large` or `WxH`).
    pub size: String,
    /// World seeds (outside the training seeds).
    pub seeds: Vec<u64>,
    /// Map files held out of training for evaluation (the last ones of `--maps`).
    pub maps: usize,
}

/// Worlds of the training episodes, cycled in order: episode `e` uses kind `e mod kinds`,
/// size `(e / kinds) mod sizes`, seed `seed_base + e` (or map `e mod maps` when a maps folder
/// is given, every `map_every`-th episode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldsConfig {
    /// `indoor`, `forest`, `warehouse`.
    pub kinds: Vec<String>,
    /// `small`, `medium`, `large` or `WxH`.
    pub sizes: Vec<String>,
    /// First world seed; keep it far from the evaluation seeds (bench uses 1–10).
    pub seed_base: u64,
    /// Share of episodes whose guideposts come from the inline reasoner (`fare` mode); the
    /// rest use local frontier guidance only (`rl` mode).
    pub reasoner_share: f64,
    /// With `--maps`, every this-many-th episode runs on a map file instead (0 = never).
    pub map_every: u64,
}

/// Imitation warm-up: the guidepost waypoint w_t* acts, the policy learns to predict it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImitationConfig {
    /// Warm-up episodes (0 = none).
    pub episodes: u64,
    /// Gradient steps after each warm-up episode.
    pub updates_per_episode: u64,
    /// Learning rate.
    pub lr: f64,
    /// Weight of the imitation cross-entropy in the SAC policy loss at the first SAC episode;
    /// it falls linearly to 0 over `aux_episodes` (0 = no auxiliary loss).
    pub aux_weight: f64,
    /// SAC episodes over which the auxiliary weight decays.
    pub aux_episodes: u64,
}

/// Discrete SAC with twin critics, hard target copies and automatic entropy tuning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SacConfig {
    /// SAC episodes after the warm-up.
    pub episodes: u64,
    /// Discount factor.
    pub gamma: f64,
    /// Policy learning rate (Adam).
    pub lr_policy: f64,
    /// Critic learning rate (Adam).
    pub lr_q: f64,
    /// Entropy temperature learning rate (on log α).
    pub lr_alpha: f64,
    /// Initial log α.
    pub init_log_alpha: f64,
    /// Target entropy as a fraction of ln(slots) (0.05 in the reference).
    pub entropy_fraction: f64,
    /// Transitions per gradient step.
    pub batch: usize,
    /// Replay buffer capacity (FIFO).
    pub buffer: usize,
    /// Transitions needed before gradient steps start.
    pub min_buffer: usize,
    /// Gradient steps after each episode, per decision of the episode.
    pub updates_per_decision: f64,
    /// At most this many gradient steps after one episode.
    pub max_updates_per_episode: u64,
    /// Target critics are copied every this many gradient steps.
    pub target_every: u64,
    /// Gradient norm clip of the policy.
    pub clip_policy: f32,
    /// Gradient norm clip of the critics.
    pub clip_q: f32,
    /// Checkpoint every this many episodes.
    pub checkpoint_every: u64,
    /// Rollout threads beside the learner (0 = one per core).
    pub workers: usize,
    /// Whether the critics read the ground truth ([`crate::train::privileged`]).
    pub privileged_critic: bool,
}

/// Reward of one decision, by [`RewardKind`]: `frontier`, −distance/`distance_scale` +
/// observed frontier points/`frontier_scale`; `cost-to-go`, −(distance + L*(after) −
/// L*(before))/`distance_scale`; either + `dev_weight`·r_dev, plus `completion_bonus` when the
/// map is done.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardConfig {
    /// What rewards progress.
    pub kind: RewardKind,
    /// Metres per unit of distance penalty.
    pub distance_scale: f64,
    /// Frontier points per unit of reward.
    pub frontier_scale: f64,
    /// Weight of the instruction-following reward r_dev.
    pub dev_weight: f64,
    /// Bonus when the episode completes.
    pub completion_bonus: f64,
}

/// What a decision's reward counts as progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardKind {
    /// The frontier points the decision's move saw (a look about 1/(1−γ) decisions ahead).
    Frontier,
    /// The oracle's cost-to-go L* ([`crate::oracle::cost_to_go`], on the ground truth): the
    /// potential-based reward −(d_t + L*(s_{t+1}) − L*(s_t)), whose sum over an episode is
    /// minus its distance up to the start's L* (`frontier_scale` is not used).
    CostToGo,
}

impl TrainConfig {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = fare_protocol::input::read_text(path, fare_agent::config::MAX_CONFIG_BYTES)?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks config text; `name` labels errors.
    pub fn parse(text: &str, name: &str) -> Result<Self> {
        let err = |key: &str, problem: String| -> Error {
            AgentError::ConfigValue { source_name: name.into(), key: key.into(), problem }.into()
        };
        let cfg: TrainConfig =
            fare_protocol::config_file::from_toml(text).map_err(|e| AgentError::config(name, e))?;
        cfg.net.validate().map_err(|m| err("net", m))?;
        let positive = [
            ("window_m", cfg.window_m),
            ("sac.lr_policy", cfg.sac.lr_policy),
            ("sac.lr_q", cfg.sac.lr_q),
            ("imitation.lr", cfg.imitation.lr),
            ("reward.distance_scale", cfg.reward.distance_scale),
            ("reward.frontier_scale", cfg.reward.frontier_scale),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(k, format!("must be a positive number, got {v}")));
            }
        }
        if !(0.0..=1.0).contains(&cfg.sac.gamma) {
            return Err(err("sac.gamma", format!("must be in [0, 1], got {}", cfg.sac.gamma)));
        }
        if !(0.0..=1.0).contains(&cfg.worlds.reasoner_share) {
            let v = cfg.worlds.reasoner_share;
            return Err(err("worlds.reasoner_share", format!("must be in [0, 1], got {v}")));
        }
        if cfg.sac.batch == 0
            || cfg.sac.buffer < cfg.sac.batch
            || cfg.sac.min_buffer > cfg.sac.buffer
        {
            return Err(err(
                "sac.batch",
                "must be positive and at most sac.buffer, and sac.min_buffer at most sac.buffer"
                    .into(),
            ));
        }
        for (k, v) in [
            ("sac.target_every", cfg.sac.target_every),
            ("sac.checkpoint_every", cfg.sac.checkpoint_every),
        ] {
            if v == 0 {
                return Err(err(k, "must be positive".into()));
            }
        }
        for (k, empty) in [
            ("worlds.kinds", cfg.worlds.kinds.is_empty()),
            ("worlds.sizes", cfg.worlds.sizes.is_empty()),
        ] {
            if empty {
                return Err(err(k, "must not be empty".into()));
            }
        }
        let e = &cfg.eval;
        if e.every > 0 {
            if e.kinds.is_empty() && e.maps == 0 {
                return Err(err(
                    "eval.kinds",
                    "needs a kind (or eval.maps) when eval.every > 0".into(),
                ));
            }
            if !e.kinds.is_empty() && e.seeds.is_empty() {
                return Err(err("eval.seeds", "must not be empty when eval.kinds is not".into()));
            }
            e.size
                .parse::<fare_sim::generate::WorldSize>()
                .map_err(|x| err("eval.size", x.to_string()))?;
            let train = cfg.worlds.seed_base
                ..cfg.worlds.seed_base + cfg.imitation.episodes + cfg.sac.episodes;
            if let Some(s) = e.seeds.iter().find(|s| train.contains(s)) {
                return Err(err(
                    "eval.seeds",
                    format!("seed {s} is a training seed ({}..{})", train.start, train.end),
                ));
            }
        }
        if !(cfg.imitation.aux_weight.is_finite() && cfg.imitation.aux_weight >= 0.0) {
            let v = cfg.imitation.aux_weight;
            return Err(err("imitation.aux_weight", format!("must be at least 0, got {v}")));
        }
        if !(cfg.sac.entropy_fraction.is_finite() && (0.0..1.0).contains(&cfg.sac.entropy_fraction))
        {
            let v = cfg.sac.entropy_fraction;
            return Err(err("sac.entropy_fraction", format!("must be in [0, 1), got {v}")));
        }
        for k in cfg.worlds.kinds.iter().chain(&cfg.eval.kinds) {
            k.parse::<fare_sim::generate::WorldKind>()
                .map_err(|e| err("worlds.kinds", e.to_string()))?;
        }
        for s in &cfg.worlds.sizes {
            s.parse::<fare_sim::generate::WorldSize>()
                .map_err(|e| err("worlds.sizes", e.to_string()))?;
        }
        Ok(cfg)
    }
}
