//! Step 5 of a decision: the global belief graph G_global (paper eqs. 6–10).
//!
//! Louvain communities of G_t are ranked by their modularity term Q(c); the top k are kept,
//! and every pruned community is merged into the kept group it shares the most edges with
//! (repeatedly, so communities that only touch pruned ones join through them). Each group is
//! one global node — centroid snapped to a member viewpoint, summed utility, explored flag,
//! member count — and groups that share G_t edges are joined by a global edge whose cost is
//! the shortest path between their centroids through the two groups.
//!
//! Because pruned communities are merged rather than dropped, the global graph is connected
//! whenever G_t is, and every viewpoint (so every frontier-bearing one) belongs to a global
//! node. Ids are kept across refreshes by matching groups on shared members.
//!
//! Refreshing runs Louvain on all of G_t, so [`GlobalGraphState::update`] only does it when
//! G_t has grown by `refresh_growth` since the last refresh or `refresh_interval` decisions
//! have passed; in between it refreshes utilities, explored flags and the robot's node.

use super::louvain::{Partition, louvain};
use super::modularity::{CommunityTerm, community_terms, total_modularity};
use crate::graph::paths::distance_within;
use crate::graph::{NodeId, ShortestPaths, Utility, ViewpointGraph};
use fare_sim::Point2;
use serde::Serialize;
use std::collections::HashMap;

/// How the global graph is built and refreshed (`[communities]` in the planner TOML).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GlobalGraphConfig {
    /// Communities kept by modularity (k of eq. 10).
    pub top_k: usize,
    /// Seed of the Louvain node order.
    pub seed: u64,
    /// Refresh when G_t has this many more nodes, as a fraction of its size at the last refresh.
    pub refresh_growth: f64,
    /// Refresh at least every this many decisions (when G_t changed at all).
    pub refresh_interval: u32,
}

impl Default for GlobalGraphConfig {
    fn default() -> Self {
        Self { top_k: 16, seed: 0, refresh_growth: 0.1, refresh_interval: 20 }
    }
}

/// Id of a global node, stable across refreshes while its community persists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[repr(transparent)]
pub struct GlobalId(pub u32);

/// One global node: a kept community with the pruned communities merged into it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GlobalNode {
    /// Stable id.
    pub id: GlobalId,
    /// The member viewpoint nearest the members' mean position.
    pub viewpoint: NodeId,
    /// Position of that viewpoint, metres, world frame.
    pub pos: Point2,
    /// Sum of the members' utilities.
    pub utility: u32,
    /// Whether no member has utility left.
    pub explored: bool,
    /// Member viewpoints, ascending.
    pub members: Vec<NodeId>,
    /// Indices (into [`CommunityAnalysis::communities`]) of the Louvain communities in this
    /// node: the kept one first, then the merged ones.
    pub communities: Vec<usize>,
}

/// A global edge between two nodes that share G_t edges.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GlobalEdge {
    /// Lower id.
    pub a: GlobalId,
    /// Higher id.
    pub b: GlobalId,
    /// Shortest path between the two centroids through the two groups, metres.
    pub cost_m: f64,
}

/// The community detection behind one refresh, kept for export and checking.
#[derive(Debug, Clone, PartialEq)]
pub struct CommunityAnalysis {
    /// G_t's viewpoints; position = dense index used below.
    pub nodes: Vec<NodeId>,
    /// G_t as dense adjacency lists.
    pub adjacency: Vec<Vec<u32>>,
    /// The Louvain partition (before pruning).
    pub partition: Partition,
    /// Per-community terms, in community order.
    pub terms: Vec<CommunityTerm>,
    /// Total modularity Q (eq. 6).
    pub modularity: f64,
    /// Indices of the kept communities, highest Q(c) first.
    pub kept: Vec<usize>,
}

impl CommunityAnalysis {
    /// Member viewpoints of each community, in community order.
    pub fn communities(&self) -> Vec<Vec<NodeId>> {
        self.partition
            .members()
            .into_iter()
            .map(|m| m.into_iter().map(|i| self.nodes[i as usize]).collect())
            .collect()
    }
}

