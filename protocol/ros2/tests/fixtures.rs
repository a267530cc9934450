//! One or more sample values of every message type, chosen to exercise the layout: strings of
//! every length mod 4 (and UTF-8), empty and odd-sized sequences, negative cells, fields that
//! need padding before them.

use fare_ros2::cdr;
use fare_ros2::error::CdrError;
use fare_ros2::geometry::planar_pose;
use fare_ros2::msg::*;

/// Decodes bytes as a fixture's type; true when they give its value.
pub type SameAs = Box<dyn Fn(&[u8]) -> Result<bool, CdrError>>;

/// A message with its JSON value and our CDR bytes.
pub struct Fixture {
    /// ROS type name.
    pub type_name: &'static str,
    /// serde_json of the struct.
    pub value: serde_json::Value,
    /// Our encoding.
    pub cdr: Vec<u8>,
    /// Decodes bytes as this type; true when they give the original value.
    pub same: SameAs,
}

pub fn fixture<M: RosMessage>(m: M) -> Fixture {
    let cdr = cdr::encode(&m).expect("encode");
    let value = serde_json::to_value(&m).expect("json");
    Fixture {
        type_name: M::TYPE.name,
        value,
        cdr,
        same: Box::new(move |b| cdr::decode::<M>(b).map(|d| d == m)),
    }
}

fn header(sec: i32, frame: &str) -> Header {
    Header::new(Time { sec, nanosec: 123_456_789 }, frame)
}

pub fn cov(scale: f64) -> [f64; 36] {
    std::array::from_fn(|i| i as f64 * scale)
}

pub fn marker(id: i32, frame: &str) -> Marker {
    Marker {
        header: header(7, frame),
        ns: "communities".into(),
        id,
        marker_type: Marker::LINE_LIST,
        action: Marker::ADD,
        pose: planar_pose(0.0, 0.0, 0.0),
        scale: Vector3 { x: 0.05, y: 0.0, z: 0.0 },
        color: ColorRGBA { r: 0.1, g: 0.5, b: 1.0, a: 0.8 },
        lifetime: Duration { sec: 2, nanosec: 500_000_000 },
        frame_locked: true,
        points: vec![Point { x: 1.0, y: 2.0, z: 0.0 }, Point { x: -3.5, y: 0.25, z: 0.1 }],
        colors: vec![ColorRGBA { r: 1.0, g: 0.0, b: 0.0, a: 1.0 }; 2],
        text: "node 7 — ü".into(),
        ..Marker::default()
    }
}

pub fn grid(w: u32, h: u32, frame: &str) -> OccupancyGrid {
    let mut g = OccupancyGrid {
        header: header(3, frame),
        data: (0..w * h).map(|i| [-1i8, 0, 100, 50, 7][i as usize % 5]).collect(),
        ..OccupancyGrid::default()
    };
    g.info.map_load_time = Time { sec: 2, nanosec: 1 };
    g.info.resolution = 0.05;
    g.info.width = w;
    g.info.height = h;
    g.info.origin = planar_pose(-12.5, -7.25, 0.0);
    g
}

pub fn transform(parent: &str, child: &str, x: f64) -> TransformStamped {
    TransformStamped {
        header: header(11, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 { x, y: -0.5, z: 0.0 },
            rotation: planar_pose(0.0, 0.0, 0.3).orientation,
        },
    }
}

pub fn all() -> Vec<Fixture> {
    let mut out = Vec::new();
    for s in ["", "a", "ab", "abc", "abcd", "héllo wörld"] {
        out.push(fixture(StringMsg { data: s.into() }));
    }
    out.push(fixture(Time { sec: -5, nanosec: 999_999_999 }));
    out.push(fixture(Duration { sec: 3, nanosec: 7 }));
    for f in ["", "map", "base_link_long"] {
        out.push(fixture(header(1, f)));
    }
    out.push(fixture(ColorRGBA { r: 0.1, g: 0.5, b: 1.0, a: 0.25 }));
    out.push(fixture(Point { x: 1.5, y: -2.25, z: 1e-9 }));
    out.push(fixture(Vector3 { x: 0.1, y: 0.2, z: 0.3 }));
    out.push(fixture(Quaternion { x: 0.1, y: 0.2, z: 0.3, w: 0.927 }));
    out.push(fixture(planar_pose(3.0, 4.0, 1.0)));
    for f in ["m", "map", "mapp", "odom_"] {
        out.push(fixture(PoseStamped { header: header(9, f), pose: planar_pose(1.0, 2.0, -0.5) }));
    }
    let pwc = PoseWithCovariance { pose: planar_pose(1.0, 1.0, 0.1), covariance: cov(0.01) };
    out.push(fixture(pwc));
    out.push(fixture(PoseWithCovarianceStamped { header: header(4, "map"), pose: pwc }));
    let tw = Twist {
        linear: Vector3 { x: 0.5, y: 0.0, z: 0.0 },
        angular: Vector3 { x: 0.0, y: 0.0, z: -0.2 },
    };
    out.push(fixture(tw));
    out.push(fixture(TwistWithCovariance { twist: tw, covariance: cov(-0.5) }));
    out.push(fixture(transform("map", "odom", 1.0).transform));
    out.push(fixture(transform("odom", "base_link", 2.0)));
    out.push(fixture(grid(3, 5, "m").info));
    for (w, h, f) in [(3, 5, "m"), (0, 0, ""), (1, 1, "map"), (7, 2, "abc")] {
        out.push(fixture(grid(w, h, f)));
    }
    out.push(fixture(Odometry {
        header: header(5, "odom"),
        child_frame_id: "base_link".into(),
        pose: pwc,
        twist: TwistWithCovariance { twist: tw, covariance: cov(2.0) },
    }));
    out.push(fixture(Path { header: header(6, "map"), poses: vec![] }));
    out.push(fixture(Path {
        header: header(6, "map"),
        poses: (0..3)
            .map(|i| PoseStamped { header: header(i, "m"), pose: planar_pose(i as f64, 0.5, 0.0) })
            .collect(),
    }));
    out.push(fixture(TFMessage { transforms: vec![] }));
    out.push(fixture(TFMessage {
        transforms: vec![transform("map", "odom", 1.0), transform("odom", "base", 2.0)],
    }));
    out.push(fixture(UVCoordinate { u: 0.5, v: 0.75 }));
    out.push(fixture(MeshFile { filename: "m.stl".into(), data: vec![0, 255, 3] }));
    out.push(fixture(CompressedImage {
        header: header(1, "cam"),
        format: "png".into(),
        data: vec![137, 80, 78],
    }));
    out.push(fixture(Marker::default()));
    let mut textured = marker(3, "map");
    textured.texture = CompressedImage {
        header: header(2, "t"),
        format: "jpeg".into(),
        data: vec![1, 2, 3, 4, 5],
    };
    textured.uv_coordinates = vec![UVCoordinate { u: 0.0, v: 1.0 }];
    textured.mesh_file = MeshFile { filename: "x.dae".into(), data: vec![9; 6] };
    textured.mesh_use_embedded_materials = true;
    out.push(fixture(textured));
    out.push(fixture(MarkerArray { markers: vec![marker(1, "map"), marker(2, "mp")] }));
    out
}
