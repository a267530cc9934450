//! Every rule of the codec and of validation, one test named after it; and input that must
//! never make the codec panic.

use std::time::{Duration, Instant};

use bincode::config::standard;
use fare_protocol::validate::{MAX_DESCRIPTION_BYTES, MAX_GRAPH_EDGES, MAX_GRAPH_NODES};
use fare_protocol::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, GuidanceMode,
    GuidepostWeights, Header, MapUpdateMsg, Message, PROTOCOL_VERSION, PathSource, Point, PoseMsg,
    ProtocolError, StatusMsg, ValidationError, WaypointMsg, check_path_against_graph, decode,
    encode,
};
use proptest::prelude::*;

use crate::roundtrip;

/// A 3 × 3 grid of nodes 10..=18, 2 m apart, joined to their right and upper neighbours; the
/// robot at node 10 (lower left); the bottom row explored.
fn grid() -> GlobalGraphMsg {
    let nodes = (0..9u32)
        .map(|i| GraphNode {
            id: 10 + i,
            x: f64::from(i % 3) * 2.0,
            y: f64::from(i / 3) * 2.0,
            utility: if i < 3 { 0 } else { 5 },
            explored: i < 3,
            members: 1,
        })
        .collect();
    let mut edges = Vec::new();
    for i in 0..9u32 {
        if i % 3 < 2 {
            edges.push(GraphEdge { a: 10 + i, b: 11 + i, cost_m: 2.0 });
        }
        if i < 6 {
            edges.push(GraphEdge { a: 10 + i, b: 13 + i, cost_m: 2.0 });
        }
    }
    GlobalGraphMsg {
        header: Header::new("r1", 41, 1_767_225_600_000),
        robot_node: 10,
        nodes,
        edges,
    }
}

/// A path over `nodes` of [`grid`], waypoints at the nodes' positions, answering it.
fn path_on_grid(nodes: &[u32]) -> GlobalPathMsg {
    let g = grid();
    let at = |id: u32| {
        g.nodes.iter().find(|n| n.id == id).map_or(Point::new(-9.0, -9.0), |n| Point::new(n.x, n.y))
    };
    GlobalPathMsg {
        header: Header::new("r1", 3, 1_767_225_600_100),
        graph_seq: 41,
        nodes: nodes.to_vec(),
        waypoints: nodes.iter().map(|&id| at(id)).collect(),
        strategy: "up the left side".into(),
        source: PathSource::Llm,
        guideposts: GuidepostWeights::default(),
    }
}

fn pose() -> PoseMsg {
    PoseMsg { header: Header::new("r1", 1, 1_767_225_600_000), x: 1.0, y: 2.0, yaw: 0.5 }
}

fn map() -> MapUpdateMsg {
    MapUpdateMsg {
        header: Header::new("r1", 1, 1_767_225_600_000),
        resolution_m: 0.1,
        origin: Point::new(-5.0, -5.0),
        width: 3,
        height: 2,
        cells: vec![-1, 0, 100, 50, 0, -1],
    }
}

fn status() -> StatusMsg {
    StatusMsg {
        header: Header::new("r1", 1, 1_767_225_600_000),
        mode: GuidanceMode::Guided,
        decisions: 10,
        guided_steps: 7,
        fallback_steps: 3,
        mode_switches: 2,
        paths_received: 4,
        coverage: Some(0.5),
        pose: Point::new(1.0, 1.0),
    }
}

/// bincode of `m` with no check at all: what a faulty or hostile sender could put on the wire.
fn raw<M: serde::Serialize>(m: &M) -> Vec<u8> {
    bincode::serde::encode_to_vec(m, standard()).expect("in-memory encoding cannot fail")
}

fn invalid<M: Message>(m: &M) -> ValidationError {
    m.validate().expect_err("the message breaks a rule")
}

/// The rule broken by `m`, as both `decode` (of its raw bytes) and `encode` report it.
fn rejected<M: Message + std::fmt::Debug>(m: &M) -> ValidationError {
    let err = invalid(m);
    // compared as Debug text: a NaN in the error is not equal to itself
    let want = format!("{:?}", ProtocolError::Invalid { kind: M::KIND, rule: err.clone() });
    assert_eq!(format!("{:?}", decode::<M>(&raw(m)).expect_err("decode accepts it")), want);
    assert_eq!(format!("{:?}", encode(m).expect_err("encode accepts it")), want);
    err
}

