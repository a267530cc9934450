//! The subcommands, each a function of its parsed arguments; `main` only dispatches. Worlds
//! and their configurations come from [`fare_agent::scenario`]; `run` is the robot's own
//! ([`fare_agent_cli::run_command`]).

pub mod bench;
pub mod communities;
pub mod explore;
pub mod graph;
pub mod train;
pub mod train_goal;

use crate::error::{Error, Result};
use std::path::Path;

/// Creates the output folder `dir` (and its parents).
pub fn create_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))
}
