//! FARE's edge to ROS 2 robots running rmw_zenoh, with no ROS installed: everything needed to
//! read a SLAM map and TF and to publish Nav2 goals and RViz markers as a first-class ROS 2
//! node, plus MCAP recordings of the same messages.
//!
//! In the order a sample meets them:
//!
//! - [`msg`]: the message types as serde structs in CDR field order, each with its
//!   [`RosType`](msg::RosType) (ROS and DDS names, RIHS01 hash, size limit, `ros2msg` text),
//!   and the [`Distro`](msg::Distro) whose key format to speak.
//! - [`cdr`]: payload encode/decode (4-byte encapsulation header, XCDR1 little-endian; padding
//!   contents ignored, big-endian read, everything else refused with a [`CdrError`]).
//! - [`names`], [`qos`], [`keys`]: ROS name rules and resolution, QoS and its token form, the
//!   data key expressions and `@ros2_lv` graph tokens.
//! - [`attachment`]: the 33-byte `(seq, timestamp, gid)` every sample carries.
//! - [`node`]: a [`RosNode`] on a Zenoh session with [`RosPublisher`]s and
//!   [`RosSubscription`]s (zenoh-ext advanced pub/sub for TRANSIENT_LOCAL, bad samples counted
//!   and skipped).
//! - [`geometry`], [`tf`]: poses and transforms as nalgebra isometries, a [`TfBuffer`]
//!   that composes map → odom → base_link, and [`frame_name`], the one rule that `/map` and
//!   `map` are the same frame.
//! - [`grid`]: validation of incoming occupancy grids.
//! - [`recording`]: the [`McapRecorder`].
//! - [`error`]: the error types.
//!
//! ```
//! use fare_ros2::{cdr, keys, msg::{Distro, Header, PoseStamped, RosMessage, Time}, geometry};
//!
//! let goal = PoseStamped {
//!     header: Header::new(Time { sec: 12, nanosec: 5 }, "map"),
//!     pose: geometry::planar_pose(3.0, -1.5, 0.25),
//! };
//! let bytes = cdr::encode(&goal)?;
//! assert_eq!(&bytes[..4], &[0x00, 0x01, 0x00, 0x00]);
//! assert_eq!(cdr::decode::<PoseStamped>(&bytes)?, goal);
//! assert!(cdr::decode::<PoseStamped>(&bytes[..bytes.len() - 8]).is_err());
//! assert_eq!(
//!     keys::topic_key(0, "/goal_pose", PoseStamped::TYPE, Distro::Jazzy),
//!     "0/goal_pose/geometry_msgs::msg::dds_::PoseStamped_/RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod attachment;
pub mod cdr;
pub mod error;
pub mod geometry;
pub mod grid;
pub mod keys;
pub mod msg;
pub mod names;
pub mod node;
pub mod qos;
pub mod recording;
pub mod tf;

pub use attachment::Attachment;
pub use error::{
    AttachmentError, CdrError, Error, GeometryError, GridError, NameError, Result, TfError,
};
pub use grid::{GridGeometry, validate_grid};
pub use node::{
    Endpoint, NodeConfig, Received, RosNode, RosPublisher, RosSubscription, SubscriptionStats,
};
pub use qos::Qos;
pub use recording::McapRecorder;
pub use tf::{TfBuffer, TfFrames, frame_name};