// --- the graph's own rules ---

#[test]
fn valid_fixtures_pass() {
    let g = grid();
    assert_eq!(g.validate(), Ok(()));
    assert_eq!(check_path_against_graph(&path_on_grid(&[10, 13, 16]), &g), Ok(()));
    assert!(decode::<PoseMsg>(&raw(&pose())).is_ok());
    assert!(decode::<MapUpdateMsg>(&raw(&map())).is_ok());
    assert!(decode::<StatusMsg>(&raw(&status())).is_ok());
}

#[test]
fn graph_rejects_edges_to_unknown_nodes() {
    let mut g = grid();
    g.edges.push(GraphEdge { a: 12, b: 99, cost_m: 1.0 });
    let edge = g.edges.len() - 1;
    assert_eq!(rejected(&g), ValidationError::UnknownEdgeNode { edge, id: 99 });
}

#[test]
fn graph_rejects_self_loops() {
    let mut g = grid();
    g.edges[2] = GraphEdge { a: 14, b: 14, cost_m: 0.0 };
    assert_eq!(rejected(&g), ValidationError::SelfLoop { edge: 2, id: 14 });
}

#[test]
fn graph_rejects_duplicate_node_ids() {
    let mut g = grid();
    g.nodes[5].id = 11;
    assert_eq!(rejected(&g), ValidationError::DuplicateNodeId { id: 11 });
}

#[test]
fn graph_rejects_negative_costs() {
    let mut g = grid();
    g.edges[0].cost_m = -0.5;
    assert_eq!(rejected(&g), ValidationError::NegativeCost { edge: 0, cost_m: -0.5 });
}

#[test]
fn graph_rejects_infinite_costs() {
    let mut g = grid();
    g.edges[1].cost_m = f64::INFINITY;
    assert!(
        matches!(rejected(&g), ValidationError::NonFinite { field, .. } if field == "edges[1].cost_m")
    );
}

#[test]
fn graph_rejects_an_unknown_robot_node() {
    let mut g = grid();
    g.robot_node = 7;
    assert_eq!(rejected(&g), ValidationError::UnknownRobotNode { id: 7 });
}

#[test]
fn graph_rejects_more_than_1024_nodes() {
    let mut g = grid();
    g.nodes = (0..=MAX_GRAPH_NODES as u32)
        .map(|id| GraphNode { id, x: 0.0, y: 0.0, utility: 0, explored: false, members: 1 })
        .collect();
    g.edges.clear();
    g.robot_node = 0;
    assert!(matches!(rejected(&g), ValidationError::TooMany { count: 1025, max: 1024, .. }));
}

#[test]
fn graph_rejects_more_than_8192_edges() {
    let mut g = grid();
    g.edges = vec![GraphEdge { a: 10, b: 11, cost_m: 2.0 }; MAX_GRAPH_EDGES + 1];
    assert!(matches!(rejected(&g), ValidationError::TooMany { count: 8193, max: 8192, .. }));
}

// --- the path's own rules ---

#[test]
fn path_rejects_an_empty_node_list() {
    assert_eq!(rejected(&path_on_grid(&[])), ValidationError::EmptyPath);
}

#[test]
fn path_rejects_more_than_256_nodes() {
    let mut p = path_on_grid(&[10, 13]);
    p.nodes = vec![10; 257];
    p.waypoints = vec![Point::default(); 257];
    assert!(matches!(rejected(&p), ValidationError::TooMany { count: 257, max: 256, .. }));
}

#[test]
fn path_needs_one_waypoint_per_node() {
    let mut p = path_on_grid(&[10, 13, 16]);
    p.waypoints.pop();
    let err = ValidationError::WaypointCountMismatch { nodes: 3, waypoints: 2 };
    assert_eq!(rejected(&p), err);
}

#[test]
fn path_rejects_overlong_strategy() {
    let mut p = path_on_grid(&[10, 13]);
    p.strategy = "s".repeat(8193);
    assert!(matches!(rejected(&p), ValidationError::TextTooLong { field: "strategy", .. }));
}

