//! `robot-agent explore`: one exploration with a progress bar, then the three output files.

use crate::cli::ExploreArgs;
use crate::episode::Episode;
use crate::error::{Error, Result};
use crate::link::{EmbeddedReasoner, InlineReasoner, Link, zenoh_config};
use crate::planner::PlannerKind;
use crate::report::{RunSummary, draw_trajectory, write_coverage_csv};
use fare_reasoner::service::ServiceConfig;
use indicatif::{ProgressBar, ProgressStyle};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// Runs the exploration described by `args` and writes its outputs.
pub fn run(args: &ExploreArgs) -> Result<RunSummary> {
    let reasoner = args.reasoner.as_str();
    if !matches!(reasoner, "none" | "inline" | "embedded" | "remote") {
        return Err(Error::Link(format!(
            "--reasoner must be inline, embedded, remote or none, got {reasoner:?}"
        )));
    }
    let default_planner = if reasoner == "none" { "rl" } else { "fare" };
    let planner: PlannerKind = args.planner.as_deref().unwrap_or(default_planner).parse()?;
    let period = match args.decision_hz {
        Some(hz) if hz.is_finite() && hz > 0.0 => Some(Duration::from_secs_f64(1.0 / hz)),
        Some(hz) => {
            return Err(Error::Link(format!("--decision-hz must be a positive number, got {hz}")));
        }
        None => None,
    };
    let (world, cfg) = super::world_and_config(&args.world)?;
    let seed = if args.world.world.parse::<fare_sim::generate::WorldKind>().is_ok() {
        args.world.seed
    } else {
        0
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::Output { path: args.out.clone(), message: e.to_string() })?;
    tracing::info!(world = %world.name, planner = %planner, node_resolution_m = cfg.node_resolution_m, "exploring");

    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(1000) };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {percent:>3}% explored  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let mut ep =
        Episode::new(world, &cfg, planner.build_with(&cfg.planner, args.model.as_deref())?);
    // The link (and, for `embedded`, the reasoner on the same session) lives for the run.
    // The operator's description, else the generated world's own; inline, its rule-table
    // strategy sets the heuristic's weights directly.
    let description =
        args.env_description.as_deref().or(ep.sim.world().description()).map(String::from);
    let mut inline =
        (reasoner == "inline").then(|| InlineReasoner::for_environment(description.as_deref()));
    let (mut link, embedded) = match reasoner {
        "none" | "inline" => (None, None),
        _ => {
            let zcfg = zenoh_config(args.zenoh_config.as_deref())?;
            let session = zenoh::open(zcfg)
                .wait()
                .map_err(|e| Error::Link(format!("opening the zenoh session: {e}")))?;
            let embedded = match reasoner {
                "embedded" => {
                    Some(EmbeddedReasoner::start(session.clone(), ServiceConfig::default())?)
                }
                _ => None,
            };
            let mut link = Link::open(session, &args.robot_id)?;
            if let Some(d) = &description {
                link.set_description(d)?;
            }
            (Some(link), embedded)
        }
    };
    if reasoner == "none" && args.env_description.is_some() {
        tracing::warn!(
            "--env-description has no effect without a reasoner (--reasoner inline|embedded|remote)"
        );
    }
    let done = loop {
        let t0 = Instant::now();
        let r = match (link.as_mut(), inline.as_mut()) {
            (Some(l), _) => ep.step_linked(l)?,
            (None, Some(i)) => ep.step_linked(i)?,
            (None, None) => ep.step()?,
        };
        let m = ep.sim.metrics();
        bar.set_position((ep.sim.coverage() * 1000.0) as u64);
        bar.set_message(format!(
            "step {}  {:.0} m  {:?}",
            m.steps,
            m.distance_m,
            ep.agent.guidance.mode()
        ));
        if let Some(r) = r {
            break r;
        }
        if let Some(p) = period {
            std::thread::sleep(p.saturating_sub(t0.elapsed()));
        }
    };
    bar.finish_and_clear();
    let link_stats = link.as_ref().map(|l| l.stats).unwrap_or_default();
    drop(embedded);
    drop(link);

    let mut summary = RunSummary::from_episode(&ep, seed, done, cfg.node_resolution_m);
    summary.reasoner = reasoner.to_string();
    summary.graphs_sent = link_stats.graphs_sent;
    summary.link_bad_messages = link_stats.bad_messages;
    summary.write_json(&args.out.join("metrics.json"))?;
    write_coverage_csv(&ep, &args.out.join("coverage.csv"))?;
    draw_trajectory(&ep, &args.out.join("trajectory.png"))?;
    Ok(summary)
}
