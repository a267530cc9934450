//! Louvain community detection (Blondel et al. 2008) on an unweighted, undirected graph.
//!
//! The method alternates two phases until modularity stops improving:
//!
//! 1. **local moving** — every node, visited in a seeded random order, moves to the neighbouring
//!    community with the largest modularity gain (staying put unless some gain is strictly
//!    positive; ties go to the lowest community id). Passes over all nodes repeat until no node
//!    moves, or a pass improves modularity by no more than the threshold (as in Blondel et
//!    al.'s reference code).
//! 2. **aggregation** — each community becomes one node of a new, weighted graph: edges between
//!    communities add up, edges inside a community become a self-loop on its node.
//!
//! The levels stop when a local-moving phase moves nothing, or when one level improves
//! modularity by no more than the threshold ([`DEFAULT_THRESHOLD`], like networkx's
//! `threshold`).
//!
//! Plain Louvain locks every node into its level-0 community once the graph is aggregated, so
//! a node moved early into the wrong community stays there; on small graphs (a few hundred
//! viewpoints) that costs a few percent of modularity against the best of several networkx
//! runs. Two standard remedies are applied, both cheap next to one run:
//!
//! - **refinement by iteration** (iterated Louvain): the levels are run again starting from
//!   the last partition instead of singletons, so single nodes can move between the found
//!   communities and the coarse graph can merge further; repeated while modularity improves
//!   (at most [`LouvainOptions::iterations`] rounds);
//! - **restarts**: [`LouvainOptions::restarts`] runs with node orders drawn from the seed's
//!   random stream; the partition of highest modularity is kept (the first on a tie). Small
//!   graphs get more restarts than large ones ([`LouvainOptions::for_graph`]).
//!
//! Measured on 27 viewpoint graphs (three worlds; two seeds after 20–200 greedy decisions at
//! 80 × 60 m, 280–1750 nodes, and whole 130 × 100 m explorations, 4700–7700 nodes) against the
//! best of five networkx 3.6.1 `louvain_communities` seeds: one plain run reaches 97.1 %
//! (worst) / 99.5 % (mean) of that modularity, [`louvain`] 99.7 % / 100.5 %, in 1.9× the total
//! time of plain runs (still 10–30× faster than one networkx run). In a whole `fare`
//! exploration (indoor 80 × 60 m, seed 1) the communities stage went from 0.34 to 0.45 ms per
//! decision, the decision from 2.15 to 2.19 ms.
//!
//! Aggregated graphs follow networkx's convention for self-loops: a self-loop of weight `w`
//! adds `w` to the internal weight of its node and `2w` to its degree.
//!
//! Because the input is unweighted, every weight, degree and community total stays an integer
//! through the levels, so gains are compared exactly in integer arithmetic (`2m·k_{u,c} −
//! k_u·Σ_tot(c)`, in `i128`), and partitions are ranked by their exact modularity numerator.
//! The result therefore depends only on the graph and the seed, never on rounding; each move
//! strictly increases modularity, which also guarantees termination.

use rand::{SeedableRng, seq::SliceRandom};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Smallest modularity improvement of a local-moving pass or of a level that is worth another
/// one (networkx's default `threshold`).
pub const DEFAULT_THRESHOLD: f64 = 1e-7;

/// A partition of the nodes `0..n` of a graph into communities.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Partition {
    /// Community id of each node. Ids are dense (`0..k`) and numbered in order of first
    /// appearance by node index, so node 0 (if any) is always in community 0.
    pub community: Vec<u32>,
}

impl Partition {
    /// A partition built from arbitrary labels, one per node: nodes with equal labels share a
    /// community. Ids are renumbered densely in order of first appearance by node index.
    pub fn from_labels(labels: &[u32]) -> Self {
        let mut dense: HashMap<u32, u32> = HashMap::new();
        let community = labels
            .iter()
            .map(|&label| {
                let next = dense.len() as u32;
                *dense.entry(label).or_insert(next)
            })
            .collect();
        Self { community }
    }

    /// Every node in its own community.
    pub fn singletons(n: usize) -> Self {
        Self { community: (0..n as u32).collect() }
    }

    /// Number of communities (`max id + 1`, or 0 for an empty partition).
    pub fn count(&self) -> usize {
        self.community.iter().max().map_or(0, |&max| max as usize + 1)
    }

    /// The members of each community, in community-id order, each list sorted ascending.
    pub fn members(&self) -> Vec<Vec<u32>> {
        let mut members = vec![Vec::new(); self.count()];
        for (node, &c) in self.community.iter().enumerate() {
            members[c as usize].push(node as u32);
        }
        members
    }
}

/// How much work [`louvain_with`] spends on one graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LouvainOptions {
    /// Another pass of local moving, or another level, is tried only while the last one
    /// improved modularity by more than this.
    pub threshold: f64,
    /// Independent runs (different node orders from the seed's stream); the best is kept.
    pub restarts: u32,
    /// Rounds of each run: the first starts from singletons, each further one from the last
    /// partition; rounds stop early once one does not improve modularity.
    pub iterations: u32,
}

impl Default for LouvainOptions {
    /// Three restarts of up to four rounds each (what [`louvain`] uses on small graphs).
    fn default() -> Self {
        Self { threshold: DEFAULT_THRESHOLD, restarts: 3, iterations: 4 }
    }
}

