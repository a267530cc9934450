//! `robot-agent train`: the attention policy learnt with discrete SAC in the bundled
//! simulator, after an imitation warm-up on the guidepost waypoints.
//!
//! Episodes cycle through the configured world kinds and sizes on seeds from
//! `worlds.seed_base` (and DungeonMaps from a folder, when given), half of them (by
//! `worlds.reasoner_share`) with guideposts from the inline reasoner and the rest with local
//! frontier guidance only, so the policy works in both modes. The planner that acts is the
//! same [`RlPlanner`](fare_agent::planner::rl::RlPlanner) that `explore` and `bench` run, with
//! sampling on ([`planner::TrainingPlanner`]).
//!
//! Rollouts run on `sac.workers` threads beside the learner. Every `eval.every` episodes the
//! policy is evaluated greedily on held-out worlds ([`eval`]) against the greedy and guided
//! teachers.
//!
//! Output folder: `train.csv` (one row per episode, and one per evaluation with phase
//! `eval`), `learning_curve.png`, `checkpoint/` (networks, optimisers, counters; a run given
//! the same folder resumes from it), `policy.fpm` (the latest policy, refreshed at every
//! checkpoint) and `best.fpm` / `best.txt` (the policy kept by the held-out evaluation, and
//! its score and episode: the warm-up's imitation of the teachers, also kept as
//! `warmup.fpm`, replaced by a later checkpoint only when that one scores better and travels
//! no more than the teachers in either mode on every held-out world kind; the shipped
//! `models/policy.fpm` is this `best.fpm`).

pub mod config;
pub mod critic;
pub mod curve;
pub mod eval;
pub mod goal;
pub mod planner;
pub mod privileged;
pub mod replay;
pub mod rollout;
pub mod sac;

pub use config::{EMBEDDED_CONFIG, TrainConfig};

use crate::error::{Error, Result};
use crate::maps::map_files;
use eval::{Baselines, EvalResult, EvalSet};
use fare_agent::policy::{ModelMeta, Policy};
use fare_agent::scenario::{Scenario, ScenarioSpec, WorldSource};
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use replay::Replay;
use rollout::{Acting, Rollout, rollout};
use sac::{Learner, StepStats};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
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

/// The columns of `train.csv`, in order.
const COLUMNS: [&str; 23] = [
    "episode",
    "phase",
    "world",
    "size",
    "seed",
    "mode",
    "return",
    "distance_m",
    "decisions",
    "done_reason",
    "mean_deviation",
    "q_loss",
    "policy_loss",
    "imitation_loss",
    "entropy",
    "alpha",
    "wall_s",
    "eval_rl_m",
    "eval_fare_m",
    "eval_greedy_m",
    "eval_guided_m",
    "eval_score",
    "eval_eligible",
];

/// The header line of `train.csv`.
fn csv_header() -> String {
    COLUMNS.join(",") + "\n"
}

