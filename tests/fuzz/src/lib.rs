//! Fuzz targets for every decoder of untrusted bytes in FARE, as plain functions of `&[u8]`.
//!
//! Each target hands the bytes to one decoder and whatever the decoder accepts on to the code
//! that consumes it next in the product (a decoded graph to the reasoner's heuristic and
//! prompt, a decoded path to the robot's check against its graph, an LLM answer's path to the
//! graph check), so a panic anywhere on the way is a crash. The map targets stay thin — bytes
//! to files to `fare_sim::mapfile::load` — so they survive changes inside the loader.
//!
//! The AFL++ binary (`src/bin/fare-fuzz.rs`, `--features afl`) runs one target named on its
//! command line; `tests/smoke.rs` replays the seed corpus (`corpus/<target>/`) and a few
//! thousand mutations of it through every target in `cargo test`. See `scripts/fuzz.sh`.
#![deny(missing_docs)]

use fare_protocol::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, Header, MapUpdateMsg,
    Message, PoseMsg, ReasonerStatusMsg, StatusMsg, WaypointMsg, check_path_against_graph, decode,
};
use fare_reasoner::heuristic::{HeuristicWeights, Memory, plan};
use fare_reasoner::llm::Dialect;
use fare_reasoner::llm::answer::{check_path, extract_json, path_ids};
use fare_reasoner::llm::prompt::{Prompt, characterisation_prompt, path_prompt};
use fare_reasoner::strategy::{Characterisation, GeneratedStrategy, Strategy};
use fare_ros2::msg::{
    Header as RosHeader, OccupancyGrid, Odometry, PoseStamped, PoseWithCovarianceStamped,
    Quaternion, TFMessage, Time, Transform, TransformStamped, Vector3,
};
use fare_ros2::{Attachment, TfBuffer, TfFrames, cdr, geometry, validate_grid};
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

/// One fuzz target.
#[derive(Debug, Clone, Copy)]
pub struct Target {
    /// Name on the command line and of the corpus folder.
    pub name: &'static str,
    /// What it feeds, for `fare-fuzz --list`.
    pub about: &'static str,
    /// The harness: must not panic, whatever the bytes.
    pub run: fn(&[u8]),
}

