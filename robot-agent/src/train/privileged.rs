//! What only the critics see during training: ground truth (cao2024deep's privileged critic).
//!
//! The actor sees the belief; the twin critics of discrete SAC also see, for each node of the
//! local graph, how much of the *true* free space near it is still unknown, and how much of
//! the whole map is. With that, the long-horizon value of a move ("this branch still hides a
//! room", "the map is nearly done") is a function of the critic's input instead of something
//! it must guess from frontier shapes. Only the actor ships: these features are never an
//! input of a planner's decision.

use fare_agent::graph::NodeId;
use fare_agent::world_model::PlanView;
use fare_sim::{CellIndex, GridSpec, World};
use std::sync::Arc;

/// Privileged features per node.
pub const PRIVILEGED_FEATURES: usize = 2;
/// Unknown true-free cells within range are divided by this (a disk of 6.4 m at 0.4 m holds
/// ≈ 800 cells).
const HIDDEN_SCALE: f32 = 200.0;

/// The ground truth a training episode's critics read.
#[derive(Debug, Clone)]
pub struct Privileged {
    spec: GridSpec,
    free: Arc<[bool]>,
    range_m: f64,
    /// Truth-free cells as belief cells, made on the first call (the belief's geometry is
    /// known then).
    free_in_belief: Option<Arc<[CellIndex]>>,
}

impl Privileged {
    /// The truth of `world`; node features count cells within `range_m` of a node.
    pub fn new(world: &World, range_m: f64) -> Self {
        let g = &world.grid;
        let free: Vec<bool> = (0..g.cells.len()).map(|i| !g.is_occupied_at(i)).collect();
        Self { spec: g.spec, free: free.into(), range_m, free_in_belief: None }
    }

    fn truth_free_at(&self, belief: &GridSpec, c: CellIndex) -> bool {
        let t = self.spec.cell_at(belief.center(c));
        self.spec.index(t).is_some_and(|i| self.free[i])
    }

    /// `MAX_NODES × PRIVILEGED_FEATURES` features of `local` (local index order, padding
    /// rows zero): the true free cells within range of the node that the belief has not seen
    /// (scaled), and the share of the whole map's true free cells not yet seen.
    pub fn features(&mut self, view: &PlanView<'_>, local: &[NodeId], rows: usize) -> Vec<f32> {
        let bspec = *view.belief.spec();
        if self.free_in_belief.is_none() {
            let cells: Vec<CellIndex> = (0..bspec.len())
                .map(|i| bspec.cell_of_index(i))
                .filter(|&c| self.truth_free_at(&bspec, c))
                .collect();
            self.free_in_belief = Some(cells.into());
        }
        let all = self.free_in_belief.as_deref().unwrap_or(&[]);
        let hidden = all.iter().filter(|&&c| view.belief.is_unknown(c)).count();
        let share = hidden as f32 / all.len().max(1) as f32;
        let r = (self.range_m / bspec.resolution_m).ceil() as i64;
        let r2 = (self.range_m / bspec.resolution_m).powi(2);
        let mut out = vec![0f32; rows * PRIVILEGED_FEATURES];
        for (i, &n) in local.iter().take(rows).enumerate() {
            let c = bspec.cell_at(view.graph.node(n).pos);
            let mut count = 0usize;
            for dy in -r..=r {
                for dx in -r..=r {
                    if (dx * dx + dy * dy) as f64 > r2 {
                        continue;
                    }
                    let q = CellIndex { x: c.x + dx, y: c.y + dy };
                    if bspec.contains(q)
                        && view.belief.is_unknown(q)
                        && self.truth_free_at(&bspec, q)
                    {
                        count += 1;
                    }
                }
            }
            out[i * PRIVILEGED_FEATURES] = (count as f32 / HIDDEN_SCALE).min(4.0);
            out[i * PRIVILEGED_FEATURES + 1] = share;
        }
        out
    }
}