#[test]
fn path_rejects_guidepost_weights_out_of_range() {
    let bad = [
        ("utility_exponent", GuidepostWeights { utility_exponent: -0.5, ..Default::default() }),
        ("utility_exponent", GuidepostWeights { utility_exponent: 4.5, ..Default::default() }),
        ("utility_exponent", GuidepostWeights { utility_exponent: f32::NAN, ..Default::default() }),
        ("min_utility", GuidepostWeights { min_utility: 10_001, ..Default::default() }),
        ("target_bonus", GuidepostWeights { target_bonus: f32::INFINITY, ..Default::default() }),
        ("target_bonus", GuidepostWeights { target_bonus: -1.0, ..Default::default() }),
    ];
    for (field, w) in bad {
        let mut p = path_on_grid(&[10, 13]);
        p.guideposts = w;
        let err = rejected(&p);
        assert!(
            matches!(err, ValidationError::WeightOutOfRange { field: f, .. } if f == field),
            "{w:?}: {err}"
        );
        assert!(w.check().is_err());
    }
    assert!(GuidepostWeights::FRONTIER.check().is_ok());
}

// --- the path against the graph it answers ---

#[test]
fn path_rejects_unknown_node_ids() {
    let p = path_on_grid(&[10, 13, 77]);
    let err = ValidationError::UnknownPathNode { index: 2, id: 77 };
    assert_eq!(check_path_against_graph(&p, &grid()), Err(err));
}

#[test]
fn path_rejects_non_adjacent_steps() {
    // 10 (0,0) to 14 (2,2) is a diagonal: no such edge.
    let p = path_on_grid(&[10, 14, 17]);
    let err = ValidationError::NotAdjacent { index: 0, from: 10, to: 14 };
    assert_eq!(check_path_against_graph(&p, &grid()), Err(err));
}

#[test]
fn path_may_walk_an_edge_against_its_listed_direction() {
    let mut g = grid();
    g.robot_node = 13;
    // edges are listed 10→13 and 10→11; walking 13→10→11→14 is fine.
    let p = path_on_grid(&[13, 10, 11, 14]);
    assert_eq!(check_path_against_graph(&p, &g), Ok(()));
}

#[test]
fn path_must_start_at_the_robot_node() {
    let p = path_on_grid(&[11, 14]);
    let err = ValidationError::PathNotFromRobotNode { first: 11, robot_node: 10 };
    assert_eq!(check_path_against_graph(&p, &grid()), Err(err));
}

#[test]
fn path_must_end_at_an_unexplored_node() {
    let p = path_on_grid(&[10, 11, 12]);
    assert_eq!(
        check_path_against_graph(&p, &grid()),
        Err(ValidationError::TargetExplored { id: 12 })
    );
}

#[test]
fn path_rejects_stale_graph_seq() {
    let mut p = path_on_grid(&[10, 13]);
    p.graph_seq = 40;
    let err = ValidationError::StaleGraphSeq { got: 40, want: 41 };
    assert_eq!(check_path_against_graph(&p, &grid()), Err(err));
}

#[test]
fn path_rejects_another_robots_graph() {
    let mut p = path_on_grid(&[10, 13]);
    p.header.robot_id = "r2".into();
    let err = ValidationError::RobotMismatch { path: "r2".into(), graph: "r1".into() };
    assert_eq!(check_path_against_graph(&p, &grid()), Err(err));
}

#[test]
fn path_waypoints_must_match_node_positions() {
    let mut p = path_on_grid(&[10, 13, 16]);
    p.waypoints[1].y += 1e-7; // within tolerance
    assert_eq!(check_path_against_graph(&p, &grid()), Ok(()));
    p.waypoints[1].y += 1e-3;
    assert!(matches!(
        check_path_against_graph(&p, &grid()),
        Err(ValidationError::WaypointMismatch { index: 1, id: 13, .. })
    ));
}

#[test]
fn path_check_applies_the_graphs_own_rules() {
    let mut g = grid();
    g.nodes[4].x = f64::NAN;
    let p = path_on_grid(&[10, 13]);
    assert!(matches!(
        check_path_against_graph(&p, &g),
        Err(ValidationError::NonFinite { field, .. }) if field == "nodes[4].x"
    ));
}

// --- the other messages' rules ---

#[test]
fn env_rejects_description_over_8192_bytes() {
    let mut e = EnvironmentMsg {
        header: Header::new("r1", 1, 1),
        description: "é".repeat(MAX_DESCRIPTION_BYTES / 2),
    };
    assert!(encode(&e).is_ok());
    e.description.push('x');
    let err = ValidationError::TextTooLong { field: "description", len: 8193, max: 8192 };
    assert_eq!(rejected(&e), err);
}

