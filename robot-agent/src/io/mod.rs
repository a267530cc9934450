//! Steps 1 and 8 of a decision on hardware: the robot's body behind Zenoh.
//!
//! In simulation the decision loop drives the in-process [`fare_sim::Simulator`] directly
//! ([`crate::episode`]); on a robot, [`zenoh_robot::ZenohRobot`] receives SLAM map updates and
//! poses and sends waypoints, and the `sim` binary plays that robot over Zenoh for tests.

pub mod zenoh_robot;

pub use zenoh_robot::ZenohRobot;
