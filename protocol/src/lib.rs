//! Wire protocol between the robot agent and the reasoner service.
//!
//! This crate is the home of every message that crosses the Zenoh link (global graph, global
//! path, environment description, telemetry, hardware map/pose/waypoint) with its key
//! expressions, codec and validation. The foundation release only fixes the protocol version
//! and the key layout; the messages arrive with the Zenoh link.
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

/// Version carried by every message; a receiver rejects other versions.
pub const PROTOCOL_VERSION: u16 = 1;

/// Key expressions, with the robot id in them so that one reasoner serves many robots.
pub mod keys {
    /// Key on which robot `robot` publishes its pruned global belief graph.
    pub fn graph(robot: &str) -> String {
        format!("fare/{robot}/graph")
    }

    /// Key on which the reasoner publishes global paths for robot `robot`.
    pub fn path(robot: &str) -> String {
        format!("fare/{robot}/path")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn keys_carry_the_robot_id() {
        assert_eq!(super::keys::graph("r7"), "fare/r7/graph");
        assert_eq!(super::keys::path("r7"), "fare/r7/path");
    }
}
