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
//! Refreshing clusters G_t again, so [`GlobalGraphState::update`] only does it when G_t has
//! grown by `refresh_growth` since the last refresh or `refresh_interval` decisions have
//! passed; in between it refreshes utilities, explored flags and the robot's node.
//!
//! Up to `incremental_from` viewpoints ([`INCREMENTAL_FROM`] by default) a refresh runs
//! Louvain on all of G_t. Above, where a refresh costs tens of milliseconds however little
//! changed (G_t is indexed again and the global edges costed by path searches through their
//! two groups), a refresh updates the last partition where edges changed since
//! ([`louvain_from`], within 1 % of the modularity of a full run), keeps the edge costs of
//! groups that did not change, and comes only with growth: in between, new viewpoints join
//! the global node of a neighbour that is a member.

use super::louvain::{Partition, louvain, louvain_from};
use super::modularity::{CommunityTerm, community_terms, total_modularity};
use crate::graph::paths::RestrictedSearch;
use crate::graph::{EdgeChanges, NodeId, ShortestPaths, Utility, ViewpointGraph};
use fare_sim::Point2;
use serde::Serialize;
use std::collections::{HashMap, HashSet};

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
    /// Refresh at least every this many decisions (when G_t changed at all), below
    /// `incremental_from` viewpoints.
    pub refresh_interval: u32,
    /// Size of G_t (viewpoints) from which refreshes update the last partition and come only
    /// with growth (see the module documentation); [`INCREMENTAL_FROM`] when not given.
    #[serde(default = "default_incremental_from")]
    pub incremental_from: usize,
}

fn default_incremental_from() -> usize {
    INCREMENTAL_FROM
}

impl Default for GlobalGraphConfig {
    fn default() -> Self {
        Self {
            top_k: 16,
            seed: 0,
            refresh_growth: 0.1,
            refresh_interval: 20,
            incremental_from: INCREMENTAL_FROM,
        }
    }
}

