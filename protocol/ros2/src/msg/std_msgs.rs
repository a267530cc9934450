//! `std_msgs`: the header every stamped message starts with, colours, and the status string.

use super::{SMALL_MAX_BYTES, Time};
use serde::{Deserialize, Serialize};

/// `std_msgs/msg/Header`: when and in which coordinate frame the data was taken.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// The coordinate frame of the data (`map`, `odom`, `base_link`, …).
    pub frame_id: String,
}

impl Header {
    /// A header in `frame_id` stamped `stamp`.
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Self {
        Self { stamp, frame_id: frame_id.into() }
    }
}

ros_message!(
    Header,
    "std_msgs/msg/Header",
    "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01",
    max = SMALL_MAX_BYTES,
    deps = [Time],
    fields = "builtin_interfaces/Time stamp\nstring frame_id\n"
);

/// `std_msgs/msg/ColorRGBA`: a colour, each channel in `0.0..=1.0`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity (0 is invisible in RViz).
    pub a: f32,
}

ros_message!(
    ColorRGBA,
    "std_msgs/msg/ColorRGBA",
    "RIHS01_77a7a5b9ae477306097665106e0413ba74440245b1f3d0c6d6405fe5c7813fe8",
    max = SMALL_MAX_BYTES,
    deps = [],
    fields = "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"
);

/// `std_msgs/msg/String`: the agent's status line (a short JSON or text summary).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text, UTF-8.
    pub data: String,
}

ros_message!(
    StringMsg,
    "std_msgs/msg/String",
    "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
    max = 1024 * 1024,
    deps = [],
    fields = "string data\n"
);
