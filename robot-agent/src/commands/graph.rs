//! `robot-agent graph`: explore S decisions with the greedy planner, then export G_t, its
//! communities and the global graph (`graph.json`, `communities.png`).

use super::create_out_dir;
use crate::cli::GraphArgs;
use crate::error::{Error, Result};
use crate::report::draw_communities;
use crate::report::graph_json::GraphExport;
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_agent::scenario::Scenario;

/// Runs the command; returns what was written to `graph.json`.
pub fn run(args: &GraphArgs) -> Result<GraphExport> {
    let spec = args.world.spec()?;
    let Scenario { world, config } = spec.build()?;
    create_out_dir(&args.out)?;
    let name = world.name.clone();
    let mut ep = Episode::new(world, &config, PlannerKind::Greedy.build()?);
    while ep.sim.metrics().steps < args.steps {
        if ep.step()?.is_some() {
            break;
        }
    }
    // Integrate the last move and rebuild the global graph on exactly this G_t.
    let scans = ep.pending_scans().to_vec();
    let now = ep.now();
    let agent = &mut ep.agent;
    agent.decide(&scans, now);
    agent.refresh_global();
    let global = agent.model.global.current().ok_or_else(|| {
        Error::write(args.out.join("graph.json"), "no global graph: G_t is still empty")
    })?;
    let export = GraphExport::new(&name, args.world.seed, ep.sim.metrics().steps, agent, global);
    export.write(&args.out.join("graph.json"))?;
    draw_communities(agent, global, &args.out.join("communities.png"))?;
    Ok(export)
}
