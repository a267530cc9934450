//! One process plays both sides of a ROS 2 system over Zenoh: a latched map published before
//! anyone listens, TF, and a goal; each step prints a line and checks its result.

use fare_ros2::geometry::{isometry_to_pose, isometry_to_transform, planar, planar_pose};
use fare_ros2::msg::{Header, OccupancyGrid, PoseStamped, TFMessage, Time, TransformStamped};
use fare_ros2::{NodeConfig, Qos, RosNode, TfBuffer, TfFrames, validate_grid};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::time::Duration;
use zenoh::Wait;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let mut cfg = zenoh::Config::default();
    cfg.insert_json5("scouting/multicast/enabled", "false")?;
    cfg.insert_json5("listen/endpoints", "[]")?;
    let session = zenoh::open(cfg).wait()?;

    // The "robot": a SLAM node that publishes its map once, latched, and TF.
    let slam =
        RosNode::declare(&session, NodeConfig { name: "slam".into(), ..NodeConfig::default() })?;
    let mut map_pub = slam.publisher::<OccupancyGrid>("map", Qos::latched(1))?;
    let mut map = OccupancyGrid {
        header: Header::new(Time { sec: 1, nanosec: 0 }, "map"),
        ..Default::default()
    };
    map.info.resolution = 0.05;
    map.info.width = 4;
    map.info.height = 3;
    map.info.origin = planar_pose(-0.1, -0.1, 0.0);
    map.data = vec![0, 0, 100, -1, 0, 0, 100, -1, 0, 0, 0, -1];
    map_pub.publish(&map)?;
    println!("1. map published on {} before any subscriber", map_pub.endpoint().key);

    // The agent joins late and still gets the map.
    let agent = RosNode::declare(&session, NodeConfig::default())?;
    let mut map_sub = agent.subscription::<OccupancyGrid>("map", Qos::latched(1))?;
    let got = map_sub.recv_timeout(Duration::from_secs(5)).ok_or("no map")?;
    let geo = validate_grid(&got.message)?;
    println!(
        "2. late subscriber got the {}×{} map (seq {})",
        geo.width, geo.height, got.attachment.sequence_number
    );
    assert_eq!(got.message, map);

    // TF: map → odom → base_link.
    let mut tf_sub = agent.subscription::<TFMessage>("tf", Qos::reliable(100))?;
    let mut tf_pub = slam.publisher::<TFMessage>("tf", Qos::reliable(100))?;
    let edge = |parent: &str, child: &str, x: f64, yaw: f64| TransformStamped {
        header: Header::new(Time { sec: 2, nanosec: 0 }, parent),
        child_frame_id: child.into(),
        transform: isometry_to_transform(&Isometry3::from_parts(
            Translation3::new(x, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        )),
    };
    tf_pub.publish(&TFMessage {
        transforms: vec![edge("map", "odom", 1.0, 0.5), edge("odom", "base_link", 2.0, 0.0)],
    })?;
    let mut tf = TfBuffer::new();
    let msg = tf_sub.recv_timeout(Duration::from_secs(5)).ok_or("no tf")?;
    tf.apply(&msg.message, false);
    let pose = tf.robot_pose(&TfFrames::default())?;
    let (x, y, yaw) = planar(&pose.iso);
    println!("3. robot at ({x:.3}, {y:.3}) yaw {yaw:.3} in map");
    assert!((yaw - 0.5).abs() < 1e-9);

    // A goal one metre ahead, as Nav2's bt_navigator expects it.
    let mut goal_sub = slam.subscription::<PoseStamped>("goal_pose", Qos::reliable(10))?;
    let mut goal_pub = agent.publisher::<PoseStamped>("goal_pose", Qos::reliable(10))?;
    let ahead = pose.iso * Translation3::new(1.0, 0.0, 0.0);
    goal_pub.publish(&PoseStamped {
        header: Header::new(msg.message.transforms[0].header.stamp, "map"),
        pose: isometry_to_pose(&ahead),
    })?;
    let goal = goal_sub.recv_timeout(Duration::from_secs(5)).ok_or("no goal")?;
    println!(
        "4. goal received with seq {} from GID {:02x?}",
        goal.attachment.sequence_number,
        &goal.attachment.source_gid[..4]
    );
    assert_eq!(goal.attachment.source_gid, goal_pub.gid());

    let graph = agent.graph(Duration::from_secs(1))?;
    println!("5. {} graph tokens, e.g. {}", graph.len(), agent.identity().node_token());
    assert!(graph.iter().any(|k| k.contains("/MS/%/%/fare_agent/%map/")));
    session.close().wait()?;
    Ok(())
}
