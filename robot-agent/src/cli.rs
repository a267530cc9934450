//! Command-line interface of `robot-agent`: the subcommands' arguments, parsed by clap. Every
//! choice from a fixed list (`--planner`, `--reasoner`, `--protocol`) is checked against its
//! names, so `--help` lists the values and a typo is refused with them before anything runs.
//! `run` takes the robot's own flags ([`RunArgs`], shared with the `fare-agent` binary).

use crate::error::Result;
use crate::planners::LabPlanner;
use clap::{Args, Parser, Subcommand, ValueEnum};
use fare_agent::scenario::{ScenarioSpec, WorldSource};
pub use fare_agent_cli::{LogArgs, RunArgs, init_logging, number_within, timeout_s};
use fare_sim::generate::WorldSize;
use std::path::PathBuf;

/// FARE robot agent: explores a world and reports how it went.
#[derive(Debug, Parser)]
#[command(name = "robot-agent", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// Logging (default: `info` for `run`, a robot's service log; else warnings only, as
    /// `explore` and `bench` show a progress bar and their summary).
    #[command(flatten)]
    pub log: LogArgs,
}

impl Cli {
    /// The log filter this command line asks for ([`LogArgs::filter`], with the command's
    /// default).
    pub fn log_filter(&self) -> String {
        self.log.filter(self.default_log())
    }

    fn default_log(&self) -> &'static str {
        match self.command {
            Command::Run(_) => "info",
            _ => "warn",
        }
    }
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one exploration in the simulator and write metrics.json, coverage.csv and
    /// trajectory.png.
    Explore(ExploreArgs),
    /// Explore S decisions with the greedy planner, then write graph.json (G_t, Louvain
    /// communities, modularity, the global graph) and communities.png.
    Graph(GraphArgs),
    /// Louvain communities and modularity of a graph given as JSON (for checks and timing).
    Communities(CommunitiesArgs),
    /// Every planner on the same worlds and seeds, in parallel: results.csv and table.md.
    Bench(BenchArgs),
    /// Run on a robot: map and pose in over Zenoh, goals out — FARE's own messages
    /// (`--io fare`) or a ROS 2 node over rmw_zenoh (`--io ros2`); `sim` plays the robot for
    /// tests and demos. The same as the robot's own `fare-agent` binary.
    Run(RunArgs),
    /// Train the attention policy (imitation warm-up, then discrete SAC) in the simulator:
    /// train.csv, learning_curve.png, checkpoint/ and policy.fpm.
    Train(TrainArgs),
    /// Learn the goal choice from the oracle's cost-to-go by dataset aggregation (the known-map
    /// teacher labels every decision), evaluated as `rl` against `greedy`: rounds.csv,
    /// round_R.fpm, policy.fpm (the best round) and best.txt.
    TrainGoal(TrainGoalArgs),
}

/// `robot-agent train-goal` (see [`crate::commands::train_goal`]).
#[derive(Debug, Clone, Args)]
pub struct TrainGoalArgs {
    /// Comma-separated world kinds.
    #[arg(long, value_delimiter = ',', default_value = "indoor,forest,warehouse")]
    pub worlds: Vec<String>,
    /// Size of the generated worlds.
    #[arg(long, default_value = "medium")]
    pub size: WorldSize,
    /// Rounds of labelling and fitting.
    #[arg(long, default_value_t = 2)]
    pub rounds: usize,
    /// Labelled episodes per world kind and round.
    #[arg(long, default_value_t = 6)]
    pub runs: u64,
    /// First seed of the labelled episodes (training seeds start at 1000).
    #[arg(long, default_value_t = 1000)]
    pub seed_base: u64,
    /// First seed of the evaluation (the tuning seeds 101-105 by default, never 1-10).
    #[arg(long, default_value_t = 101)]
    pub eval_seed_base: u64,
    /// Evaluation episodes per world kind.
    #[arg(long, default_value_t = 5)]
    pub eval_runs: u64,
    /// Temperature of the soft-min target over the candidates' costs, metres.
    #[arg(long, default_value_t = 5.0)]
    pub tau_m: f64,
    /// L2 pull of the weights towards greedy's (standardised features).
    #[arg(long, default_value_t = 1.0)]
    pub l2: f64,
    /// Adam steps of the fit.
    #[arg(long, default_value_t = 1500)]
    pub iterations: usize,
    /// Adam step size.
    #[arg(long, default_value_t = 0.02)]
    pub lr: f64,
    /// Parallel episodes (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// The policy model whose network the rounds' models keep (default: the shipped one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "runs/train-goal")]
    pub out: PathBuf,
}

