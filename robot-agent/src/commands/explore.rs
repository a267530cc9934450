//! `robot-agent explore`: one exploration with a progress bar, then the three output files.
//!
//! On a terminal the progress is an indicatif bar; when stderr is not a terminal (a log file,
//! CI) it is a plain line each time another tenth of the area is explored. Logs stay at
//! warnings unless asked for (`-v`, `--log`, `RUST_LOG`: see [`crate::cli::Cli::log`]), so a
//! first run shows the bar and `main`'s one-line summary.
//!
//! Every argument is checked before anything starts (the world, the config, the model, the
//! robot id and description, the Zenoh config), so a bad one fails with its own message and
//! leaves no reasoner thread or session behind. An episode that hits the decision cap is
//! written like any other; `main` then exits with status 3, so scripts can tell it apart.

use super::create_out_dir;
use crate::cli::{ExploreArgs, ReasonerMode};
use crate::error::{Error, Result};
use crate::planners::LabPlanner;
use crate::report::{RunSummary, draw_trajectory, write_coverage_csv};
use fare_agent::Error as AgentError;
use fare_agent::episode::{DoneReason, Episode};
use fare_agent::io::record::RunRecorder;
use fare_agent::link::{
    EmbeddedHandle, GuidanceSource, InlineReasoner, Link, LinkStats, open_session,
    start_embedded_reasoner, zenoh_config,
};
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Runs the exploration described by `args` and writes its outputs.
pub fn run(args: &ExploreArgs) -> Result<RunSummary> {
    let reasoner = args.reasoner;
    let default_planner =
        if reasoner == ReasonerMode::None { PlannerKind::Rl } else { PlannerKind::Fare };
    let planner = args.planner.unwrap_or(LabPlanner::Explorer(default_planner));
    if args.model.is_some() && !planner.uses_model() {
        return Err(Error::Argument {
            flag: "--model",
            problem: format!("applies to --planner rl or fare only, not {planner}"),
        });
    }
    if reasoner != ReasonerMode::None && reasoner != ReasonerMode::Inline {
        fare_protocol::keys::check_robot_id(&args.robot_id).map_err(AgentError::RobotId)?;
    }
    if let Some(d) = &args.env_description {
        check_description(d)?;
    }
    let zenoh = match reasoner {
        ReasonerMode::None | ReasonerMode::Inline => None,
        _ => Some(zenoh_config(args.zenoh_config.as_deref())?),
    };
    // `--decision-hz` is within 0.001..=1000 (clap), so the period fits a Duration.
    let period = args.decision_hz.map(|hz| Duration::from_secs_f64(1.0 / hz));
    let spec = args.world.spec()?;
    let seed = spec.world.seed();
    let Scenario { world, config: cfg } = spec.build()?;
    tracing::info!(world = %world.name, planner = %planner, node_resolution_m = cfg.node_resolution_m, "exploring");

    let uses_strategy = planner.uses_strategy();
    let mut ep = planner.episode(world, &cfg, args.model.as_deref())?;
    if let Some(p) = period {
        ep = ep.paced(p);
    }
    // The operator's description, else the generated world's own; inline, its rule-table
    // strategy sets the heuristic's weights directly.
    let description =
        args.env_description.as_deref().or(ep.sim.world().description()).map(String::from);
    // `fare-nostrategy` runs its reasoner without the description (the default weights).
    let description = description.filter(|_| uses_strategy);
    if reasoner == ReasonerMode::None && args.env_description.is_some() {
        tracing::warn!(
            "--env-description has no effect without a reasoner (--reasoner inline|embedded|remote)"
        );
    }
    let mut reasoner_link = ReasonerLink::open(args, zenoh, description.as_deref())?;
    // Everything is checked and open: only now is the output folder made.
    create_out_dir(&args.out)?;
    let mut recorder = args.record.as_deref().map(RunRecorder::create).transpose()?;
    let done = explore(&mut ep, reasoner_link.source(), period, args.quiet, recorder.as_mut())?;
    if let Some(r) = recorder {
        r.finish()?;
    }
    let link_stats = reasoner_link.link_stats();
    drop(reasoner_link);

    let mut summary = RunSummary::from_episode(&ep, seed, done, cfg.node_resolution_m);
    summary.reasoner = reasoner.name().to_string();
    summary.graphs_sent = link_stats.graphs_sent;
    summary.link_bad_messages = link_stats.bad_messages;
    summary.write_json(&args.out.join("metrics.json"))?;
    write_coverage_csv(&ep, &args.out.join("coverage.csv"))?;
    draw_trajectory(&ep, &args.out.join("trajectory.png"))?;
    Ok(summary)
}