impl LouvainOptions {
    /// What [`louvain`] spends on a graph of `nodes` nodes. Single runs fall short of
    /// networkx's best on small graphs (down to 97 % on viewpoint graphs of 300–600 nodes) but
    /// match it on large ones (≥ 99.7 % above 4000 nodes), where every extra run costs the most
    /// and the decision loop pays for it: three restarts of up to four rounds up to 1000 nodes,
    /// two of up to two rounds up to 2500, one plain run above.
    pub fn for_graph(nodes: usize) -> Self {
        let (restarts, iterations) = match nodes {
            0..=1000 => (3, 4),
            1001..=2500 => (2, 2),
            _ => (1, 1),
        };
        Self { threshold: DEFAULT_THRESHOLD, restarts, iterations }
    }

    /// One plain Louvain run (Blondel et al.): a single restart of a single round.
    pub fn plain(threshold: f64) -> Self {
        Self { threshold, restarts: 1, iterations: 1 }
    }
}

/// Louvain communities of `adjacency` with the options for its size
/// ([`LouvainOptions::for_graph`]).
///
/// `adjacency[u]` lists the neighbours of node `u`; the graph must be simple and undirected
/// (each edge listed from both ends, no duplicates; self-loops are ignored). Nodes without
/// neighbours stay singleton communities; an empty graph gives an empty partition. The same
/// graph and `seed` always give the same partition.
///
/// # Panics
///
/// If a neighbour id is not below `adjacency.len()`.
pub fn louvain(adjacency: &[Vec<u32>], seed: u64) -> Partition {
    louvain_with(adjacency, seed, &LouvainOptions::for_graph(adjacency.len()))
}

/// One plain Louvain run with an explicit threshold ([`LouvainOptions::plain`]).
///
/// # Panics
///
/// If a neighbour id is not below `adjacency.len()`.
pub fn louvain_with_threshold(adjacency: &[Vec<u32>], seed: u64, threshold: f64) -> Partition {
    louvain_with(adjacency, seed, &LouvainOptions::plain(threshold))
}

/// Louvain communities of `adjacency` with explicit options (see the module documentation).
///
/// # Panics
///
/// If a neighbour id is not below `adjacency.len()`.
pub fn louvain_with(adjacency: &[Vec<u32>], seed: u64, opts: &LouvainOptions) -> Partition {
    let graph = WeightedGraph::from_adjacency(adjacency);
    if graph.two_m == 0 {
        return Partition::singletons(adjacency.len());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut scratch = Scratch::default();
    let mut best: Option<(i128, Vec<u32>)> = None;
    for _ in 0..opts.restarts.max(1) {
        let (labels, score) =
            rounds(&graph, None, opts.iterations.max(1), opts.threshold, &mut rng, &mut scratch)
                .expect("at least one round ran");
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, labels));
        }
    }
    Partition::from_labels(&best.expect("at least one restart ran").1)
}

/// Up to `count` rounds of the levels ([`run_levels`]), each from the last kept partition —
/// the first from `start` (labels and their [`WeightedGraph::partition_score`]) or from
/// singletons — kept while a round raises the score. Returns the last kept labels and score:
/// `start` itself when no round gained, `None` only without `start` and rounds.
fn rounds(
    graph: &WeightedGraph,
    start: Option<(Vec<u32>, i128)>,
    count: u32,
    threshold: f64,
    rng: &mut ChaCha8Rng,
    scratch: &mut Scratch,
) -> Option<(Vec<u32>, i128)> {
    let (mut labels, mut score) = match start {
        Some((l, s)) => (Some(l), s),
        None => (None, i128::MIN),
    };
    for _ in 0..count {
        let next = run_levels(graph, labels.as_deref(), threshold, rng, scratch);
        let next_score = graph.partition_score(&next, scratch);
        if next_score <= score {
            break;
        }
        (labels, score) = (Some(next), next_score);
    }
    labels.map(|l| (l, score))
}

