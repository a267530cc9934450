//! `robot-agent graph`: explore S decisions with the greedy planner, then export G_t, its
//! communities and the global graph (`graph.json`, `communities.png`).

use crate::cli::GraphArgs;
use crate::episode::Episode;
use crate::error::{Error, Result};
use crate::planner::PlannerKind;
use crate::report::draw_communities;
use crate::report::graph_json::GraphExport;

/// Runs the command; returns what was written to `graph.json`.
pub fn run(args: &GraphArgs) -> Result<GraphExport> {
    let (world, cfg) = super::world_and_config(&args.world)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::Output { path: args.out.clone(), message: e.to_string() })?;
    let name = world.name.clone();
    let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build()?);
    while ep.sim.metrics().steps < args.steps {
        if ep.step()?.is_some() {
            break;
        }
    }
    // Integrate the last move and rebuild the global graph on exactly this G_t.
    let scans = ep.pending_scans().to_vec();
    let agent = &mut ep.agent;
    agent.decide(&scans);
    agent.refresh_global();
    let global = agent.global.current().ok_or_else(|| Error::Output {
        path: args.out.clone(),
        message: "no global graph".into(),
    })?;
    let export = GraphExport::new(&name, args.world.seed, ep.sim.metrics().steps, agent, global);
    export.write(&args.out.join("graph.json"))?;
    draw_communities(agent, global, &args.out.join("communities.png"))?;
    Ok(export)
}
