//! `robot-agent explore`: one exploration with a progress bar, then the three output files.

use crate::cli::ExploreArgs;
use crate::episode::Episode;
use crate::error::{Error, Result};
use crate::planner::PlannerKind;
use crate::report::{RunSummary, draw_trajectory, write_coverage_csv};
use indicatif::{ProgressBar, ProgressStyle};

/// Runs the exploration described by `args` and writes its outputs.
pub fn run(args: &ExploreArgs) -> Result<RunSummary> {
    let planner: PlannerKind = args.planner.parse()?;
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
    let mut ep = Episode::new(world, &cfg, planner.build());
    let done = ep.run(|ep| {
        let m = ep.sim.metrics();
        bar.set_position((ep.sim.coverage() * 1000.0) as u64);
        bar.set_message(format!("step {}  {:.0} m", m.steps, m.distance_m));
    })?;
    bar.finish_and_clear();

    let summary = RunSummary::from_episode(&ep, seed, done, cfg.node_resolution_m);
    summary.write_json(&args.out.join("metrics.json"))?;
    write_coverage_csv(&ep, &args.out.join("coverage.csv"))?;
    draw_trajectory(&ep, &args.out.join("trajectory.png"))?;
    Ok(summary)
}
