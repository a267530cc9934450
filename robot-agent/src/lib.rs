//! FARE's lab: everything around the robot agent ([`fare_agent`]) that a robot does not run.
//!
//! - [`cli`] and [`commands`]: `robot-agent explore`, `graph`, `communities`, `bench`,
//!   `train` (and `run`, the robot's own command line from `fare-agent-cli`);
//! - [`planners`]: the planners a lab run can name — the robot's explorers and
//!   [`oracle`], the known-map limit, which plans on the ground truth;
//! - [`report`]: metrics, pictures and charts; [`train`]: the policy's training (discrete
//!   SAC, the privileged critics, held-out evaluation); [`parallel`]: episodes on every core;
//! - [`maps`]: folders of map files; [`sim_body`]: the simulated robot the `sim` binary
//!   plays over Zenoh for `run`.
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod cli;
pub mod commands;
pub mod error;
pub mod maps;
pub mod oracle;
pub mod parallel;
pub mod planners;
pub mod report;
pub mod sim_body;
pub mod train;

pub use error::{Error, Result};