/// Louvain communities of `adjacency` updated from an earlier partition instead of found
/// from scratch, for a graph that changed in a few places since.
///
/// `start[u]` is node `u`'s community in the earlier partition (any labels; `u32::MAX` for a
/// node that is new: it starts alone); `revisit` lists the nodes whose edges changed (new nodes
/// are revisited anyway). Local moving visits only those, in a seeded shuffled order, and a
/// node that moves puts its neighbours outside its new community back in line (the queue of
/// Traag et al.'s Leiden local moving), until no move gains; the communities are then
/// aggregated and the usual levels run on top, so they can still merge as the graph grows.
/// Work is proportional to the changed part and the number of communities, apart from the
/// linear passes that build and aggregate the graph. Deterministic for a given input and
/// `seed`. The modularity is checked against [`louvain`] on the same graphs in the tests and
/// in the decision bench.
///
/// # Panics
///
/// If a neighbour id is not below `adjacency.len()`, or `start` has another length.
pub fn louvain_from(
    adjacency: &[Vec<u32>],
    seed: u64,
    start: &[u32],
    revisit: &[u32],
) -> Partition {
    assert_eq!(start.len(), adjacency.len(), "one earlier label per node");
    let graph = WeightedGraph::from_adjacency(adjacency);
    let n = graph.len();
    if graph.two_m == 0 {
        return Partition::singletons(n);
    }
    // Earlier labels renumbered below n; new nodes alone.
    let mut dense: HashMap<u32, u32> = HashMap::new();
    let mut community: Vec<u32> = Vec::with_capacity(n);
    let mut line: Vec<u32> = Vec::new();
    for (u, &label) in start.iter().enumerate() {
        if label == u32::MAX {
            community.push(u32::MAX);
            line.push(u as u32);
        } else {
            let next = dense.len() as u32;
            community.push(*dense.entry(label).or_insert(next));
        }
    }
    // The communities a change touches start again from singletons: a community that grew
    // at its edge may be better cut another way now.
    let mut affected = vec![false; dense.len()];
    let touched = revisit.iter().copied().filter(|&u| (u as usize) < n);
    for u in touched.chain(line.clone()) {
        for v in std::iter::once(u as usize).chain(graph.arcs(u as usize).map(|(v, _)| v)) {
            if let Some(a) = affected.get_mut(community[v] as usize) {
                *a = true;
            }
        }
    }
    // Kept communities renumbered densely first, then one id per reset node: all below n.
    let mut kept_id = vec![u32::MAX; dense.len()];
    let mut next = 0u32;
    for (k, id) in kept_id.iter_mut().enumerate() {
        if !affected[k] {
            *id = next;
            next += 1;
        }
    }
    let mut reset = vec![false; n];
    for (u, c) in community.iter_mut().enumerate() {
        if *c == u32::MAX || affected[*c as usize] {
            if *c != u32::MAX {
                line.push(u as u32);
            }
            reset[u] = true;
            *c = next;
            next += 1;
        } else {
            *c = kept_id[*c as usize];
        }
    }
    line.sort_unstable();
    line.dedup();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    line.shuffle(&mut rng);
    let mut scratch = Scratch::default();
    queued_moves(&graph, &mut community, line, &mut scratch);
    // The levels above run on a graph of communities, small next to G_t: rounds from the
    // last partition (see [`louvain_with`]) are cheap there.
    let (level, ids) = aggregate(&graph, &community, &mut scratch);
    let (top, _) =
        rounds(&level, None, 4, DEFAULT_THRESHOLD, &mut rng, &mut scratch).expect("one round ran");
    // Then one pass over the nodes on the borders of the communities that changed.
    let mut labels: Vec<u32> = community.iter().map(|&c| top[ids[c as usize] as usize]).collect();
    let border: Vec<u32> = (0..n as u32)
        .filter(|&u| reset[u as usize] || graph.arcs(u as usize).any(|(v, _)| reset[v]))
        .filter(|&u| graph.arcs(u as usize).any(|(v, _)| labels[v] != labels[u as usize]))
        .collect();
    labels = Partition::from_labels(&labels).community;
    queued_moves(&graph, &mut labels, border, &mut scratch);
    // Last, one round of the levels over all of G_t from that partition (the refinement of
    // [`louvain_with`]): a linear pass or two that repairs what the local update missed, kept
    // only if it gains.
    let labels = Partition::from_labels(&labels).community;
    let score = graph.partition_score(&labels, &mut scratch);
    let (labels, _) =
        rounds(&graph, Some((labels, score)), 1, DEFAULT_THRESHOLD, &mut rng, &mut scratch)
            .expect("a start was given");
    Partition::from_labels(&labels)
}

/// Local moving of the nodes in `line` and of those their moves put back in line, on the
/// partition `community` (ids below `graph.len()`), each move to the neighbouring community of
/// largest gain (ties as in [`local_moving`]), until the line is empty.
fn queued_moves(
    graph: &WeightedGraph,
    community: &mut [u32],
    line: Vec<u32>,
    scratch: &mut Scratch,
) {
    let n = graph.len();
    let mut tot = vec![0u64; n];
    for (u, &c) in community.iter().enumerate() {
        tot[c as usize] += graph.degrees[u];
    }
    let mut queued = vec![false; n];
    for &u in &line {
        queued[u as usize] = true;
    }
    let mut line: std::collections::VecDeque<u32> = line.into();
    scratch.reset(n);
    while let Some(u) = line.pop_front() {
        let u = u as usize;
        queued[u] = false;
        let k_u = graph.degrees[u];
        if k_u == 0 {
            continue;
        }
        let (own, best, _) = best_move(graph, u, community, &mut tot, scratch);
        tot[best] += k_u;
        if best != own {
            community[u] = best as u32;
            for (v, _) in graph.arcs(u) {
                if !queued[v] && community[v] as usize != best {
                    queued[v] = true;
                    line.push_back(v as u32);
                }
            }
        }
    }
}

/// The Louvain levels on `graph`, from singletons or from the partition `start` (labels per
/// node): local moving, aggregation, again on the aggregated graph, until a level moves nothing
/// or gains no more than `threshold`. Returns each node's community label.
fn run_levels(
    graph: &WeightedGraph,
    start: Option<&[u32]>,
    threshold: f64,
    rng: &mut ChaCha8Rng,
    scratch: &mut Scratch,
) -> Vec<u32> {
    // `assignment[u]`: the node of the current level graph that holds original node `u`.
    let mut assignment: Vec<u32> = (0..graph.len() as u32).collect();
    let mut level = std::borrow::Cow::Borrowed(graph);
    let mut modularity = graph.singleton_modularity();
    let mut initial = start.map(<[u32]>::to_vec);
    loop {
        let from_start = initial.is_some();
        let community = match local_moving(&level, initial.take(), threshold, rng, scratch) {
            Some(c) => c,
            None => break,
        };
        let (next, dense) = aggregate(&level, &community, scratch);
        for a in &mut assignment {
            *a = dense[community[*a as usize] as usize];
        }
        let next_modularity = next.singleton_modularity();
        level = std::borrow::Cow::Owned(next);
        // A round that starts from a partition may gain little on its first level and still
        // merge on the next: only levels from singletons stop on a small gain.
        if !from_start && next_modularity - modularity <= threshold {
            break;
        }
        modularity = next_modularity;
    }
    assignment
}

