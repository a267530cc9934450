//! `sensor_msgs`: only what a [`Marker`](super::Marker) embeds.

use super::{Header, LARGE_MAX_BYTES};
use serde::{Deserialize, Serialize};

/// `sensor_msgs/msg/CompressedImage`: part of every [`Marker`](super::Marker) (its texture);
/// empty in the markers the agent publishes.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and frame.
    pub header: Header,
    /// Image format (`jpeg`, `png`, …).
    pub format: String,
    /// The compressed image bytes.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

ros_message!(
    CompressedImage,
    "sensor_msgs/msg/CompressedImage",
    "RIHS01_15640771531571185e2efc8a100baf923961a4d15d5569652e6cb6691e8e371a",
    max = LARGE_MAX_BYTES,
    deps = [Header],
    fields = "std_msgs/Header header\nstring format\nuint8[] data\n"
);