#[test]
fn status_rejects_coverage_outside_zero_to_one() {
    let mut s = status();
    s.coverage = Some(1.5);
    assert_eq!(rejected(&s), ValidationError::CoverageOutOfRange { value: 1.5 });
    s.coverage = None;
    assert!(encode(&s).is_ok());
}

#[test]
fn map_rejects_cell_count_other_than_width_times_height() {
    let mut m = map();
    m.cells.pop();
    let err = ValidationError::CellCountMismatch { cells: 5, width: 3, height: 2 };
    assert_eq!(rejected(&m), err);
}

#[test]
fn map_rejects_width_times_height_that_overflows_u32() {
    let mut m = map();
    m.width = u32::MAX;
    m.height = u32::MAX;
    assert!(matches!(rejected(&m), ValidationError::CellCountMismatch { .. }));
}

#[test]
fn map_rejects_cell_values_outside_minus_one_to_100() {
    let mut m = map();
    m.cells[4] = 101;
    assert_eq!(rejected(&m), ValidationError::CellOutOfRange { index: 4, value: 101 });
    m.cells[4] = -2;
    assert_eq!(rejected(&m), ValidationError::CellOutOfRange { index: 4, value: -2 });
}

#[test]
fn map_rejects_non_positive_resolution() {
    for value in [0.0, -0.1, f64::NAN] {
        let mut m = map();
        m.resolution_m = value;
        assert!(matches!(rejected(&m), ValidationError::BadResolution { .. }), "{value}");
    }
}

#[test]
fn pose_rejects_infinite_yaw() {
    let mut p = pose();
    p.yaw = f64::NEG_INFINITY;
    assert!(matches!(rejected(&p), ValidationError::NonFinite { field, .. } if field == "yaw"));
}

#[test]
fn waypoint_rejects_nan_coordinates() {
    let w = WaypointMsg { header: Header::new("r1", 1, 1), node: 3, x: 0.0, y: f64::NAN };
    assert!(matches!(rejected(&w), ValidationError::NonFinite { field, .. } if field == "y"));
}

// --- the codec ---

#[test]
fn decode_rejects_oversized_payload_before_decoding() {
    // A valid pose followed by padding: decoding it would report trailing bytes, so TooLarge
    // shows that the length was checked first.
    let mut bytes = raw(&pose());
    bytes.resize(PoseMsg::MAX_BYTES + 1, 0);
    let err = ProtocolError::TooLarge { kind: "pose", len: 1025, max: 1024 };
    assert_eq!(decode::<PoseMsg>(&bytes), Err(err));
    let huge = vec![0xFF; GlobalGraphMsg::MAX_BYTES + 1];
    assert!(matches!(decode::<GlobalGraphMsg>(&huge), Err(ProtocolError::TooLarge { .. })));
}

#[test]
fn map_rejects_more_than_8_million_cells() {
    let mut m = map();
    (m.width, m.height) = (4096, 2048); // 8 Mi cells: over 8 MiB with the header
    m.cells = vec![0; 4096 * 2048];
    assert!(matches!(
        encode(&m),
        Err(ProtocolError::Invalid { rule: ValidationError::TooMany { max: 8_000_000, .. }, .. })
    ));
    // on the wire it is refused by size before it is decoded
    assert!(matches!(decode::<MapUpdateMsg>(&raw(&m)), Err(ProtocolError::TooLarge { .. })));
}

#[test]
fn decode_rejects_wrong_version() {
    let mut p = pose();
    p.header.version = PROTOCOL_VERSION + 1;
    let err = ProtocolError::WrongVersion {
        kind: "pose",
        got: PROTOCOL_VERSION + 1,
        want: PROTOCOL_VERSION,
    };
    assert_eq!(decode::<PoseMsg>(&raw(&p)), Err(err.clone()));
    assert_eq!(encode(&p), Err(err));
}

#[test]
fn decode_rejects_trailing_bytes() {
    let mut bytes = encode(&path_on_grid(&[10, 13])).unwrap();
    bytes.extend([0, 0, 0]);
    let err = ProtocolError::TrailingBytes { kind: "path", extra: 3 };
    assert_eq!(decode::<GlobalPathMsg>(&bytes), Err(err));
}

