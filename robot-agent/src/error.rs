//! Errors of the robot-agent library.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong on the robot side.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A planner configuration is malformed or out of range; `source_name` is the file (or
    /// the embedded default) it came from.
    #[error("config {source_name}: {message}")]
    Config {
        /// Where the configuration came from.
        source_name: String,
        /// What is wrong, naming the key.
        message: String,
    },
    /// The simulator refused something (bad map file, blocked move).
    #[error(transparent)]
    Sim(#[from] fare_sim::Error),
    /// Writing an output file failed.
    #[error("writing {path}: {message}")]
    Output {
        /// The file being written.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A planner name that does not exist.
    #[error("unknown planner {0:?} (one of: {list})", list = crate::planner::PlannerKind::names())]
    UnknownPlanner(String),
    /// A policy model file is missing, corrupt or does not fit this build.
    #[error("policy model {path}: {message}")]
    Model {
        /// The file (or `<embedded>` for the shipped weights).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Training failed (bad training config, checkpoint, output).
    #[error("training: {0}")]
    Train(String),
    /// The Zenoh link failed (session, declaration, publication).
    #[error("zenoh link: {0}")]
    Link(String),
}