/// The global belief graph.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalGraph {
    /// Global nodes, ascending by id.
    pub nodes: Vec<GlobalNode>,
    /// Global edges, ascending by (a, b).
    pub edges: Vec<GlobalEdge>,
    /// The global node the robot is in.
    pub robot: GlobalId,
    /// How this graph was made.
    pub analysis: CommunityAnalysis,
    member_of: HashMap<NodeId, usize>,
}

impl GlobalGraph {
    /// The global node with `id`.
    pub fn node(&self, id: GlobalId) -> Option<&GlobalNode> {
        self.nodes.iter().find(|n| n.id == id)
    }

    /// The global node a viewpoint belongs to, if it was in G_t at the last refresh.
    pub fn node_of(&self, v: NodeId) -> Option<&GlobalNode> {
        self.member_of.get(&v).map(|&i| &self.nodes[i])
    }

    /// Whether every node can reach every other over global edges.
    pub fn is_connected(&self) -> bool {
        let Some(first) = self.nodes.first() else { return true };
        let mut seen = vec![first.id];
        let mut stack = vec![first.id];
        while let Some(a) = stack.pop() {
            for e in &self.edges {
                let other = if e.a == a {
                    e.b
                } else if e.b == a {
                    e.a
                } else {
                    continue;
                };
                if !seen.contains(&other) {
                    seen.push(other);
                    stack.push(other);
                }
            }
        }
        seen.len() == self.nodes.len()
    }

    /// Refreshes utilities, explored flags and the robot's node without re-clustering.
    fn refresh_values(&mut self, graph: &ViewpointGraph, utility: &Utility, robot: NodeId) {
        for n in &mut self.nodes {
            n.utility = n.members.iter().map(|&m| utility.value(m)).sum();
            n.explored = n.utility == 0;
        }
        self.robot = match self.member_of.get(&robot) {
            Some(&i) => self.nodes[i].id,
            // A viewpoint created since the refresh: the node of the nearest member.
            None => {
                let p = graph.node(robot).pos;
                self.nodes
                    .iter()
                    .flat_map(|n| n.members.iter().map(move |&m| (n.id, m)))
                    .min_by(|a, b| {
                        graph.node(a.1).pos.distance(p).total_cmp(&graph.node(b.1).pos.distance(p))
                    })
                    .map_or(self.robot, |(id, _)| id)
            }
        };
    }
}

/// Keeps the global graph of an exploration up to date.
#[derive(Debug, Clone)]
pub struct GlobalGraphState {
    cfg: GlobalGraphConfig,
    current: Option<GlobalGraph>,
    nodes_at_refresh: usize,
    decisions_since: u32,
    next_id: u32,
    refreshes: u32,
}

impl GlobalGraphState {
    /// No global graph yet.
    pub fn new(cfg: GlobalGraphConfig) -> Self {
        Self {
            cfg,
            current: None,
            nodes_at_refresh: 0,
            decisions_since: 0,
            next_id: 0,
            refreshes: 0,
        }
    }

    /// The current global graph, once built.
    pub fn current(&self) -> Option<&GlobalGraph> {
        self.current.as_ref()
    }

    /// Number of full refreshes so far.
    pub fn refreshes(&self) -> u32 {
        self.refreshes
    }

    /// Brings the global graph up to date after a decision's graph and utility updates;
    /// returns whether it was rebuilt.
    pub fn update(
        &mut self,
        graph: &ViewpointGraph,
        utility: &Utility,
        paths: &ShortestPaths,
        robot: NodeId,
    ) -> bool {
        self.decisions_since += 1;
        let size = paths.reachable_count();
        let grown = size as f64 >= self.nodes_at_refresh as f64 * (1.0 + self.cfg.refresh_growth);
        let due =
            self.decisions_since >= self.cfg.refresh_interval && size != self.nodes_at_refresh;
        if self.current.is_none() || grown || due {
            self.refresh(graph, utility, paths, robot);
            true
        } else {
            if let Some(g) = &mut self.current {
                g.refresh_values(graph, utility, robot);
            }
            false
        }
    }

