//! The FARE simulator: the world a robot explores, and nothing about how it explores.
//!
//! Like a gym environment, this crate knows ground truth and physics but no planner:
//!
//! - [`grid`]: the cell geometry ([`GridSpec`]) shared by ground truth and every belief map,
//!   and the exact ray/segment traversal ([`grid::trace_segment`]) everybody uses;
//! - [`world`]: a [`World`] is a ground-truth [`OccupancyGrid`] plus a start pose, made by the
//!   seeded generators in [`generate`] (`indoor`, `forest`, `warehouse`) or read from map files
//!   by [`mapfile`] (ROS map_server YAML + PGM, DungeonMaps PNG);
//! - [`lidar`]: a 360° range sensor and the single definition of which cells a beam reveals;
//! - [`simulator`]: a [`Simulator`] moves the robot along straight segments, scans on the way,
//!   and keeps the episode [`metrics`] (distance, time, explored fraction of the reachable free
//!   area, steps).
//!
//! ```
//! use fare_sim::{generate::{WorldKind, WorldSize}, LidarConfig, SimConfig, Simulator};
//! let world = fare_sim::generate::generate(WorldKind::Warehouse, WorldSize::Small, 7).unwrap();
//! let mut sim = Simulator::new(world, SimConfig::default());
//! let scan = sim.scan();
//! assert_eq!(scan.beams.len(), 360);
//! assert!(sim.coverage() > 0.0);
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod body;
pub mod error;
pub mod footprint;
pub mod generate;
pub mod grid;
pub mod lidar;
pub mod mapfile;
pub mod math;
pub mod metrics;
pub mod simulator;
pub mod world;

pub use body::RobotBody;
pub use error::{Error, Result};
pub use footprint::Footprint;
pub use grid::{CellIndex, GridSpec};
pub use lidar::{Beam, LidarConfig, Scan};
pub use mapfile::MapOptions;
pub use math::Point2;
pub use metrics::EpisodeMetrics;
pub use simulator::{SimConfig, Simulator};
pub use world::{OccupancyGrid, Truth, World};
