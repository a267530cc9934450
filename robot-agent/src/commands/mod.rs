//! The subcommands, each a function of its parsed arguments; `main` only dispatches. Worlds
//! and their configurations come from [`crate::scenario`].

#[cfg(feature = "lab")]
pub mod bench;
pub mod communities;
#[cfg(feature = "lab")]
pub mod explore;
#[cfg(feature = "lab")]
pub mod graph;
pub mod run;
#[cfg(feature = "lab")]
pub mod train;

use crate::error::{Error, Result};
use std::path::Path;

/// Creates the output folder `dir` (and its parents).
pub fn create_out_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))
}
