//! Frontiers: known-free cells with an unknown cell among their 8 neighbours, down-sampled to
//! at most one point per `block × block` cells (the point is the block's first frontier cell
//! in row-major order, so it is itself a frontier cell).
//!
//! Only cells within one cell of a changed cell can change frontier status, so an update costs
//! in proportion to what the last scans revealed, not to the map size.

use super::grid::{BeliefGrid, CellState};
use super::update::ChangeSet;
use fare_sim::{CellIndex, GridSpec};

/// Whether `c` is a frontier cell of `belief`: free, with an unknown 8-neighbour on the grid
/// that is open to it — a diagonal neighbour behind a closed corner (both cells beside the
/// corner occupied) can be neither seen nor entered from `c`, so it does not count.
pub fn is_frontier(belief: &BeliefGrid, c: CellIndex) -> bool {
    let occupied =
        |dx: i64, dy: i64| belief.state(CellIndex::new(c.x + dx, c.y + dy)) == CellState::Occupied;
    belief.state(c) == CellState::Free
        && (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                (dx, dy) != (0, 0)
                    && belief.is_unknown(CellIndex::new(c.x + dx, c.y + dy))
                    && !(dx != 0 && dy != 0 && occupied(dx, 0) && occupied(0, dy))
            })
        })
}

/// Frontier cells and their down-sampled points, kept up to date incrementally.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierMap {
    spec: GridSpec,
    block: i64,
    blocks_w: i64,
    frontier: Vec<bool>,
    count: usize,
    /// Per block: its representative frontier cell, if it has any frontier cell.
    points: Vec<Option<CellIndex>>,
}

impl FrontierMap {
    /// An empty frontier map; `block` is the down-sampling size in cells (≥ 1).
    pub fn new(spec: GridSpec, block: u32) -> Self {
        let block = block.max(1) as i64;
        let blocks_w = (spec.width as i64 + block - 1) / block;
        let blocks_h = (spec.height as i64 + block - 1) / block;
        Self {
            frontier: vec![false; spec.len()],
            points: vec![None; (blocks_w * blocks_h) as usize],
            spec,
            block,
            blocks_w,
            count: 0,
        }
    }

    /// The frontier map of `belief` built from scratch (after the belief moved onto a new
    /// geometry), with this map's block size.
    pub fn rebuilt(&self, belief: &BeliefGrid) -> Self {
        let mut out = Self::new(*belief.spec(), self.block as u32);
        let spec = out.spec;
        for i in 0..spec.len() {
            let c = spec.cell_of_index(i);
            if is_frontier(belief, c) {
                out.frontier[i] = true;
                out.count += 1;
            }
        }
        let blocks_h = out.points.len() as i64 / out.blocks_w.max(1);
        for by in 0..blocks_h {
            for bx in 0..out.blocks_w {
                out.refresh_block(bx, by);
            }
        }
        out
    }

    /// Down-sampling block size, cells.
    pub fn block(&self) -> i64 {
        self.block
    }

    /// Number of frontier cells.
    pub fn cell_count(&self) -> usize {
        self.count
    }

    /// Whether `c` is currently a frontier cell.
    pub fn is_frontier_cell(&self, c: CellIndex) -> bool {
        self.spec.index(c).is_some_and(|i| self.frontier[i])
    }

    /// Re-evaluates the cells around `changes`; returns the blocks whose point changed, as
    /// (block x, block y).
    pub fn update(&mut self, belief: &BeliefGrid, changes: &ChangeSet) -> Vec<(i64, i64)> {
        let mut dirty_blocks = Vec::new();
        for &c in &changes.cells {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let n = CellIndex::new(c.x + dx, c.y + dy);
                    let Some(i) = self.spec.index(n) else { continue };
                    let f = is_frontier(belief, n);
                    if f != self.frontier[i] {
                        self.frontier[i] = f;
                        if f {
                            self.count += 1
                        } else {
                            self.count -= 1
                        }
                        dirty_blocks.push((n.x.div_euclid(self.block), n.y.div_euclid(self.block)));
                    }
                }
            }
        }
        dirty_blocks.sort_unstable();
        dirty_blocks.dedup();
        dirty_blocks.retain(|&(bx, by)| self.refresh_block(bx, by));
        dirty_blocks
    }

    /// Recomputes a block's point; returns whether it changed.
    fn refresh_block(&mut self, bx: i64, by: i64) -> bool {
        let mut rep = None;
        'scan: for y in by * self.block..(by + 1) * self.block {
            for x in bx * self.block..(bx + 1) * self.block {
                if self.is_frontier_cell(CellIndex::new(x, y)) {
                    rep = Some(CellIndex::new(x, y));
                    break 'scan;
                }
            }
        }
        let slot = &mut self.points[(by * self.blocks_w + bx) as usize];
        let changed = *slot != rep;
        *slot = rep;
        changed
    }

    /// Down-sampled frontier points whose block overlaps the square of `radius_cells` around
    /// `center` (callers filter by exact distance).
    pub fn points_near(
        &self,
        center: CellIndex,
        radius_cells: i64,
    ) -> impl Iterator<Item = CellIndex> + '_ {
        let b = self.block;
        let blocks_h = self.points.len() as i64 / self.blocks_w;
        let (bx0, bx1) = (
            ((center.x - radius_cells).div_euclid(b)).max(0),
            ((center.x + radius_cells).div_euclid(b)).min(self.blocks_w - 1),
        );
        let (by0, by1) = (
            ((center.y - radius_cells).div_euclid(b)).max(0),
            ((center.y + radius_cells).div_euclid(b)).min(blocks_h - 1),
        );
        (by0..=by1).flat_map(move |by| {
            (bx0..=bx1).filter_map(move |bx| self.points[(by * self.blocks_w + bx) as usize])
        })
    }

    /// Every down-sampled frontier point.
    pub fn points(&self) -> impl Iterator<Item = CellIndex> + '_ {
        self.points.iter().flatten().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fare_sim::Point2;

    #[test]
    fn frontier_is_free_next_to_unknown() {
        let spec = GridSpec { width: 6, height: 6, resolution_m: 1.0, origin: Point2::default() };
        let mut b = BeliefGrid::new(spec);
        let mut ch = ChangeSet::default();
        for y in 0..6 {
            for x in 0..3 {
                b.set(CellIndex::new(x, y), CellState::Free);
                ch.cells.push(CellIndex::new(x, y));
            }
        }
        b.set(CellIndex::new(2, 0), CellState::Occupied);
        let mut f = FrontierMap::new(spec, 2);
        f.update(&b, &ch);
        let cells: Vec<_> = (0..6).filter(|&y| f.is_frontier_cell(CellIndex::new(2, y))).collect();
        assert_eq!(cells, vec![1, 2, 3, 4, 5]);
        assert_eq!(f.cell_count(), 5);
        assert!(!f.is_frontier_cell(CellIndex::new(1, 3)));
        assert_eq!(f.points().count(), 3);
    }
}
