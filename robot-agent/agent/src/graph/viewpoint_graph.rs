//! The viewpoint graph G_t: lattice viewpoints in known free space and collision-free edges.
//!
//! Lattice point (i, j) owns the block of cells nearest to cell (i·s, j·s), where
//! s = node_resolution / cell size (cells (i·s + dx, j·s + dy) with dx, dy in
//! [−⌊s/2⌋, s − 1 − ⌊s/2⌋]; the blocks tile the grid). Its node stands on the block's
//! anchor cell (i·s, j·s) when the robot's body fits there ([`BeliefGrid::is_passable`]),
//! otherwise on another passable cell of the block, a passage's cell first (fewest passable
//! 8-neighbours): a one-cell door or corridor on a row or column between lattice lines still
//! gets a viewpoint, so what lies behind it can be reached and seen. Where a node stands is a function of the belief alone (it moves within
//! its block as cells become passable, and goes inactive when none is), so the incremental
//! graph equals one built from scratch; its [`NodeId`] never changes.
//!
//! Extra nodes (the start pose) may sit anywhere passable; they connect to the lattice
//! points of the 5 × 5 neighbourhood around their nearest lattice point. An edge exists when
//! the body fits along the whole segment between two nodes (and they are not on the same
//! cell: a start pose on a lattice node's cell gets no near-zero-length edge to it). Edge
//! lengths come from grid coordinates ([`GridSpec::distance_m`]), so they do not depend on
//! where the map's origin lies.
//!
//! [`ViewpointGraph::update`] touches only lattice points whose block lies within a cell of
//! the changed cells' box and edges within three lattice steps of it: the endpoints of an edge are at most two
//! lattice steps apart plus less than one step of snapping per axis, and every cell the
//! segment crosses lies within that distance of both endpoints on each axis.

use super::edge_check::segment_is_passable;
use crate::belief::{BeliefGrid, CellBox};
use fare_sim::{CellIndex, GridSpec, Point2};
use serde::{Deserialize, Serialize};

/// Index of a node in the graph; stable for the graph's lifetime.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[repr(transparent)]
pub struct NodeId(pub u32);

impl NodeId {
    /// As a vector index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One viewpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Position, metres, world frame (a cell centre).
    pub pos: Point2,
    /// The cell the node stands on.
    pub cell: CellIndex,
    /// Lattice coordinates, or `None` for an extra node (the start).
    pub lattice: Option<(i64, i64)>,
    /// Whether the node stands on known free space (inactive nodes have no edges).
    pub active: bool,
    /// Neighbours and edge lengths (metres), unordered.
    pub neighbors: Vec<(NodeId, f64)>,
}

/// The collision-free viewpoint graph.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewpointGraph {
    spec: GridSpec,
    stride: i64,
    lat_w: i64,
    lat_h: i64,
    lattice: Vec<Option<NodeId>>,
    /// Offsets from a block's anchor to its cells, nearest first (the order `snap` tries).
    block: Vec<(i64, i64)>,
    nodes: Vec<Node>,
    extras: Vec<NodeId>,
    edge_count: usize,
    /// The node the robot stands on: it keeps its cell while that stays passable.
    pinned: Option<NodeId>,
    /// Lattice points to place again at the next update (a node that was pinned).
    resnap: Vec<(i64, i64)>,
    /// Nodes given up for now ([`ViewpointGraph::close`]): they keep no edges.
    closed: Vec<NodeId>,
    /// Edges added or removed since the last [`ViewpointGraph::take_edge_changes`].
    changes: EdgeChanges,
}

/// The node pairs whose edge was added or removed since the last
/// [`ViewpointGraph::take_edge_changes`] (in any order, possibly both and repeatedly: the
/// graph says which edges are there now), for what is kept up to date from them
/// ([`super::reach::Reach`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EdgeChanges {
    /// Node pairs whose edge changed.
    pub pairs: Vec<(NodeId, NodeId)>,
    /// Whether pairs were dropped because nobody took them for long (then everything may
    /// have changed).
    pub overflowed: bool,
}

/// Logged edge changes beyond which the log is dropped and marked overflowed: a graph nobody
/// takes changes from does not grow a log without bound.
const MAX_LOGGED_CHANGES: usize = 1 << 20;

