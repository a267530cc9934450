//! Errors of the robot agent: each variant names the file, key, value or action at fault and
//! keeps the error that caused it as its source. A variant's text is its own context only; the
//! cause is not repeated in it, so printing the chain (`fare_agent_cli::one_line`) shows each
//! cause once.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A cause of any type, kept as the source of an error (burn's record loader's, an encoder's,
/// or a text where the library only gives one).
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Everything that can go wrong on the robot side.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration is not TOML of the expected shape (syntax, a value of the wrong type,
    /// a missing key); `source_name` is the file or the embedded default it came from.
    #[error("config {source_name}")]
    ConfigParse {
        /// Where the configuration came from.
        source_name: String,
        /// What the TOML reader refused.
        #[source]
        source: toml::de::Error,
    },
    /// A configuration file sets a key the embedded default does not have (a typo).
    #[error("config {source_name}: unknown key {key}")]
    UnknownKey {
        /// Where the configuration came from.
        source_name: String,
        /// The key, dotted (`graph.node_res`).
        key: String,
    },
    /// A configuration value is out of range, or does not fit with another one.
    #[error("config {source_name}: {key} {problem}")]
    ConfigValue {
        /// Where the configuration came from.
        source_name: String,
        /// The key, dotted (`graph.node_resolution_m`).
        key: String,
        /// What is wrong, e.g. `must be between 0.1 and 10 metres, got -1`.
        problem: String,
    },
    /// A name that is not one of a fixed list (a planner, a robot face, a reasoner mode).
    #[error("{name:?} is no {what}; the {what}s are {known}")]
    UnknownName {
        /// What was being named (`planner`).
        what: &'static str,
        /// The name given.
        name: String,
        /// The names there are, comma-separated.
        known: String,
    },
    /// The simulator refused something (bad map file, bad world size, blocked move).
    #[error(transparent)]
    Sim(#[from] fare_sim::Error),
    /// A world name that is neither a generated kind nor an existing map file.
    #[error(
        "{name:?} is neither a world kind (indoor, forest, warehouse) nor an existing map file"
    )]
    UnknownWorld {
        /// The name given.
        name: String,
    },
    /// `--start` given for a generated world (it applies to map files).
    #[error("--start applies to map files; {world} is a generated world with its own start")]
    StartNeedsMap {
        /// The world given.
        world: String,
    },
    /// Writing an output file (or creating its folder) failed.
    #[error("writing {}", path.display())]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// What went wrong (I/O, encoding).
        #[source]
        source: BoxError,
    },
    /// A policy model file is missing, corrupt or does not fit this build.
    #[error("policy model {}", path.display())]
    Model {
        /// The file (or `<embedded ...>` for the shipped weights).
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: BoxError,
    },
    /// A Zenoh session config file could not be read, or a setting does not apply.
    #[error(transparent)]
    Session(#[from] fare_protocol::session::SessionConfigError),
    /// A Zenoh operation failed (opening the session, declaring, publishing).
    #[error("zenoh: {action}")]
    Zenoh {
        /// What the robot was doing.
        action: &'static str,
        /// Zenoh's reason.
        #[source]
        source: zenoh::Error,
    },
    /// An outgoing message could not be encoded (too large, invalid fields).
    #[error("encoding the {what}")]
    Encode {
        /// Which message.
        what: &'static str,
        /// The codec's reason.
        #[source]
        source: fare_protocol::ProtocolError,
    },
    /// A robot id that cannot be part of a key.
    #[error("robot id")]
    RobotId(#[source] fare_protocol::ProtocolError),
    /// An environment description longer than a message may carry.
    #[error("the environment description has {bytes} bytes, more than {max}")]
    DescriptionTooLong {
        /// Its length.
        bytes: usize,
        /// The limit.
        max: usize,
    },
    /// The robot sent no map update and pose in time (`run`).
    #[error("no map update and pose from robot {robot:?} within {timeout_s} s")]
    RobotSilent {
        /// The robot id.
        robot: String,
        /// How long the agent waited, seconds.
        timeout_s: f64,
    },
    /// An input file (e.g. `--ros2-config`) could not be read: missing, not a regular file,
    /// too large or not UTF-8.
    #[error(transparent)]
    Input(#[from] fare_protocol::input::InputError),
    /// The ROS 2 face (`--io ros2`) or a recording failed: names, declaring, publishing,
    /// writing MCAP.
    #[error("ros2")]
    Ros2(#[from] fare_ros2::Error),
    /// A stop was asked for before the robot sent a map and a pose (`run`).
    #[error("stopped before the robot sent a map and a pose")]
    Interrupted,
    /// `--reasoner embedded` in a build without the in-process reasoner.
    #[error(
        "this build has no embedded reasoner (cargo feature `embedded-reasoner`); run a reasoner-service and use --reasoner remote"
    )]
    NoEmbeddedReasoner,
    /// The in-process reasoner could not be started (its runtime or thread).
    #[error("starting the embedded reasoner")]
    EmbeddedReasoner(#[source] std::io::Error),
}

pub use fare_protocol::error::{error_line, one_line};

impl Error {
    /// A config error of `source_name` (a file, or an embedded default) from the TOML reader.
    pub fn config(source_name: &str, e: fare_protocol::config_file::TomlError) -> Self {
        use fare_protocol::config_file::TomlError;
        let source_name = source_name.to_string();
        match e {
            TomlError::Syntax(source) => Error::ConfigParse { source_name, source },
            TomlError::Value { key, message } => {
                Error::ConfigValue { source_name, key, problem: format!("is not valid: {message}") }
            }
            TomlError::UnknownKey { key } => Error::UnknownKey { source_name, key },
            TomlError::NotATable { key } => {
                Error::ConfigValue { source_name, key, problem: "must be a table".into() }
            }
            _ => Error::ConfigValue { source_name, key: String::new(), problem: e.to_string() },
        }
    }

    /// An error writing `path`, keeping `source`.
    pub fn write(path: impl Into<PathBuf>, source: impl Into<BoxError>) -> Self {
        Self::Write { path: path.into(), source: source.into() }
    }
}