#[test]
fn decode_rejects_bad_robot_id() {
    for id in ["", "r1/path", "r*", "a".repeat(65).as_str()] {
        let mut p = pose();
        p.header.robot_id = id.into();
        let err = ProtocolError::BadRobotId { id: id.into() };
        assert_eq!(decode::<PoseMsg>(&raw(&p)), Err(err.clone()));
        assert_eq!(encode(&p), Err(err));
    }
}

#[test]
fn decode_rejects_nan_coordinates() {
    let mut g = grid();
    g.nodes[2].y = f64::NAN;
    match decode::<GlobalGraphMsg>(&raw(&g)) {
        Err(ProtocolError::Invalid {
            kind: "graph",
            rule: ValidationError::NonFinite { field, value },
        }) => {
            assert_eq!(field, "nodes[2].y");
            assert!(value.is_nan());
        }
        other => panic!("{other:?}"),
    }
    let mut p = path_on_grid(&[10, 13]);
    p.waypoints[0].x = f64::NAN;
    assert!(matches!(decode::<GlobalPathMsg>(&raw(&p)), Err(ProtocolError::Invalid { .. })));
}

#[test]
fn decode_rejects_bad_enum_tags_and_bools() {
    let s = raw(&status());
    let header_len = raw(&status().header).len();
    let mut bad_mode = s.clone();
    bad_mode[header_len] = 7; // GuidanceMode has variants 0 and 1
    assert!(matches!(decode::<StatusMsg>(&bad_mode), Err(ProtocolError::Malformed { .. })));
    let g = raw(&grid());
    // first node: header, robot_node (1), count (1), id (1), x, y (16), utility (1), explored
    let explored = raw(&grid().header).len() + 1 + 1 + 1 + 16 + 1;
    let mut bad_bool = g.clone();
    assert!(bad_bool[explored] <= 1);
    bad_bool[explored] = 2;
    assert!(matches!(decode::<GlobalGraphMsg>(&bad_bool), Err(ProtocolError::Malformed { .. })));
}

/// A varint claiming `n` elements, as bincode's standard config writes lengths above `u32::MAX`.
fn huge_len(n: u64) -> Vec<u8> {
    let mut v = vec![253];
    v.extend(n.to_le_bytes());
    v
}

#[test]
fn forged_length_prefix_does_not_allocate() {
    let t = Instant::now();
    let header = raw(&Header::new("r1", 1, 1));
    // a graph whose node list claims 2^40 entries
    let mut graph = header.clone();
    graph.push(0); // robot_node
    graph.extend(huge_len(1 << 40));
    graph.extend([0u8; 64]);
    // a map whose cell list claims 2^40 cells
    let mut cells = raw(&map());
    cells.truncate(cells.len() - 7); // drop the cell count and cells
    cells.extend(huge_len(1 << 40));
    // a pose whose robot id claims 2^40 bytes (a string is allocated before it is read)
    let mut id = vec![PROTOCOL_VERSION as u8];
    id.extend(huge_len(1 << 40));
    // an environment whose description claims u64::MAX bytes
    let mut desc = header;
    desc.extend(huge_len(u64::MAX));
    let results = [
        (decode::<GlobalGraphMsg>(&graph).map(drop), "truncated"),
        (decode::<MapUpdateMsg>(&cells).map(drop), "truncated"),
        (decode::<PoseMsg>(&id).map(drop), "a length prefix exceeds the payload"),
        (decode::<EnvironmentMsg>(&desc).map(drop), "a length prefix exceeds the payload"),
    ];
    for (r, why) in results {
        assert!(
            matches!(&r, Err(ProtocolError::Malformed { reason, .. }) if reason == why),
            "{r:?}"
        );
    }
    assert!(t.elapsed() < Duration::from_secs(2), "took {:?}", t.elapsed());
}

/// Decodes `bytes` as every kind; what matters is that it returns.
fn decode_as_every_kind(bytes: &[u8]) {
    let _ = decode::<GlobalGraphMsg>(bytes);
    let _ = decode::<GlobalPathMsg>(bytes);
    let _ = decode::<EnvironmentMsg>(bytes);
    let _ = decode::<StatusMsg>(bytes);
    let _ = decode::<MapUpdateMsg>(bytes);
    let _ = decode::<PoseMsg>(bytes);
    let _ = decode::<WaypointMsg>(bytes);
}