/// One line of `train.csv`, filled by column name; unset columns stay empty.
#[derive(Debug, Default)]
struct CsvRow(Vec<(&'static str, String)>);

impl CsvRow {
    /// Sets column `name` (one of [`COLUMNS`]) to `value`.
    fn set(mut self, name: &'static str, value: impl std::fmt::Display) -> Self {
        debug_assert!(COLUMNS.contains(&name), "no train.csv column {name}");
        self.0.push((name, value.to_string()));
        self
    }

    /// The line, in [`COLUMNS`] order.
    fn line(&self) -> String {
        let field = |c: &&str| self.0.iter().find(|(n, _)| n == c).map_or("", |(_, v)| v.as_str());
        COLUMNS.iter().map(field).collect::<Vec<_>>().join(",") + "\n"
    }
}

impl EpisodeLog {
    fn csv_row(&self) -> String {
        CsvRow::default()
            .set("episode", self.episode)
            .set("phase", self.phase)
            .set("world", &self.world)
            .set("size", &self.size)
            .set("seed", self.seed)
            .set("mode", self.mode)
            .set("return", format!("{:.4}", self.ret))
            .set("distance_m", format!("{:.3}", self.distance_m))
            .set("decisions", self.decisions)
            .set("done_reason", self.done)
            .set("mean_deviation", format!("{:.5}", self.mean_deviation))
            .set("q_loss", format!("{:.6}", self.stats.q_loss))
            .set("policy_loss", format!("{:.6}", self.stats.policy_loss))
            .set("imitation_loss", format!("{:.6}", self.stats.imitation_loss))
            .set("entropy", format!("{:.5}", self.stats.entropy))
            .set("alpha", format!("{:.6}", self.alpha))
            .set("wall_s", format!("{:.1}", self.wall_s))
            .line()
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
    let d = fare_agent::policy::cpu();
    d.autodiff()
}

/// What a rollout thread hands the learner: episode `e`, its world and its transitions.
type Finished = Result<(u64, EpisodePlan, bool, Rollout)>;

/// Trains as `cfg` says; returns the episode logs of this invocation in episode order.
///
/// Rollout threads (`sac.workers`, one per core by default) run episodes with the latest
/// policy the learner has published while the learner, on this thread, turns each finished
/// episode into gradient steps; episodes may therefore finish out of order, and a resumed run
/// starts after the last episode of an unbroken run of finished ones.
pub fn train(cfg: &TrainConfig, opts: &TrainOptions) -> Result<Vec<EpisodeLog>> {
    let maps = opts.maps.as_deref().map(map_files).transpose()?.unwrap_or_default();
    if cfg.eval.every > 0 && cfg.eval.maps > 0 && maps.len() <= cfg.eval.maps {
        return Err(Error::Argument {
            flag: "--maps",
            problem: format!(
                "eval.maps holds out {} map files, so the folder needs more than that (it has {})",
                cfg.eval.maps,
                maps.len()
            ),
        });
    }
    let held_out = if cfg.eval.every > 0 { cfg.eval.maps.min(maps.len()) } else { 0 };
    let (train_maps, eval_maps) = maps.split_at(maps.len() - held_out);
    let mut run = Run::open(cfg, opts, eval_maps)?;
    let workers = match cfg.sac.workers {
        0 => crate::parallel::cores(),
        n => n,
    };
    let published = Mutex::new(run.model());
    let next = AtomicU64::new(run.first);
    let policy_device = run.learner.device().clone().without_autodiff();
    let (first, last) = (run.first, run.last);
    std::thread::scope(|scope| -> Result<()> {
        // Bounded: rollouts wait for a learner that is behind rather than act on a stale policy.
        let (tx, rx) = mpsc::sync_channel::<Finished>(workers);
        for _ in 0..workers.min(last.saturating_sub(first) as usize) {
            let tx = tx.clone();
            let (published, next, device) = (&published, &next, &policy_device);
            scope.spawn(move || {
                loop {
                    let e = next.fetch_add(1, Ordering::SeqCst);
                    if e >= last {
                        break;
                    }
                    let model = match published.lock() {
                        Ok(m) => m.clone(),
                        Err(_) => break,
                    };
                    let policy = Policy::from_model(model, device.clone());
                    if tx.send(run_episode(cfg, train_maps, e, policy)).is_err() {
                        break; // the learner stopped
                    }
                }
            });
        }
        drop(tx);
        for (received, msg) in (1u64..).zip(rx) {
            run.learn_from(msg?, received)?;
            if let Ok(mut m) = published.lock() {
                *m = run.model();
            }
            let done = first + received;
            if done.is_multiple_of(cfg.sac.checkpoint_every) || done == last {
                run.save()?;
            }
            if run.eval_due(done) {
                run.evaluate(done, &policy_device)?;
            }
        }
        Ok(())
    })?;
    run.save()?;
    run.bar.finish_and_clear();
    let mut logs = run.logs;
    logs.sort_by_key(|l| l.episode);
    Ok(logs)
}

/// One invocation of the training: the learner and what it writes and keeps.
struct Run<'a> {
    cfg: &'a TrainConfig,
    opts: &'a TrainOptions,
    learner: Learner,
    /// `train.csv`.
    csv: PathBuf,
    /// The checkpoint folder.
    ck: PathBuf,
    /// The first episode of this invocation, and one past its last.
    first: u64,
    last: u64,
    bar: ProgressBar,
    evals: EvalSet,
    /// The teachers on the held-out set, when an evaluation is due in this invocation.
    baselines: Option<Baselines>,
    /// The best held-out score so far (of this or an earlier invocation).
    best: Option<f64>,
    /// Not checkpointed: a resumed run refills it before SAC steps.
    replay: Replay,
    /// Finished episodes not yet part of an unbroken run from the start.
    finished: std::collections::BTreeSet<u64>,
    logs: Vec<EpisodeLog>,
    started: Instant,
}

impl<'a> Run<'a> {
    /// The output folder, the learner (resumed from its checkpoint when there is one), the
    /// progress bar, the held-out set and the teachers' distances on it.
    fn open(cfg: &'a TrainConfig, opts: &'a TrainOptions, eval_maps: &[PathBuf]) -> Result<Self> {
        let out = &opts.out;
        let ck = out.join("checkpoint");
        let (learner, csv) = open_run(cfg, out, &ck)?;
        let total = cfg.imitation.episodes + cfg.sac.episodes;
        let first = learner.state.episodes;
        let last = opts.max_episodes.map_or(total, |m| total.min(first + m));
        let bar = if opts.quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} episodes  {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_position(first);
        let mut run = Self {
            cfg,
            opts,
            learner,
            csv,
            ck,
            first,
            last,
            bar,
            evals: EvalSet::new(&cfg.eval, eval_maps)?,
            baselines: None,
            best: read_best(out),
            replay: Replay::new(cfg.sac.buffer),
            finished: std::collections::BTreeSet::new(),
            logs: Vec::new(),
            started: Instant::now(),
        };
        if (first + 1..=last).any(|d| run.eval_due(d)) {
            run.baselines = Some(run.evals.baselines()?);
        }
        Ok(run)
    }

    /// Every `eval.every` episodes, and once at the end of the warm-up: the imitated teacher
    /// is then the candidate a SAC checkpoint has to beat.
    fn eval_due(&self, done: u64) -> bool {
        let e = &self.cfg.eval;
        e.every > 0
            && !self.evals.is_empty()
            && (done.is_multiple_of(e.every) || done == self.cfg.imitation.episodes)
    }

    /// The model file's metadata now.
    fn meta(&self) -> ModelMeta {
        ModelMeta {
            net: self.cfg.net,
            window_m: self.cfg.window_m,
            episodes: self.learner.state.episodes,
            updates: self.learner.state.updates,
            note: format!("robot-agent train --config {}", self.opts.config_name),
            goal: None,
        }
    }

    /// The current policy with its metadata.
    fn model(&self) -> fare_agent::policy::PolicyModel {
        self.learner.model(self.meta())
    }

    /// Checkpoint, `policy.fpm` and the learning curve.
    fn save(&self) -> Result<()> {
        save(&self.learner, &self.ck, &self.opts.out, &self.meta(), &self.csv)
    }

    /// The `received`-th finished episode: into the replay buffer, then its gradient steps,
    /// its `train.csv` row and the progress bar.
    fn learn_from(
        &mut self,
        (e, plan, follow, r): (u64, EpisodePlan, bool, Rollout),
        received: u64,
    ) -> Result<()> {
        let cfg = self.cfg;
        for t in &r.transitions {
            self.replay.push(t.clone());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ e.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let imitation = e < cfg.imitation.episodes;
        let stats = learn(
            cfg,
            &mut self.learner,
            &self.replay,
            &mut rng,
            imitation,
            aux_weight(cfg, e),
            r.decisions,
        );
        self.finished.insert(e);
        let mut unbroken = self.learner.state.episodes.max(self.first);
        while self.finished.remove(&unbroken) {
            unbroken += 1;
        }
        self.learner.state.episodes = unbroken;
        let log = EpisodeLog {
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
            alpha: self.learner.state.log_alpha.exp(),
            wall_s: self.started.elapsed().as_secs_f64(),
        };
        append(&self.csv, &log.csv_row())?;
        let per_min = received as f64 / (self.started.elapsed().as_secs_f64() / 60.0).max(1e-9);
        self.bar.inc(1);
        self.bar.set_message(format!(
            "{per_min:.1} episodes/min  {} {} {:.0} m ret {:.1} H {:.2}",
            log.phase, log.mode, log.distance_m, log.ret, log.stats.entropy
        ));
        tracing::debug!(?log, "episode");
        self.logs.push(log);
        Ok(())
    }

    /// The held-out evaluation after `done` episodes: its `train.csv` row and line, and the
    /// best policy kept (see the module docs).
    fn evaluate(&mut self, done: u64, device: &burn::prelude::Device) -> Result<()> {
        let Some(base) = &self.baselines else { return Ok(()) };
        let out = &self.opts.out;
        let model = self.model();
        let result = self.evals.evaluate(&model, device, base)?;
        let wall = self.started.elapsed().as_secs_f64();
        append(&self.csv, &eval_row(done, &self.cfg.eval.size, &result, base, wall))?;
        let line = format!(
            "eval after {done} episodes: rl {:.1} m (greedy {:.1}), fare {:.1} m (guided {:.1}), score {}{}",
            result.rl.mean_m(),
            base.greedy.mean_m(),
            result.fare.mean_m(),
            base.guided.mean_m(),
            result.score.map_or("incomplete".into(), |s| format!("{s:.4}")),
            if result.eligible { "" } else { " (longer than a teacher)" },
        );
        tracing::info!("{line}");
        match (self.opts.quiet, self.bar.is_hidden()) {
            (true, _) => {}
            (false, true) => eprintln!("{line}"),
            (false, false) => self.bar.println(line),
        }
        // The warm-up's copy of the teachers is the first best; a SAC checkpoint replaces it
        // only when it is no longer than the teachers and scores better.
        let warm_up = done == self.cfg.imitation.episodes && self.best.is_none();
        if warm_up {
            model.save(&out.join("warmup.fpm"))?;
        }
        if let Some(score) = result.score
            && (warm_up || (result.eligible && self.best.is_none_or(|b| score < b)))
        {
            self.best = Some(score);
            model.save(&out.join("best.fpm"))?;
            let note = format!("{score}\n{done}\n");
            std::fs::write(out.join("best.txt"), note).map_err(|e| Error::write(out, e))?;
        }
        curve::draw(&self.csv, &out.join("learning_curve.png"))
    }
}

/// Checkpoint, `policy.fpm` and the learning curve.
fn save(learner: &Learner, ck: &Path, out: &Path, meta: &ModelMeta, csv: &Path) -> Result<()> {
    learner.save(ck)?;
    learner.model(meta.clone()).save(&out.join("policy.fpm"))?;
    curve::draw(csv, &out.join("learning_curve.png"))
}

/// The best evaluation score of an earlier invocation in `out` (`best.txt`), if any.
fn read_best(out: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(out.join("best.txt")).ok()?;
    text.lines().next()?.trim().parse().ok()
}

/// Weight of the imitation cross-entropy in the SAC loss of episode `e`: `aux_weight` at the
/// first SAC episode, falling linearly to 0 over `aux_episodes`.
fn aux_weight(cfg: &TrainConfig, e: u64) -> f64 {
    let i = &cfg.imitation;
    let k = e.saturating_sub(i.episodes);
    if e < i.episodes || i.aux_episodes == 0 || k >= i.aux_episodes {
        return 0.0;
    }
    i.aux_weight * (1.0 - k as f64 / i.aux_episodes as f64)
}

/// The `train.csv` row of one evaluation: `distance_m` is the `rl` mode's mean,
/// `mean_deviation` the `fare` mode's mean d_t, `decisions` both modes'.
fn eval_row(done: u64, size: &str, r: &EvalResult, base: &Baselines, wall_s: f64) -> String {
    let m = |x: f64| format!("{x:.3}");
    CsvRow::default()
        .set("episode", done)
        .set("phase", "eval")
        .set("world", "held-out")
        .set("size", size)
        .set("seed", 0)
        .set("mode", "rl+fare")
        .set("distance_m", m(r.rl.mean_m()))
        .set("decisions", r.rl.decisions + r.fare.decisions)
        .set("done_reason", if r.score.is_some() { "complete" } else { "incomplete" })
        .set("mean_deviation", format!("{:.5}", r.fare.mean_deviation))
        .set("wall_s", format!("{wall_s:.1}"))
        .set("eval_rl_m", m(r.rl.mean_m()))
        .set("eval_fare_m", m(r.fare.mean_m()))
        .set("eval_greedy_m", m(base.greedy.mean_m()))
        .set("eval_guided_m", m(base.guided.mean_m()))
        .set("eval_score", r.score.map_or(String::new(), |s| format!("{s:.5}")))
        .set("eval_eligible", r.eligible)
        .line()
}

/// Episode `e` with `policy`: its world, then a rollout (the teacher acting during the
/// warm-up); whether it followed the reasoner.
fn run_episode(cfg: &TrainConfig, maps: &[PathBuf], e: u64, policy: Policy) -> Finished {
    let plan = EpisodePlan::for_episode(cfg, (!maps.is_empty()).then_some(maps), e)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ e.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let Scenario { world, config: agent_cfg } = ScenarioSpec::new(plan.world.clone()).build()?;
    let follow = rng.random::<f64>() < cfg.worlds.reasoner_share;
    let acting = if e < cfg.imitation.episodes { Acting::Teacher } else { Acting::Policy };
    let r = rollout(
        world,
        &agent_cfg,
        policy,
        follow,
        acting,
        rng,
        &cfg.reward,
        cfg.sac.privileged_critic,
    )?;
    Ok((e, plan, follow, r))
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
        std::fs::write(&csv_path, csv_header()).map_err(|e| Error::write(&csv_path, e))?;
    }
    Ok((learner, csv_path))
}

/// The world of one training episode, as the config's cycle picks it.
#[derive(Debug, Clone)]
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
    aux_weight: f64,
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
            learner.sac_step(&batch, &cfg.sac, aux_weight)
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
        let wall = logs.iter().map(|l| l.wall_s).fold(0.0, f64::max);
        let per_min = logs.len() as f64 / (wall / 60.0).max(1e-9);
        let _ = write!(
            s,
            "episodes {}..={} in {wall:.0} s ({per_min:.1} episodes/min); last: {} {:.0} m return {:.1}",
            a.episode, b.episode, b.done, b.distance_m, b.ret
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_imitation_auxiliary_weight_decays_to_zero_after_the_warm_up() {
        let mut cfg = TrainConfig::parse(EMBEDDED_CONFIG, "embedded").unwrap();
        cfg.imitation.episodes = 4;
        cfg.imitation.aux_weight = 2.0;
        cfg.imitation.aux_episodes = 10;
        assert_eq!(aux_weight(&cfg, 3), 0.0, "the warm-up has the pure imitation loss");
        assert_eq!(aux_weight(&cfg, 4), 2.0);
        assert!((aux_weight(&cfg, 9) - 1.0).abs() < 1e-12);
        assert_eq!(aux_weight(&cfg, 14), 0.0);
        assert_eq!(aux_weight(&cfg, 1000), 0.0);
    }

    #[test]
    fn train_csv_rows_put_every_field_under_its_header() {
        let log = EpisodeLog {
            episode: 7,
            phase: "sac",
            world: "forest".into(),
            size: "medium".into(),
            seed: 1007,
            mode: "rl",
            ret: 1.5,
            distance_m: 123.4,
            decisions: 9,
            done: "complete",
            mean_deviation: 0.25,
            stats: StepStats::default(),
            alpha: 0.5,
            wall_s: 3.0,
        };
        let header: Vec<&str> = COLUMNS.to_vec();
        assert_eq!(csv_header().trim_end().split(',').collect::<Vec<_>>(), header);
        let row = log.csv_row();
        let fields: Vec<&str> = row.trim_end().split(',').collect();
        assert_eq!(fields.len(), COLUMNS.len(), "{row}");
        let at = |name: &str| fields[COLUMNS.iter().position(|c| *c == name).unwrap()];
        assert_eq!((at("seed"), at("world"), at("distance_m")), ("1007", "forest", "123.400"));
        assert_eq!((at("alpha"), at("eval_score")), ("0.500000", ""));
    }
}
