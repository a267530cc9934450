//! MCAP recordings read back by the Python `mcap` + `mcap-ros2-support` readers.

use crate::fixtures::{self, cov, grid, marker, transform};
use crate::util::oracle;
use fare_ros2::McapRecorder;
use fare_ros2::geometry::planar_pose;
use fare_ros2::msg::*;
use serde_json::{Map, Value, json};

struct Expected(Map<String, Value>);

impl Expected {
    fn write<M: RosMessage>(
        &mut self,
        rec: &mut McapRecorder<std::io::BufWriter<std::fs::File>>,
        topic: &str,
        t: u64,
        m: &M,
    ) {
        rec.write(topic, t, m).unwrap();
        let e = self.0.entry(topic).or_insert_with(|| json!({"type": M::TYPE.name, "values": []}));
        e["values"].as_array_mut().unwrap().push(serde_json::to_value(m).unwrap());
    }
}

#[test]
fn every_channel_of_a_recording_decodes_with_mcap_ros2_support() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut rec = McapRecorder::create(&path).unwrap();
    let mut exp = Expected(Map::new());
    let h = |sec| Header::new(Time { sec, nanosec: 0 }, "map");
    for k in 0..3u64 {
        let t = 1_000_000_000 * (k + 1);
        exp.write(&mut rec, "/map", t, &grid(40 + k as u32, 30, "map"));
        exp.write(
            &mut rec,
            "/tf",
            t,
            &TFMessage {
                transforms: vec![
                    transform("map", "odom", k as f64),
                    transform("odom", "base_link", 0.5),
                ],
            },
        );
        exp.write(
            &mut rec,
            "/goal_pose",
            t + 1,
            &PoseStamped { header: h(k as i32), pose: planar_pose(k as f64, 1.0, 0.5) },
        );
        exp.write(
            &mut rec,
            "/fare/global_graph",
            t + 2,
            &MarkerArray { markers: vec![marker(1, "map"), marker(2, "map")] },
        );
        exp.write(
            &mut rec,
            "/fare/plan",
            t + 3,
            &Path {
                header: h(k as i32),
                poses: (0..4)
                    .map(|i| PoseStamped {
                        header: h(0),
                        pose: planar_pose(i as f64, k as f64, 0.0),
                    })
                    .collect(),
            },
        );
        exp.write(
            &mut rec,
            "/fare/status",
            t + 4,
            &StringMsg { data: format!("{{\"step\": {k}, \"guidance\": \"reasoner\"}}") },
        );
        exp.write(
            &mut rec,
            "/odom",
            t + 5,
            &Odometry { header: h(1), child_frame_id: "base_link".into(), ..Odometry::default() },
        );
        exp.write(
            &mut rec,
            "/pose",
            t + 6,
            &PoseWithCovarianceStamped {
                header: h(2),
                pose: PoseWithCovariance { pose: planar_pose(1.0, 2.0, 3.0), covariance: cov(0.1) },
            },
        );
    }
    // a payload straight off the wire goes in unchanged
    let wire = fare_ros2::cdr::encode(&fixtures::grid(5, 5, "map")).unwrap();
    rec.write_cdr("/map", OccupancyGrid::TYPE, 9_000_000_000, &wire).unwrap();
    exp.0["/map"]["values"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::to_value(fixtures::grid(5, 5, "map")).unwrap());
    // a topic keeps its type
    assert!(matches!(
        rec.write("/map", 1, &StringMsg::default()),
        Err(fare_ros2::Error::TopicType { .. })
    ));
    assert_eq!(rec.messages(), 25);
    rec.finish().unwrap();

    let e = dir.path().join("expected.json");
    std::fs::write(&e, Value::Object(exp.0).to_string()).unwrap();
    let out = oracle(&["mcap".as_ref(), path.as_path(), e.as_path()]);
    let summary: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary, json!({"channels": 8, "messages": 25}));
}
