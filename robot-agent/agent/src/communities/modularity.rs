//! Modularity of a partition of an unweighted, undirected graph, whole and per community.
//!
//! For a graph with `m` edges and a community `c` with `L_c` edges inside it and degree sum
//! `d_c`, networkx's `modularity(G, communities)` is
//!
//! ```text
//! Q = Σ_c [ L_c/m − (d_c/2m)² ]
//! ```
//!
//! The per-community term kept here is that summand scaled to edge units,
//!
//! ```text
//! q_c = m · [ L_c/m − (d_c/2m)² ] = L_c − d_c²/(4m),   so that   Q = Σ_c q_c / m.
//! ```
//!
//! Relation to the paper's eq. 9, `Q(c) = Σin − (Σtot)²/2m`: with Blondel et al.'s conventions,
//! `Σin` sums the adjacency matrix over ordered pairs inside `c` (each inner edge twice, so
//! `Σin = 2·L_c`) and `Σtot` is the degree sum (`Σtot = d_c`). Then
//!
//! ```text
//! Q(c) = 2·L_c − d_c²/(2m) = 2·q_c,   and   Q = Σ_c Q(c) / 2m = Σ_c q_c / m.
//! ```
//!
//! So `q_c` is exactly half the paper's `Q(c)`: the same ranking of communities, and the same
//! sign, with `Σin` counted in edges rather than edge ends. [`CommunityTerm`] keeps `L_c` as
//! `sigma_in` and `d_c` as `sigma_tot`.

use super::louvain::Partition;

/// The modularity bookkeeping of one community.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommunityTerm {
    /// `L_c`: number of edges with both ends in the community.
    pub sigma_in: f64,
    /// `d_c`: sum of the degrees of the community's nodes.
    pub sigma_tot: f64,
    /// `q_c = L_c − d_c²/(4m)`: the community's share of modularity in edge units (half the
    /// paper's eq. 9 `Q(c)`, see the [module docs](self)); `Σ_c q_c / m` is the modularity.
    /// 0 when the graph has no edges.
    pub q: f64,
}

/// Each community's share of the modularity, `q_c / m` (they sum to the total; all 0 for a
/// graph without edges).
pub fn community_shares(terms: &[CommunityTerm], edge_count: usize) -> Vec<f64> {
    let m = edge_count as f64;
    terms.iter().map(|t| if m > 0.0 { t.q / m } else { 0.0 }).collect()
}

/// Number of undirected edges `m`: half the total length of the adjacency lists.
pub fn edge_count(adjacency: &[Vec<u32>]) -> usize {
    adjacency.iter().map(Vec::len).sum::<usize>() / 2
}

/// The [`CommunityTerm`] of each community of `partition`, indexed by community id
/// (`0..partition.count()`).
///
/// `adjacency` must be simple and undirected (each edge listed from both ends).
///
/// # Panics
///
/// If `partition` does not give a community to every node of `adjacency`, or a neighbour id is
/// out of range.
pub fn community_terms(adjacency: &[Vec<u32>], partition: &Partition) -> Vec<CommunityTerm> {
    assert_eq!(
        partition.community.len(),
        adjacency.len(),
        "the partition must give a community to every node"
    );
    let k = partition.count();
    // Arc ends inside each community (each inner edge counted from both ends) and degree sums.
    let mut inner_ends = vec![0u64; k];
    let mut degrees = vec![0u64; k];
    for (u, neighbours) in adjacency.iter().enumerate() {
        let c = partition.community[u] as usize;
        degrees[c] += neighbours.len() as u64;
        inner_ends[c] +=
            neighbours.iter().filter(|&&v| partition.community[v as usize] as usize == c).count()
                as u64;
    }
    let m = edge_count(adjacency) as f64;
    inner_ends
        .iter()
        .zip(&degrees)
        .map(|(&ends, &d)| {
            let sigma_in = ends as f64 / 2.0;
            let sigma_tot = d as f64;
            let q = if m > 0.0 { sigma_in - sigma_tot * sigma_tot / (4.0 * m) } else { 0.0 };
            CommunityTerm { sigma_in, sigma_tot, q }
        })
        .collect()
}