/// An undirected graph with integer weights, in compressed rows: each edge between distinct
/// nodes is stored from both ends, self-loops apart.
#[derive(Debug, Clone)]
struct WeightedGraph {
    /// `offsets[u]..offsets[u + 1]` indexes the arcs leaving `u`.
    offsets: Vec<usize>,
    /// Arc heads (never the tail itself).
    targets: Vec<u32>,
    /// Arc weights, all positive.
    weights: Vec<u64>,
    /// Weight of each node's self-loop (0 for none).
    self_loops: Vec<u64>,
    /// Weighted degree: arc weights plus twice the self-loop.
    degrees: Vec<u64>,
    /// Twice the total edge weight (the sum of the degrees).
    two_m: u64,
}

impl WeightedGraph {
    fn from_adjacency(adjacency: &[Vec<u32>]) -> Self {
        let n = adjacency.len();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut targets = Vec::with_capacity(adjacency.iter().map(Vec::len).sum());
        offsets.push(0);
        for (u, neighbours) in adjacency.iter().enumerate() {
            targets.extend(neighbours.iter().copied().filter(|&v| v as usize != u));
            offsets.push(targets.len());
        }
        assert!(targets.iter().all(|&v| (v as usize) < n), "neighbour id out of range");
        let weights = vec![1; targets.len()];
        let degrees: Vec<u64> = offsets.windows(2).map(|w| (w[1] - w[0]) as u64).collect();
        let two_m = targets.len() as u64;
        Self { offsets, targets, weights, self_loops: vec![0; n], degrees, two_m }
    }

    fn len(&self) -> usize {
        self.degrees.len()
    }

    fn arcs(&self, u: usize) -> impl Iterator<Item = (usize, u64)> + '_ {
        let range = self.offsets[u]..self.offsets[u + 1];
        self.targets[range.clone()].iter().zip(&self.weights[range]).map(|(&v, &w)| (v as usize, w))
    }

    /// Modularity of the partition into single nodes: `Σ_i [s_i/m − (k_i/2m)²]`, with `s_i` the
    /// self-loop weight, evaluated exactly as `Σ_i (2·2m·s_i − k_i²) / (2m)²`.
    fn singleton_modularity(&self) -> f64 {
        if self.two_m == 0 {
            return 0.0;
        }
        let two_m = i128::from(self.two_m);
        let numerator: i128 = self
            .self_loops
            .iter()
            .zip(&self.degrees)
            .map(|(&s, &k)| 2 * two_m * i128::from(s) - i128::from(k) * i128::from(k))
            .sum();
        numerator as f64 / (two_m * two_m) as f64
    }
}

impl WeightedGraph {
    /// Modularity of the partition `labels` (a community id below `len()` per node) times
    /// `(2m)²`, exactly: `Σ_c (2m·2·in_c − tot_c²)`, so partitions compare without rounding.
    fn partition_score(&self, labels: &[u32], scratch: &mut Scratch) -> i128 {
        scratch.reset(self.len());
        let mut twice_inner: u64 = 0;
        for (u, &c) in labels.iter().enumerate() {
            twice_inner += 2 * self.self_loops[u];
            twice_inner +=
                self.arcs(u).filter(|&(v, _)| labels[v] == c).map(|(_, w)| w).sum::<u64>();
            if self.degrees[u] > 0 {
                scratch.add(c as usize, self.degrees[u]);
            }
        }
        let tot_sq: i128 =
            scratch.touched.iter().map(|&c| i128::from(scratch.acc[c as usize]).pow(2)).sum();
        scratch.clear_touched();
        i128::from(self.two_m) * i128::from(twice_inner) - tot_sq
    }
}

/// Buffers reused across phases and levels.
#[derive(Debug, Default)]
struct Scratch {
    /// Weight from the current node (or community) to each community; 0 when untouched.
    acc: Vec<u64>,
    /// Communities with a non-zero entry in `acc`.
    touched: Vec<u32>,
}

impl Scratch {
    fn reset(&mut self, n: usize) {
        self.acc.clear();
        self.acc.resize(n, 0);
        self.touched.clear();
    }

    fn add(&mut self, c: usize, w: u64) {
        if self.acc[c] == 0 {
            self.touched.push(c as u32);
        }
        self.acc[c] += w;
    }

    fn clear_touched(&mut self) {
        for &c in &self.touched {
            self.acc[c as usize] = 0;
        }
        self.touched.clear();
    }
}

/// Node `u` (of positive degree) taken out of its community: its community, the neighbouring
/// community of largest modularity gain (its own unless some gain is strictly larger; ties
/// to the lowest id), and that gain over staying, times 2m². `tot[own]` loses `u`'s degree;
/// the caller adds it to the chosen community's.
fn best_move(
    graph: &WeightedGraph,
    u: usize,
    community: &[u32],
    tot: &mut [u64],
    scratch: &mut Scratch,
) -> (usize, usize, i128) {
    let k_u = graph.degrees[u];
    let own = community[u] as usize;
    for (v, w) in graph.arcs(u) {
        scratch.add(community[v] as usize, w);
    }
    tot[own] -= k_u;
    let two_m = i128::from(graph.two_m);
    // Gain of joining c (u already removed), times 2m²: 2m·k_{u,c} − k_u·Σ_tot(c).
    let score =
        |k_uc: u64, tot_c: u64| two_m * i128::from(k_uc) - i128::from(k_u) * i128::from(tot_c);
    let own_score = score(scratch.acc[own], tot[own]);
    let (mut best, mut best_score) = (own, own_score);
    for &c in &scratch.touched {
        let c = c as usize;
        if c == own {
            continue;
        }
        let s = score(scratch.acc[c], tot[c]);
        if s > best_score || (s == best_score && best != own && c < best) {
            (best, best_score) = (c, s);
        }
    }
    scratch.clear_touched();
    (own, best, best_score - own_score)
}

