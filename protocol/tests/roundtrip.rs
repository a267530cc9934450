//! Arbitrary valid messages of every kind survive encode → decode unchanged, every byte consumed.

use fare_protocol::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, GuidanceMode,
    GuidepostWeights, Header, MapUpdateMsg, Message, PROTOCOL_VERSION, PathSource, Point, PoseMsg,
    ReasonerStatusMsg, RejectCount, StatusMsg, WaypointMsg, check_path_against_graph, decode,
    encode,
};
use proptest::prelude::*;
use proptest::sample::Index;

/// Any finite `f64`, of either sign, including zero and subnormals.
pub fn finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    (POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO).prop_filter("finite", |v| v.is_finite())
}

/// A metre-scale coordinate, the kind a real map has.
pub fn coord() -> impl Strategy<Value = f64> {
    prop_oneof![-1e4..1e4f64, finite()]
}

pub fn point() -> impl Strategy<Value = Point> {
    (coord(), coord()).prop_map(|(x, y)| Point { x, y })
}

pub fn header() -> impl Strategy<Value = Header> {
    ("[A-Za-z0-9_-]{1,64}", any::<u64>(), any::<u64>())
        .prop_map(|(robot_id, seq, stamp_ms)| Header::new(robot_id, seq, stamp_ms))
}

fn node(id: u32) -> impl Strategy<Value = GraphNode> {
    (coord(), coord(), any::<u32>(), any::<bool>(), any::<u32>()).prop_map(
        move |(x, y, utility, explored, members)| GraphNode {
            id,
            x,
            y,
            utility,
            explored,
            members,
        },
    )
}

/// An edge between two distinct nodes of `ids` (which has at least two).
fn edge(ids: Vec<u32>) -> impl Strategy<Value = GraphEdge> {
    let n = ids.len();
    (0..n, 0..n - 1, prop_oneof![0.0..100.0f64, finite().prop_map(f64::abs)]).prop_map(
        move |(i, j, cost_m)| {
            let j = if j >= i { j + 1 } else { j };
            GraphEdge { a: ids[i], b: ids[j], cost_m }
        },
    )
}

pub fn graph() -> impl Strategy<Value = GlobalGraphMsg> {
    proptest::collection::hash_set(any::<u32>(), 1..48)
        .prop_flat_map(|ids| {
            let ids: Vec<u32> = ids.into_iter().collect();
            let nodes: Vec<_> = ids.iter().map(|&id| node(id)).collect();
            let edges = if ids.len() < 2 {
                Just(Vec::new()).boxed()
            } else {
                proptest::collection::vec(edge(ids.clone()), 0..96).boxed()
            };
            (header(), any::<Index>().prop_map(move |i| *i.get(&ids)), nodes, edges)
        })
        .prop_map(|(header, robot_node, nodes, edges)| GlobalGraphMsg {
            header,
            robot_node,
            nodes,
            edges,
        })
}

fn source() -> impl Strategy<Value = PathSource> {
    prop_oneof![Just(PathSource::Heuristic), Just(PathSource::Llm), Just(PathSource::RuleFallback)]
}

/// A path valid on its own (not checked against any graph), up to the 256-node limit.
pub fn path() -> impl Strategy<Value = GlobalPathMsg> {
    (1..=256usize)
        .prop_flat_map(|n| {
            (
                header(),
                any::<u64>(),
                proptest::collection::vec(any::<u32>(), n),
                proptest::collection::vec(point(), n),
                "\\PC{0,64}",
                source(),
                guideposts(),
            )
        })
        .prop_map(|(header, graph_seq, nodes, waypoints, strategy, source, guideposts)| {
            GlobalPathMsg { header, graph_seq, nodes, waypoints, strategy, source, guideposts }
        })
}

/// Guidepost weights anywhere in their ranges, the bounds included.
pub fn guideposts() -> impl Strategy<Value = GuidepostWeights> {
    (
        prop_oneof![Just(0.0), Just(GuidepostWeights::MAX_UTILITY_EXPONENT), 0.0f32..=4.0],
        prop_oneof![Just(GuidepostWeights::MAX_MIN_UTILITY), 0u32..=10_000],
        prop_oneof![Just(0.0), Just(GuidepostWeights::MAX_TARGET_BONUS), 0.0f32..=10.0],
    )
        .prop_map(|(utility_exponent, min_utility, target_bonus)| GuidepostWeights {
            utility_exponent,
            min_utility,
            target_bonus,
        })
}