    /// Rebuilds the global graph now.
    pub fn refresh(
        &mut self,
        graph: &ViewpointGraph,
        utility: &Utility,
        paths: &ShortestPaths,
        robot: NodeId,
    ) {
        let mut g = build(graph, utility, paths, robot, &self.cfg);
        self.assign_ids(&mut g);
        self.nodes_at_refresh = paths.reachable_count();
        self.decisions_since = 0;
        self.refreshes += 1;
        self.current = Some(g);
    }

    /// Gives each new node the id of the previous node it shares the most members with
    /// (greedily, largest overlaps first), or a fresh id.
    fn assign_ids(&mut self, g: &mut GlobalGraph) {
        let mut pairs = Vec::new();
        if let Some(prev) = &self.current {
            for (ni, n) in g.nodes.iter().enumerate() {
                let mut overlap: HashMap<usize, usize> = HashMap::new();
                for m in &n.members {
                    if let Some(&pi) = prev.member_of.get(m) {
                        *overlap.entry(pi).or_default() += 1;
                    }
                }
                pairs.extend(overlap.into_iter().map(|(pi, c)| (c, ni, prev.nodes[pi].id)));
            }
        }
        pairs.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut ids: Vec<Option<GlobalId>> = vec![None; g.nodes.len()];
        let mut taken = Vec::new();
        for (_, ni, old) in pairs {
            if ids[ni].is_none() && !taken.contains(&old) {
                ids[ni] = Some(old);
                taken.push(old);
            }
        }
        let robot_index = g.nodes.iter().position(|n| n.id == g.robot);
        let remap: Vec<GlobalId> = ids
            .into_iter()
            .map(|id| {
                id.unwrap_or_else(|| {
                    self.next_id += 1;
                    GlobalId(self.next_id - 1)
                })
            })
            .collect();
        for (n, id) in g.nodes.iter_mut().zip(&remap) {
            n.id = *id;
        }
        for e in &mut g.edges {
            let (a, b) = (remap[e.a.0 as usize], remap[e.b.0 as usize]);
            (e.a, e.b) = if a < b { (a, b) } else { (b, a) };
        }
        if let Some(r) = robot_index {
            g.robot = remap[r];
        }
        // Keep nodes and edges in id order (member_of indexes nodes, so rebuild it).
        g.nodes.sort_by_key(|n| n.id);
        g.edges.sort_by_key(|e| (e.a, e.b));
        g.member_of = g
            .nodes
            .iter()
            .enumerate()
            .flat_map(|(i, n)| n.members.iter().map(move |&m| (m, i)))
            .collect();
    }
}

/// Builds a global graph with provisional ids (= group index), stage by stage: G_t densely
/// indexed → Louvain → top k by Q(c) → pruned communities merged into groups → one global
/// node per group → global edges with path-length costs.
fn build(
    graph: &ViewpointGraph,
    utility: &Utility,
    paths: &ShortestPaths,
    robot: NodeId,
    cfg: &GlobalGraphConfig,
) -> GlobalGraph {
    let dense = Dense::of(graph, paths);
    let partition = louvain(&dense.adjacency, cfg.seed);
    let terms = community_terms(&dense.adjacency, &partition);
    let modularity = total_modularity(&dense.adjacency, &partition);

    // Top k by Q(c).
    let mut order: Vec<usize> = (0..partition.count()).collect();
    order.sort_by(|&a, &b| terms[b].q.total_cmp(&terms[a].q).then(a.cmp(&b)));
    let kept: Vec<usize> = order.iter().copied().take(cfg.top_k.max(1)).collect();

    let between = edges_between(&dense.adjacency, &partition);
    let groups = Groups::merge(&partition, &order, &kept, &between);
    let global_nodes = groups.nodes(graph, utility, robot, &dense, &order);
    let edges = groups.edges(graph, &dense, &between, &global_nodes);

    let robot_group = dense
        .index
        .get(robot.index())
        .and_then(|&d| groups.of_node.get(d as usize))
        .copied()
        .unwrap_or(0);
    let member_of = global_nodes
        .iter()
        .enumerate()
        .flat_map(|(i, n)| n.members.iter().map(move |&m| (m, i)))
        .collect();
    let Dense { nodes, adjacency, .. } = dense;
    GlobalGraph {
        nodes: global_nodes,
        edges,
        robot: GlobalId(robot_group as u32),
        analysis: CommunityAnalysis { nodes, adjacency, partition, terms, modularity, kept },
        member_of,
    }
}