/// Every strict prefix of a valid encoding is refused.
fn truncations_fail<M: Message>(m: &M) -> Result<(), TestCaseError> {
    let bytes = encode(m).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for len in 0..bytes.len() {
        prop_assert!(decode::<M>(&bytes[..len]).is_err(), "prefix of {} bytes accepted", len);
        decode_as_every_kind(&bytes[..len]);
    }
    Ok(())
}

proptest! {
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        decode_as_every_kind(&bytes);
    }

    #[test]
    fn random_bytes_after_a_valid_header_never_panic(
        h in roundtrip::header(),
        tail in proptest::collection::vec(any::<u8>(), 0..512),
    ) {
        let mut bytes = raw(&h);
        bytes.extend(tail);
        decode_as_every_kind(&bytes);
    }

    #[test]
    fn flipped_bytes_never_panic(m in roundtrip::graph(), at in any::<prop::sample::Index>(), v: u8) {
        let mut bytes = encode(&m).unwrap();
        let i = at.index(bytes.len());
        bytes[i] = v;
        decode_as_every_kind(&bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn truncated_encodings_are_refused_and_never_panic(
        g in roundtrip::graph(),
        p in roundtrip::path(),
        e in roundtrip::env(),
        s in roundtrip::status(),
        m in roundtrip::map(),
        po in roundtrip::pose(),
        w in roundtrip::waypoint(),
    ) {
        truncations_fail(&g)?;
        truncations_fail(&p)?;
        truncations_fail(&e)?;
        truncations_fail(&s)?;
        truncations_fail(&m)?;
        truncations_fail(&po)?;
        truncations_fail(&w)?;
    }
}

fn reasoner_status() -> fare_protocol::ReasonerStatusMsg {
    fare_protocol::ReasonerStatusMsg {
        header: Header::new("r1", 1, 1_767_225_600_000),
        llm_calls: 3,
        llm_valid: 1,
        llm_retries: 1,
        llm_timeouts: 0,
        prompt_tokens: 900,
        completion_tokens: 40,
        paths_llm: 1,
        paths_heuristic: 5,
        paths_rule_fallback: 1,
        latency_ms_p50: 800.0,
        latency_ms_p95: 1200.0,
        latency_ms_max: 1300.0,
        rejected: vec![fare_protocol::RejectCount { reason: "unknown_id".into(), count: 2 }],
        strategy: "rules: warehouse".into(),
    }
}

#[test]
fn reasoner_status_rejects_negative_or_nan_latencies() {
    assert!(encode(&reasoner_status()).is_ok());
    let mut s = reasoner_status();
    s.latency_ms_p95 = -1.0;
    assert!(matches!(
        rejected(&s),
        ValidationError::NegativeLatency { field: "latency_ms_p95", .. }
    ));
    s.latency_ms_p95 = f64::NAN;
    assert!(matches!(rejected(&s), ValidationError::NonFinite { .. }));
}

#[test]
fn reasoner_status_rejects_more_than_32_reasons_and_long_reasons() {
    let mut s = reasoner_status();
    s.rejected =
        (0..33).map(|i| fare_protocol::RejectCount { reason: format!("r{i}"), count: 1 }).collect();
    assert!(matches!(rejected(&s), ValidationError::TooMany { .. }));
    let mut s = reasoner_status();
    s.rejected[0].reason = "x".repeat(65);
    assert!(matches!(rejected(&s), ValidationError::TextTooLong { .. }));
}

#[test]
fn path_source_indices_are_stable_on_the_wire() {
    // Older receivers know 0 and 1; the new variant is appended as 2. The source byte comes
    // just before the guidepost weights (4-byte float, varint, 4-byte float).
    for (source, byte) in
        [(PathSource::Heuristic, 0u8), (PathSource::Llm, 1), (PathSource::RuleFallback, 2)]
    {
        let mut p = path_on_grid(&[10, 13]);
        p.source = source;
        p.guideposts =
            GuidepostWeights { utility_exponent: 2.0, min_utility: 5, target_bonus: 0.5 };
        let bytes = raw(&p);
        let (head, weights) = bytes.split_at(bytes.len() - 9);
        assert_eq!(*head.last().unwrap(), byte);
        let mut want = 2.0f32.to_le_bytes().to_vec();
        want.push(5);
        want.extend(0.5f32.to_le_bytes());
        assert_eq!(weights, want.as_slice());
    }
}