/// Where global guidance comes from in `explore` (`--reasoner`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReasonerMode {
    /// The heuristic reasoner in the decision loop: deterministic, no Zenoh.
    Inline,
    /// The reasoner service in-process, over a Zenoh session.
    Embedded,
    /// A `reasoner-service` reached through `--zenoh-config`.
    Remote,
    /// No reasoner: local frontier guidance only.
    None,
}

impl ReasonerMode {
    /// The name written to metrics.json.
    pub fn name(self) -> &'static str {
        match self {
            ReasonerMode::Inline => "inline",
            ReasonerMode::Embedded => "embedded",
            ReasonerMode::Remote => "remote",
            ReasonerMode::None => "none",
        }
    }
}

/// Episode rules of `bench` (`--protocol`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProtocolChoice {
    /// `ariadne` when `--maps` holds DungeonMaps PNGs, else `native`.
    Auto,
    /// The planner TOML's sensor, decision cap and 99 % coverage.
    Native,
    /// ARiADNE's test rules in DungeonMaps pixels (DungeonMaps PNGs only).
    Ariadne,
}

/// Least and greatest `--decision-hz`.
pub const DECISION_HZ_RANGE: (f64, f64) = (0.001, 1000.0);

/// A decision rate, Hz (`--decision-hz`): 0.001 to 1000.
pub fn decision_hz(s: &str) -> std::result::Result<f64, String> {
    number_within(s, DECISION_HZ_RANGE.0, DECISION_HZ_RANGE.1, "Hz")
}