/// An environment description short enough for its message.
fn check_description(d: &str) -> Result<()> {
    let max = fare_protocol::validate::MAX_DESCRIPTION_BYTES;
    if d.len() > max {
        return Err(AgentError::DescriptionTooLong { bytes: d.len(), max }.into());
    }
    Ok(())
}

/// Where the run's reasoner paths come from; the link (and, for `embedded`, the reasoner on
/// the same session) lives for the run.
enum ReasonerLink {
    None,
    Inline(InlineReasoner),
    Linked {
        // Stopped before the link closes (fields drop in order).
        _embedded: Option<EmbeddedHandle>,
        link: Link,
    },
}

impl ReasonerLink {
    /// `zenoh` is the session config, for the modes that open one.
    fn open(
        args: &ExploreArgs,
        zenoh: Option<zenoh::Config>,
        description: Option<&str>,
    ) -> Result<Self> {
        let session = match (args.reasoner, zenoh) {
            (ReasonerMode::None, _) => return Ok(Self::None),
            (ReasonerMode::Inline, _) => {
                return Ok(Self::Inline(InlineReasoner::for_environment(description)));
            }
            (_, Some(cfg)) => open_session(cfg)?,
            (_, None) => open_session(zenoh_config(None)?)?,
        };
        let embedded = (args.reasoner == ReasonerMode::Embedded)
            .then(|| start_embedded_reasoner(session.clone()))
            .transpose()?;
        let mut link = Link::open(session, &args.robot_id)?;
        if let Some(d) = description {
            link.set_description(d)?;
        }
        Ok(Self::Linked { _embedded: embedded, link })
    }

    fn source(&mut self) -> Option<&mut dyn GuidanceSource> {
        match self {
            Self::None => None,
            Self::Inline(i) => Some(i),
            Self::Linked { link, .. } => Some(link),
        }
    }

    fn link_stats(&self) -> LinkStats {
        match self {
            Self::Linked { link, .. } => link.stats,
            _ => LinkStats::default(),
        }
    }
}

/// Steps `ep` to its end with a progress bar (plain lines off a terminal, nothing when
/// `quiet`), pacing each decision to `period` if given.
fn explore(
    ep: &mut Episode,
    mut source: Option<&mut dyn GuidanceSource>,
    period: Option<Duration>,
    quiet: bool,
    mut recorder: Option<&mut RunRecorder>,
) -> Result<DoneReason> {
    let plain = !quiet && !std::io::stderr().is_terminal();
    let bar = if quiet || plain { ProgressBar::hidden() } else { ProgressBar::new(1000) };
    let mut tenths_shown = 0;
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {percent:>3}% explored  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let done = loop {
        let t0 = Instant::now();
        let r = match source.as_deref_mut() {
            Some(s) => ep.step_linked(s)?,
            None => ep.step()?,
        };
        let m = ep.sim.metrics();
        bar.set_position((ep.sim.coverage() * 1000.0) as u64);
        bar.set_message(format!(
            "step {}  {:.0} m  {:?}",
            m.steps,
            m.distance_m,
            ep.agent.guidance.mode()
        ));
        let tenths = (ep.sim.coverage() * 10.0).floor() as u32;
        if plain && tenths > tenths_shown {
            tenths_shown = tenths;
            eprintln!(
                "explored {:>3.0} %: step {}, {:.0} m",
                ep.sim.coverage() * 100.0,
                m.steps,
                m.distance_m
            );
        }
        if let Some(rec) = recorder.as_deref_mut() {
            record_step(rec, ep)?;
        }
        if let Some(r) = r {
            break r;
        }
        if let Some(p) = period {
            std::thread::sleep(p.saturating_sub(t0.elapsed()));
        }
    };
    bar.finish_and_clear();
    Ok(done)
}

/// Records the episode's last decision at its simulated time (the robot heading along its
/// last move).
fn record_step(rec: &mut RunRecorder, ep: &Episode) -> Result<()> {
    let t_ns = (ep.sim.metrics().time_s.max(0.0) * 1e9) as u64;
    let pose = ep.sim.pose();
    let goal = ep.trajectory.last().copied();
    let yaw = match ep.trajectory.len() {
        n if n >= 2 => {
            let (a, b) = (ep.trajectory[n - 2], ep.trajectory[n - 1]);
            (b.y - a.y).atan2(b.x - a.x)
        }
        _ => 0.0,
    };
    Ok(rec.decision(&ep.agent, t_ns, pose, yaw, goal)?)
}
