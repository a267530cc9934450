//! The robot's command line: the flags of a run on a robot ([`RunArgs`], shared by the
//! robot's own `fare-agent` binary and the lab's `robot-agent run`), logging, the number and
//! name checks every flag goes through, and [`one_line`], how every binary prints an error.
//!
//! The run itself is [`fare_agent::run::run`]; this crate adds what a process needs around
//! it: a SIGINT/SIGTERM handler that asks the run to stop, and `metrics.json`.
#![deny(missing_docs)]

use anyhow::Context as _;
use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use fare_agent::goal_watch::GoalRules;
use fare_agent::io::IoKind;
use fare_agent::planner::PlannerKind;
use fare_agent::run::{RunReasoner, RunReport, RunSpec, StopFlag};
use std::path::PathBuf;
use std::time::Duration;

pub use fare_agent::error::{error_line, one_line};

/// Logging flags of every binary.
#[derive(Debug, Clone, Default, Args)]
pub struct LogArgs {
    /// Log filter (tracing env-filter syntax), e.g. `info` or `fare_agent=debug`; beats `-v`
    /// and `RUST_LOG`.
    #[arg(long, global = true, env = "FARE_LOG")]
    pub log: Option<String>,
    /// More log on stderr: `-v` info (e.g. every guidance switch), `-vv` debug, `-vvv` trace.
    /// Beats `RUST_LOG`; `--log` beats it.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
}

impl LogArgs {
    /// The filter these flags ask for: `--log` (or `FARE_LOG`), else the level of `-v`, else
    /// `RUST_LOG`, else `default`.
    pub fn filter(&self, default: &str) -> String {
        self.filter_with(std::env::var("RUST_LOG").ok(), default)
    }

    /// [`LogArgs::filter`] with `rust_log` for the environment's `RUST_LOG`.
    pub fn filter_with(&self, rust_log: Option<String>, default: &str) -> String {
        if let Some(f) = &self.log {
            return f.clone();
        }
        match self.verbose {
            0 => {}
            1 => return "info".into(),
            2 => return "debug".into(),
            _ => return "trace".into(),
        }
        match rust_log.filter(|f| !f.trim().is_empty()) {
            Some(f) => f,
            None => default.into(),
        }
    }
}

/// Logs to stderr with a tracing env-filter (`info` when the filter does not parse).
pub fn init_logging(filter: &str) {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_new(filter).unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
}

/// A finite number within `lo..=hi`, or why not; every number flag goes through one of
/// these, so nothing out of range (NaN, infinities, a rate whose period overflows a
/// `Duration`) gets past the command line.
pub fn number_within(s: &str, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        Ok(v) => Err(format!("must be between {lo} and {hi} {unit}, got {v}")),
        Err(e) => Err(format!("{e}: want a number between {lo} and {hi} {unit}")),
    }
}

/// Least and greatest `--timeout-s`, seconds.
pub const TIMEOUT_S_RANGE: (f64, f64) = (0.1, 86_400.0);

/// A timeout in seconds (`--timeout-s` of `run` and `sim`): 0.1 to 86400.
pub fn timeout_s(s: &str) -> Result<f64, String> {
    number_within(s, TIMEOUT_S_RANGE.0, TIMEOUT_S_RANGE.1, "seconds")
}

/// A clap value parser for one of the agent's named choices (planners, faces, reasoner
/// modes): `--help` lists the names, and any other value is refused with them.
pub fn choice<T>(all: &'static [T], name: fn(T) -> &'static str) -> impl TypedValueParser<Value = T>
where
    T: Copy + Send + Sync + 'static,
{
    PossibleValuesParser::new(all.iter().map(move |&t| name(t))).try_map(move |s: String| {
        all.iter().copied().find(|&t| name(t) == s).ok_or_else(|| format!("unknown value {s:?}"))
    })
}

/// `--planner` of a robot: one of the explorers.
pub fn planner_choice() -> impl TypedValueParser<Value = PlannerKind> {
    choice(&PlannerKind::ALL, PlannerKind::name)
}