/// The default size of G_t (viewpoints) from which a refresh updates the last partition
/// instead of running Louvain on all of G_t (`communities.incremental_from`): above every
/// graph of the 80 × 60 and 130 × 100 m benchmarks (≤ 7 700 viewpoints), so their
/// communities are those of a full run.
pub const INCREMENTAL_FROM: usize = 10_000;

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
    /// Centroid pairs (lower group first at build time) whose edge cost was found within
    /// their two groups: the costs a later refresh may keep.
    within: HashSet<(NodeId, NodeId)>,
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

    /// Puts the viewpoints of `fresh` that joined G_t since the last refresh (and those they
    /// bring in) into the global node of a neighbour that is a member, the lowest such
    /// neighbour's, so that frontier found between refreshes belongs to a global node. Used
    /// on large graphs, where refreshes wait for G_t to grow by the configured share.
    fn join_new(&mut self, graph: &ViewpointGraph, paths: &ShortestPaths, fresh: &[NodeId]) {
        let mut line: std::collections::VecDeque<NodeId> = fresh
            .iter()
            .copied()
            .filter(|n| paths.reachable(*n) && !self.member_of.contains_key(n))
            .collect();
        let mut waiting = 0;
        while let Some(v) = line.pop_front() {
            if self.member_of.contains_key(&v) {
                continue;
            }
            let home = graph
                .node(v)
                .neighbors
                .iter()
                .filter_map(|e| self.member_of.get(&e.0).map(|&i| (e.0, i)))
                .min();
            match home {
                Some((_, i)) => {
                    let members = &mut self.nodes[i].members;
                    let at = members.binary_search(&v).unwrap_or_else(|k| k);
                    members.insert(at, v);
                    self.member_of.insert(v, i);
                    waiting = 0;
                    for e in &graph.node(v).neighbors {
                        if paths.reachable(e.0) && !self.member_of.contains_key(&e.0) {
                            line.push_back(e.0);
                        }
                    }
                }
                // No member beside it yet: try again once the others have joined.
                None if waiting <= line.len() => {
                    waiting += 1;
                    line.push_back(v);
                }
                None => {}
            }
        }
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
    /// Each viewpoint's Louvain community at the last refresh (`u32::MAX` outside G_t).
    labels: Vec<u32>,
    /// Viewpoints whose edges changed since the last refresh.
    touched: Vec<bool>,
    /// Whether changes were lost since (then the next refresh runs in full).
    lost_changes: bool,
    /// Viewpoints whose edges changed since the last decision.
    fresh: Vec<NodeId>,
    /// Whether new viewpoints joined global nodes since the last refresh ([`GlobalGraph::join_new`]).
    joined_since_refresh: bool,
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
            labels: Vec::new(),
            touched: Vec::new(),
            lost_changes: false,
            fresh: Vec::new(),
            joined_since_refresh: false,
        }
    }

    /// Notes the viewpoints whose edges changed, for the next refresh.
    pub fn note_changes(&mut self, changes: &EdgeChanges) {
        self.lost_changes |= changes.overflowed;
        for &(a, b) in &changes.pairs {
            for n in [a, b] {
                if self.touched.len() <= n.index() {
                    self.touched.resize(n.index() + 1, false);
                }
                self.touched[n.index()] = true;
                self.fresh.push(n);
            }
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
        // On a large G_t new viewpoints join between refreshes instead (see `join_new`).
        let due = self.decisions_since >= self.cfg.refresh_interval
            && size != self.nodes_at_refresh
            && size < self.cfg.incremental_from;
        if self.current.is_none() || grown || due {
            self.refresh(graph, utility, paths, robot);
            true
        } else {
            let fresh = std::mem::take(&mut self.fresh);
            if let Some(g) = &mut self.current {
                if size >= self.cfg.incremental_from {
                    // The first time since the refresh (G_t may have crossed the threshold
                    // since), every viewpoint changed since it; then this decision's.
                    let candidates: Vec<NodeId> = if self.lost_changes {
                        (0..graph.nodes().len() as u32).map(NodeId).collect()
                    } else if self.joined_since_refresh {
                        fresh
                    } else {
                        (0..self.touched.len() as u32)
                            .filter(|&i| self.touched[i as usize])
                            .map(NodeId)
                            .collect()
                    };
                    g.join_new(graph, paths, &candidates);
                    self.joined_since_refresh = true;
                }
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
        let prior = (!self.lost_changes && !self.labels.is_empty()).then_some(Prior {
            labels: &self.labels,
            touched: &self.touched,
            graph: self.current.as_ref(),
        });
        let mut g = build(graph, utility, paths, robot, &self.cfg, prior);
        self.labels.clear();
        self.labels.resize(graph.nodes().len(), u32::MAX);
        for (d, &n) in g.analysis.nodes.iter().enumerate() {
            self.labels[n.index()] = g.analysis.partition.community[d];
        }
        self.touched.clear();
        self.fresh.clear();
        self.joined_since_refresh = false;
        self.lost_changes = false;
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

/// The last refresh's communities and what changed since.
struct Prior<'a> {
    /// Community per viewpoint (`u32::MAX` outside the last G_t).
    labels: &'a [u32],
    /// Viewpoints whose edges changed since.
    touched: &'a [bool],
    /// The last global graph.
    graph: Option<&'a GlobalGraph>,
}

impl Prior<'_> {
    /// The last graph's node that `node` still is exactly — on the same viewpoint, with the
    /// same members, none of whose edges changed since — so that paths through it are the same.
    fn unchanged(&self, node: &GlobalNode) -> Option<GlobalId> {
        let old = self.graph?.nodes.iter().find(|n| n.viewpoint == node.viewpoint)?;
        let touched = |m: &NodeId| self.touched.get(m.index()).copied().unwrap_or(false);
        (old.members == node.members && !node.members.iter().any(touched)).then_some(old.id)
    }

    /// The last graph's cost from viewpoint `from` to `to` between its nodes `a` and `b`, when
    /// it was found within the two.
    fn cost_within(
        &self,
        (from, a): (NodeId, GlobalId),
        (to, b): (NodeId, GlobalId),
    ) -> Option<f64> {
        let g = self.graph.filter(|g| g.within.contains(&(from, to)))?;
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        g.edges.iter().find(|e| e.a == lo && e.b == hi).map(|e| e.cost_m)
    }
}

/// Builds a global graph with provisional ids (= group index), stage by stage: G_t densely
/// indexed → Louvain (or, on a large G_t, the `prior` partition updated) → top k by Q(c) →
/// pruned communities merged into groups → one global node per group → global edges with
/// path-length costs.
fn build(
    graph: &ViewpointGraph,
    utility: &Utility,
    paths: &ShortestPaths,
    robot: NodeId,
    cfg: &GlobalGraphConfig,
    prior: Option<Prior<'_>>,
) -> GlobalGraph {
    let dense = Dense::of(graph, paths);
    let partition = match &prior {
        Some(p) if dense.nodes.len() >= cfg.incremental_from => {
            let start: Vec<u32> = dense
                .nodes
                .iter()
                .map(|n| p.labels.get(n.index()).copied().unwrap_or(u32::MAX))
                .collect();
            let revisit: Vec<u32> = (0..dense.nodes.len() as u32)
                .filter(|&d| {
                    p.touched.get(dense.nodes[d as usize].index()).copied().unwrap_or(false)
                })
                .collect();
            louvain_from(&dense.adjacency, cfg.seed, &start, &revisit)
        }
        _ => louvain(&dense.adjacency, cfg.seed),
    };
    let terms = community_terms(&dense.adjacency, &partition);
    let modularity = total_modularity(&dense.adjacency, &partition);

    // Top k by Q(c).
    let mut order: Vec<usize> = (0..partition.count()).collect();
    order.sort_by(|&a, &b| terms[b].q.total_cmp(&terms[a].q).then(a.cmp(&b)));
    let kept: Vec<usize> = order.iter().copied().take(cfg.top_k.max(1)).collect();

    let between = edges_between(&dense.adjacency, &partition);
    let groups = Groups::merge(&partition, &order, &kept, &between);
    let global_nodes = groups.nodes(graph, utility, robot, &dense, &order);
    let (edges, within) = groups.edges(graph, &dense, &between, &global_nodes, prior.as_ref());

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
        within,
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
    /// alone do not connect them). A cost found within the two groups is taken from `prior`
    /// when neither group changed since ([`Prior::unchanged`]). Returns the edges and the
    /// centroid pairs costed within their two groups.
    fn edges(
        &self,
        graph: &ViewpointGraph,
        dense: &Dense,
        between: &HashMap<(u32, u32), u32>,
        nodes: &[GlobalNode],
        prior: Option<&Prior<'_>>,
    ) -> (Vec<GlobalEdge>, HashSet<(NodeId, NodeId)>) {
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
        // Each group's node in the last graph, where it did not change.
        let same: Vec<Option<GlobalId>> =
            nodes.iter().map(|n| prior.and_then(|p| p.unchanged(n))).collect();
        let mut search = RestrictedSearch::default();
        let mut within = HashSet::new();
        let edges = pairs
            .into_iter()
            .map(|(a, b)| {
                let (sa, sb) = (nodes[a].viewpoint, nodes[b].viewpoint);
                let kept = prior
                    .zip(same[a].zip(same[b]))
                    .and_then(|(p, (ia, ib))| p.cost_within((sa, ia), (sb, ib)));
                let in_pair = |v: NodeId| {
                    let d = dense.index[v.index()];
                    d != u32::MAX
                        && (self.of_node[d as usize] == a || self.of_node[d as usize] == b)
                };
                let found = kept.or_else(|| search.distances(graph, sa, &[sb], in_pair)[0]);
                if found.is_some() {
                    within.insert((sa, sb));
                }
                let cost = found
                    .or_else(|| search.distances(graph, sa, &[sb], |_| true)[0])
                    .unwrap_or(f64::INFINITY);
                GlobalEdge { a: GlobalId(a as u32), b: GlobalId(b as u32), cost_m: cost }
            })
            .collect();
        (edges, within)
    }
}
