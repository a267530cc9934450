//! On the wire, loopback only: the Python stand-in (`tests/python/rmw_standin.py`, eclipse-zenoh
//! 1.10.2 + rosbags + rclpy) plays an rmw_zenoh robot; our node joins late, gets the latched
//! map, resolves the pose from TF while bad samples are mixed in, and publishes goals that the
//! stand-in checks (attachments, sequence numbers, payloads, graph tokens).

use crate::util::{crate_dir, python, script};
use fare_ros2::geometry::{isometry_to_pose, planar};
use fare_ros2::msg::{Header, OccupancyGrid, PoseStamped, TFMessage, Time};
use fare_ros2::{NodeConfig, Qos, RosNode, TfBuffer, TfFrames, validate_grid};
use nalgebra::{Isometry3, Translation3};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use zenoh::Wait;

const GOALS: usize = 5;

/// Kills the stand-in if the test fails before it exits.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

#[test]
fn late_joining_node_gets_the_latched_map_resolves_tf_and_its_goals_check_out() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let map_yaml = crate_dir().join("../../maps/real/small_house/map.yaml");
    let mut child = Command::new(python())
        .arg(script("rmw_standin.py"))
        .args([port.to_string(), map_yaml.display().to_string(), dir.path().display().to_string()])
        .args([GOALS.to_string(), "90".into()])
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn the stand-in");
    let stdout = child.stdout.take().unwrap();
    let mut guard = Guard(child);
    let (tx, lines) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let ready = lines.recv_timeout(Duration::from_secs(60)).expect("stand-in READY within 60 s");
    let info: serde_json::Value =
        serde_json::from_str(ready.strip_prefix("READY ").expect("READY line")).unwrap();
    // The map was published before this session existed.
    std::thread::sleep(Duration::from_millis(300));

    let mut cfg = zenoh::Config::default();
    cfg.insert_json5("mode", r#""peer""#).unwrap();
    cfg.insert_json5("connect/endpoints", &format!(r#"["tcp/127.0.0.1:{port}"]"#)).unwrap();
    cfg.insert_json5("listen/endpoints", "[]").unwrap();
    cfg.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let session = zenoh::open(cfg).wait().unwrap();
    let node = RosNode::declare(&session, NodeConfig::default()).unwrap();

    // 1. the latched map, as published, cell for cell
    let mut map_sub = node.subscription::<OccupancyGrid>("map", Qos::latched(1)).unwrap();
    let map = map_sub.recv_timeout(Duration::from_secs(30)).expect("the latched map arrives");
    let geo = validate_grid(&map.message).unwrap();
    assert_eq!(
        (geo.width, geo.height),
        (info["width"].as_u64().unwrap() as u32, info["height"].as_u64().unwrap() as u32)
    );
    assert!((geo.resolution - 0.05).abs() < 1e-6);
    assert_eq!(map.message.header.frame_id, "map");
    let (ox, oy, _) = planar(&geo.origin);
    assert_eq!((ox, oy), (-12.5, -12.5));
    let cells: Vec<i8> = std::fs::read(dir.path().join("map_cells.bin"))
        .unwrap()
        .into_iter()
        .map(|b| b as i8)
        .collect();
    assert!(map.message.data == cells, "cells differ from the published map");
    assert_eq!(map.attachment.sequence_number, 1);

    // 2. TF: bad samples refused and counted, the good ones compose map → base_link
    let mut tf_sub = node.subscription::<TFMessage>("tf", Qos::reliable(100)).unwrap();
    let mut tf = TfBuffer::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    let pose = loop {
        assert!(Instant::now() < deadline, "no usable TF within 30 s: {:?}", tf_sub.stats());
        if let Some(r) = tf_sub.recv_timeout(Duration::from_millis(200)) {
            assert!(tf.apply(&r.message, false).rejected.is_empty());
        }
        let s = tf_sub.stats();
        if let Ok(p) = tf.robot_pose(&TfFrames::default())
            && s.no_attachment >= 1
            && s.bad_payload >= 1
        {
            break p;
        }
    };
    let (bx, by, byaw) = planar(&pose.iso);
    assert!(
        (bx - 0.5).abs() < 1e-9
            && (by - 5.0).abs() < 1e-9
            && (byaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{bx} {by} {byaw}"
    );
    assert_eq!(pose.oldest_stamp, Some(Time { sec: 101, nanosec: 0 }));

    // 3. goals: robot pose + k metres along map x, frame map
    let mut goals = node.publisher::<PoseStamped>("goal_pose", Qos::reliable(10)).unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    while !goals.has_subscribers().unwrap() {
        assert!(Instant::now() < deadline, "the stand-in's goal subscriber is not matched");
        std::thread::sleep(Duration::from_millis(20));
    }
    for k in 0..GOALS {
        let goal = Translation3::new(k as f64, 0.0, 0.0) * pose.iso;
        let msg = PoseStamped {
            header: Header::new(Time::from_nanos(0), "map"),
            pose: isometry_to_pose(&Isometry3::from(goal)),
        };
        let a = goals.publish(&msg).unwrap();
        assert_eq!(a.sequence_number, k as i64 + 1);
        std::thread::sleep(Duration::from_millis(100));
    }
    // our own view of the graph includes the stand-in's tokens
    let graph = node.graph(Duration::from_secs(2)).unwrap();
    assert!(graph.iter().any(|k| k.ends_with("/NN/%/%/slam_toolbox")), "{graph:?}");

    // the stand-in checks what it got and exits
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = guard.0.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "stand-in still running after 60 s");
        std::thread::sleep(Duration::from_millis(50));
    };
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("standin_report.json")).unwrap(),
    )
    .unwrap();
    assert!(status.success(), "stand-in found problems: {:#}", report["failures"]);
    assert_eq!(report["goals"], GOALS);
    assert_eq!(report["sequence_numbers"], serde_json::json!([1, 2, 3, 4, 5]));
    let s = tf_sub.stats();
    eprintln!(
        "tf stats {s:?}, map stats {:?}, {} tf batches",
        map_sub.stats(),
        report["tf_batches"]
    );
    assert!(s.accepted >= 1 && s.no_attachment >= 1 && s.bad_payload >= 1);
    session.close().wait().unwrap();
}
