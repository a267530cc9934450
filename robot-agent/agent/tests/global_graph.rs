//! The global belief graph: connected, covers every frontier, stable ids, top-k by Q(c).

use crate::util::{episode, random_world};
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_sim::generate::{WorldKind, WorldSize};
use proptest::prelude::*;

fn explored(mut ep: Episode, steps: usize) -> Episode {
    for _ in 0..steps {
        if ep.step().unwrap().is_some() {
            break;
        }
    }
    let scans = ep.pending_scans().to_vec();
    ep.agent.decide(&scans, std::time::Duration::ZERO);
    ep.agent.refresh_global();
    ep
}

fn check_invariants(ep: &Episode, top_k: usize) -> Result<(), TestCaseError> {
    let a = &ep.agent.model;
    let g = a.global.current().expect("global graph");
    prop_assert!(g.is_connected(), "global graph split apart");
    prop_assert!(g.nodes.len() <= top_k.max(1));
    prop_assert!(g.analysis.kept.len() == g.nodes.len().min(g.analysis.kept.len()));
    // Every G_t viewpoint, so every frontier-bearing one, is in exactly one global node.
    let members: usize = g.nodes.iter().map(|n| n.members.len()).sum();
    prop_assert_eq!(members, g.analysis.nodes.len());
    for (i, n) in a.graph.nodes().iter().enumerate() {
        let id = fare_agent::graph::NodeId(i as u32);
        if n.active && a.paths.reachable(id) {
            prop_assert!(
                g.node_of(id).is_some(),
                "viewpoint {i} (utility {}) in no global node",
                a.utility.value(id)
            );
        }
    }
    // The robot's node holds the robot; utilities are member sums; costs are real paths.
    prop_assert_eq!(g.node_of(a.robot()).map(|n| n.id), Some(g.robot));
    for n in &g.nodes {
        let u: u32 = n.members.iter().map(|&m| a.utility.value(m)).sum();
        prop_assert_eq!(n.utility, u);
        prop_assert_eq!(n.explored, u == 0);
        prop_assert!(n.members.contains(&n.viewpoint));
    }
    for e in &g.edges {
        let (na, nb) = (g.node(e.a).unwrap(), g.node(e.b).unwrap());
        prop_assert!(e.a < e.b);
        prop_assert!(e.cost_m.is_finite() && e.cost_m + 1e-9 >= na.pos.distance(nb.pos));
    }
    // Kept communities are the top k by Q(c).
    let terms = &g.analysis.terms;
    let min_kept = g.analysis.kept.iter().map(|&c| terms[c].q).fold(f64::INFINITY, f64::min);
    for (c, t) in terms.iter().enumerate() {
        if !g.analysis.kept.contains(&c) {
            prop_assert!(
                t.q <= min_kept,
                "pruned community {c} has Q(c) {} above a kept one {min_kept}",
                t.q
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn global_graph_invariants_hold_on_random_worlds(seed in 0u64..10_000, steps in 1usize..80, top_k in 1usize..20) {
        let mut cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
        cfg.communities.top_k = top_k;
        let ep = explored(Episode::new(random_world(seed), &cfg, PlannerKind::Greedy.build().unwrap()), steps);
        check_invariants(&ep, top_k)?;
    }
}

#[test]
fn global_graph_invariants_hold_on_every_world() {
    for kind in WorldKind::ALL {
        let ep = explored(episode(kind, WorldSize::Medium, 2, PlannerKind::Greedy), 200);
        check_invariants(&ep, 16).unwrap();
    }
}

#[test]
fn ids_are_stable_across_a_refresh_that_changes_nothing() {
    let mut ep =
        explored(episode(WorldKind::Warehouse, WorldSize::Medium, 1, PlannerKind::Nearest), 150);
    let before = ep.agent.model.global.current().unwrap().clone();
    ep.agent.refresh_global();
    let after = ep.agent.model.global.current().unwrap();
    assert_eq!(&before.nodes, &after.nodes);
    assert_eq!(&before.edges, &after.edges);
    assert_eq!(before.robot, after.robot);
}

#[test]
fn ids_persist_while_communities_persist() {
    // After a few more decisions most communities are still there, and keep their ids.
    let ep = explored(episode(WorldKind::Indoor, WorldSize::Medium, 1, PlannerKind::Greedy), 250);
    let before = ep.agent.model.global.current().unwrap().clone();
    let ep2 = explored(ep, 3);
    let after = ep2.agent.model.global.current().unwrap().clone();
    let mut kept_ids = 0;
    for n in &before.nodes {
        // The node in `after` holding most of n's members should carry n's id.
        let mut best = None;
        for m in &after.nodes {
            let shared = n.members.iter().filter(|v| m.members.binary_search(v).is_ok()).count();
            if best.is_none_or(|(s, _)| shared > s) {
                best = Some((shared, m.id));
            }
        }
        if best.is_some_and(|(s, id)| s * 2 > n.members.len() && id == n.id) {
            kept_ids += 1;
        }
    }
    assert!(
        kept_ids * 4 >= before.nodes.len() * 3,
        "only {kept_ids} of {} ids survived",
        before.nodes.len()
    );
}

#[test]
fn past_incremental_from_refreshes_update_the_partition_and_new_viewpoints_join_between() {
    use fare_agent::communities::{DEFAULT_THRESHOLD, louvain_with_threshold, total_modularity};
    use fare_agent::graph::NodeId;
    for kind in WorldKind::ALL {
        let mut cfg = AgentConfig::embedded(ConfigBase::from(kind)).unwrap();
        cfg.communities.incremental_from = 300;
        let world = fare_sim::generate::generate(kind, WorldSize::Medium, 4).unwrap();
        let mut ep = Episode::new(world, &cfg, PlannerKind::Greedy.build().unwrap());
        let (mut updated, mut last, mut worst) = (0, 0, f64::INFINITY);
        for step in 0..400 {
            if ep.step().unwrap().is_some() {
                break;
            }
            let m = &ep.agent.model;
            let Some(g) = m.global.current() else { continue };
            // Between refreshes too (past the threshold: below it the next refresh comes within
            // `refresh_interval` decisions), every viewpoint the robot can reach is in a global
            // node, whose members stay sorted.
            let joined = m.paths.reachable_count() >= 300;
            for (i, n) in m.graph.nodes().iter().enumerate().filter(|_| joined) {
                let id = NodeId(i as u32);
                if n.active && m.paths.reachable(id) {
                    assert!(g.node_of(id).is_some(), "{kind:?} decision {step}: {id:?} in no node");
                }
            }
            for n in &g.nodes {
                assert!(n.members.windows(2).all(|w| w[0] < w[1]));
            }
            // A refresh past the threshold updated the last partition: within 1 % of the
            // modularity of a plain Louvain run on the same G_t.
            if m.global.refreshes() != last {
                last = m.global.refreshes();
                let a = &g.analysis;
                if a.nodes.len() >= 300 && last > 1 {
                    let full = louvain_with_threshold(&a.adjacency, 0, DEFAULT_THRESHOLD);
                    let ratio = a.modularity / total_modularity(&a.adjacency, &full);
                    worst = worst.min(ratio);
                    updated += 1;
                }
            }
        }
        assert!(updated >= 3, "{kind:?}: {updated} updated refreshes");
        assert!(worst >= 0.99, "{kind:?}: modularity down to {worst:.4} of a full run");
        eprintln!("{kind:?}: {updated} updated refreshes, modularity ≥ {worst:.4} of a full run");
    }
}
