//! `tf2_msgs`: the message on `/tf` and `/tf_static`.

use super::{LARGE_MAX_BYTES, TransformStamped};
use serde::{Deserialize, Serialize};

/// `tf2_msgs/msg/TFMessage`: a batch of parent → child transforms.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    /// The transforms, each from `header.frame_id` (parent) to `child_frame_id`.
    pub transforms: Vec<TransformStamped>,
}

ros_message!(
    TFMessage,
    "tf2_msgs/msg/TFMessage",
    "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    max = LARGE_MAX_BYTES,
    deps = [TransformStamped],
    fields = "geometry_msgs/TransformStamped[] transforms\n"
);
