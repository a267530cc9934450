//! The viewpoint graph G_t: lattice viewpoints in known free space and collision-free edges.
//!
//! Lattice point (i, j) sits at the centre of cell (i·s, j·s), where s = node_resolution /
//! cell size. A node is active where the robot's body fits ([`BeliefGrid::is_passable`]).
//! Extra nodes (the start pose) may sit anywhere passable; they connect to the lattice
//! points of the 5 × 5 neighbourhood around their nearest lattice point. An edge exists when
//! the body fits along the whole segment between two nodes (and they are not on the same
//! cell: a start pose on a lattice point's cell gets no near-zero-length edge to it). Edge
//! lengths come from grid coordinates ([`GridSpec::distance_m`]), so they do not depend on
//! where the map's origin lies.
//!
//! [`ViewpointGraph::update`] touches only lattice points within the changed cells' box and
//! edges within two lattice steps of it: an edge is at most 2√2 steps long, so any edge that
//! crosses a changed cell has an endpoint within √2 steps of that cell.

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
    nodes: Vec<Node>,
    extras: Vec<NodeId>,
    edge_count: usize,
}

/// Lattice offsets of the 5 × 5 neighbourhood, without the centre (K = 25 with the node itself).
const NEIGHBOURHOOD: i64 = 2;

impl ViewpointGraph {
    /// An empty graph on `spec` with a lattice stride of `stride` cells (≥ 1).
    pub fn new(spec: GridSpec, stride: u32) -> Self {
        let stride = stride.max(1) as i64;
        let lat_w = (spec.width as i64 + stride - 1) / stride;
        let lat_h = (spec.height as i64 + stride - 1) / stride;
        Self {
            spec,
            stride,
            lat_w,
            lat_h,
            lattice: vec![None; (lat_w * lat_h) as usize],
            nodes: Vec::new(),
            extras: Vec::new(),
            edge_count: 0,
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
        let s = self.stride;
        let (i0, i1) =
            ((bbox.x0.max(0) + s - 1).div_euclid(s), bbox.x1.div_euclid(s).min(self.lat_w - 1));
        let (j0, j1) =
            ((bbox.y0.max(0) + s - 1).div_euclid(s), bbox.y1.div_euclid(s).min(self.lat_h - 1));
        for j in j0..=j1 {
            for i in i0..=i1 {
                if let Some(id) = self.lattice[(j * self.lat_w + i) as usize] {
                    out.push(id);
                }
            }
        }
        out.extend(
            self.extras.iter().copied().filter(|e| bbox.contains(self.nodes[e.index()].cell)),
        );
        out
    }

    /// Brings nodes and edges up to date with the belief after the cells in `changed` changed.
    /// Returns the nodes that were created.
    pub fn update(&mut self, belief: &BeliefGrid, changed: &CellBox) -> Vec<NodeId> {
        if changed.is_empty() {
            return Vec::new();
        }
        // A cell's passability depends on the cells within the footprint.
        let changed = &changed.expanded(belief.footprint().reach_cells());
        let s = self.stride;
        // 1. Lattice points in the changed box: create on free cells, (de)activate on change.
        let mut created = Vec::new();
        let (i0, i1) = (
            (changed.x0.max(0) + s - 1).div_euclid(s),
            changed.x1.div_euclid(s).min(self.lat_w - 1),
        );
        let (j0, j1) = (
            (changed.y0.max(0) + s - 1).div_euclid(s),
            changed.y1.div_euclid(s).min(self.lat_h - 1),
        );
        for j in j0..=j1 {
            for i in i0..=i1 {
                let cell = CellIndex::new(i * s, j * s);
                let free = belief.is_passable(cell);
                match self.lattice[(j * self.lat_w + i) as usize] {
                    None if free => {
                        let id = NodeId(self.nodes.len() as u32);
                        self.nodes.push(Node {
                            pos: self.spec.center(cell),
                            cell,
                            lattice: Some((i, j)),
                            active: true,
                            neighbors: Vec::new(),
                        });
                        self.lattice[(j * self.lat_w + i) as usize] = Some(id);
                        created.push(id);
                    }
                    Some(id) if self.nodes[id.index()].active != free => self.set_active(id, free),
                    _ => {}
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
        // 2. Edges of every node within two lattice steps of the changed box.
        let near = self.nodes_in(&changed.expanded(NEIGHBOURHOOD * s));
        for &a in &near {
            for b in self.candidate_neighbours(a) {
                let (pa, pb) = (self.nodes[a.index()].pos, self.nodes[b.index()].pos);
                let ok = self.nodes[a.index()].cell != self.nodes[b.index()].cell
                    && self.nodes[a.index()].active
                    && self.nodes[b.index()].active
                    && segment_is_passable(belief, pa, pb);
                self.set_edge(a, b, ok.then(|| self.spec.distance_m(pa, pb)));
            }
        }
        created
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
