//! The FARE robot agent: the fast-thinking loop that runs on the robot, and its edges.
//!
//! One decision visits these modules in order (see [`decision::Agent::decide`]); data flows
//! one way, world model → guidance → planners and policy:
//!
//! 1. sensing — LiDAR scans from the in-process simulator ([`episode`]), or map updates and
//!    poses from a robot over Zenoh ([`io`]);
//! 2. [`belief`] — the belief grid (free / occupied / unknown) and its frontiers;
//! 3. [`graph`] — the collision-free viewpoint graph G_t, updated around what changed;
//! 4. [`graph::utility`] — frontiers observable from each viewpoint (paper eq. 3);
//! 5. [`communities`] — the global belief graph: Louvain communities, top-k by modularity;
//!    together these are the [`world_model`], which planners read as a
//!    [`PlanView`](world_model::PlanView);
//! 6. [`guidance`] — the reasoner's path while alive, fresh and still useful, else local
//!    frontier guidance, and the guideposts it points to; [`link`] carries graphs and paths
//!    over Zenoh (or runs the reasoner's core inline); the time it is judged on is passed in
//!    ([`clock`]);
//! 7. [`planner`] — the next waypoint (`nearest`, `greedy`, `guided`, `tare`, `dsvp`, and the
//!    attention [`policy`] as `rl` and `fare`);
//! 8. motion — the simulator moves along the chosen edge, sensing on the way; a robot gets
//!    the waypoint as a goal for its own navigation stack ([`io`]), and a goal it makes no
//!    progress towards is given up ([`goal_watch`]).
//!
//! [`scenario`] turns a world spec (a generated kind, size and seed, or a map file) into a
//! world and its [`config`]; [`episode`] runs one in the simulator, [`run`] on a robot
//! through one of the [`io`] faces. Benchmarks, training, reports, the known-map oracle and
//! the command line are not here: they are the lab (`fare-robot-agent`), which builds on this
//! crate, and the robot's own binary is `fare-agent-cli`.
//!
//! ```
//! use fare_agent::{episode::Episode, planner::PlannerKind, scenario::{ScenarioSpec, WorldSource}};
//! use fare_sim::generate::{WorldKind, WorldSize};
//! let spec = ScenarioSpec::new(WorldSource::Generated {
//!     kind: WorldKind::Indoor,
//!     size: WorldSize::Small,
//!     seed: 1,
//! });
//! let s = spec.build().unwrap();
//! let mut ep = Episode::new(s.world, &s.config, PlannerKind::Nearest.build().unwrap());
//! for _ in 0..5 { ep.step().unwrap(); }
//! assert!(ep.sim.metrics().distance_m > 0.0);
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod belief;
pub mod clock;
pub mod communities;
pub mod config;
pub mod decision;
pub mod episode;
pub mod error;
pub mod goal_watch;
pub mod graph;
pub mod guidance;
pub mod io;
pub mod link;
pub mod planner;
pub mod policy;
pub mod run;
pub mod scenario;
#[cfg(test)]
pub(crate) mod testutil;
pub mod world_model;

pub use error::{Error, Result};
