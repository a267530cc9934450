//! The FARE robot agent: the fast-thinking loop that runs on the robot.
//!
//! One decision visits these modules in order (see [`decision::Agent::decide`]):
//!
//! 1. sensing — LiDAR scans from the in-process simulator ([`episode`]), or map updates and
//!    poses from a robot over Zenoh ([`io`]);
//! 2. [`belief`] — the belief grid (free / occupied / unknown) and its frontiers;
//! 3. [`graph`] — the collision-free viewpoint graph G_t, updated around what changed;
//! 4. [`graph::utility`] — frontiers observable from each viewpoint (paper eq. 3);
//! 5. [`communities`] — the global belief graph: Louvain communities, top-k by modularity;
//! 6. [`guidance`] — the reasoner's path while alive, fresh and still useful, else local
//!    frontier guidance; [`link`] carries graphs and paths over Zenoh;
//! 7. [`planner`] — the next waypoint (`nearest`, `greedy`, `tare`, and the attention
//!    [`policy`] as `rl` and `fare`);
//! 8. motion — the simulator moves along the chosen edge, sensing on the way.
//!
//! [`report`] writes what a run leaves behind; [`commands`] holds the CLI subcommands.
//!
//! ```
//! use fare_agent::{config::{AgentConfig, ConfigBase}, episode::Episode, planner::PlannerKind};
//! use fare_sim::generate::{generate, WorldKind, WorldSize};
//! let world = generate(WorldKind::Indoor, WorldSize::Small, 1).unwrap();
//! let cfg = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
//! let mut ep = Episode::new(world, &cfg, PlannerKind::Nearest.build().unwrap());
//! for _ in 0..5 { ep.step().unwrap(); }
//! assert!(ep.sim.metrics().distance_m > 0.0);
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod belief;
pub mod cli;
pub mod commands;
pub mod communities;
pub mod config;
pub mod decision;
pub mod episode;
pub mod error;
pub mod graph;
pub mod guidance;
pub mod io;
pub mod link;
pub mod planner;
pub mod policy;
pub mod report;
pub mod train;

pub use error::{Error, Result};
