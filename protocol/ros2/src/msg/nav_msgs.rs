//! `nav_msgs`: the occupancy grid from SLAM, odometry, and planned paths.

use super::{
    Header, LARGE_MAX_BYTES, Pose, PoseStamped, PoseWithCovariance, SMALL_MAX_BYTES, Time,
    TwistWithCovariance, int8_seq,
};
use serde::{Deserialize, Serialize};

/// Most cells an [`OccupancyGrid`] may carry (64 Mi; one byte each on the wire): the bound of
/// its payload limit, and of the grids [`crate::grid::validate_grid`] accepts.
pub const MAX_GRID_CELLS: usize = 64 * 1024 * 1024;

/// `nav_msgs/msg/MapMetaData`: size, resolution and placement of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Cell edge, metres.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// Pose of cell (0, 0)'s outer corner in the grid's frame.
    pub origin: Pose,
}

ros_message!(
    MapMetaData,
    "nav_msgs/msg/MapMetaData",
    "RIHS01_2772d4b2000ef2b35dbaeb80fd3946c1369f817fb4f75677d916d27c17d763c8",
    max = SMALL_MAX_BYTES,
    deps = [Time, Pose],
    fields = "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n"
);

/// `nav_msgs/msg/OccupancyGrid`: the map on `/map`, row-major from cell (0, 0), each cell an
/// occupancy probability in percent (0–100) or −1 for unknown. Check it with
/// [`crate::grid::validate_grid`] before use.
///
/// Payload limit: [`MAX_GRID_CELLS`] cells plus 64 KiB.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Stamp and frame (`map`).
    pub header: Header,
    /// Size, resolution, origin.
    pub info: MapMetaData,
    /// `width × height` cells, row-major (x fastest).
    #[serde(with = "int8_seq")]
    pub data: Vec<i8>,
}

ros_message!(
    OccupancyGrid,
    "nav_msgs/msg/OccupancyGrid",
    "RIHS01_8d348150c12913a31ee0ec170fbf25089e4745d17035792a1ba94d6f0bc0cfc7",
    max = MAX_GRID_CELLS + 64 * 1024,
    deps = [Header, MapMetaData],
    fields = "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n"
);

/// `nav_msgs/msg/Odometry`: the robot's pose (in `header.frame_id`, usually `odom`) and
/// velocity (in `child_frame_id`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and pose frame.
    pub header: Header,
    /// The frame of the twist (the robot's base).
    pub child_frame_id: String,
    /// Pose estimate.
    pub pose: PoseWithCovariance,
    /// Velocity estimate.
    pub twist: TwistWithCovariance,
}

ros_message!(
    Odometry,
    "nav_msgs/msg/Odometry",
    "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
    max = SMALL_MAX_BYTES,
    deps = [Header, PoseWithCovariance, TwistWithCovariance],
    fields = "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
);

/// `nav_msgs/msg/Path`: a planned path as a sequence of poses.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame of the path.
    pub header: Header,
    /// The poses, in order.
    pub poses: Vec<PoseStamped>,
}

ros_message!(
    Path,
    "nav_msgs/msg/Path",
    "RIHS01_1957a5bb3cee5da65c4e52e52b65a93df227efce4c20f8458b36e73066ca334b",
    max = LARGE_MAX_BYTES,
    deps = [Header, PoseStamped],
    fields = "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n"
);
