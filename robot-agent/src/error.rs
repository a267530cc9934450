//! Errors of the lab: what the benchmark, the training and the reports add to the robot
//! agent's own ([`fare_agent::Error`], kept whole as [`Error::Agent`]). A variant's text is its
//! own context only; the cause is its source (printed once by `fare_agent_cli::one_line`).
//!
//! A value given on the command line is checked by clap before anything runs (ranges, and
//! value enums for the planner, reasoner and protocol choices); what depends on several
//! flags together is [`Error::Argument`].

use std::path::PathBuf;

/// Result alias of the lab.
pub type Result<T, E = Error> = std::result::Result<T, E>;

pub use fare_agent::error::BoxError;

/// Everything that can go wrong in the lab.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The robot agent's own error (config, world, model, Zenoh, files it writes).
    #[error(transparent)]
    Agent(#[from] fare_agent::Error),
    /// The simulator refused something (bad map file, bad world size, blocked move).
    #[error(transparent)]
    Sim(#[from] fare_sim::Error),
    /// An input file (a training config, a graph) could not be read: missing, not a regular
    /// file, too large or not UTF-8.
    #[error(transparent)]
    Input(#[from] fare_protocol::input::InputError),
    /// An input file (a graph for `robot-agent communities`) could not be read.
    #[error("reading {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why it could not be read.
        #[source]
        source: std::io::Error,
    },
    /// A graph given to `robot-agent communities` is not JSON of the expected shape.
    #[error("graph {source_name}")]
    GraphJson {
        /// The file.
        source_name: String,
        /// What the JSON reader refused.
        #[source]
        source: serde_json::Error,
    },
    /// A graph given to `robot-agent communities` is malformed (an unknown node, a
    /// self-loop, repeated ids).
    #[error("graph {source_name}: {problem}")]
    GraphInput {
        /// The file.
        source_name: String,
        /// What is wrong, naming the node or edge.
        problem: String,
    },
    /// A folder of map files could not be listed.
    #[error("maps folder {}", path.display())]
    MapFolder {
        /// The folder.
        path: PathBuf,
        /// Why it could not be listed.
        #[source]
        source: std::io::Error,
    },
    /// A folder of map files holds no map.
    #[error("maps folder {}: no .png or .yaml maps in the folder", path.display())]
    NoMaps {
        /// The folder.
        path: PathBuf,
    },
    /// `bench --maps` on a folder that mixes DungeonMaps PNGs and map_server YAMLs without
    /// `--protocol` saying which rules to run.
    #[error(
        "maps folder {}: mixes DungeonMaps .png and map_server .yaml maps; give --protocol native (or bench each format on its own)",
        path.display()
    )]
    MixedMapFormats {
        /// The folder.
        path: PathBuf,
    },
    /// `bench --protocol ariadne` on worlds that are not all DungeonMaps PNGs.
    #[error("--protocol ariadne runs on DungeonMaps PNGs only: give --maps a folder of .png maps")]
    AriadneNeedsDungeonMaps,
    /// Writing an output file (or creating its folder) failed.
    #[error("writing {}", path.display())]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// What went wrong (I/O, encoding, drawing).
        #[source]
        source: BoxError,
    },
    /// A training checkpoint could not be written or read back.
    #[error("checkpoint {}", path.display())]
    Checkpoint {
        /// The checkpoint file or folder.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: BoxError,
    },
    /// The training trace was poisoned by a panic in the planner that fills it.
    #[error("training: the decision trace was poisoned")]
    TracePoisoned,
    /// A command-line argument that makes no sense, alone or with the others
    /// (`bench --runs 0`, a planner listed twice, `--model` for planners without a policy).
    #[error("{flag}: {problem}")]
    Argument {
        /// The flag, e.g. `--runs`.
        flag: &'static str,
        /// What is wrong with it.
        problem: String,
    },
}

impl Error {
    /// An error writing `path`, keeping `source`.
    pub fn write(path: impl Into<PathBuf>, source: impl Into<BoxError>) -> Self {
        Self::Write { path: path.into(), source: source.into() }
    }
}