/// G_t — the viewpoints reachable from the robot — densely indexed in `NodeId` order.
struct Dense {
    /// Viewpoint of each dense index.
    nodes: Vec<NodeId>,
    /// Dense index of each viewpoint (`u32::MAX` outside G_t).
    index: Vec<u32>,
    /// Sorted adjacency lists over dense indices.
    adjacency: Vec<Vec<u32>>,
}

impl Dense {
    fn of(graph: &ViewpointGraph, paths: &ShortestPaths) -> Self {
        let nodes: Vec<NodeId> =
            (0..graph.nodes().len() as u32).map(NodeId).filter(|&n| paths.reachable(n)).collect();
        let mut index = vec![u32::MAX; graph.nodes().len()];
        for (i, n) in nodes.iter().enumerate() {
            index[n.index()] = i as u32;
        }
        let adjacency: Vec<Vec<u32>> = nodes
            .iter()
            .map(|&n| {
                let mut a: Vec<u32> = graph
                    .node(n)
                    .neighbors
                    .iter()
                    .map(|e| index[e.0.index()])
                    .filter(|&d| d != u32::MAX)
                    .collect();
                a.sort_unstable();
                a
            })
            .collect();
        Self { nodes, index, adjacency }
    }
}

/// G_t edges between two communities, counted per (lower, higher) community pair.
fn edges_between(adjacency: &[Vec<u32>], partition: &Partition) -> HashMap<(u32, u32), u32> {
    let mut between: HashMap<(u32, u32), u32> = HashMap::new();
    for (u, nbrs) in adjacency.iter().enumerate() {
        let cu = partition.community[u];
        for &v in nbrs {
            let cv = partition.community[v as usize];
            if cu < cv {
                *between.entry((cu, cv)).or_default() += 1;
            }
        }
    }
    between
}

/// The kept communities with the pruned ones merged in: one group per global node.
struct Groups {
    /// Group of each community.
    of_community: Vec<Option<usize>>,
    /// Group of each dense node.
    of_node: Vec<usize>,
    /// Dense members of each group.
    members: Vec<Vec<u32>>,
    /// Number of groups.
    count: usize,
}