/// A graph and a path that passes `check_path_against_graph` on it: the graph has a chain
/// `nodes[0] - nodes[1] - …` among its edges and the path walks a stretch of it.
pub fn graph_and_path() -> impl Strategy<Value = (GlobalGraphMsg, GlobalPathMsg)> {
    (graph(), any::<Index>(), any::<Index>(), "\\PC{0,32}", source(), any::<u64>()).prop_map(
        |(mut graph, start, len, strategy, source, seq)| {
            let n = graph.nodes.len();
            for w in 0..n.saturating_sub(1) {
                let (a, b) = (graph.nodes[w].id, graph.nodes[w + 1].id);
                graph.edges.push(GraphEdge { a, b, cost_m: 1.0 });
            }
            let start = start.index(n);
            let end = start + len.index((n - start).min(256));
            graph.robot_node = graph.nodes[start].id;
            graph.nodes[end].explored = false;
            let steps = &graph.nodes[start..=end];
            let path = GlobalPathMsg {
                header: Header::new(graph.header.robot_id.clone(), seq, graph.header.stamp_ms),
                graph_seq: graph.header.seq,
                nodes: steps.iter().map(|s| s.id).collect(),
                waypoints: steps.iter().map(|s| Point::new(s.x, s.y)).collect(),
                strategy,
                source,
                guideposts: GuidepostWeights::default(),
            };
            (graph, path)
        },
    )
}

pub fn env() -> impl Strategy<Value = EnvironmentMsg> {
    (header(), prop_oneof!["\\PC{0,200}", "[a-z ]{8000,8192}"])
        .prop_map(|(header, description)| EnvironmentMsg { header, description })
}

pub fn status() -> impl Strategy<Value = StatusMsg> {
    let mode = prop_oneof![Just(GuidanceMode::Guided), Just(GuidanceMode::Fallback)];
    let counters = [any::<u64>(), any::<u64>(), any::<u64>(), any::<u64>(), any::<u64>()];
    (header(), mode, counters, proptest::option::of(0.0..=1.0f64), point()).prop_map(
        |(header, mode, [decisions, guided, fallback, switches, paths], coverage, pose)| {
            StatusMsg {
                header,
                mode,
                decisions,
                guided_steps: guided,
                fallback_steps: fallback,
                mode_switches: switches,
                paths_received: paths,
                coverage,
                pose,
            }
        },
    )
}

pub fn reasoner_status() -> impl Strategy<Value = ReasonerStatusMsg> {
    let reasons = proptest::collection::vec(("[a-z_]{1,64}", any::<u64>()), 0..=32);
    (header(), [any::<u64>(); 9], [0.0..1e7f64, 0.0..1e7f64, 0.0..1e7f64], reasons, "\\PC{0,64}")
        .prop_map(|(header, c, [p50, p95, max], reasons, strategy)| ReasonerStatusMsg {
            header,
            llm_calls: c[0],
            llm_valid: c[1],
            llm_retries: c[2],
            llm_timeouts: c[3],
            prompt_tokens: c[4],
            completion_tokens: c[5],
            paths_llm: c[6],
            paths_heuristic: c[7],
            paths_rule_fallback: c[8],
            latency_ms_p50: p50,
            latency_ms_p95: p95,
            latency_ms_max: max,
            rejected: reasons
                .into_iter()
                .map(|(reason, count)| RejectCount { reason, count })
                .collect(),
            strategy,
        })
}

pub fn map() -> impl Strategy<Value = MapUpdateMsg> {
    (0..48u32, 0..48u32)
        .prop_flat_map(|(w, h)| {
            let cells = proptest::collection::vec(-1i8..=100, (w * h) as usize);
            (header(), 1e-4..10.0f64, point(), Just(w), Just(h), cells)
        })
        .prop_map(|(header, resolution_m, origin, width, height, cells)| MapUpdateMsg {
            header,
            resolution_m,
            origin,
            width,
            height,
            cells,
        })
}

pub fn pose() -> impl Strategy<Value = PoseMsg> {
    (header(), coord(), coord(), -10.0..10.0f64).prop_map(|(header, x, y, yaw)| PoseMsg {
        header,
        x,
        y,
        yaw,
    })
}

pub fn waypoint() -> impl Strategy<Value = WaypointMsg> {
    (header(), any::<u32>(), coord(), coord()).prop_map(|(header, node, x, y)| WaypointMsg {
        header,
        node,
        x,
        y,
    })
}