/// Every target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "protocol-graph",
        about: "GlobalGraphMsg decode, then the heuristic plan and the LLM path prompt on it",
        run: graph,
    },
    Target {
        name: "protocol-path",
        about: "GlobalPathMsg decode, then the robot's check of it against a graph",
        run: path,
    },
    Target {
        name: "protocol-env",
        about: "EnvironmentMsg decode, then rule-based strategy and the characterisation prompt",
        run: env,
    },
    Target { name: "protocol-status", about: "StatusMsg decode", run: decode_only::<StatusMsg> },
    Target {
        name: "protocol-reasoner-status",
        about: "ReasonerStatusMsg decode",
        run: decode_only::<ReasonerStatusMsg>,
    },
    Target { name: "protocol-map", about: "MapUpdateMsg decode", run: decode_only::<MapUpdateMsg> },
    Target { name: "protocol-pose", about: "PoseMsg decode", run: decode_only::<PoseMsg> },
    Target {
        name: "protocol-waypoint",
        about: "WaypointMsg decode",
        run: decode_only::<WaypointMsg>,
    },
    Target {
        name: "llm-answer",
        about: "an LLM answer's content: JSON extraction, path ids, path check, strategy and \
                characterisation schemas, the retry prompt",
        run: llm_answer,
    },
    Target {
        name: "llm-response",
        about: "an LLM server's HTTP body in every dialect, then its content as llm-answer",
        run: llm_response,
    },
    Target {
        name: "map-ros",
        about: "a ROS map_server YAML, NUL, then its image (written as map.pgm and map.png)",
        run: map_ros,
    },
    Target { name: "map-dungeon", about: "a DungeonMaps PNG", run: map_dungeon },
    Target {
        name: "ros2-grid",
        about: "nav_msgs/OccupancyGrid CDR decode, then the grid checks (validate_grid)",
        run: ros2_grid,
    },
    Target {
        name: "ros2-tf",
        about: "tf2_msgs/TFMessage CDR decode (first byte odd: tf_static) into a TF buffer \
                holding map → odom, then the robot's pose lookup",
        run: ros2_tf,
    },
    Target {
        name: "ros2-pose",
        about: "first byte picks nav_msgs/Odometry, PoseWithCovarianceStamped or PoseStamped \
                (CDR decode, then the pose as an isometry) or an rmw_zenoh attachment",
        run: ros2_pose,
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

fn decode_only<M: Message>(data: &[u8]) {
    let _ = decode::<M>(data);
}

fn graph(data: &[u8]) {
    let Ok(g) = decode::<GlobalGraphMsg>(data) else { return };
    let memory = Memory::default();
    if let Some(p) = plan(&g, &memory, &HeuristicWeights::default()) {
        let ids: Vec<i64> = p.iter().map(|&n| i64::from(n)).collect();
        let _ = check_path(&ids, &g, true);
    }
    let _ = path_prompt(&g, &memory, None);
}

fn path(data: &[u8]) {
    if let Ok(p) = decode::<GlobalPathMsg>(data) {
        let _ = check_path_against_graph(&p, &GRAPH);
    }
}

fn env(data: &[u8]) {
    if let Ok(e) = decode::<EnvironmentMsg>(data) {
        let _ = GeneratedStrategy::from_rules(&e.description);
        let _ = characterisation_prompt(&e.description);
    }
}

/// A graph answers are checked against: a 4 × 3 lattice (ids 0–11, 2 m apart, bottom row
/// explored, the robot at 0) and an unexplored node 99 with no edge (unreachable).
pub fn graph_fixture() -> GlobalGraphMsg {
    let mut nodes: Vec<GraphNode> = (0..12u32)
        .map(|i| GraphNode {
            id: i,
            x: f64::from(i % 4) * 2.0,
            y: f64::from(i / 4) * 2.0,
            utility: if i < 4 { 0 } else { 3 + i },
            explored: i < 4,
            members: 1,
        })
        .collect();
    nodes.push(GraphNode { id: 99, x: 20.0, y: 20.0, utility: 7, explored: false, members: 2 });
    let mut edges = Vec::new();
    for i in 0..12u32 {
        if i % 4 < 3 {
            edges.push(GraphEdge { a: i, b: i + 1, cost_m: 2.0 });
        }
        if i < 8 {
            edges.push(GraphEdge { a: i, b: i + 4, cost_m: 2.0 });
        }
    }
    GlobalGraphMsg { header: Header::new("r1", 7, 1_767_225_600_000), robot_node: 0, nodes, edges }
}

static GRAPH: LazyLock<GlobalGraphMsg> = LazyLock::new(graph_fixture);
static PROMPT: LazyLock<Prompt> = LazyLock::new(|| path_prompt(&GRAPH, &Memory::default(), None));

/// What the reasoner does with an LLM answer's content (`reason.rs`, `generate.rs`).
fn answer(content: &str) {
    if let Ok(v) = extract_json(content) {
        if let Ok(ids) = path_ids(&v) {
            for join_hops in [false, true] {
                let _ = check_path(&ids, &GRAPH, join_hops);
            }
        }
        let _ = serde_json::from_value::<Characterisation>(v.clone());
        let _ = serde_json::from_value::<Strategy>(v);
    }
    let _ = PROMPT.with_correction(content, "the answer was rejected");
}

fn llm_answer(data: &[u8]) {
    answer(&String::from_utf8_lossy(data));
}

fn llm_response(data: &[u8]) {
    // As the client reads a body: text (invalid UTF-8 replaced), then JSON.
    let Ok(body) = serde_json::from_str(&String::from_utf8_lossy(data)) else { return };
    for dialect in [Dialect::OpenAi, Dialect::LlamaCppPython, Dialect::Ollama] {
        if let Ok(raw) = dialect.parse(&body) {
            answer(&raw.content);
        }
    }
}

thread_local! {
    /// Where map bytes become files: one folder per thread (the smoke test runs targets in
    /// parallel), under `$FARE_FUZZ_SCRATCH` when set.
    static SCRATCH: tempfile::TempDir = {
        let base = std::env::var_os("FARE_FUZZ_SCRATCH").map_or_else(std::env::temp_dir, PathBuf::from);
        // An environment failure, not an input: the harness cannot run without the folder.
        tempfile::tempdir_in(&base).unwrap_or_else(|e| panic!("scratch folder in {}: {e}", base.display()))
    };
}

/// Creates this thread's scratch folder now (call before AFL's fork server starts, so that the
/// forked children share it instead of each making one).
pub fn prepare() {
    SCRATCH.with(|_| ());
}

fn with_files(files: &[(&str, &[u8])], load: impl FnOnce(&Path)) {
    SCRATCH.with(|dir| {
        for (name, bytes) in files {
            if std::fs::write(dir.path().join(name), bytes).is_err() {
                return;
            }
        }
        load(dir.path());
    });
}

fn map_ros(data: &[u8]) {
    let (yaml, image) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    with_files(&[("map.yaml", yaml), ("map.pgm", image), ("map.png", image)], |dir| {
        let _ = fare_sim::mapfile::load(&dir.join("map.yaml"), &fare_sim::MapOptions::default());
    });
}

fn map_dungeon(data: &[u8]) {
    with_files(&[("dungeon.png", data)], |dir| {
        let _ = fare_sim::mapfile::load(&dir.join("dungeon.png"), &fare_sim::MapOptions::default());
    });
}

fn ros2_grid(data: &[u8]) {
    if let Ok(grid) = cdr::decode::<OccupancyGrid>(data) {
        let _ = validate_grid(&grid);
    }
}

/// The static `map → odom` transform a TF input lands on (a fresh buffer per input, so a
/// finding replays alone).
pub fn map_to_odom() -> TransformStamped {
    TransformStamped {
        header: RosHeader::new(Time { sec: 1, nanosec: 0 }, "map"),
        child_frame_id: "odom".into(),
        transform: Transform {
            translation: Vector3 { x: 1.5, y: -0.5, z: 0.0 },
            rotation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
        },
    }
}

fn ros2_tf(data: &[u8]) {
    let Some((&flag, payload)) = data.split_first() else { return };
    let Ok(msg) = cdr::decode::<TFMessage>(payload) else { return };
    let mut tf = TfBuffer::new();
    let _ = tf.set_transform(&map_to_odom(), true);
    let _ = tf.apply(&msg, flag & 1 == 1);
    let _ = tf.robot_pose(&TfFrames::default());
    for t in &msg.transforms {
        let _ = tf.lookup("map", &t.child_frame_id);
    }
}

fn ros2_pose(data: &[u8]) {
    let Some((&pick, payload)) = data.split_first() else { return };
    let pose = match pick % 4 {
        0 => cdr::decode::<Odometry>(payload).map(|m| m.pose.pose).ok(),
        1 => cdr::decode::<PoseWithCovarianceStamped>(payload).map(|m| m.pose.pose).ok(),
        2 => cdr::decode::<PoseStamped>(payload).map(|m| m.pose).ok(),
        _ => {
            let _ = Attachment::from_bytes(payload);
            None
        }
    };
    if let Some(p) = pose {
        let _ = geometry::pose_to_isometry(&p);
    }
}