impl Groups {
    /// Merges pruned communities into the kept group they share the most edges with,
    /// most-connected first; a community that touches only pruned ones joins once one of them
    /// has joined; communities cut off from every kept one (only if G_t is disconnected) get
    /// groups of their own.
    fn merge(
        partition: &Partition,
        order: &[usize],
        kept: &[usize],
        between: &HashMap<(u32, u32), u32>,
    ) -> Self {
        let count = partition.count();
        let mut touching: Vec<Vec<(usize, u32)>> = vec![Vec::new(); count];
        for (&(a, b), &c) in between {
            touching[a as usize].push((b as usize, c));
            touching[b as usize].push((a as usize, c));
        }
        for t in &mut touching {
            t.sort_unstable();
        }
        let mut group_of: Vec<Option<usize>> = vec![None; count];
        for (gi, &c) in kept.iter().enumerate() {
            group_of[c] = Some(gi);
        }
        loop {
            let mut changed = false;
            for &c in order {
                if group_of[c].is_some() {
                    continue;
                }
                let mut per_group: Vec<(usize, u32)> = Vec::new();
                for &(o, n) in &touching[c] {
                    if let Some(g) = group_of[o] {
                        match per_group.iter_mut().find(|e| e.0 == g) {
                            Some(e) => e.1 += n,
                            None => per_group.push((g, n)),
                        }
                    }
                }
                if let Some(&(g, _)) =
                    per_group.iter().max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
                {
                    group_of[c] = Some(g);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut groups = kept.len();
        for &c in order {
            if group_of[c].is_none() {
                group_of[c] = Some(groups);
                groups += 1;
            }
        }
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); groups];
        for (i, &c) in partition.community.iter().enumerate() {
            if let Some(g) = group_of[c as usize] {
                members[g].push(i as u32);
            }
        }
        let of_node =
            partition.community.iter().map(|&c| group_of[c as usize].unwrap_or(0)).collect();
        Self { of_community: group_of, of_node, members, count: groups }
    }

    /// One global node per group: centroid snapped to the member nearest the members' mean,
    /// summed utility, explored flag, members, and its communities (the kept one first).
    fn nodes(
        &self,
        graph: &ViewpointGraph,
        utility: &Utility,
        robot: NodeId,
        dense: &Dense,
        order: &[usize],
    ) -> Vec<GlobalNode> {
        let mut comms: Vec<Vec<usize>> = vec![Vec::new(); self.count];
        for &c in order {
            if let Some(g) = self.of_community[c] {
                comms[g].push(c);
            }
        }
        (0..self.count)
            .map(|g| {
                let ms: Vec<NodeId> =
                    self.members[g].iter().map(|&i| dense.nodes[i as usize]).collect();
                let (sx, sy) = ms.iter().fold((0.0, 0.0), |(x, y), &m| {
                    (x + graph.node(m).pos.x, y + graph.node(m).pos.y)
                });
                let mean = Point2::new(sx / ms.len().max(1) as f64, sy / ms.len().max(1) as f64);
                let viewpoint = ms
                    .iter()
                    .copied()
                    .min_by(|&a, &b| {
                        graph
                            .node(a)
                            .pos
                            .distance(mean)
                            .total_cmp(&graph.node(b).pos.distance(mean))
                            .then(a.cmp(&b))
                    })
                    .unwrap_or(robot);
                let u: u32 = ms.iter().map(|&m| utility.value(m)).sum();
                GlobalNode {
                    id: GlobalId(g as u32),
                    viewpoint,
                    pos: graph.node(viewpoint).pos,
                    utility: u,
                    explored: u == 0,
                    members: ms,
                    communities: comms[g].clone(),
                }
            })
            .collect()
    }

    /// A global edge between every two groups that share G_t edges, costing the shortest
    /// path between their centroids through the two groups (through all of G_t when the two
    /// alone do not connect them).
    fn edges(
        &self,
        graph: &ViewpointGraph,
        dense: &Dense,
        between: &HashMap<(u32, u32), u32>,
        nodes: &[GlobalNode],
    ) -> Vec<GlobalEdge> {
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for &(a, b) in between.keys() {
            let group = |c: u32| self.of_community[c as usize].unwrap_or(0);
            let (ga, gb) = (group(a), group(b));
            if ga != gb {
                pairs.push((ga.min(gb), ga.max(gb)));
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        pairs
            .into_iter()
            .map(|(a, b)| {
                let (sa, sb) = (nodes[a].viewpoint, nodes[b].viewpoint);
                let in_pair = |v: NodeId| {
                    let d = dense.index[v.index()];
                    d != u32::MAX
                        && (self.of_node[d as usize] == a || self.of_node[d as usize] == b)
                };
                let cost = distance_within(graph, sa, sb, in_pair)
                    .or_else(|| paths_between(graph, sa, sb))
                    .unwrap_or(f64::INFINITY);
                GlobalEdge { a: GlobalId(a as u32), b: GlobalId(b as u32), cost_m: cost }
            })
            .collect()
    }
}

/// Shortest path between two viewpoints over all of G_t (when the two groups alone do not
/// connect their centroids).
fn paths_between(graph: &ViewpointGraph, a: NodeId, b: NodeId) -> Option<f64> {
    distance_within(graph, a, b, |_| true)
}
