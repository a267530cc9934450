//! `geometry_msgs`: points, orientations, poses and transforms (3-D, metres and radians; the
//! planar agent uses x, y and the yaw of the orientation).

use super::{Header, SMALL_MAX_BYTES, covariance};
use serde::{Deserialize, Serialize};

/// `geometry_msgs/msg/Point`: a position, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// z, metres.
    pub z: f64,
}

ros_message!(
    Point,
    "geometry_msgs/msg/Point",
    "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881",
    max = SMALL_MAX_BYTES,
    deps = [],
    fields = "float64 x\nfloat64 y\nfloat64 z\n"
);

/// `geometry_msgs/msg/Vector3`: a direction or a size (marker scale), metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

ros_message!(
    Vector3,
    "geometry_msgs/msg/Vector3",
    "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d",
    max = SMALL_MAX_BYTES,
    deps = [],
    fields = "float64 x\nfloat64 y\nfloat64 z\n"
);

/// `geometry_msgs/msg/Quaternion`: an orientation as (x, y, z, w); should have norm 1, which
/// [`crate::geometry`] checks before using it. The default is the identity (w = 1), as in
/// ROS 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x (imaginary i).
    pub x: f64,
    /// y (imaginary j).
    pub y: f64,
    /// z (imaginary k).
    pub z: f64,
    /// w (real part).
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

ros_message!(
    Quaternion,
    "geometry_msgs/msg/Quaternion",
    "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684",
    max = SMALL_MAX_BYTES,
    deps = [],
    fields = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
);

/// `geometry_msgs/msg/Pose`: position and orientation in some frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position, metres.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

ros_message!(
    Pose,
    "geometry_msgs/msg/Pose",
    "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa",
    max = SMALL_MAX_BYTES,
    deps = [Point, Quaternion],
    fields = "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"
);

/// `geometry_msgs/msg/PoseStamped`: a pose in `header.frame_id`; the agent's goals on
/// `/goal_pose` (frame `map`), which Nav2's bt_navigator turns into a NavigateToPose goal.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame of the pose.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

ros_message!(
    PoseStamped,
    "geometry_msgs/msg/PoseStamped",
    "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8",
    max = SMALL_MAX_BYTES,
    deps = [Header, Pose],
    fields = "std_msgs/Header header\ngeometry_msgs/Pose pose\n"
);

/// `geometry_msgs/msg/PoseWithCovariance`: a pose estimate with its 6 × 6 covariance over
/// (x, y, z, rot x, rot y, rot z), row-major.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The estimate.
    pub pose: Pose,
    /// Row-major 6 × 6 covariance.
    #[serde(with = "covariance")]
    pub covariance: [f64; 36],
}

impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self { pose: Pose::default(), covariance: [0.0; 36] }
    }
}

ros_message!(
    PoseWithCovariance,
    "geometry_msgs/msg/PoseWithCovariance",
    "RIHS01_9a7c0fd234b7f45c6098745ecccd773ca1085670e64107135397aee31c02e1bb",
    max = SMALL_MAX_BYTES,
    deps = [Pose],
    fields = "geometry_msgs/Pose pose\nfloat64[36] covariance\n"
);

/// `geometry_msgs/msg/PoseWithCovarianceStamped`: slam_toolbox's `pose` topic and AMCL's
/// `amcl_pose`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseWithCovarianceStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The estimate.
    pub pose: PoseWithCovariance,
}

ros_message!(
    PoseWithCovarianceStamped,
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e",
    max = SMALL_MAX_BYTES,
    deps = [Header, PoseWithCovariance],
    fields = "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n"
);

/// `geometry_msgs/msg/Twist`: linear (m/s) and angular (rad/s) velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

ros_message!(
    Twist,
    "geometry_msgs/msg/Twist",
    "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    max = SMALL_MAX_BYTES,
    deps = [Vector3],
    fields = "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"
);

/// `geometry_msgs/msg/TwistWithCovariance`: a velocity estimate (part of [`Odometry`](super::Odometry)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The estimate.
    pub twist: Twist,
    /// Row-major 6 × 6 covariance.
    #[serde(with = "covariance")]
    pub covariance: [f64; 36],
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self { twist: Twist::default(), covariance: [0.0; 36] }
    }
}

ros_message!(
    TwistWithCovariance,
    "geometry_msgs/msg/TwistWithCovariance",
    "RIHS01_49f574f033f095d8b6cd1beaca5ca7925e296e84af1716d16c89d38b059c8c18",
    max = SMALL_MAX_BYTES,
    deps = [Twist],
    fields = "geometry_msgs/Twist twist\nfloat64[36] covariance\n"
);

/// `geometry_msgs/msg/Transform`: the pose of a child frame in its parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Child origin in the parent frame, metres.
    pub translation: Vector3,
    /// Child orientation in the parent frame.
    pub rotation: Quaternion,
}

ros_message!(
    Transform,
    "geometry_msgs/msg/Transform",
    "RIHS01_beb83fbe698636351461f6f35d1abb20010c43d55374d81bd041f1ba2581fddc",
    max = SMALL_MAX_BYTES,
    deps = [Vector3, Quaternion],
    fields = "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"
);

/// `geometry_msgs/msg/TransformStamped`: one edge of the TF tree, parent `header.frame_id` →
/// `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// Child in parent.
    pub transform: Transform,
}

ros_message!(
    TransformStamped,
    "geometry_msgs/msg/TransformStamped",
    "RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206",
    max = SMALL_MAX_BYTES,
    deps = [Header, Transform],
    fields = "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"
);
