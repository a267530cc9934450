//! fare-ros2's integration tests, as one test binary.
//!
//! - `oracle`: our bytes against independent implementations (rosbags, the ROS 2 Kilted
//!   wheels' rclpy + Fast-CDR, eclipse-zenoh's `z_serialize`, the wheels' type descriptions).
//! - `wire`: a Python stand-in for an rmw_zenoh robot on loopback: late-joined map, TF with
//!   bad samples mixed in, goals checked on the other side, graph tokens.
//! - `recording`: MCAP files read back by `mcap` + `mcap-ros2-support`.
//! - `malformed`: each decoder rule, and random bytes that must never panic.
//!
//! The Python side needs the `.venv` that `scripts/test.sh` sets up (or `FARE_PYTHON`).

mod fixtures;
mod malformed;
mod oracle;
mod recording;
mod util;
mod wire;
