//! `robot-agent train`: the attention policy learnt with discrete SAC in the bundled
//! simulator, after an imitation warm-up on the guidepost waypoints.
//!
//! Episodes cycle through the configured world kinds and sizes on seeds from
//! `worlds.seed_base` (and DungeonMaps from a folder, when given), half of them (by
//! `worlds.reasoner_share`) with guideposts from the inline reasoner and the rest with local
//! frontier guidance only, so the policy works in both modes. The planner that acts is the
//! same [`RlPlanner`](crate::planner::rl::RlPlanner) that `explore` and `bench` run, with
//! sampling on.
//!
//! Output folder: `train.csv` (one row per episode), `learning_curve.png`, `checkpoint/`
//! (networks, optimisers, counters; a run given the same folder resumes from it) and
//! `policy.fpm` (the policy as a model file, refreshed at every checkpoint).

pub mod config;
pub mod curve;
pub mod replay;
pub mod rollout;
pub mod sac;

pub use config::{EMBEDDED_CONFIG, TrainConfig};

use crate::error::{Error, Result};
use crate::policy::{ModelMeta, Policy};
use crate::scenario::{Scenario, ScenarioSpec, WorldSource, map_files};
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use replay::Replay;
use rollout::{Acting, rollout};
use sac::{Learner, StepStats};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One row of `train.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeLog {
    /// Episode index (0-based, over the whole run including resumed parts).
    pub episode: u64,
    /// `imitation` or `sac`.
    pub phase: &'static str,
    /// World kind or map file.
    pub world: String,
    /// World size.
    pub size: String,
    /// World seed.
    pub seed: u64,
    /// `fare` (reasoner guideposts) or `rl` (local guidance).
    pub mode: &'static str,
    /// Sum of rewards.
    pub ret: f64,
    /// Distance travelled, metres.
    pub distance_m: f64,
    /// Decisions.
    pub decisions: usize,
    /// Why the episode ended.
    pub done: &'static str,
    /// Mean d_t.
    pub mean_deviation: f64,
    /// Mean losses over the episode's gradient steps.
    pub stats: StepStats,
    /// Entropy temperature after the episode.
    pub alpha: f64,
    /// Seconds since the start of this invocation.
    pub wall_s: f64,
}

const CSV_HEADER: &str = "episode,phase,world,size,seed,mode,return,distance_m,decisions,done_reason,mean_deviation,q_loss,policy_loss,imitation_loss,entropy,alpha,wall_s\n";

impl EpisodeLog {
    fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{},{:.4},{:.3},{},{},{:.5},{:.6},{:.6},{:.6},{:.5},{:.6},{:.1}\n",
            self.episode,
            self.phase,
            self.world,
            self.size,
            self.seed,
            self.mode,
            self.ret,
            self.distance_m,
            self.decisions,
            self.done,
            self.mean_deviation,
            self.stats.q_loss,
            self.stats.policy_loss,
            self.stats.imitation_loss,
            self.stats.entropy,
            self.alpha,
            self.wall_s
        )
    }
}

/// Options of a run besides the config file.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Output folder (resumed from when it holds a checkpoint).
    pub out: PathBuf,
    /// DungeonMaps / map_server files mixed into the episodes.
    pub maps: Option<PathBuf>,
    /// Stop after this many episodes in this invocation (for short tests).
    pub max_episodes: Option<u64>,
    /// Hide the progress bar.
    pub quiet: bool,
    /// The config file's path, recorded in the model's note.
    pub config_name: String,
}

/// The device training runs on: the first NVIDIA GPU when built with `cuda`, else the CPU.
fn train_device() -> burn::prelude::Device {
    #[cfg(feature = "cuda")]
    let d = burn::prelude::Device::cuda(0);
    #[cfg(not(feature = "cuda"))]
    let d = crate::policy::cpu();
    d.autodiff()
}

/// Trains as `cfg` says; returns the episode logs of this invocation.
pub fn train(cfg: &TrainConfig, opts: &TrainOptions) -> Result<Vec<EpisodeLog>> {
    let out = &opts.out;
    let maps = opts.maps.as_deref().map(map_files).transpose()?;
    let ck = out.join("checkpoint");
    let (mut learner, csv_path) = open_run(cfg, out, &ck)?;
    let total = cfg.imitation.episodes + cfg.sac.episodes;
    let first = learner.state.episodes;
    let last = opts.max_episodes.map_or(total, |m| total.min(first + m));
    let bar = if opts.quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} episodes  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(first);
    // The replay buffer is not checkpointed: a resumed run refills it before SAC steps.
    let mut replay = Replay::new(cfg.sac.buffer);
    let mut logs = Vec::new();
    let started = Instant::now();
    let meta = |l: &Learner| ModelMeta {
        net: cfg.net,
        window_m: cfg.window_m,
        episodes: l.state.episodes,
        updates: l.state.updates,
        note: format!("robot-agent train --config {}", opts.config_name),
    };
    for e in first..last {
        let plan = EpisodePlan::for_episode(cfg, maps.as_deref(), e)?;
        let log = train_episode(cfg, &mut learner, &mut replay, plan, e, &meta, started)?;
        append(&csv_path, &log.csv_row())?;
        bar.inc(1);
        bar.set_message(format!(
            "{} {} {:.0} m ret {:.1} q {:.3}",
            log.phase, log.mode, log.distance_m, log.ret, log.stats.q_loss
        ));
        tracing::debug!(?log, "episode");
        logs.push(log);
        if (e + 1).is_multiple_of(cfg.sac.checkpoint_every) || e + 1 == last {
            learner.save(&ck)?;
            learner.model(meta(&learner)).save(&out.join("policy.fpm"))?;
            curve::draw(&csv_path, &out.join("learning_curve.png"))?;
        }
    }
    bar.finish_and_clear();
    Ok(logs)
}

/// The output folder, the learner (resumed from the checkpoint in `ck` when there is one)
/// and `train.csv` (with its header when the run starts afresh).
fn open_run(cfg: &TrainConfig, out: &Path, ck: &Path) -> Result<(Learner, PathBuf)> {
    std::fs::create_dir_all(out).map_err(|e| Error::write(out, e))?;
    let device = train_device();
    device.seed(cfg.seed);
    let learner = if ck.join("state.json").exists() {
        tracing::info!(checkpoint = %ck.display(), "resuming");
        Learner::load(ck, cfg.net, &cfg.sac, device.clone())?
    } else {
        Learner::new(cfg.net, &cfg.sac, device.clone())
    };
    let csv_path = out.join("train.csv");
    if learner.state.episodes == 0 || !csv_path.exists() {
        std::fs::write(&csv_path, CSV_HEADER).map_err(|e| Error::write(&csv_path, e))?;
    }
    Ok((learner, csv_path))
}

/// Episode `e` on the world of `plan`: a rollout of the current policy (the teacher acting
/// during the warm-up), its transitions into the replay buffer, then the gradient steps.
fn train_episode(
    cfg: &TrainConfig,
    learner: &mut Learner,
    replay: &mut Replay,
    plan: EpisodePlan,
    e: u64,
    meta: &impl Fn(&Learner) -> ModelMeta,
    started: Instant,
) -> Result<EpisodeLog> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ e.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let Scenario { world, config: agent_cfg } = ScenarioSpec::new(plan.world).build()?;
    let follow = rng.random::<f64>() < cfg.worlds.reasoner_share;
    let imitation = e < cfg.imitation.episodes;
    let policy = Policy::from_model(
        learner.model(meta(learner)),
        learner.device().clone().without_autodiff(),
    );
    let acting = if imitation { Acting::Teacher } else { Acting::Policy };
    let r = rollout(world, &agent_cfg, policy, follow, acting, rng.clone(), &cfg.reward)?;
    for t in &r.transitions {
        replay.push(t.clone());
    }
    let stats = learn(cfg, learner, replay, &mut rng, imitation, r.decisions);
    learner.state.episodes = e + 1;
    Ok(EpisodeLog {
        episode: e,
        phase: if imitation { "imitation" } else { "sac" },
        world: plan.name,
        size: plan.size,
        seed: plan.seed,
        mode: if follow { "fare" } else { "rl" },
        ret: r.ret,
        distance_m: r.distance_m,
        decisions: r.decisions,
        done: r.done.name(),
        mean_deviation: r.mean_deviation,
        stats,
        alpha: learner.state.log_alpha.exp(),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// The world of one training episode, as the config's cycle picks it.
struct EpisodePlan {
    /// Where the world comes from.
    world: WorldSource,
    /// The `world` column: the kind, or the map file.
    name: String,
    /// The `size` column: the size as the config writes it, or `map`.
    size: String,
    /// The `seed` column: `worlds.seed_base + e`.
    seed: u64,
}

impl EpisodePlan {
    /// Episode `e`: kind `e mod kinds`, size `(e / kinds) mod sizes`, seed `seed_base + e`, or
    /// map `(e / map_every) mod maps` on every `map_every`-th episode when maps are given.
    fn for_episode(cfg: &TrainConfig, maps: Option<&[PathBuf]>, e: u64) -> Result<Self> {
        let w = &cfg.worlds;
        let kinds = w.kinds.len() as u64;
        let seed = w.seed_base + e;
        let on_map = maps.filter(|_| w.map_every > 0 && (e + 1).is_multiple_of(w.map_every));
        if let Some(m) = on_map {
            let path = m[(e / w.map_every) as usize % m.len()].clone();
            return Ok(Self {
                name: path.display().to_string(),
                world: WorldSource::MapFile(path),
                size: "map".into(),
                seed,
            });
        }
        let kind = &w.kinds[(e % kinds) as usize];
        let size = &w.sizes[((e / kinds) % w.sizes.len() as u64) as usize];
        // Both were checked when the config was parsed ([`TrainConfig::parse`]).
        let world = WorldSource::Generated { kind: kind.parse()?, size: size.parse()?, seed };
        Ok(Self { world, name: kind.clone(), size: size.clone(), seed })
    }
}

/// The gradient steps after one episode of `decisions` decisions: imitation steps during the
/// warm-up, SAC steps once the replay buffer is full enough; their mean losses.
fn learn(
    cfg: &TrainConfig,
    learner: &mut Learner,
    replay: &Replay,
    rng: &mut ChaCha8Rng,
    imitation: bool,
    decisions: usize,
) -> StepStats {
    let updates = if imitation {
        cfg.imitation.updates_per_episode
    } else if replay.len() >= cfg.sac.min_buffer {
        ((decisions as f64 * cfg.sac.updates_per_decision) as u64)
            .min(cfg.sac.max_updates_per_episode)
    } else {
        0
    };
    let mut sum = StepStats::default();
    for _ in 0..updates {
        let batch = replay.sample(cfg.sac.batch, rng);
        let s = if imitation {
            learner.imitation_step(&batch, cfg.imitation.lr, &cfg.sac)
        } else {
            learner.sac_step(&batch, &cfg.sac)
        };
        sum.q_loss += s.q_loss;
        sum.policy_loss += s.policy_loss;
        sum.entropy += s.entropy;
        sum.imitation_loss += s.imitation_loss;
    }
    let k = updates.max(1) as f64;
    StepStats {
        q_loss: sum.q_loss / k,
        policy_loss: sum.policy_loss / k,
        entropy: sum.entropy / k,
        imitation_loss: sum.imitation_loss / k,
    }
}

fn append(path: &Path, line: &str) -> Result<()> {
    use std::io::Write;
    let mut f =
        std::fs::OpenOptions::new().append(true).open(path).map_err(|e| Error::write(path, e))?;
    f.write_all(line.as_bytes()).map_err(|e| Error::write(path, e))
}

/// A one-line summary of logs (for the command's final message).
pub fn summary(logs: &[EpisodeLog]) -> String {
    let mut s = String::new();
    if let (Some(a), Some(b)) = (logs.first(), logs.last()) {
        let _ = write!(
            s,
            "episodes {}..={} in {:.0} s; last: {} {:.0} m return {:.1}",
            a.episode, b.episode, b.wall_s, b.done, b.distance_m, b.ret
        );
    }
    s
}