/// The local-moving phase on `graph`, starting from singletons or from `initial` (a community
/// id below `graph.len()` per node), visiting nodes in one seeded shuffled order. Passes repeat
/// while nodes move and a pass gains more than `threshold`. Returns each node's community (ids
/// are node ids of `graph`), or `None` when it started from singletons and no node moved.
fn local_moving(
    graph: &WeightedGraph,
    initial: Option<Vec<u32>>,
    threshold: f64,
    rng: &mut ChaCha8Rng,
    scratch: &mut Scratch,
) -> Option<Vec<u32>> {
    let n = graph.len();
    let from_partition = initial.is_some();
    let mut community: Vec<u32> = initial.unwrap_or_else(|| (0..n as u32).collect());
    let mut tot = vec![0u64; n];
    for (u, &c) in community.iter().enumerate() {
        tot[c as usize] += graph.degrees[u];
    }
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.shuffle(rng);
    scratch.reset(n);
    let two_m = i128::from(graph.two_m);
    // ΔQ = score difference / 2m² = 2·difference / (2m)².
    let to_modularity = 2.0 / (two_m * two_m) as f64;
    let mut moved = false;
    loop {
        let mut moves = 0usize;
        let mut pass_gain: i128 = 0;
        for &u in &order {
            let u = u as usize;
            let k_u = graph.degrees[u];
            if k_u == 0 {
                continue;
            }
            let (own, best, gain) = best_move(graph, u, &community, &mut tot, scratch);
            tot[best] += k_u;
            if best != own {
                community[u] = best as u32;
                moves += 1;
                pass_gain += gain;
            }
        }
        if moves == 0 {
            break;
        }
        moved = true;
        if pass_gain as f64 * to_modularity <= threshold {
            break;
        }
    }
    (moved || from_partition).then_some(community)
}

