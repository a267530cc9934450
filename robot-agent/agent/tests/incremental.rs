//! The incremental updates (frontiers, graph, utility) equal a recomputation from scratch.

use crate::util::{episode, random_world};
use fare_agent::belief::frontier::is_frontier;
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::graph::{Utility, ViewpointGraph};
use fare_agent::planner::PlannerKind;
use fare_sim::generate::{WorldKind, WorldSize};

/// Checks frontiers, utility and the graph of `ep` against brute force.
fn assert_matches_brute_force(ep: &Episode, what: &str) {
    let a = &ep.agent.model;
    let spec = *a.belief.spec();
    // Frontier cells are exactly the free cells with an unknown 8-neighbour.
    let mut n = 0;
    for i in 0..spec.len() {
        let c = spec.cell_of_index(i);
        assert_eq!(
            a.frontiers.is_frontier_cell(c),
            is_frontier(&a.belief, c),
            "{what}: frontier at {c:?}"
        );
        n += is_frontier(&a.belief, c) as usize;
    }
    assert_eq!(a.frontiers.cell_count(), n);
    // Utility equals a full recount.
    let brute = Utility::brute_force_raw(&a.graph, &a.belief, &a.frontiers, a.utility.range_m());
    for (i, want) in brute.iter().enumerate() {
        let id = fare_agent::graph::NodeId(i as u32);
        assert_eq!(a.utility.raw(id), *want, "{what}: utility of node {i}");
    }
    // The graph equals one built in a single update over the whole map (same node set,
    // same edges), so no change was missed.
    let mut fresh = ViewpointGraph::new(spec, a.graph.stride() as u32);
    fresh.add_extra_node(a.graph.node(fare_agent::graph::NodeId(0)).pos);
    let all = fare_agent::belief::CellBox::covering(&spec);
    fresh.update(&a.belief, &all);
    let key = |g: &ViewpointGraph| {
        let mut e: Vec<_> = g
            .edges()
            .map(|(u, v, _)| {
                let (a, b) = (g.node(u).cell, g.node(v).cell);
                if a < b { (a, b) } else { (b, a) }
            })
            .collect();
        e.sort();
        e
    };
    // The robot's own node is pinned where it stands; unpinned it goes where a fresh build
    // puts it.
    let mut g = a.graph.clone();
    g.pin(None);
    g.update(&a.belief, &fare_agent::belief::CellBox::EMPTY);
    assert_eq!(key(&fresh), key(&g), "{what}: edges differ from a fresh build");
    assert_eq!(fresh.active_count(), g.active_count(), "{what}: node count");
}

#[test]
fn incremental_state_matches_brute_force_along_explorations() {
    for (kind, planner) in [
        (WorldKind::Indoor, PlannerKind::Greedy),
        (WorldKind::Forest, PlannerKind::Nearest),
        (WorldKind::Warehouse, PlannerKind::Greedy),
    ] {
        let mut ep = episode(kind, WorldSize::Small, 3, planner);
        for step in 0..120 {
            if ep.step().unwrap().is_some() {
                break;
            }
            if step % 20 == 0 {
                // The agent integrates scans at the start of a decision, so compare right after one.
                assert_matches_brute_force(&ep, &format!("{kind} step {step}"));
            }
        }
    }
}

#[test]
fn incremental_state_matches_brute_force_on_random_worlds_and_resolutions() {
    for seed in 0..6u64 {
        let mut cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
        cfg.node_resolution_m = [0.4, 0.8, 1.2, 1.6, 2.0, 2.8][seed as usize];
        let mut ep = Episode::new(random_world(seed), &cfg, PlannerKind::Nearest.build().unwrap());
        for _ in 0..25 {
            if ep.step().unwrap().is_some() {
                break;
            }
        }
        assert_matches_brute_force(&ep, &format!("random world {seed}"));
    }
}
