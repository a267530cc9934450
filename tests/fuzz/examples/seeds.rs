//! Writes the seed corpus of every fuzz target into `tests/fuzz/corpus/<target>/`: valid
//! messages of each kind (encoded by the codec), LLM answers and server bodies as they come
//! in practice, a small ROS map (YAML + PGM and + PNG) and a small DungeonMaps PNG.
//!
//!     cargo run -p fare-fuzz --example seeds
//!
//! The corpus is committed; rerun this when a message layout changes.

use fare_fuzz::graph_fixture;
use fare_protocol::{
    EnvironmentMsg, GlobalPathMsg, GuidanceMode, GuidepostWeights, Header, MapUpdateMsg, Message,
    PathSource, Point, PoseMsg, ReasonerStatusMsg, RejectCount, StatusMsg, WaypointMsg, encode,
};
use fare_reasoner::strategy::{keywords, rules};
use fare_ros2::msg::{
    Header as RosHeader, MapMetaData, OccupancyGrid, Odometry, PoseStamped,
    PoseWithCovarianceStamped, Quaternion, RosMessage, TFMessage, Time, Transform,
    TransformStamped, Vector3,
};
use fare_ros2::{Attachment, cdr, geometry::planar_pose};
use std::path::{Path, PathBuf};

fn header(seq: u64) -> Header {
    Header::new("r1", seq, 1_767_225_600_000 + seq)
}

fn write(root: &Path, target: &str, name: &str, bytes: &[u8]) {
    let dir = root.join(target);
    std::fs::create_dir_all(&dir).expect("corpus folder");
    std::fs::write(dir.join(name), bytes).expect("seed written");
}

fn message<M: Message>(root: &Path, target: &str, name: &str, m: &M) {
    write(root, target, name, &encode(m).expect("a valid seed message"));
}

/// A `w` × `h` map, obstacles on the border and a 2 × 2 pillar, as PGM (P5) bytes.
fn pgm(w: usize, h: usize) -> (Vec<u8>, Vec<u8>) {
    let grey: Vec<u8> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            let wall = x == 0 || y == 0 || x == w - 1 || y == h - 1 || (x / 2 == 2 && y / 2 == 2);
            if wall { 0 } else { 254 }
        })
        .collect();
    let mut out = format!("P5\n{w} {h}\n255\n").into_bytes();
    out.extend_from_slice(&grey);
    (out, grey)
}

