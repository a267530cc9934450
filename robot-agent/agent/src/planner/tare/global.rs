//! TARE's global level: the unexplored space beyond the local horizon, summarised by coarse
//! grid cells that hold frontier viewpoints, and an open tour of those cells from the robot.
//!
//! Each cell is represented by its frontier viewpoint nearest the robot by path. The tour's
//! legs are path lengths on the viewpoint graph (TARE's keypose-graph shortest paths,
//! `grid_world.cpp`), or straight lines between representatives as an ablation.

use super::in_square;
use crate::graph::NodeId;
use crate::graph::paths::distances_within;
use crate::world_model::PlanView;
use fare_reasoner::tour::{TourCosts, open_tour};
use fare_sim::Point2;
use std::collections::BTreeMap;

/// Representatives of the cells of side `cell_m` (grid anchored at the world origin) that hold
/// frontier viewpoints outside the horizon square of side `horizon_m` centred on `centre`,
/// with their path length from the robot, in cell order.
pub fn cell_representatives(
    view: &PlanView<'_>,
    centre: Point2,
    horizon_m: f64,
    cell_m: f64,
) -> Vec<(NodeId, f64)> {
    let mut cells: BTreeMap<(i64, i64), (NodeId, f64)> = BTreeMap::new();
    for (n, _, d) in view.frontier_nodes() {
        let p = view.graph.node(n).pos;
        if in_square(centre, horizon_m, p) {
            continue;
        }
        let key = ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64);
        let e = cells.entry(key).or_insert((n, d));
        if d < e.1 {
            *e = (n, d);
        }
    }
    cells.into_values().collect()
}

/// The open tour from the robot through `reps` (from [`cell_representatives`]), as indices
/// into `reps`: legs by graph path length when `path_costs`, else by straight line.
pub fn global_tour(view: &PlanView<'_>, reps: &[(NodeId, f64)], path_costs: bool) -> Vec<usize> {
    let nodes: Vec<NodeId> = reps.iter().map(|r| r.0).collect();
    let rows = global_legs(view, &nodes, path_costs);
    let costs =
        TourCosts::new(reps.iter().map(|r| r.1).collect(), |i, j| rows[i][j].min(rows[j][i]), None);
    open_tour(&costs)
}

/// Leg costs between `nodes`, `rows[i][j]` from `nodes[i]` to `nodes[j]`: graph path length
/// (`INFINITY` when unreachable) when `path_costs`, else straight-line distance.
pub fn global_legs(view: &PlanView<'_>, nodes: &[NodeId], path_costs: bool) -> Vec<Vec<f64>> {
    if path_costs {
        nodes
            .iter()
            .map(|&a| {
                distances_within(view.graph, a, nodes, |_| true)
                    .into_iter()
                    .map(|d| d.unwrap_or(f64::INFINITY))
                    .collect()
            })
            .collect()
    } else {
        let pos = |n: NodeId| view.graph.node(n).pos;
        nodes.iter().map(|&a| nodes.iter().map(|&b| pos(a).distance(pos(b))).collect()).collect()
    }
}