/// Lattice offsets of the 5 × 5 neighbourhood, without the centre (K = 25 with the node itself).
const NEIGHBOURHOOD: i64 = 2;

impl ViewpointGraph {
    /// An empty graph on `spec` with a lattice stride of `stride` cells (≥ 1).
    pub fn new(spec: GridSpec, stride: u32) -> Self {
        let stride = stride.max(1) as i64;
        // Enough points that every cell's nearest lattice point exists.
        let points = |cells: u32| (cells.max(1) as i64 - 1 + stride / 2).div_euclid(stride) + 1;
        let (lat_w, lat_h) = (points(spec.width), points(spec.height));
        let h = stride / 2;
        let mut block: Vec<(i64, i64)> =
            (-h..stride - h).flat_map(|dy| (-h..stride - h).map(move |dx| (dx, dy))).collect();
        block.sort_by_key(|&(dx, dy)| (dx * dx + dy * dy, dy, dx));
        Self {
            spec,
            stride,
            lat_w,
            lat_h,
            lattice: vec![None; (lat_w * lat_h) as usize],
            block,
            nodes: Vec::new(),
            extras: Vec::new(),
            edge_count: 0,
            pinned: None,
            resnap: Vec::new(),
            closed: Vec::new(),
            changes: EdgeChanges::default(),
        }
    }

    /// Moves the graph onto the larger geometry `spec` whose cell (x + shift.0, y + shift.1)
    /// is this graph's cell (x, y); `shift` is a multiple of the stride on both axes, so every
    /// lattice point, node position and [`NodeId`] stays as it was.
    ///
    /// # Panics
    /// If `shift` is not a multiple of the stride or `spec` has another resolution (a bug in
    /// the caller, [`crate::belief::MapFollower`] aligns it).
    pub fn regrid(&mut self, spec: GridSpec, shift: (i64, i64)) {
        let s = self.stride;
        assert!(shift.0 % s == 0 && shift.1 % s == 0, "shift {shift:?} off the stride {s}");
        assert!((spec.resolution_m - self.spec.resolution_m).abs() < 1e-12);
        let (di, dj) = (shift.0 / s, shift.1 / s);
        let mut grown = ViewpointGraph::new(spec, s as u32);
        for n in &mut self.nodes {
            n.cell = CellIndex::new(n.cell.x + shift.0, n.cell.y + shift.1);
            if let Some((i, j)) = &mut n.lattice {
                (*i, *j) = (*i + di, *j + dj);
            }
        }
        for (id, n) in self.nodes.iter().enumerate() {
            if let Some((i, j)) = n.lattice
                && (0..grown.lat_w).contains(&i)
                && (0..grown.lat_h).contains(&j)
            {
                grown.lattice[(j * grown.lat_w + i) as usize] = Some(NodeId(id as u32));
            }
        }
        for l in &mut self.resnap {
            *l = (l.0 + di, l.1 + dj);
        }
        self.spec = spec;
        (self.lat_w, self.lat_h, self.lattice) = (grown.lat_w, grown.lat_h, grown.lattice);
    }

    /// Gives node `a` up until [`ViewpointGraph::reopen`]: its edges go, and no update gives
    /// it new ones (a goal the robot could not reach). The node the robot stands on is not
    /// closed by the callers.
    pub fn close(&mut self, a: NodeId) {
        if !self.closed.contains(&a) {
            self.closed.push(a);
            let nbrs: Vec<NodeId> = self.nodes[a.index()].neighbors.iter().map(|e| e.0).collect();
            for b in nbrs {
                self.set_edge(a, b, None);
            }
        }
    }

    /// Takes a closed node back: its edges are checked against `belief` again.
    pub fn reopen(&mut self, a: NodeId, belief: &BeliefGrid) {
        if let Some(k) = self.closed.iter().position(|&c| c == a) {
            self.closed.swap_remove(k);
            self.refresh_edges(belief, a);
        }
    }

    /// Whether node `a` is closed.
    pub fn is_closed(&self, a: NodeId) -> bool {
        self.closed.contains(&a)
    }

    /// Whether the edge a–b is there.
    pub fn has_edge(&self, a: NodeId, b: NodeId) -> bool {
        self.nodes[a.index()].neighbors.iter().any(|e| e.0 == b)
    }

