//! Bridges: viewpoints where the lattice misses what the body can reach.
//!
//! The lattice puts one viewpoint per block and joins viewpoints by straight edges, so a
//! frontier can lie where the body can walk (a 4-connected walk of passable cells, the
//! simulator's and the reachable area's rule) but no viewpoint reaches or sees it: a gap
//! between furniture specks that no straight edge threads, a door whose only free cells lie
//! off every node's line of sight. When no reachable viewpoint is worth anything, the episode
//! would end there. Before it does, [`find`] walks the belief from the robot's cell, cell by
//! cell, to the nearest passable cell that sees a frontier cell from close by
//! ([`NEAR_M`]), and returns the walk pulled taut into straight, passable legs short enough
//! for the graph to join: the viewpoint graph gets a node at each leg's end
//! ([`ViewpointGraph::add_extra_node`](super::ViewpointGraph::add_extra_node)), and the last
//! one is worth a visit until the robot stands on it ([`Utility::promise`](super::Utility::promise)).
//! So `no_utility` means that no frontier cell the footprint can walk up to is left.

use super::edge_check::{segment_is_free, segment_is_passable};
use crate::belief::{BeliefGrid, FrontierMap};
use fare_sim::CellIndex;
use std::collections::VecDeque;

/// How close to a frontier cell a bridge's end stands, metres: near enough that the scans
/// from there see past the frontier (well inside any LiDAR's range), and at least one cell.
pub const NEAR_M: f64 = 1.2;

/// The walk to the nearest cell the robot's body can reach from `from` that sees a frontier
/// cell within [`NEAR_M`], as the cells where its straight legs end (`from` excluded, the
/// target last), each leg passable ([`segment_is_passable`]) and at most `max_leg` cells long
/// on either axis. Cells for which `skip` holds (where the robot already stood, or a goal
/// given up) are never the target. `None` when no such cell is reachable.
pub fn find(
    belief: &BeliefGrid,
    frontiers: &FrontierMap,
    from: CellIndex,
    max_leg: i64,
    skip: impl Fn(CellIndex) -> bool,
) -> Option<Vec<CellIndex>> {
    let spec = *belief.spec();
    let from_i = spec.index(from)?;
    if !belief.is_passable(from) {
        return None;
    }
    let near = ((NEAR_M / spec.resolution_m).ceil() as i64).max(1);
    let sees_frontier = |c: CellIndex| {
        let p = spec.center(c);
        (-near..=near).flat_map(|dy| (-near..=near).map(move |dx| (dx, dy))).any(|(dx, dy)| {
            let f = CellIndex::new(c.x + dx, c.y + dy);
            frontiers.is_frontier_cell(f)
                && (dx * dx + dy * dy) <= near * near
                && segment_is_free(belief, p, spec.center(f))
        })
    };
    // Breadth first over passable cells, 4-connected: nearest target by walk length.
    let mut parent = vec![u32::MAX; spec.len()];
    parent[from_i] = from_i as u32;
    let mut queue = VecDeque::from([from]);
    let mut target = None;
    while let Some(c) = queue.pop_front() {
        if c != from && !skip(c) && sees_frontier(c) {
            target = Some(c);
            break;
        }
        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let n = CellIndex::new(c.x + dx, c.y + dy);
            if let Some(i) = spec.index(n)
                && parent[i] == u32::MAX
                && belief.is_passable(n)
            {
                parent[i] = spec.index(c)? as u32;
                queue.push_back(n);
            }
        }
    }
    let mut walk = vec![target?];
    while let Some(&c) = walk.last()
        && c != from
    {
        walk.push(spec.cell_of_index(parent[spec.index(c)?] as usize));
    }
    walk.reverse();
    Some(taut(belief, &walk, max_leg))
}

/// The ends of the straight legs along `walk` (its first cell excluded): from each end, the
/// farthest cell of the walk still joined by a passable segment no longer than `max_leg`
/// cells on either axis. A 4-connected walk of passable cells always has one: the next cell.
fn taut(belief: &BeliefGrid, walk: &[CellIndex], max_leg: i64) -> Vec<CellIndex> {
    let spec = belief.spec();
    let mut ends = Vec::new();
    let mut at = 0;
    while at + 1 < walk.len() {
        let a = walk[at];
        let mut next = at + 1;
        for (j, &b) in walk.iter().enumerate().skip(at + 2) {
            if (b.x - a.x).abs().max((b.y - a.y).abs()) > max_leg {
                break;
            }
            if segment_is_passable(belief, spec.center(a), spec.center(b)) {
                next = j;
            }
        }
        ends.push(walk[next]);
        at = next;
    }
    ends
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::{CellState, ChangeSet};
    use fare_sim::{GridSpec, Point2};

    /// A 0.4 m belief from rows of text: `.` free, `#` occupied, `?` unknown (row 0 at the top).
    fn belief(rows: &[&str]) -> (BeliefGrid, FrontierMap) {
        let (w, h) = (rows[0].len() as u32, rows.len() as u32);
        let spec = GridSpec { width: w, height: h, resolution_m: 0.4, origin: Point2::default() };
        let mut b = BeliefGrid::new(spec).with_body(&fare_sim::RobotBody::default());
        let mut changes = ChangeSet::default();
        for (r, row) in rows.iter().enumerate() {
            for (x, ch) in row.chars().enumerate() {
                let c = CellIndex::new(x as i64, (h as usize - 1 - r) as i64);
                let s = match ch {
                    '.' => CellState::Free,
                    '#' => CellState::Occupied,
                    _ => CellState::Unknown,
                };
                b.set(c, s);
                changes.push(c);
            }
        }
        let mut f = FrontierMap::new(spec, 2);
        f.update(&b, &changes);
        (b, f)
    }

    #[test]
    fn a_bridge_walks_a_zigzag_gap_to_the_frontier_in_passable_legs() {
        // The only way to the unknown on the right is a staircase gap no straight line
        // between far cells threads.
        let (b, f) = belief(&[
            "##########???",
            "#....###...??",
            "#....##..##??",
            "#....#..####?",
            "#......#####?",
            "#############",
        ]);
        let from = CellIndex::new(1, 3);
        let ends = find(&b, &f, from, 3, |_| false).expect("a bridge");
        let target = *ends.last().unwrap();
        // Out of the room and up the staircase, each leg passable and short.
        assert!(target.x >= 6 && target.y >= 2, "{target:?}");
        let mut at = from;
        for &e in &ends {
            assert!((e.x - at.x).abs().max((e.y - at.y).abs()) <= 3, "{at:?} -> {e:?}");
            assert!(segment_is_passable(&b, b.spec().center(at), b.spec().center(e)));
            at = e;
        }
        // Skipping every cell leaves no bridge; a robot in a wall has none either.
        assert_eq!(find(&b, &f, from, 3, |_| true), None);
        assert_eq!(find(&b, &f, CellIndex::new(0, 0), 3, |_| false), None);
    }

    #[test]
    fn no_bridge_where_the_body_cannot_walk_to_any_frontier() {
        let (b, f) = belief(&[
            "#######???", //
            "#.....#???",
            "#.....#???",
            "#######???",
        ]);
        assert_eq!(find(&b, &f, CellIndex::new(2, 1), 3, |_| false), None);
    }
}
