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
//! one is worth a visit until the robot stands on it or its frontier cell is cleared
//! ([`Utility::promise`](super::Utility::promise)). The walk keeps off viewpoints given up,
//! never ends where the robot stood, and does not aim again at a frontier cell an earlier
//! bridge's end was stood on without clearing (a hole the scans never fill). So a
//! utility-driven planner ends `no_utility` only when no frontier cell the footprint can walk
//! up to is left but those.

use super::edge_check::segment_is_free;
use crate::belief::{BeliefGrid, FrontierMap};
use fare_sim::CellIndex;
use fare_sim::grid::first_blocking;
use std::collections::VecDeque;

/// How close to a frontier cell a bridge's end stands, metres: near enough that the scans
/// from there see past the frontier (well inside any LiDAR's range), and at least one cell.
pub const NEAR_M: f64 = 1.2;

/// A bridge: where its straight legs end (the target last), and the frontier cell its target
/// was chosen to see.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bridge {
    /// The ends of the legs from the robot's cell (excluded), the target last.
    pub ends: Vec<CellIndex>,
    /// The frontier cell the target sees within [`NEAR_M`].
    pub aim: CellIndex,
}

/// What a bridge must keep clear of.
#[derive(Clone, Copy)]
pub struct Avoid<'a> {
    /// Cells the walk may not enter (a viewpoint given up stands there).
    pub blocked: &'a dyn Fn(CellIndex) -> bool,
    /// Cells that are never the target (where the robot already stood).
    pub stood: &'a dyn Fn(CellIndex) -> bool,
    /// Frontier cells not to aim at again (an earlier bridge's end was stood on and they
    /// stayed frontier: the scans do not clear them).
    pub spent: &'a dyn Fn(CellIndex) -> bool,
}

/// The walk to the nearest cell the robot's body can reach from `from` that sees a frontier
/// cell within [`NEAR_M`], as the cells where its straight legs end, each leg passable
/// ([`BeliefGrid::is_passable`], off `avoid.blocked`) and at most `max_leg` cells long on
/// either axis; `None` when no such cell is reachable.
pub fn find(
    belief: &BeliefGrid,
    frontiers: &FrontierMap,
    from: CellIndex,
    max_leg: i64,
    avoid: &Avoid<'_>,
) -> Option<Bridge> {
    let spec = *belief.spec();
    let from_i = spec.index(from)?;
    if !belief.is_passable(from) {
        return None;
    }
    let walkable = |c: CellIndex| belief.is_passable(c) && !(avoid.blocked)(c);
    let near = ((NEAR_M / spec.resolution_m).ceil() as i64).max(1);
    let aim_of = |c: CellIndex| {
        let p = spec.center(c);
        (-near..=near).flat_map(|dy| (-near..=near).map(move |dx| (dx, dy))).find_map(|(dx, dy)| {
            let f = CellIndex::new(c.x + dx, c.y + dy);
            (frontiers.is_frontier_cell(f)
                && !(avoid.spent)(f)
                && (dx * dx + dy * dy) <= near * near
                && segment_is_free(belief, p, spec.center(f)))
            .then_some(f)
        })
    };
    // Breadth first over walkable cells, 4-connected: nearest target by walk length.
    let mut parent = vec![u32::MAX; spec.len()];
    parent[from_i] = from_i as u32;
    let mut queue = VecDeque::from([from]);
    let mut found = None;
    while let Some(c) = queue.pop_front() {
        if c != from
            && !(avoid.stood)(c)
            && let Some(aim) = aim_of(c)
        {
            found = Some((c, aim));
            break;
        }
        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let n = CellIndex::new(c.x + dx, c.y + dy);
            if let Some(i) = spec.index(n)
                && parent[i] == u32::MAX
                && walkable(n)
            {
                parent[i] = spec.index(c)? as u32;
                queue.push_back(n);
            }
        }
    }
    let (target, aim) = found?;
    let mut walk = vec![target];
    while let Some(&c) = walk.last()
        && c != from
    {
        walk.push(spec.cell_of_index(parent[spec.index(c)?] as usize));
    }
    walk.reverse();
    Some(Bridge { ends: taut(belief, &walk, max_leg, &walkable), aim })
}

/// The ends of the straight legs along `walk` (its first cell excluded): from each end, the
/// farthest cell of the walk still joined by a segment over `walkable` cells no longer than
/// `max_leg` cells on either axis (an exact corner passes through either side, the motion
/// rule of [`first_blocking`]). A 4-connected walk of walkable cells always has one: the next
/// cell.
fn taut(
    belief: &BeliefGrid,
    walk: &[CellIndex],
    max_leg: i64,
    walkable: &impl Fn(CellIndex) -> bool,
) -> Vec<CellIndex> {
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
            if first_blocking(spec, spec.center(a), spec.center(b), walkable).is_none() {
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
    use super::super::edge_check::segment_is_passable;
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
        let none = |_: CellIndex| false;
        let free = Avoid { blocked: &none, stood: &none, spent: &none };
        let bridge = find(&b, &f, from, 3, &free).expect("a bridge");
        let (ends, target) = (&bridge.ends, *bridge.ends.last().unwrap());
        assert!(f.is_frontier_cell(bridge.aim), "{bridge:?}");
        // Out of the room and up the staircase, each leg passable and short.
        assert!(target.x >= 6 && target.y >= 2, "{target:?}");
        let mut at = from;
        for &e in ends {
            assert!((e.x - at.x).abs().max((e.y - at.y).abs()) <= 3, "{at:?} -> {e:?}");
            assert!(segment_is_passable(&b, b.spec().center(at), b.spec().center(e)));
            at = e;
        }
        // Standing everywhere already, aiming at nothing new, or a blocked staircase: no
        // bridge; a robot in a wall has none either.
        let all = |_: CellIndex| true;
        assert_eq!(find(&b, &f, from, 3, &Avoid { stood: &all, ..free }), None);
        assert_eq!(find(&b, &f, from, 3, &Avoid { spent: &all, ..free }), None);
        let step = |c: CellIndex| c == CellIndex::new(6, 1);
        assert_eq!(find(&b, &f, from, 3, &Avoid { blocked: &step, ..free }), None);
        assert_eq!(find(&b, &f, CellIndex::new(0, 0), 3, &free), None);
    }

    #[test]
    fn no_bridge_where_the_body_cannot_walk_to_any_frontier() {
        let (b, f) = belief(&[
            "#######???", //
            "#.....#???",
            "#.....#???",
            "#######???",
        ]);
        let none = |_: CellIndex| false;
        let free = Avoid { blocked: &none, stood: &none, spent: &none };
        assert_eq!(find(&b, &f, CellIndex::new(2, 1), 3, &free), None);
    }
}
