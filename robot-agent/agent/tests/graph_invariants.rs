//! What must always hold of the belief and the viewpoint graph, over random worlds.

use crate::util::random_world;
use fare_agent::belief::CellState;
use fare_agent::config::{AgentConfig, ConfigBase};
use fare_agent::episode::Episode;
use fare_agent::planner::PlannerKind;
use fare_sim::grid::{first_blocking, trace_segment};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn no_edge_crosses_an_occupied_or_unknown_cell(seed in 0u64..10_000, steps in 1usize..60, node_res in 0.4f64..2.4, greedy: bool) {
        let mut cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
        cfg.node_resolution_m = node_res;
        let planner = if greedy { PlannerKind::Greedy } else { PlannerKind::Nearest };
        let mut ep = Episode::new(random_world(seed), &cfg, planner.build().unwrap());
        for _ in 0..steps {
            if ep.step().unwrap().is_some() {
                break;
            }
        }
        let a = &ep.agent.model;
        let spec = *a.belief.spec();
        for (u, v, len) in a.graph.edges() {
            let (pu, pv) = (a.graph.node(u).pos, a.graph.node(v).pos);
            prop_assert!((pu.distance(pv) - len).abs() < 1e-9);
            prop_assert!(a.graph.node(u).active && a.graph.node(v).active);
            // Every cell it touches is known free, except one of the two beside an exact corner
            // (motion passes a corner through either side).
            let blocked = first_blocking(&spec, pu, pv, |c| a.belief.state(c) == CellState::Free);
            prop_assert!(blocked.is_none(), "edge {:?}-{:?} crosses {:?}", u, v, blocked);
            for s in trace_segment(&spec, pu, pv).filter(|s| !s.beside_corner) {
                prop_assert_eq!(a.belief.state(s.cell), CellState::Free);
            }
            // 5 × 5 lattice neighbourhood: at most two lattice steps per axis, plus less than
            // a step of snapping within the blocks (stride − 1 cells); half a step more from an
            // extra node, which joins the neighbourhood of its nearest lattice point.
            let step = a.graph.stride() as f64 * spec.resolution_m;
            let lattice = a.graph.node(u).lattice.is_some() && a.graph.node(v).lattice.is_some();
            let per_axis = 3.0 * step - spec.resolution_m;
            let max = if lattice { per_axis * 2f64.sqrt() } else { (per_axis + 0.5 * step) * 2f64.sqrt() + spec.resolution_m };
            prop_assert!(len <= max + 1e-9, "edge of {len} m");
        }
        // The belief never claims more than the ground truth: known free is free, known
        // occupied is occupied, and only observed cells are known (the simulator may have
        // observed more: the scans of the last move are integrated by the next decision).
        let gt = &ep.sim.world().grid;
        for (i, s) in a.belief.cells().iter().enumerate() {
            match s {
                CellState::Free => prop_assert!(gt.cells[i] == fare_sim::Truth::Free && ep.sim.observed()[i]),
                CellState::Occupied => prop_assert!(gt.cells[i] != fare_sim::Truth::Free && ep.sim.observed()[i]),
                CellState::Unknown => {}
            }
        }
        // Every node stands on known free space.
        for n in a.graph.nodes().iter().filter(|n| n.active) {
            prop_assert_eq!(a.belief.state(n.cell), CellState::Free);
        }
    }
}