fn png(img: image::DynamicImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).expect("PNG encoding");
    out.into_inner()
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("corpus");

    // --- protocol messages
    let g = graph_fixture();
    message(&root, "protocol-graph", "lattice", &g);
    let mut small = g.clone();
    small.nodes.truncate(2);
    small.edges.retain(|e| e.a < 2 && e.b < 2);
    small.nodes[1].explored = false;
    message(&root, "protocol-graph", "two-nodes", &small);
    let path = |nodes: Vec<u32>, source| GlobalPathMsg {
        header: header(3),
        graph_seq: 7,
        waypoints: nodes.iter().map(|&n| Point::new(f64::from(n % 4) * 2.0, 0.0)).collect(),
        nodes,
        strategy: "frontier-first".into(),
        source,
        guideposts: GuidepostWeights::default(),
    };
    message(&root, "protocol-path", "heuristic", &path(vec![0, 4, 8], PathSource::Heuristic));
    message(&root, "protocol-path", "llm", &path(vec![0, 1, 2, 6], PathSource::Llm));
    let env = |d: &str| EnvironmentMsg { header: header(1), description: d.into() };
    message(&root, "protocol-env", "office", &env("An office floor: long corridors, many rooms."));
    message(&root, "protocol-env", "empty", &env(""));
    let status = |coverage| StatusMsg {
        header: header(9),
        mode: GuidanceMode::Guided,
        decisions: 120,
        guided_steps: 80,
        fallback_steps: 40,
        mode_switches: 3,
        paths_received: 33,
        coverage,
        pose: Point::new(3.5, -1.25),
    };
    message(&root, "protocol-status", "coverage", &status(Some(0.42)));
    message(&root, "protocol-status", "no-coverage", &status(None));
    let rs = ReasonerStatusMsg {
        header: header(5),
        llm_calls: 12,
        llm_valid: 10,
        llm_retries: 2,
        llm_timeouts: 1,
        prompt_tokens: 9000,
        completion_tokens: 300,
        paths_llm: 10,
        paths_heuristic: 4,
        paths_rule_fallback: 2,
        latency_ms_p50: 420.0,
        latency_ms_p95: 900.5,
        latency_ms_max: 1200.0,
        rejected: vec![RejectCount { reason: "not_adjacent".into(), count: 2 }],
        strategy: "balanced".into(),
    };
    message(&root, "protocol-reasoner-status", "llm", &rs);
    let map = MapUpdateMsg {
        header: header(2),
        resolution_m: 0.1,
        origin: Point::new(-2.0, -1.0),
        width: 4,
        height: 3,
        cells: vec![-1, 0, 0, 100, 0, 0, 50, 100, -1, -1, 0, 0],
    };
    message(&root, "protocol-map", "small", &map);
    message(
        &root,
        "protocol-pose",
        "pose",
        &PoseMsg { header: header(4), x: 1.5, y: -2.0, yaw: 0.3 },
    );
    let wp = WaypointMsg { header: header(6), node: 5, x: 2.0, y: 2.0 };
    message(&root, "protocol-waypoint", "waypoint", &wp);

    // --- LLM answers and bodies
    let answers = [
        ("plain", r#"{"path": [0, 4, 8]}"#),
        ("strings", r#"{"path": ["0", "1", " 5 ", "9"]}"#),
        (
            "think-fence",
            "<think>node 8 looks {open}</think>Sure:\n```json\n{\"path\": [0, 8]}\n```",
        ),
        ("prose", "The best route is {\"path\": [0, 99]} because it is unexplored."),
    ];
    for (name, a) in answers {
        write(&root, "llm-answer", name, a.as_bytes());
    }
    // Valid characterisation and strategy answers, as the rule table makes them.
    let c = keywords::characterise("A warehouse: long aisles between tall racks.");
    let c_json = serde_json::to_string(&c).expect("JSON");
    let s_json = serde_json::to_string(&rules::strategy_for(&c)).expect("JSON");
    write(&root, "llm-answer", "characterisation", c_json.as_bytes());
    write(&root, "llm-answer", "strategy", format!("```json\n{s_json}\n```").as_bytes());
    let content = serde_json::to_string(r#"{"path": [0, 1, 5]}"#).expect("a JSON string");
    let openai = format!(
        r#"{{"choices": [{{"message": {{"role": "assistant", "content": {content}}}, "finish_reason": "stop"}}], "usage": {{"prompt_tokens": 812, "completion_tokens": 9}}}}"#
    );
    let ollama = format!(
        r#"{{"message": {{"role": "assistant", "content": {content}}}, "done_reason": "stop", "prompt_eval_count": 812, "eval_count": 9}}"#
    );
    write(&root, "llm-response", "openai", openai.as_bytes());
    write(&root, "llm-response", "ollama", ollama.as_bytes());
    write(
        &root,
        "llm-response",
        "truncated",
        br#"{"choices": [{"message": {"content": null}, "finish_reason": "length"}]}"#,
    );

    // --- map files
    let (w, h) = (12, 10);
    let (pgm_bytes, grey) = pgm(w, h);
    let yaml = |image: &str, start: &str| {
        format!(
            "image: {image}\nmode: trinary\nresolution: 0.4\norigin: [-1.0, -2.0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n{start}"
        )
    };
    let mut ros = yaml("map.pgm", "start: [0.0, 0.0]\n").into_bytes();
    ros.push(0);
    ros.extend_from_slice(&pgm_bytes);
    write(&root, "map-ros", "pgm", &ros);
    let gray = image::GrayImage::from_raw(w as u32, h as u32, grey).expect("w × h bytes");
    let mut ros_png = yaml("map.png", "").into_bytes();
    ros_png.push(0);
    ros_png.extend_from_slice(&png(image::DynamicImage::ImageLuma8(gray)));
    write(&root, "map-ros", "png-auto-start", &ros_png);

    // 40 × 40 px: grey border, free inside, the 16 × 16 yellow start marker at (8, 8).
    let dungeon = image::RgbImage::from_fn(40, 40, |x, y| {
        let marker = (8..24).contains(&x) && (8..24).contains(&y);
        let wall = x < 4 || y < 4 || x >= 36 || y >= 36;
        image::Rgb(if marker {
            [255, 216, 0]
        } else if wall {
            [127, 127, 127]
        } else {
            [195, 195, 194]
        })
    });
    write(&root, "map-dungeon", "marker", &png(image::DynamicImage::ImageRgb8(dungeon)));

    ros2_seeds(&root);
    println!("seeds written under {}", root.display());
}

fn cdr_seed<M: RosMessage>(root: &Path, target: &str, name: &str, prefix: &[u8], m: &M) {
    let mut bytes = prefix.to_vec();
    bytes.extend_from_slice(&cdr::encode(m).expect("a valid seed message"));
    write(root, target, name, &bytes);
}

/// ROS 2 messages as rmw_zenoh carries them (CDR, little endian), and an attachment.
fn ros2_seeds(root: &Path) {
    let stamp = Time { sec: 1_767_225_600, nanosec: 500 };
    let grid = OccupancyGrid {
        header: RosHeader::new(stamp, "map"),
        info: MapMetaData {
            map_load_time: stamp,
            resolution: 0.05,
            width: 4,
            height: 3,
            origin: planar_pose(-1.0, -2.0, 0.0),
        },
        data: vec![-1, 0, 0, 100, 0, 0, 50, 100, -1, -1, 0, 0],
    };
    cdr_seed(root, "ros2-grid", "small", &[], &grid);
    let tf = |parent: &str, child: &str, x: f64| TransformStamped {
        header: RosHeader::new(stamp, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 { x, y: 0.25, z: 0.0 },
            rotation: Quaternion { x: 0.0, y: 0.0, z: 0.38268343236, w: 0.92387953251 },
        },
    };
    let odom = TFMessage { transforms: vec![tf("odom", "base_link", 2.0)] };
    cdr_seed(root, "ros2-tf", "odom-base", &[0], &odom);
    let chain =
        TFMessage { transforms: vec![tf("map", "odom", 1.0), tf("odom", "base_link", 2.0)] };
    cdr_seed(root, "ros2-tf", "static-chain", &[1], &chain);
    let mut odometry = Odometry { header: RosHeader::new(stamp, "odom"), ..Odometry::default() };
    odometry.child_frame_id = "base_link".into();
    odometry.pose.pose = planar_pose(1.0, 2.0, 0.5);
    cdr_seed(root, "ros2-pose", "odometry", &[0], &odometry);
    let mut amcl =
        PoseWithCovarianceStamped { header: RosHeader::new(stamp, "map"), ..Default::default() };
    amcl.pose.pose = planar_pose(-3.0, 0.5, 1.0);
    cdr_seed(root, "ros2-pose", "amcl", &[1], &amcl);
    let goal =
        PoseStamped { header: RosHeader::new(stamp, "map"), pose: planar_pose(4.0, 4.0, 0.0) };
    cdr_seed(root, "ros2-pose", "goal", &[2], &goal);
    let att = Attachment {
        sequence_number: 7,
        source_timestamp_ns: 1_767_225_600_000_000_500,
        source_gid: [3; 16],
    };
    let mut bytes = vec![3];
    bytes.extend_from_slice(&att.to_bytes());
    write(root, "ros2-pose", "attachment", &bytes);
}