/// The aggregation phase: one node per community of `community`. Returns the new graph and, per
/// community id of `community`, its node in the new graph (`u32::MAX` for unused ids); new
/// nodes are numbered in order of first appearance by node index.
fn aggregate(
    graph: &WeightedGraph,
    community: &[u32],
    scratch: &mut Scratch,
) -> (WeightedGraph, Vec<u32>) {
    let n = graph.len();
    let mut dense = vec![u32::MAX; n];
    let mut k = 0usize;
    for &c in community {
        if dense[c as usize] == u32::MAX {
            dense[c as usize] = k as u32;
            k += 1;
        }
    }
    // Members of each new node, grouped by a counting sort.
    let mut start = vec![0usize; k + 1];
    for &c in community {
        start[dense[c as usize] as usize + 1] += 1;
    }
    for i in 0..k {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; n];
    for (u, &c) in community.iter().enumerate() {
        let d = dense[c as usize] as usize;
        members[fill[d]] = u as u32;
        fill[d] += 1;
    }

    scratch.reset(k);
    let mut offsets = Vec::with_capacity(k + 1);
    let mut targets = Vec::new();
    let mut weights = Vec::new();
    let mut self_loops = vec![0u64; k];
    let mut degrees = vec![0u64; k];
    offsets.push(0);
    for c in 0..k {
        for &u in &members[start[c]..start[c + 1]] {
            let u = u as usize;
            self_loops[c] += graph.self_loops[u];
            degrees[c] += graph.degrees[u];
            for (v, w) in graph.arcs(u) {
                let d = dense[community[v] as usize] as usize;
                if d == c {
                    // Each internal edge appears from both ends: count it once.
                    if u < v {
                        self_loops[c] += w;
                    }
                } else {
                    scratch.add(d, w);
                }
            }
        }
        for &d in &scratch.touched {
            targets.push(d);
            weights.push(scratch.acc[d as usize]);
        }
        scratch.clear_touched();
        offsets.push(targets.len());
    }
    let next = WeightedGraph { offsets, targets, weights, self_loops, degrees, two_m: graph.two_m };
    (next, dense)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::communities::modularity::tests::{KARATE_EDGES, adjacency_from_edges};
    use crate::communities::modularity::total_modularity;
    use rand::Rng;

    fn clique_edges(nodes: std::ops::Range<u32>) -> Vec<(u32, u32)> {
        let mut edges = Vec::new();
        for u in nodes.clone() {
            for v in u + 1..nodes.end {
                edges.push((u, v));
            }
        }
        edges
    }

    /// `count` cliques of `size` nodes, clique `i` joined to clique `i + 1` (mod `count`) by one
    /// edge, like networkx's `ring_of_cliques`.
    fn ring_of_cliques(count: u32, size: u32) -> Vec<Vec<u32>> {
        let mut edges = Vec::new();
        for i in 0..count {
            edges.extend(clique_edges(i * size..(i + 1) * size));
            let next = (i + 1) % count;
            edges.push((i * size + 1, next * size));
        }
        adjacency_from_edges((count * size) as usize, &edges)
    }

    /// A planted partition: `groups` groups of `size`, edges inside with probability `p_in`,
    /// across with `p_out`.
    fn planted(groups: u32, size: u32, p_in: f64, p_out: f64, seed: u64) -> Vec<Vec<u32>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = groups * size;
        let mut edges = Vec::new();
        for u in 0..n {
            for v in u + 1..n {
                let p = if u / size == v / size { p_in } else { p_out };
                if rng.random_bool(p) {
                    edges.push((u, v));
                }
            }
        }
        adjacency_from_edges(n as usize, &edges)
    }

    fn grid_8(side: u32) -> Vec<Vec<u32>> {
        let id = |x: u32, y: u32| y * side + x;
        let mut edges = Vec::new();
        for y in 0..side {
            for x in 0..side {
                if x + 1 < side {
                    edges.push((id(x, y), id(x + 1, y)));
                }
                if y + 1 < side {
                    edges.push((id(x, y), id(x, y + 1)));
                    if x + 1 < side {
                        edges.push((id(x, y), id(x + 1, y + 1)));
                    }
                    if x > 0 {
                        edges.push((id(x, y), id(x - 1, y + 1)));
                    }
                }
            }
        }
        adjacency_from_edges((side * side) as usize, &edges)
    }

    #[test]
    fn two_cliques_joined_by_one_edge_give_two_communities() {
        let mut edges = clique_edges(0..5);
        edges.extend(clique_edges(5..10));
        edges.push((4, 5));
        let adjacency = adjacency_from_edges(10, &edges);
        for seed in 0..10 {
            let partition = louvain(&adjacency, seed);
            assert_eq!(partition.members(), vec![vec![0, 1, 2, 3, 4], vec![5, 6, 7, 8, 9]]);
        }
    }

    #[test]
    fn ring_of_six_five_cliques_finds_the_cliques() {
        let adjacency = ring_of_cliques(6, 5);
        // Each clique: 10 inner edges, degree sum 22; m = 66. Q = 6·(10/66 − (22/132)²) = 49/66.
        let optimum = 49.0 / 66.0;
        for seed in 0..10 {
            let partition = louvain(&adjacency, seed);
            assert_eq!(partition.count(), 6, "seed {seed}");
            let expected: Vec<Vec<u32>> = (0..6).map(|i| (i * 5..i * 5 + 5).collect()).collect();
            assert_eq!(partition.members(), expected);
            let q = total_modularity(&adjacency, &partition);
            assert!((q - optimum).abs() < 1e-12, "q = {q}");
        }
    }

    #[test]
    fn karate_club_reaches_known_modularity() {
        let adjacency = adjacency_from_edges(34, KARATE_EDGES);
        // networkx's Louvain, over 300 seeds, gives 0.385–0.4198 (the optimum), mostly above 0.415.
        let qs: Vec<f64> =
            (0..100).map(|seed| total_modularity(&adjacency, &louvain(&adjacency, seed))).collect();
        for (seed, &q) in qs.iter().enumerate() {
            assert!(q > 0.38 && q < 0.4198 + 1e-4, "seed {seed}: q = {q}");
        }
        let good = qs.iter().filter(|&&q| q > 0.415).count();
        assert!(good >= 80, "{good} of 100 seeds above 0.415");
        let best = qs.iter().copied().fold(f64::MIN, f64::max);
        assert!(best > 0.4197, "best = {best}");
    }

    #[test]
    fn planted_partition_is_recovered() {
        let adjacency = planted(4, 25, 0.5, 0.01, 7);
        let partition = louvain(&adjacency, 3);
        let expected: Vec<Vec<u32>> = (0..4).map(|g| (g * 25..g * 25 + 25).collect()).collect();
        assert_eq!(partition.members(), expected);
    }

    #[test]
    fn same_seed_gives_same_partition() {
        let adjacency = planted(8, 30, 0.2, 0.02, 11);
        for seed in [0, 1, 42, u64::MAX] {
            assert_eq!(louvain(&adjacency, seed), louvain(&adjacency, seed));
        }
        let grid = grid_8(20);
        assert_eq!(louvain(&grid, 5), louvain(&grid, 5));
    }

    #[test]
    fn louvain_never_does_worse_than_singletons() {
        let adjacency = planted(5, 20, 0.1, 0.05, 3);
        let singletons = total_modularity(&adjacency, &Partition::singletons(100));
        for seed in 0..5 {
            let q = total_modularity(&adjacency, &louvain(&adjacency, seed));
            assert!(q > singletons + 0.1, "q = {q}, singletons = {singletons}");
        }
    }

    #[test]
    fn a_large_threshold_stops_after_one_level() {
        let adjacency = ring_of_cliques(8, 4);
        let one_level = louvain_with_threshold(&adjacency, 4, 1.0);
        let graph = WeightedGraph::from_adjacency(&adjacency);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let first = local_moving(&graph, None, 1.0, &mut rng, &mut Scratch::default());
        let first = first.expect("the first level moves nodes");
        assert_eq!(one_level, Partition::from_labels(&first));
        let q = total_modularity(&adjacency, &one_level);
        assert!(q > total_modularity(&adjacency, &Partition::singletons(32)));
    }

    /// A random geometric graph: `n` points in the unit square, joined when closer than
    /// `radius` (the shape of a viewpoint lattice, where plain Louvain is weakest).
    fn geometric(n: u32, radius: f64, seed: u64) -> Vec<Vec<u32>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pts: Vec<(f64, f64)> = (0..n).map(|_| (rng.random(), rng.random())).collect();
        let mut edges = Vec::new();
        for u in 0..n {
            for v in u + 1..n {
                let (a, b) = (pts[u as usize], pts[v as usize]);
                if (a.0 - b.0).hypot(a.1 - b.1) < radius {
                    edges.push((u, v));
                }
            }
        }
        adjacency_from_edges(n as usize, &edges)
    }

    #[test]
    fn restarts_and_rounds_never_do_worse_than_one_plain_run() {
        // The first round of the first restart is the plain run on the same random stream, so
        // the kept partition can only be as good or better; on lattice-like graphs it is better.
        let mut improved = 0;
        for seed in 0..12 {
            let adjacency = if seed % 2 == 0 {
                geometric(300, 0.09, seed)
            } else {
                planted(6, 25, 0.2, 0.03, seed)
            };
            let plain = total_modularity(
                &adjacency,
                &louvain_with_threshold(&adjacency, seed, DEFAULT_THRESHOLD),
            );
            let full = total_modularity(&adjacency, &louvain(&adjacency, seed));
            assert!(full >= plain - 1e-12, "seed {seed}: {full} < plain {plain}");
            improved += usize::from(full > plain + 1e-9);
        }
        assert!(improved >= 3, "only {improved} of 12 graphs improved on the plain run");
    }

    #[test]
    fn a_round_from_a_partition_repairs_misplaced_nodes() {
        // Two 6-cliques joined by one edge, with node 0 put in the wrong clique's community:
        // one round from that partition moves it back.
        let mut edges = clique_edges(0..6);
        edges.extend(clique_edges(6..12));
        edges.push((5, 6));
        let adjacency = adjacency_from_edges(12, &edges);
        let graph = WeightedGraph::from_adjacency(&adjacency);
        let mut bad: Vec<u32> = (0..12).map(|u| if u < 6 { 1 } else { 6 }).collect();
        bad[0] = 6;
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut scratch = Scratch::default();
        let fixed = run_levels(&graph, Some(&bad), DEFAULT_THRESHOLD, &mut rng, &mut scratch);
        let fixed = Partition::from_labels(&fixed);
        assert_eq!(fixed.members(), vec![(0..6).collect::<Vec<u32>>(), (6..12).collect()]);
        assert!(
            graph.partition_score(&fixed.community, &mut scratch)
                > graph.partition_score(&bad, &mut scratch)
        );
    }

    /// A viewpoint-like graph grown as an exploration grows it: a `w` × `h` lattice with a
    /// sixth of its points blocked and edges to the 5 × 5 neighbourhood (a few cut), its nodes
    /// numbered in breadth-first order from a corner; step `k` holds the first `k`.
    fn lattice(w: i64, h: i64, seed: u64) -> (usize, impl Fn(usize) -> Vec<Vec<u32>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let free: Vec<bool> = (0..w * h).map(|_| rng.random::<f64>() > 0.16).collect();
        let cut: Vec<f64> = (0..w * h * 25).map(|_| rng.random()).collect();
        let at =
            |x: i64, y: i64| (x >= 0 && y >= 0 && x < w && y < h).then(|| (y * w + x) as usize);
        let mut edges: Vec<Vec<usize>> = vec![Vec::new(); (w * h) as usize];
        for y in 0..h {
            for x in 0..w {
                let u = at(x, y).unwrap();
                for (k, (dx, dy)) in
                    (-2..=2).flat_map(|dy| (-2..=2).map(move |dx| (dx, dy))).enumerate()
                {
                    if let Some(v) = at(x + dx, y + dy)
                        && v > u
                        && free[u]
                        && free[v]
                        && cut[u * 25 + k] > 0.1
                    {
                        edges[u].push(v);
                        edges[v].push(u);
                    }
                }
            }
        }
        // Breadth-first order from the first free point.
        let mut order = vec![usize::MAX; edges.len()];
        let first = (0..edges.len()).find(|&u| free[u]).unwrap();
        let mut queue = std::collections::VecDeque::from([first]);
        order[first] = 0;
        let mut count = 1;
        while let Some(u) = queue.pop_front() {
            for &v in &edges[u] {
                if order[v] == usize::MAX {
                    order[v] = count;
                    count += 1;
                    queue.push_back(v);
                }
            }
        }
        let make = move |k: usize| {
            let mut adj = vec![Vec::new(); k];
            for (u, es) in edges.iter().enumerate() {
                if order[u] < k {
                    adj[order[u]] =
                        es.iter().map(|&v| order[v]).filter(|&o| o < k).map(|o| o as u32).collect();
                    adj[order[u]].sort_unstable();
                }
            }
            adj
        };
        (count, make)
    }

    #[test]
    fn updating_a_growing_graph_stays_within_a_percent_of_louvain_from_scratch() {
        for seed in 0..2u64 {
            let (total, make) = lattice(130, 100, seed);
            let mut labels: Vec<u32> = Vec::new();
            let mut before: Vec<Vec<u32>> = Vec::new();
            // The global graph's rule: again once G_t has grown by a tenth.
            let mut k = 3000;
            while k <= total {
                let adj = make(k);
                let mut start = labels.clone();
                start.resize(k, u32::MAX);
                let revisit: Vec<u32> = (0..before.len() as u32)
                    .filter(|&u| adj[u as usize] != before[u as usize])
                    .collect();
                let p = if labels.is_empty() {
                    louvain(&adj, 0)
                } else {
                    louvain_from(&adj, 0, &start, &revisit)
                };
                let (q, full) =
                    (total_modularity(&adj, &p), total_modularity(&adj, &louvain(&adj, 0)));
                eprintln!("seed {seed}, {k} nodes: {q} against {full}: {}", q / full);
                assert!(q >= 0.99 * full, "seed {seed}, {k} nodes: {q} against {full}");
                labels = p.community;
                before = adj;
                k = (k as f64 * 1.1).ceil() as usize;
            }
        }
    }

    #[test]
    fn an_update_that_touches_every_community_stays_within_the_node_ids() {
        // A path 0-1-2-3 in two communities, both touched: every node starts again alone.
        let path = adjacency_from_edges(4, &[(0, 1), (1, 2), (2, 3)]);
        let p = louvain_from(&path, 0, &[0, 0, 1, 1], &[1]);
        assert_eq!(p.community.len(), 4);
        // One community for a whole graph, every node touched.
        let adj = geometric(300, 0.12, 2);
        let all: Vec<u32> = (0..300).collect();
        let p = louvain_from(&adj, 0, &vec![7; 300], &all);
        let (q, plain) = (
            total_modularity(&adj, &p),
            total_modularity(&adj, &louvain_with_threshold(&adj, 0, DEFAULT_THRESHOLD)),
        );
        assert!(q >= 0.95 * plain, "{q} against a plain run's {plain}");
    }

    #[test]
    fn an_update_with_nothing_changed_keeps_the_partition_or_improves_it() {
        let adj = geometric(600, 0.08, 5);
        let p = louvain(&adj, 0);
        let again = louvain_from(&adj, 0, &p.community, &[]);
        assert!(total_modularity(&adj, &again) >= total_modularity(&adj, &p) - 1e-12);
        // Every node new: Louvain from singletons, local moving first.
        let fresh = louvain_from(&adj, 0, &vec![u32::MAX; adj.len()], &[]);
        assert!(total_modularity(&adj, &fresh) >= 0.97 * total_modularity(&adj, &p));
    }

    #[test]
    fn partition_score_is_modularity_times_four_m_squared() {
        let adjacency = geometric(120, 0.15, 4);
        let graph = WeightedGraph::from_adjacency(&adjacency);
        let partition = louvain(&adjacency, 1);
        let score = graph.partition_score(&partition.community, &mut Scratch::default());
        let two_m = graph.two_m as f64;
        let q = total_modularity(&adjacency, &partition);
        assert!((score as f64 / (two_m * two_m) - q).abs() < 1e-12);
    }

    #[test]
    fn isolated_nodes_stay_singletons() {
        // Nodes 0, 4 and 9 are isolated; 1–3 and 5–8 form a triangle and a 4-cycle.
        let edges = [(1, 2), (2, 3), (1, 3), (5, 6), (6, 7), (7, 8), (5, 8)];
        let adjacency = adjacency_from_edges(10, &edges);
        let partition = louvain(&adjacency, 0);
        let members = partition.members();
        for isolated in [0u32, 4, 9] {
            let c = partition.community[isolated as usize] as usize;
            assert_eq!(members[c], vec![isolated]);
        }
        assert_eq!(partition.community, vec![0, 1, 1, 1, 2, 3, 3, 3, 3, 4]);
    }

    #[test]
    fn edgeless_graph_gives_singletons() {
        let adjacency = vec![Vec::new(); 4];
        assert_eq!(louvain(&adjacency, 9), Partition::singletons(4));
    }

    #[test]
    fn empty_graph_gives_empty_partition() {
        let partition = louvain(&[], 1);
        assert!(partition.community.is_empty());
        assert_eq!(partition.count(), 0);
        assert!(partition.members().is_empty());
    }

    #[test]
    fn ids_are_dense_in_order_of_first_appearance() {
        let partition = Partition::from_labels(&[7, 3, 7, 9, 3, 0]);
        assert_eq!(partition.community, vec![0, 1, 0, 2, 1, 3]);
        assert_eq!(partition.count(), 4);
        assert_eq!(partition.members(), vec![vec![0, 2], vec![1, 4], vec![3], vec![5]]);

        let adjacency = planted(3, 10, 0.6, 0.05, 5);
        let found = louvain(&adjacency, 2);
        assert_eq!(found, Partition::from_labels(&found.community));
    }

    #[test]
    fn aggregation_preserves_modularity_and_self_loops() {
        let adjacency = planted(4, 15, 0.3, 0.05, 9);
        let graph = WeightedGraph::from_adjacency(&adjacency);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let labels: Vec<u32> = (0..60).map(|_| rng.random_range(0..7)).collect();
        let mut scratch = Scratch::default();
        let (level1, dense) = aggregate(&graph, &labels, &mut scratch);
        let partition = Partition::from_labels(&labels);
        let expected = total_modularity(&adjacency, &partition);
        assert!((level1.singleton_modularity() - expected).abs() < 1e-12);
        assert_eq!(level1.two_m, graph.two_m);
        // Degrees are arcs plus twice the self-loop; internal weight is the self-loop.
        for c in 0..level1.len() {
            let arcs: u64 = level1.arcs(c).map(|(_, w)| w).sum();
            assert_eq!(level1.degrees[c], arcs + 2 * level1.self_loops[c]);
        }
        // New nodes are numbered like `Partition::from_labels`: node d is community d.
        let terms = crate::communities::modularity::community_terms(&adjacency, &partition);
        assert_eq!(terms.len(), level1.len());
        for (d, term) in terms.iter().enumerate() {
            assert_eq!(level1.self_loops[d] as f64, term.sigma_in);
            assert_eq!(level1.degrees[d] as f64, term.sigma_tot);
        }
        for (u, &l) in labels.iter().enumerate() {
            assert_eq!(dense[l as usize], partition.community[u]);
        }
        // A second level over the aggregated graph (with self-loops) still agrees.
        let pairs: Vec<u32> = (0..level1.len() as u32).map(|c| c / 2).collect();
        let (level2, dense2) = aggregate(&level1, &pairs, &mut scratch);
        let composed: Vec<u32> =
            labels.iter().map(|&l| dense2[pairs[dense[l as usize] as usize] as usize]).collect();
        let expected2 = total_modularity(&adjacency, &Partition::from_labels(&composed));
        assert!((level2.singleton_modularity() - expected2).abs() < 1e-12);
    }
}
