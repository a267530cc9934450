//! `visualization_msgs`: markers for RViz and Foxglove (the belief graph, its communities and
//! the reasoner's path).

use super::{
    ColorRGBA, CompressedImage, Duration, Header, LARGE_MAX_BYTES, Point, Pose, SMALL_MAX_BYTES,
    Vector3,
};
use serde::{Deserialize, Serialize};

/// `visualization_msgs/msg/UVCoordinate`: a texture coordinate (part of [`Marker`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

ros_message!(
    UVCoordinate,
    "visualization_msgs/msg/UVCoordinate",
    "RIHS01_f27f7ed21fe360c6066944f856b801a0c0d1e94e815b6886444b42d90b196a26",
    max = SMALL_MAX_BYTES,
    deps = [],
    fields = "float32 u\nfloat32 v\n"
);

/// `visualization_msgs/msg/MeshFile`: an embedded mesh (part of [`Marker`]).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name, whose extension names the format.
    pub filename: String,
    /// The file's bytes.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

ros_message!(
    MeshFile,
    "visualization_msgs/msg/MeshFile",
    "RIHS01_7710ece15a148fb7c9b546364cfb215bb06098087bd6394fe5b73a493508f8c4",
    max = LARGE_MAX_BYTES,
    deps = [],
    fields = "string filename\nuint8[] data\n"
);

/// `visualization_msgs/msg/Marker`: one shape in RViz; `ns` + `id` name it, so a later
/// marker with the same pair replaces it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame of `pose` and `points`.
    pub header: Header,
    /// Namespace of the id.
    pub ns: String,
    /// Id within `ns`.
    pub id: i32,
    /// Shape: one of the `Marker::` shape constants ([`Marker::LINE_LIST`], …).
    #[serde(rename = "type")]
    pub marker_type: i32,
    /// [`Marker::ADD`], [`Marker::DELETE`] or [`Marker::DELETEALL`].
    pub action: i32,
    /// Pose of the shape (the frame of `points` for lists).
    pub pose: Pose,
    /// Size, metres (for lines only `x`, the width).
    pub scale: Vector3,
    /// Colour of the whole marker (used when `colors` is empty).
    pub color: ColorRGBA,
    /// How long the marker lives; 0 is forever.
    pub lifetime: Duration,
    /// Whether the marker moves with its frame.
    pub frame_locked: bool,
    /// Points of list and strip shapes.
    pub points: Vec<Point>,
    /// Per-point colours (empty, or one per point).
    pub colors: Vec<ColorRGBA>,
    /// Texture URI (unused here).
    pub texture_resource: String,
    /// Embedded texture (unused here).
    pub texture: CompressedImage,
    /// Texture coordinates (unused here).
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of [`Marker::TEXT_VIEW_FACING`].
    pub text: String,
    /// Mesh URI of [`Marker::MESH_RESOURCE`] (unused here).
    pub mesh_resource: String,
    /// Embedded mesh (unused here).
    pub mesh_file: MeshFile,
    /// Whether a mesh uses its own materials.
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    /// Shape: an arrow.
    pub const ARROW: i32 = 0;
    /// Shape: a box.
    pub const CUBE: i32 = 1;
    /// Shape: a sphere.
    pub const SPHERE: i32 = 2;
    /// Shape: a cylinder.
    pub const CYLINDER: i32 = 3;
    /// Shape: a polyline through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Shape: one segment per pair of `points`.
    pub const LINE_LIST: i32 = 5;
    /// Shape: a cube at each of `points`.
    pub const CUBE_LIST: i32 = 6;
    /// Shape: a sphere at each of `points`.
    pub const SPHERE_LIST: i32 = 7;
    /// Shape: a square dot at each of `points`.
    pub const POINTS: i32 = 8;
    /// Shape: `text`, facing the viewer.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Shape: the mesh of `mesh_resource`.
    pub const MESH_RESOURCE: i32 = 10;
    /// Shape: one triangle per three `points`.
    pub const TRIANGLE_LIST: i32 = 11;
    /// Action: add or replace the marker `ns`/`id`.
    pub const ADD: i32 = 0;
    /// Action: delete the marker `ns`/`id`.
    pub const DELETE: i32 = 2;
    /// Action: delete every marker (of this namespace in newer RViz).
    pub const DELETEALL: i32 = 3;
}

ros_message!(
    Marker,
    "visualization_msgs/msg/Marker",
    "RIHS01_45b13ccf791f225962bf74e746f9644518855d783a6f42ba0cc14fde2b4f3ce0",
    max = LARGE_MAX_BYTES,
    deps = [
        Header,
        Pose,
        Vector3,
        ColorRGBA,
        Duration,
        Point,
        CompressedImage,
        UVCoordinate,
        MeshFile
    ],
    fields = "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n"
);

/// `visualization_msgs/msg/MarkerArray`: markers published together.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}

ros_message!(
    MarkerArray,
    "visualization_msgs/msg/MarkerArray",
    "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf",
    max = LARGE_MAX_BYTES,
    deps = [Marker],
    fields = "visualization_msgs/Marker[] markers\n"
);