/// The flags of a run on a robot.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// The robot's face: `fare` (FARE's messages on `fare/<robot>/…`) or `ros2` (a ROS 2
    /// node over rmw_zenoh: `/map`, TF, `/goal_pose`, RViz markers).
    #[arg(long, value_parser = choice(&IoKind::ALL, IoKind::name), default_value = "fare")]
    pub io: IoKind,
    /// The `[ros2]` table overriding the embedded configs/ros2.toml (with `--io ros2`).
    #[arg(long)]
    pub ros2_config: Option<PathBuf>,
    /// Record map, pose, goals, graph markers, path and guidance events into this MCAP file
    /// (ROS 2 schemas, CDR; opens in Foxglove).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Zenoh session config (JSON5).
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Robot id used in the Zenoh keys.
    #[arg(long, default_value = "robot")]
    pub robot_id: String,
    /// Global guidance: `remote` (a reasoner-service on the network), `embedded` (the
    /// reasoner service in this process, in builds with it) or `none`.
    #[arg(long, value_parser = choice(&RunReasoner::ALL, RunReasoner::name), default_value = "remote")]
    pub reasoner: RunReasoner,
    /// Planner (default: `guided` with a reasoner, `greedy` without).
    #[arg(long, value_parser = planner_choice())]
    pub planner: Option<PlannerKind>,
    /// Planner TOML overriding the embedded map defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Give up when the robot sends nothing for this long, seconds (0.1 to 86400).
    #[arg(long, default_value_t = 30.0, value_parser = timeout_s, allow_negative_numbers = true)]
    pub timeout_s: f64,
    /// Give a goal up after this long without getting closer to it, seconds of the robot's
    /// clock (explore_lite's `progress_timeout`; 0.1 to 86400).
    #[arg(long, default_value_t = 30.0, value_parser = timeout_s, allow_negative_numbers = true)]
    pub progress_timeout_s: f64,
    /// How long a given-up goal's viewpoint stays closed, seconds (0.1 to 86400).
    #[arg(long, default_value_t = 120.0, value_parser = timeout_s, allow_negative_numbers = true)]
    pub give_up_s: f64,
    /// Folder for metrics.json (none written when absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl RunArgs {
    /// The run these flags ask for.
    pub fn spec(&self) -> RunSpec {
        RunSpec {
            io: self.io,
            ros2_config: self.ros2_config.clone(),
            record: self.record.clone(),
            zenoh_config: self.zenoh_config.clone(),
            robot_id: self.robot_id.clone(),
            reasoner: self.reasoner,
            planner: self.planner,
            config: self.config.clone(),
            // `--timeout-s` is within 0.1..=86400 (clap), so it fits a Duration.
            timeout: Duration::from_secs_f64(self.timeout_s),
            goals: GoalRules {
                progress_timeout: Duration::from_secs_f64(self.progress_timeout_s),
                give_up_for: Duration::from_secs_f64(self.give_up_s),
            },
        }
    }
}

/// Runs on a robot as the flags say, until no utility is left, the robot goes silent, or
/// SIGINT/SIGTERM; then writes `metrics.json` into `--out`.
///
/// # Errors
/// The run's ([`fare_agent::run::run`]), or writing `metrics.json`.
pub fn run_command(args: &RunArgs) -> anyhow::Result<RunReport> {
    let stop = StopFlag::new();
    let on_signal = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || on_signal.stop()) {
        tracing::warn!("no SIGINT/SIGTERM handler: {e}");
    }
    let report = fare_agent::run::run(&args.spec(), &stop)?;
    if let Some(out) = &args.out {
        let path = out.join("metrics.json");
        std::fs::create_dir_all(out).with_context(|| format!("writing {}", out.display()))?;
        let text = serde_json::to_string_pretty(&report)?;
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(report)
}

/// The one-line summary both binaries print after a run.
pub fn summary(r: &RunReport) -> String {
    format!(
        "robot {}: {} after {} decisions ({} guided, {} fallback, {} paths received)",
        r.robot_id, r.done_reason, r.decisions, r.guided_steps, r.fallback_steps, r.paths_received
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        log: LogArgs,
        #[command(flatten)]
        run: RunArgs,
    }

    #[test]
    fn logs_follow_log_then_v_then_rust_log_then_the_default() {
        let f = |argv: &[&str], rust_log: Option<&str>| {
            let cli = Cli::try_parse_from(["fare-agent"].iter().chain(argv)).unwrap();
            cli.log.filter_with(rust_log.map(String::from), "info")
        };
        assert_eq!(f(&[], None), "info");
        assert_eq!(f(&["-v"], None), "info");
        assert_eq!(f(&["-vv"], None), "debug");
        assert_eq!(f(&[], Some("fare_agent=debug")), "fare_agent=debug");
        assert_eq!(f(&[], Some(" ")), "info");
        assert_eq!(f(&["-vv"], Some("error")), "debug");
        assert_eq!(f(&["--log", "error", "-v"], Some("debug")), "error");
    }

    #[test]
    fn choices_and_numbers_are_checked_before_anything_runs() {
        let parse = |argv: &[&str]| Cli::try_parse_from(["fare-agent"].iter().chain(argv));
        let c = parse(&["--io", "ros2", "--planner", "fare-nopath", "--reasoner", "none"]).unwrap();
        assert_eq!(
            (c.run.io, c.run.planner, c.run.reasoner),
            (IoKind::Ros2, Some(PlannerKind::FareNopath), RunReasoner::None)
        );
        for bad in [
            &["--io", "ros1"][..],
            &["--planner", "oracle"],
            &["--reasoner", "inline"],
            &["--timeout-s", "0"],
            &["--timeout-s", "nan"],
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad[0]), "{bad:?}: {e}");
        }
        let spec = parse(&["--timeout-s", "2.5"]).unwrap().run.spec();
        assert_eq!(spec.timeout, Duration::from_millis(2500));
        assert_eq!(spec.reasoner, RunReasoner::Remote);
    }

    #[test]
    fn one_line_joins_each_cause_once() {
        let io = std::io::Error::other("disk on fire");
        let e = anyhow::Error::new(fare_agent::Error::write("a.json", io)).context("saving");
        assert_eq!(one_line(e.chain()), "saving: writing a.json: disk on fire");
    }
}