/// encode → decode is the identity, and the encoding is exactly one message long.
fn roundtrips<M: Message + PartialEq + std::fmt::Debug>(m: &M) -> Result<(), TestCaseError> {
    prop_assert_eq!(m.header().version, PROTOCOL_VERSION);
    let bytes = encode(m).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert!(bytes.len() <= M::MAX_BYTES);
    let (raw, read): (M, usize) =
        bincode::serde::decode_from_slice(&bytes, bincode::config::standard())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(read, bytes.len(), "decoding left bytes over");
    prop_assert_eq!(&raw, m);
    let back: M = decode(&bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
    prop_assert_eq!(&back, m);
    Ok(())
}

proptest! {
    #[test]
    fn graphs_roundtrip(m in graph()) {
        roundtrips(&m)?;
    }

    #[test]
    fn paths_roundtrip(m in path()) {
        roundtrips(&m)?;
    }

    #[test]
    fn checked_paths_roundtrip_and_still_check((g, p) in graph_and_path()) {
        prop_assert_eq!(check_path_against_graph(&p, &g), Ok(()));
        roundtrips(&g)?;
        roundtrips(&p)?;
        let (g2, p2): (GlobalGraphMsg, GlobalPathMsg) =
            (decode(&encode(&g).unwrap()).unwrap(), decode(&encode(&p).unwrap()).unwrap());
        prop_assert_eq!(check_path_against_graph(&p2, &g2), Ok(()));
    }

    #[test]
    fn environments_roundtrip(m in env()) {
        roundtrips(&m)?;
    }

    #[test]
    fn statuses_roundtrip(m in status()) {
        roundtrips(&m)?;
    }

    #[test]
    fn reasoner_statuses_roundtrip(m in reasoner_status()) {
        roundtrips(&m)?;
    }

    #[test]
    fn maps_roundtrip(m in map()) {
        roundtrips(&m)?;
    }

    #[test]
    fn poses_roundtrip(m in pose()) {
        roundtrips(&m)?;
    }

    #[test]
    fn waypoints_roundtrip(m in waypoint()) {
        roundtrips(&m)?;
    }
}

/// The largest messages the rules allow still fit their kind's byte limit.
#[test]
fn messages_at_every_count_limit_fit_their_byte_limit() {
    use fare_protocol::validate::*;
    let h = Header::new("r".repeat(64), u64::MAX, u64::MAX);
    let node = |id| GraphNode {
        id,
        x: 1.5,
        y: -2.5,
        utility: u32::MAX,
        explored: false,
        members: u32::MAX,
    };
    let n = MAX_GRAPH_NODES as u32;
    let graph = GlobalGraphMsg {
        header: h.clone(),
        robot_node: u32::MAX - 1,
        nodes: (0..n).map(|i| node(u32::MAX - 1 - i)).collect(),
        edges: (0..MAX_GRAPH_EDGES as u32)
            .map(|i| GraphEdge {
                a: u32::MAX - 1 - i % n,
                b: u32::MAX - 1 - (i + 1) % n,
                cost_m: 3.0,
            })
            .collect(),
    };
    let path = GlobalPathMsg {
        header: h.clone(),
        graph_seq: u64::MAX,
        nodes: vec![u32::MAX; MAX_PATH_NODES],
        waypoints: vec![Point::new(1.0, 2.0); MAX_PATH_NODES],
        strategy: "é".repeat(MAX_STRATEGY_BYTES / 2),
        source: PathSource::Llm,
        guideposts: GuidepostWeights {
            utility_exponent: GuidepostWeights::MAX_UTILITY_EXPONENT,
            min_utility: GuidepostWeights::MAX_MIN_UTILITY,
            target_bonus: GuidepostWeights::MAX_TARGET_BONUS,
        },
    };
    let env = EnvironmentMsg { header: h.clone(), description: "x".repeat(MAX_DESCRIPTION_BYTES) };
    let map = MapUpdateMsg {
        header: h,
        resolution_m: 0.1,
        origin: Point::default(),
        width: 4000,
        height: 2000,
        cells: vec![100; MAX_MAP_CELLS],
    };
    fn fits<M: Message>(m: &M) -> usize {
        let len = encode(m).map(|b| b.len());
        assert!(matches!(len, Ok(n) if n <= M::MAX_BYTES), "{}: {len:?}", M::KIND);
        len.unwrap_or_default()
    }
    assert!(fits(&graph) > 128 * 1024); // the limits leave the graph room, not a lot of it
    assert!(fits(&path) > 8 * 1024);
    fits(&env);
    fits(&map);
}