    /// The edges added or removed since the last call (or since the graph was made).
    pub fn take_edge_changes(&mut self) -> EdgeChanges {
        std::mem::take(&mut self.changes)
    }

    fn log_change(&mut self, a: NodeId, b: NodeId) {
        if self.changes.overflowed {
            return;
        }
        if self.changes.pairs.len() >= MAX_LOGGED_CHANGES {
            self.changes = EdgeChanges { pairs: Vec::new(), overflowed: true };
        } else {
            self.changes.pairs.push((a, b));
        }
    }

    /// Geometry of the map the graph lives on.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Lattice stride, cells.
    pub fn stride(&self) -> i64 {
        self.stride
    }

    /// All nodes ever created, indexed by [`NodeId`] (check [`Node::active`]).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node `id`.
    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.index()]
    }

    /// Number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.edge_count
    }

    /// Number of active nodes.
    pub fn active_count(&self) -> usize {
        self.nodes.iter().filter(|n| n.active).count()
    }

    /// Every undirected edge once, as (a, b, length) with a < b.
    pub fn edges(&self) -> impl Iterator<Item = (NodeId, NodeId, f64)> + '_ {
        self.nodes.iter().enumerate().flat_map(|(i, n)| {
            n.neighbors
                .iter()
                .filter(move |(b, _)| b.index() > i)
                .map(move |&(b, d)| (NodeId(i as u32), b, d))
        })
    }

    /// The lattice node at lattice coordinates (i, j), if any.
    pub fn lattice_node(&self, i: i64, j: i64) -> Option<NodeId> {
        if i < 0 || j < 0 || i >= self.lat_w || j >= self.lat_h {
            return None;
        }
        self.lattice[(j * self.lat_w + i) as usize]
    }

    /// Nearest lattice coordinates to a cell.
    fn nearest_lattice(&self, c: CellIndex) -> (i64, i64) {
        let r = |v: i64| (v + self.stride / 2).div_euclid(self.stride);
        (r(c.x), r(c.y))
    }

    /// Adds an extra node at `pos` (e.g. the start pose). Its edges appear with the next
    /// [`update`](Self::update) that covers it.
    pub fn add_extra_node(&mut self, pos: Point2) -> NodeId {
        let cell = self.spec.cell_at(pos);
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(Node { pos, cell, lattice: None, active: false, neighbors: Vec::new() });
        self.extras.push(id);
        id
    }

    /// Nodes whose cell lies in `bbox` (lattice and extra).
    pub fn nodes_in(&self, bbox: &CellBox) -> Vec<NodeId> {
        let mut out = Vec::new();
        if bbox.is_empty() {
            return out;
        }
        let ((i0, i1), (j0, j1)) = self.lattice_range(bbox);
        for j in j0..=j1 {
            for i in i0..=i1 {
                if let Some(id) = self.lattice[(j * self.lat_w + i) as usize]
                    && bbox.contains(self.nodes[id.index()].cell)
                {
                    out.push(id);
                }
            }
        }
        out.extend(
            self.extras.iter().copied().filter(|e| bbox.contains(self.nodes[e.index()].cell)),
        );
        out
    }

    /// Lattice coordinates (inclusive ranges on each axis, possibly empty) of the points whose
    /// block meets `bbox`.
    fn lattice_range(&self, bbox: &CellBox) -> ((i64, i64), (i64, i64)) {
        // The blocks partition cells by their nearest lattice point, so the points whose
        // blocks meet the box are those nearest to its cells, corner to corner.
        let (i0, j0) = self.nearest_lattice(CellIndex::new(bbox.x0, bbox.y0));
        let (i1, j1) = self.nearest_lattice(CellIndex::new(bbox.x1, bbox.y1));
        ((i0.max(0), i1.min(self.lat_w - 1)), (j0.max(0), j1.min(self.lat_h - 1)))
    }

    /// The cell the node of lattice point (i, j) should stand on: the anchor if the body fits
    /// there, else the passable block cell with the fewest passable 8-neighbours (a cell of a
    /// passage before a cell of the room beside it: straight edges need a node in the
    /// passage), nearest the anchor on a tie. Depends on the belief within one cell of the
    /// block (beyond the footprint).
    fn snap(&self, belief: &BeliefGrid, i: i64, j: i64) -> Option<CellIndex> {
        let anchor = CellIndex::new(i * self.stride, j * self.stride);
        // Off the grid nothing is passable (the belief reads it as occupied).
        if belief.is_passable(anchor) {
            return Some(anchor);
        }
        let open = |c: CellIndex| {
            (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .filter(|&(dx, dy)| (dx, dy) != (0, 0))
                .filter(|&(dx, dy)| belief.is_passable(CellIndex::new(c.x + dx, c.y + dy)))
                .count()
        };
        self.block
            .iter()
            .enumerate()
            .map(|(k, &(dx, dy))| (k, CellIndex::new(anchor.x + dx, anchor.y + dy)))
            .filter(|&(_, c)| belief.is_passable(c))
            .min_by_key(|&(k, c)| (open(c), k))
            .map(|(_, c)| c)
    }

    /// Pins the node the robot stands on (`None`: none): while pinned it keeps its cell as long
    /// as that stays passable, so the robot is never left off its node when the block's best
    /// cell changes. A node unpinned takes the cell [`snap`](Self::snap) gives at the next
    /// [`update`](Self::update), so the graph is again the one a fresh build would give.
    pub fn pin(&mut self, id: Option<NodeId>) {
        if self.pinned == id {
            return;
        }
        if let Some(old) = self.pinned
            && let Some(l) = self.nodes[old.index()].lattice
        {
            self.resnap.push(l);
        }
        self.pinned = id;
    }

    /// The cell lattice point (i, j)'s existing node `id` should stand on now.
    fn place(&self, belief: &BeliefGrid, id: NodeId, i: i64, j: i64) -> Option<CellIndex> {
        let cell = self.nodes[id.index()].cell;
        if self.pinned == Some(id) && belief.is_passable(cell) {
            return Some(cell);
        }
        self.snap(belief, i, j)
    }

    /// Brings nodes and edges up to date with the belief after the cells in `changed` changed.
    /// Returns the nodes that were created, and those that moved outside `changed` (a node
    /// unpinned): what a recount beyond the changed cells must include.
    pub fn update(&mut self, belief: &BeliefGrid, changed: &CellBox) -> Vec<NodeId> {
        let resnap = std::mem::take(&mut self.resnap);
        let mut moved = Vec::new();
        for (i, j) in resnap {
            if let Some(id) = self.lattice[(j * self.lat_w + i) as usize]
                && self.nodes[id.index()].active
                && self.settle(id, self.place(belief, id, i, j))
            {
                moved.push(id);
            }
        }
        for &a in &moved {
            self.refresh_edges(belief, a);
        }
        if changed.is_empty() {
            return moved;
        }
        // A cell's passability depends on the cells within the footprint.
        let changed = &changed.expanded(belief.footprint().reach_cells());
        let s = self.stride;
        // 1. Lattice points whose block meets the changed box: each stands where `snap` says
        //    (created, moved within its block, or deactivated).
        let mut created = moved;
        let ((i0, i1), (j0, j1)) = self.lattice_range(&changed.expanded(1));
        for j in j0..=j1 {
            for i in i0..=i1 {
                let slot = (j * self.lat_w + i) as usize;
                match self.lattice[slot] {
                    None => {
                        if let Some(cell) = self.snap(belief, i, j) {
                            let id = NodeId(self.nodes.len() as u32);
                            self.nodes.push(Node {
                                pos: self.spec.center(cell),
                                cell,
                                lattice: Some((i, j)),
                                active: true,
                                neighbors: Vec::new(),
                            });
                            self.lattice[slot] = Some(id);
                            created.push(id);
                        }
                    }
                    Some(id) => {
                        self.settle(id, self.place(belief, id, i, j));
                    }
                }
            }
        }
        for k in 0..self.extras.len() {
            let id = self.extras[k];
            let n = &self.nodes[id.index()];
            if changed.contains(n.cell) && n.active != belief.is_passable(n.cell) {
                let free = belief.is_passable(n.cell);
                self.set_active(id, free);
            }
        }
        // 2. Edges of every node within three lattice steps of the changed box.
        let near = self.nodes_in(&changed.expanded((NEIGHBOURHOOD + 1) * s));
        for &a in &near {
            self.refresh_edges(belief, a);
        }
        created
    }

    /// Puts node `id` on `want` (or deactivates it for `None`); returns whether it moved or
    /// went inactive. A node that moves loses its edges (they have the old length): the
    /// caller refreshes them.
    fn settle(&mut self, id: NodeId, want: Option<CellIndex>) -> bool {
        let n = &self.nodes[id.index()];
        if want == Some(n.cell) {
            if !n.active {
                self.set_active(id, true);
            }
            return false;
        }
        self.set_active(id, false);
        if let Some(cell) = want {
            let n = &mut self.nodes[id.index()];
            n.cell = cell;
            n.pos = self.spec.center(cell);
            n.active = true;
        }
        true
    }

    /// Recomputes every edge between `a` and its candidate neighbours.
    fn refresh_edges(&mut self, belief: &BeliefGrid, a: NodeId) {
        for b in self.candidate_neighbours(a) {
            let (pa, pb) = (self.nodes[a.index()].pos, self.nodes[b.index()].pos);
            let ok = self.nodes[a.index()].cell != self.nodes[b.index()].cell
                && !self.closed.contains(&a)
                && !self.closed.contains(&b)
                && self.nodes[a.index()].active
                && self.nodes[b.index()].active
                && segment_is_passable(belief, pa, pb);
            self.set_edge(a, b, ok.then(|| self.spec.distance_m(pa, pb)));
        }
    }

    /// Nodes within the 5 × 5 lattice neighbourhood of `a` (lattice neighbours, plus extra
    /// nodes near a lattice node, plus lattice nodes near an extra node).
    fn candidate_neighbours(&self, a: NodeId) -> Vec<NodeId> {
        let n = &self.nodes[a.index()];
        let (ci, cj) = match n.lattice {
            Some(l) => l,
            None => self.nearest_lattice(n.cell),
        };
        let mut out = Vec::with_capacity(24);
        for dj in -NEIGHBOURHOOD..=NEIGHBOURHOOD {
            for di in -NEIGHBOURHOOD..=NEIGHBOURHOOD {
                if let Some(b) = self.lattice_node(ci + di, cj + dj)
                    && b != a
                {
                    out.push(b);
                }
            }
        }
        for &e in &self.extras {
            if e == a {
                continue;
            }
            let (ei, ej) = self.nearest_lattice(self.nodes[e.index()].cell);
            if (ei - ci).abs() <= NEIGHBOURHOOD && (ej - cj).abs() <= NEIGHBOURHOOD {
                out.push(e);
            }
        }
        out
    }

    fn set_active(&mut self, id: NodeId, active: bool) {
        self.nodes[id.index()].active = active;
        if !active {
            let nbrs: Vec<NodeId> = self.nodes[id.index()].neighbors.iter().map(|e| e.0).collect();
            for b in nbrs {
                self.set_edge(id, b, None);
            }
        }
    }

    /// Adds (Some(length)) or removes (None) the undirected edge a–b.
    fn set_edge(&mut self, a: NodeId, b: NodeId, length: Option<f64>) {
        let pos = self.nodes[a.index()].neighbors.iter().position(|e| e.0 == b);
        if pos.is_some() != length.is_some() {
            self.log_change(a, b);
        }
        match (pos, length) {
            (None, Some(d)) => {
                self.nodes[a.index()].neighbors.push((b, d));
                self.nodes[b.index()].neighbors.push((a, d));
                self.edge_count += 1;
            }
            (Some(p), None) => {
                self.nodes[a.index()].neighbors.swap_remove(p);
                let nb = &mut self.nodes[b.index()].neighbors;
                if let Some(q) = nb.iter().position(|e| e.0 == a) {
                    nb.swap_remove(q);
                }
                self.edge_count -= 1;
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::CellState;
    use crate::graph::ShortestPaths;

    /// Two rooms joined by a one-cell corridor on an odd row (row 5), between the lattice's
    /// rows (anchors sit on even rows at stride 2).
    fn two_rooms(corridor_row: i64) -> BeliefGrid {
        let spec = GridSpec { width: 20, height: 11, resolution_m: 0.4, origin: Point2::default() };
        let mut b = BeliefGrid::new(spec).with_body(&fare_sim::RobotBody::default());
        for y in 0..11 {
            for x in 0..20 {
                let room = x <= 6 || x >= 13;
                let free = room || y == corridor_row;
                let s = if free { CellState::Free } else { CellState::Occupied };
                b.set(CellIndex::new(x, y), s);
            }
        }
        b
    }

    /// Whether every edge of `id` has the length between its endpoints' positions.
    fn edges_have_their_lengths(g: &ViewpointGraph, b: &BeliefGrid, id: NodeId) -> bool {
        let n = g.node(id);
        n.neighbors
            .iter()
            .all(|&(m, d)| (d - b.spec().distance_m(n.pos, g.node(m).pos)).abs() < 1e-9)
    }

    fn whole(b: &BeliefGrid) -> CellBox {
        CellBox::covering(b.spec())
    }

    #[test]
    fn a_one_cell_corridor_between_lattice_rows_gets_viewpoints_and_joins_the_rooms() {
        for row in [4, 5] {
            let b = two_rooms(row);
            let mut g = ViewpointGraph::new(*b.spec(), 2);
            g.update(&b, &whole(&b));
            let at = |x: i64, y: i64| {
                (0..g.nodes().len() as u32)
                    .map(NodeId)
                    .find(|&id| g.node(id).cell == CellIndex::new(x, y))
                    .unwrap()
            };
            let paths = ShortestPaths::compute(&g, at(0, 0));
            assert!(paths.reachable(at(18, 10)), "corridor on row {row}: rooms not joined");
            // Corridor nodes stand on the corridor's cells, in their blocks.
            for n in g.nodes().iter().filter(|n| (7..=12).contains(&n.cell.x)) {
                assert_eq!(n.cell.y, row, "{n:?}");
                let (i, j) = n.lattice.unwrap();
                assert!((n.cell.x - 2 * i).abs() <= 1 && (n.cell.y - 2 * j).abs() <= 1, "{n:?}");
            }
        }
    }

    #[test]
    fn a_node_moves_back_to_its_anchor_when_the_anchor_becomes_passable() {
        let mut b = two_rooms(5);
        let mut g = ViewpointGraph::new(*b.spec(), 2);
        g.update(&b, &whole(&b));
        let id = g.lattice_node(4, 3).unwrap();
        assert_eq!(g.node(id).cell, CellIndex::new(8, 5));
        let anchor = CellIndex::new(8, 6);
        b.set(anchor, CellState::Free);
        g.update(&b, &CellBox { x0: 8, y0: 6, x1: 8, y1: 6 });
        assert_eq!((g.node(id).cell, g.node(id).pos), (anchor, b.spec().center(anchor)));
        assert!(edges_have_their_lengths(&g, &b, id));
        // Its whole block walled: inactive, no edges.
        for c in [CellIndex::new(8, 5), CellIndex::new(7, 5), anchor] {
            b.set(c, CellState::Occupied);
        }
        g.update(&b, &CellBox { x0: 7, y0: 5, x1: 8, y1: 6 });
        assert!(!g.node(id).active && g.node(id).neighbors.is_empty());
    }

    #[test]
    fn the_robots_node_stays_where_the_robot_is_until_it_leaves() {
        let mut b = two_rooms(5);
        let mut g = ViewpointGraph::new(*b.spec(), 2);
        g.update(&b, &whole(&b));
        let id = g.lattice_node(4, 3).unwrap();
        let (was, anchor) = (CellIndex::new(8, 5), CellIndex::new(8, 6));
        g.pin(Some(id));
        b.set(anchor, CellState::Free);
        let moved = g.update(&b, &CellBox { x0: 8, y0: 6, x1: 8, y1: 6 });
        assert_eq!(g.node(id).cell, was, "pinned: the robot stands there");
        assert!(moved.is_empty());
        // Unpinned, it goes where a fresh build puts it, with edges of the new length.
        g.pin(None);
        let moved = g.update(&b, &CellBox::EMPTY);
        assert_eq!((g.node(id).cell, moved), (anchor, vec![id]));
        assert!(!g.node(id).neighbors.is_empty());
        assert!(edges_have_their_lengths(&g, &b, id));
    }
}
