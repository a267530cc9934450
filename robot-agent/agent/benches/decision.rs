//! One decision cycle (scan integration → frontiers → graph → utility → paths → global
//! graph → planner), measured midway through an exploration (50 % explored) of generated
//! indoor and forest worlds of 80 × 60, 130 × 100, 260 × 200 and 400 × 300 m: how the cost
//! of a decision grows with the map.
//!
//! `cargo bench -p fare-agent --bench decision` (`-- decision_cycle/forest` for one kind;
//! the 400 × 300 m worlds take a few minutes to explore halfway before they are measured).
//!
//! The agent is cloned outside the timed section, so each sample is exactly one `decide` on
//! the scans of the last move. Before each size it prints the stages of that decision and, for
//! the communities (updated from the last refresh once G_t is past
//! `communities.incremental_from`), their modularity against a full Louvain run on the same
//! graph.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use fare_agent::communities::{louvain, total_modularity};
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_sim::generate::{WorldKind, WorldSize, generate};
use std::hint::black_box;

/// Runs greedy exploration of the `kind` world of `size` (seed 1) until half the reachable
/// area is known.
fn midway(kind: WorldKind, size: WorldSize) -> Episode {
    let world = generate(kind, size, 1).expect("world");
    let base = ConfigBase::for_world(world.kind);
    let cfg = AgentConfig::embedded(base).expect("embedded config");
    let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
    while ep.sim.coverage() < 0.5 {
        if ep.step().expect("step").is_some() {
            break;
        }
    }
    ep
}

fn decision_cycle(c: &mut Criterion) {
    let mut group = c.benchmark_group("decision_cycle");
    let sizes = [(80.0, 60.0), (130.0, 100.0), (260.0, 200.0), (400.0, 300.0)];
    for kind in [WorldKind::Indoor, WorldKind::Forest] {
        for (w, h) in sizes {
            let size = WorldSize::Custom { width_m: w, height_m: h };
            let name = format!("{}_{w}x{h}", kind.name());
            let ep = midway(kind, size);
            eprintln!(
                "{name}: {} active nodes, {} edges, {} frontier cells, {} pending scans at {:.0}% explored",
                ep.agent.model.graph.active_count(),
                ep.agent.model.graph.edge_count(),
                ep.agent.model.frontiers.cell_count(),
                ep.pending_scans().len(),
                ep.sim.coverage() * 100.0
            );
            // The communities of a large G_t are updated from the last refresh: check them
            // against a full Louvain run on the same graph.
            let mut check = ep.agent.clone();
            check.refresh_global();
            let a = &check.model.global.current().expect("a global graph midway").analysis;
            let full = louvain(&a.adjacency, 0);
            eprintln!(
                "{name}: G_t of {} viewpoints, modularity {:.4} against {:.4} of a full Louvain run ({:.2} %)",
                a.nodes.len(),
                a.modularity,
                total_modularity(&a.adjacency, &full),
                100.0 * a.modularity / total_modularity(&a.adjacency, &full)
            );
            let scans = ep.pending_scans().to_vec();
            // One untimed run of the measured decision, by stage: a snapshot that lands on a
            // global refresh (Louvain) costs far more than an ordinary decision.
            let t = ep.agent.clone().decide(&scans, std::time::Duration::ZERO).timings;
            eprintln!(
                "{name}: stages (ms) mapping {:.2}, graph {:.2}, utility {:.2}, paths {:.2}, communities {:.2}, planning {:.2}",
                t.mapping_ms, t.graph_ms, t.utility_ms, t.paths_ms, t.communities_ms, t.planning_ms
            );
            group.bench_function(&name, |b| {
                // The agent is returned so that dropping it happens outside the timed section.
                b.iter_batched(
                    || ep.agent.clone(),
                    |mut agent| {
                        let d = agent.decide(&scans, std::time::Duration::ZERO);
                        (agent, black_box(d))
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();
}

/// One full rebuild of the global belief graph (Louvain on all of G_t, top-k, merge, edge
/// costs) on the 130 m × 100 m indoor world midway; per decision it is amortised over the
/// refresh interval (see `global_refreshes` / `steps` in an explore run's metrics.json).
fn global_refresh(c: &mut Criterion) {
    let mut ep = midway(WorldKind::Indoor, WorldSize::Large);
    let scans = ep.pending_scans().to_vec();
    ep.agent.decide(&scans, std::time::Duration::ZERO);
    eprintln!("global_refresh: G_t of {} viewpoints", ep.agent.model.paths.reachable_count());
    c.bench_function("global_refresh/indoor_130x100", |b| {
        b.iter_batched(
            || ep.agent.clone(),
            |mut agent| {
                agent.refresh_global();
                agent
            },
            BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, decision_cycle, global_refresh);
criterion_main!(benches);