/// `robot-agent train`.
#[derive(Debug, Clone, Args)]
pub struct TrainArgs {
    /// Training config (TOML, every key required); default: the embedded configs/train.toml.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder; a folder holding a checkpoint is resumed.
    #[arg(long, default_value = "runs/train")]
    pub out: PathBuf,
    /// Map files (DungeonMaps .png, map_server .yaml) mixed into the episodes.
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Stop after this many episodes in this invocation (resume later with the same --out).
    #[arg(long)]
    pub max_episodes: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Which world to explore and how the agent is configured.
#[derive(Debug, Clone, Args)]
pub struct WorldArgs {
    /// `indoor`, `forest`, `warehouse`, or a map file (.yaml map_server, .png DungeonMaps).
    #[arg(long, default_value = "warehouse")]
    pub world: String,
    /// Size of a generated world: small (40×30 m), medium (80×60 m), large (130×100 m) or WxH.
    #[arg(long, default_value = "medium")]
    pub size: WorldSize,
    /// Seed of a generated world (the same seed gives the same world everywhere).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Planner TOML whose keys override the embedded defaults for this kind of world.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override of `episode.max_steps`: the decision cap, at least 1.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub max_steps: Option<u32>,
    /// Start `X,Y` in metres (map frame) on a map file, overriding the map's own start.
    #[arg(long, value_parser = fare_agent::scenario::parse_start, allow_hyphen_values = true)]
    pub start: Option<fare_sim::Point2>,
}

impl WorldArgs {
    /// The scenario these arguments ask for.
    ///
    /// # Errors
    /// [`fare_agent::Error::UnknownWorld`] when `--world` is neither a kind
    /// nor an existing map file.
    pub fn spec(&self) -> Result<ScenarioSpec> {
        Ok(ScenarioSpec {
            world: WorldSource::parse(&self.world, self.size, self.seed)?,
            config: self.config.clone(),
            max_steps: self.max_steps,
            start: self.start,
        })
    }
}

/// `robot-agent explore`.
#[derive(Debug, Clone, Args)]
pub struct ExploreArgs {
    /// The world.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Planner: `fare` (the attention policy steered by the reasoner's path), `rl` (the
    /// policy on local frontier guidance only), `nearest` (nearest frontier), `greedy`
    /// (utility per metre), `guided` (the frontier choice weighted by the reasoner's strategy),
    /// `tare` (TARE-like), `dsvp` (DSVP-like), the ablations `fare-nopath` (strategy, no
    /// path) and `fare-nostrategy` (path, no strategy), or `oracle` (no explorer: the known-map
    /// limit, given the whole map in advance). Default: `fare` with a reasoner, `rl` without.
    #[arg(long, value_enum)]
    pub planner: Option<LabPlanner>,
    /// Global guidance: `inline` (the heuristic reasoner in the decision loop, deterministic),
    /// `embedded` (the reasoner service in-process, over a Zenoh session), `remote` (a
    /// reasoner-service reached through --zenoh-config) or `none`.
    #[arg(long, value_enum, default_value_t = ReasonerMode::Inline)]
    pub reasoner: ReasonerMode,
    /// Policy model file for `rl` and `fare` (default: the shipped models/policy.fpm).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Zenoh session config (JSON5), e.g. configs/zenoh/robot-client.json5.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Robot id used in the Zenoh keys (`fare/<robot>/...`).
    #[arg(long, default_value = "robot")]
    pub robot_id: String,
    /// Pace the simulated robot to this many decisions per second, 0.001 to 1000 (default:
    /// as fast as it goes).
    #[arg(long, value_parser = decision_hz, allow_negative_numbers = true)]
    pub decision_hz: Option<f64>,
    /// A short description of the environment (e.g. "indoor warehouse with narrow aisles"),
    /// sent to the reasoner on `fare/<robot>/env`; it characterises it once and picks a
    /// strategy for it (inline: the rule table's). Default: a generated world's own
    /// description, none for a map file. Needs a reasoner (not --reasoner none).
    #[arg(long)]
    pub env_description: Option<String>,
    /// Output folder (created if missing).
    #[arg(long, default_value = "runs/explore")]
    pub out: PathBuf,
    /// Record map, pose, goals, graph markers, path and guidance events into this MCAP file
    /// (ROS 2 schemas, CDR, simulated time; opens in Foxglove).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `robot-agent graph`.
#[derive(Debug, Clone, Args)]
pub struct GraphArgs {
    /// The world.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Decisions to explore before exporting.
    #[arg(long, default_value_t = 200)]
    pub steps: u32,
    /// Output folder (created if missing).
    #[arg(long, default_value = "runs/graph")]
    pub out: PathBuf,
}

/// `robot-agent communities`.
#[derive(Debug, Clone, Args)]
pub struct CommunitiesArgs {
    /// Input graph: `{"nodes": [ids] or count, "edges": [[u, v], ...]}`, at most
    /// 1000000 nodes in a file of at most 64 MiB.
    #[arg(long)]
    pub graph: PathBuf,
    /// Louvain seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run Louvain this many times (at least 1) and report the mean time.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Output JSON file.
    #[arg(long, default_value = "communities.json")]
    pub out: PathBuf,
}

/// `robot-agent bench`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Comma-separated generated worlds (or map files).
    #[arg(long, value_delimiter = ',', default_value = "indoor,forest,warehouse")]
    pub worlds: Vec<String>,
    /// Comma-separated planners (default: every planner this build offers).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub planners: Option<Vec<LabPlanner>>,
    /// Runs (seeds) per world and planner.
    #[arg(long, default_value_t = 10)]
    pub runs: u32,
    /// First seed; runs use seed-base, seed-base + 1, ...
    #[arg(long, default_value_t = 1)]
    pub seed_base: u64,
    /// Size of the generated worlds.
    #[arg(long, default_value = "medium")]
    pub size: WorldSize,
    /// A folder of map files to run instead of generated worlds (one run per map).
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// With `--maps`: this many random starts per map (drawn from `--seed-base` among the cells
    /// the robot's footprint can reach from the map's own start) instead of the map's start;
    /// the `seed` column of results.csv numbers them, starts.csv lists them.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..), requires = "maps")]
    pub starts: Option<u32>,
    /// Planner TOML overriding the embedded defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Episode rules: `native` (the planner TOML's sensor, cap and 99 % coverage), `ariadne`
    /// (ARiADNE's test rules in DungeonMaps pixels: 80 px sensor with 720 beams, 128
    /// decisions, done at ≤ 250 unknown free pixels), or `auto`: `ariadne` when `--maps`
    /// holds DungeonMaps PNGs, else `native`.
    #[arg(long, value_enum, default_value_t = ProtocolChoice::Auto)]
    pub protocol: ProtocolChoice,
    /// Parallel episodes (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Policy model file for `rl` and `fare` (default: the shipped models/policy.fpm).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "runs/bench")]
    pub out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter(argv: &[&str], rust_log: Option<&str>) -> String {
        let cli = Cli::try_parse_from(["robot-agent"].iter().chain(argv)).unwrap();
        cli.log.filter_with(rust_log.map(String::from), cli.default_log())
    }

    #[test]
    fn logs_are_quiet_by_default_and_come_back_with_v_or_rust_log() {
        let explore = ["explore", "--quiet"];
        assert_eq!(filter(&explore, None), "warn");
        assert_eq!(filter(&["run"], None), "info");
        assert_eq!(filter(&["-v", "explore"], None), "info");
        assert_eq!(filter(&["explore", "-vv"], None), "debug");
        assert_eq!(filter(&explore, Some("fare_agent=debug")), "fare_agent=debug");
        assert_eq!(filter(&explore, Some(" ")), "warn");
        assert_eq!(filter(&["-v", "explore"], Some("error")), "info");
        assert_eq!(filter(&["--log", "error", "-v", "explore"], Some("debug")), "error");
    }
}