/// Modularity of `partition`: `Σ_c [L_c/m − (d_c/2m)²]`, equal to networkx's
/// `modularity(G, communities)` (resolution 1, unweighted). Computed as `Σ_c q_c / m` over
/// [`community_terms`], in community-id order. 0 when the graph has no edges.
///
/// # Panics
///
/// As [`community_terms`].
pub fn total_modularity(adjacency: &[Vec<u32>], partition: &Partition) -> f64 {
    let m = edge_count(adjacency);
    let terms = community_terms(adjacency, partition);
    if m == 0 {
        return 0.0;
    }
    terms.iter().map(|t| t.q).sum::<f64>() / m as f64
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Zachary's karate club, 0-based, as in networkx's `karate_club_graph` (78 edges).
    pub(crate) const KARATE_EDGES: &[(u32, u32)] = &[
        (0, 1),
        (0, 2),
        (0, 3),
        (0, 4),
        (0, 5),
        (0, 6),
        (0, 7),
        (0, 8),
        (0, 10),
        (0, 11),
        (0, 12),
        (0, 13),
        (0, 17),
        (0, 19),
        (0, 21),
        (0, 31),
        (1, 2),
        (1, 3),
        (1, 7),
        (1, 13),
        (1, 17),
        (1, 19),
        (1, 21),
        (1, 30),
        (2, 3),
        (2, 7),
        (2, 8),
        (2, 9),
        (2, 13),
        (2, 27),
        (2, 28),
        (2, 32),
        (3, 7),
        (3, 12),
        (3, 13),
        (4, 6),
        (4, 10),
        (5, 6),
        (5, 10),
        (5, 16),
        (6, 16),
        (8, 30),
        (8, 32),
        (8, 33),
        (9, 33),
        (13, 33),
        (14, 32),
        (14, 33),
        (15, 32),
        (15, 33),
        (18, 32),
        (18, 33),
        (19, 33),
        (20, 32),
        (20, 33),
        (22, 32),
        (22, 33),
        (23, 25),
        (23, 27),
        (23, 29),
        (23, 32),
        (23, 33),
        (24, 25),
        (24, 27),
        (24, 31),
        (25, 31),
        (26, 29),
        (26, 33),
        (27, 33),
        (28, 31),
        (28, 33),
        (29, 32),
        (29, 33),
        (30, 32),
        (30, 33),
        (31, 32),
        (31, 33),
        (32, 33),
    ];

    /// Adjacency lists of an undirected graph on `n` nodes.
    pub(crate) fn adjacency_from_edges(n: usize, edges: &[(u32, u32)]) -> Vec<Vec<u32>> {
        let mut adjacency = vec![Vec::new(); n];
        for &(u, v) in edges {
            adjacency[u as usize].push(v);
            adjacency[v as usize].push(u);
        }
        adjacency
    }

    fn labels_of(n: usize, first: &[u32]) -> Partition {
        let labels: Vec<u32> = (0..n as u32).map(|u| u32::from(!first.contains(&u))).collect();
        Partition::from_labels(&labels)
    }

    fn two_cliques() -> Vec<Vec<u32>> {
        let mut edges = Vec::new();
        for base in [0, 5] {
            for u in base..base + 5 {
                for v in u + 1..base + 5 {
                    edges.push((u, v));
                }
            }
        }
        edges.push((4, 5));
        adjacency_from_edges(10, &edges)
    }

    #[test]
    fn edge_count_halves_the_adjacency() {
        assert_eq!(edge_count(&[]), 0);
        assert_eq!(edge_count(&adjacency_from_edges(34, KARATE_EDGES)), 78);
        assert_eq!(edge_count(&two_cliques()), 21);
    }

    #[test]
    fn two_cliques_by_hand() {
        let adjacency = two_cliques();
        let partition = labels_of(10, &[0, 1, 2, 3, 4]);
        let terms = community_terms(&adjacency, &partition);
        assert_eq!(terms.len(), 2);
        for t in &terms {
            assert_eq!(t.sigma_in, 10.0);
            assert_eq!(t.sigma_tot, 21.0);
            assert!((t.q - (10.0 - 441.0 / 84.0)).abs() < 1e-12);
        }
        // Q = 2·(10/21 − (21/42)²) = 20/21 − 1/2.
        let q = total_modularity(&adjacency, &partition);
        assert!((q - (20.0 / 21.0 - 0.5)).abs() < 1e-12, "q = {q}");
    }

    #[test]
    fn karate_known_splits_match_networkx() {
        let adjacency = adjacency_from_edges(34, KARATE_EDGES);
        // The two factions, with member 8 (0-based) on the officer's side.
        let hi = [0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 13, 16, 17, 19, 21];
        let q = total_modularity(&adjacency, &labels_of(34, &hi));
        assert!((q - 0.37146614069691).abs() < 1e-12, "q = {q}");
        // networkx's `club` attribute (member 8 with Mr. Hi), unweighted: 0.3582347140039448.
        let club = [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12, 13, 16, 17, 19, 21];
        let q = total_modularity(&adjacency, &labels_of(34, &club));
        assert!((q - 0.3582347140039448).abs() < 1e-12, "q = {q}");
    }

    #[test]
    fn sum_of_terms_over_m_equals_total() {
        let adjacency = adjacency_from_edges(34, KARATE_EDGES);
        let m = edge_count(&adjacency) as f64;
        let partitions = [
            Partition::singletons(34),
            Partition::from_labels(&[0; 34]),
            Partition::from_labels(&(0..34).map(|u| u % 5).collect::<Vec<_>>()),
            labels_of(34, &[0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 13, 16, 17, 19, 21]),
        ];
        for partition in &partitions {
            let terms = community_terms(&adjacency, partition);
            assert_eq!(terms.len(), partition.count());
            let sum: f64 = terms.iter().map(|t| t.q).sum();
            assert_eq!(sum / m, total_modularity(&adjacency, partition));
            // Each term is m times networkx's summand L_c/m − (d_c/2m)².
            for t in &terms {
                let summand = t.sigma_in / m - (t.sigma_tot / (2.0 * m)).powi(2);
                assert!((t.q / m - summand).abs() < 1e-15);
            }
            let total_in: f64 = terms.iter().map(|t| t.sigma_in).sum();
            let total_tot: f64 = terms.iter().map(|t| t.sigma_tot).sum();
            assert!(total_in <= m);
            assert_eq!(total_tot, 2.0 * m);
        }
    }

    #[test]
    fn trivial_partitions() {
        let adjacency = adjacency_from_edges(34, KARATE_EDGES);
        // One community holding everything: Q = 1 − 1 = 0.
        let whole = total_modularity(&adjacency, &Partition::from_labels(&[0; 34]));
        assert!(whole.abs() < 1e-15);
        // Singletons: Q = −Σ (d_i/2m)².
        let expected: f64 =
            -adjacency.iter().map(|n| (n.len() as f64 / 156.0).powi(2)).sum::<f64>();
        let q = total_modularity(&adjacency, &Partition::singletons(34));
        assert!((q - expected).abs() < 1e-15);
    }

    #[test]
    fn graphs_without_edges_have_zero_modularity() {
        assert_eq!(total_modularity(&[], &Partition::default()), 0.0);
        assert!(community_terms(&[], &Partition::default()).is_empty());
        let isolated = vec![Vec::new(); 3];
        let partition = Partition::singletons(3);
        assert_eq!(total_modularity(&isolated, &partition), 0.0);
        let terms = community_terms(&isolated, &partition);
        assert_eq!(terms.len(), 3);
        assert!(terms.iter().all(|t| t.q == 0.0 && t.sigma_in == 0.0 && t.sigma_tot == 0.0));
    }
}
