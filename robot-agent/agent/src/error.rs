//! Errors of the robot-agent library: each variant names the file, key, value or action at
//! fault and keeps the error that caused it ([`one_line`] in the binaries prints the chain).
//!
//! A value given on the command line is checked by clap before anything runs (ranges, and
//! value enums for the planner, reasoner and protocol choices); what depends on several
//! flags together is [`Error::Argument`].

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A cause of any type, kept as the source of an error (a drawing backend's, burn's record
/// loader's, or a text where the library only gives one).
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Everything that can go wrong on the robot side.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration is not TOML of the expected shape (syntax, a value of the wrong type,
    /// a missing key); `source_name` is the file or the embedded default it came from.
    #[error("config {source_name}: {}", source.message())]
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
    /// An input file (a graph for `robot-agent communities`) could not be read.
    #[error("reading {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why it could not be read.
        #[source]
        source: std::io::Error,
    },
    /// A graph given to `robot-agent communities` is not JSON of the expected shape.
    #[error("graph {source_name}: {source}")]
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
    /// A folder of map files could not be listed.
    #[error("maps folder {}: {source}", path.display())]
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
    /// `--start` given for a generated world (it applies to map files).
    #[error("--start applies to map files; {world} is a generated world with its own start")]
    StartNeedsMap {
        /// The world given.
        world: String,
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
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file or folder being written.
        path: PathBuf,
        /// What went wrong (I/O, encoding, drawing).
        #[source]
        source: BoxError,
    },
    /// A policy model file is missing, corrupt or does not fit this build.
    #[error("policy model {}: {source}", path.display())]
    Model {
        /// The file (or `<embedded ...>` for the shipped weights).
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: BoxError,
    },
    /// A training checkpoint could not be written or read back.
    #[error("checkpoint {}: {source}", path.display())]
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
    /// A Zenoh session config file could not be read, or a setting does not apply.
    #[error("zenoh config {what}: {source}")]
    ZenohConfig {
        /// The file, or the key being set.
        what: String,
        /// Zenoh's reason.
        #[source]
        source: zenoh::Error,
    },
    /// A Zenoh operation failed (opening the session, declaring, publishing).
    #[error("zenoh: {action}: {source}")]
    Zenoh {
        /// What the robot was doing.
        action: &'static str,
        /// Zenoh's reason.
        #[source]
        source: zenoh::Error,
    },
    /// An outgoing message could not be encoded (too large, invalid fields).
    #[error("encoding the {what}: {source}")]
    Encode {
        /// Which message.
        what: &'static str,
        /// The codec's reason.
        #[source]
        source: fare_protocol::ProtocolError,
    },
    /// A robot id that cannot be part of a key.
    #[error("robot id: {0}")]
    RobotId(#[source] fare_protocol::ProtocolError),
    /// An environment description longer than a message may carry.
    #[error("the environment description has {bytes} bytes, more than {max}")]
    DescriptionTooLong {
        /// Its length.
        bytes: usize,
        /// The limit.
        max: usize,
    },
    /// The robot sent no map update and pose in time (`robot-agent run`).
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
    #[error("ros2: {0}")]
    Ros2(#[from] fare_ros2::Error),
    /// SIGINT or SIGTERM came before the robot sent a map and a pose (`robot-agent run`).
    #[error("stopped by a signal before the robot sent a map and a pose")]
    Interrupted,
    /// A command-line argument that makes no sense, alone or with the others
    /// (`bench --runs 0`, a planner listed twice, `--model` for planners without a policy).
    #[error("{flag}: {problem}")]
    Argument {
        /// The flag, e.g. `--runs`.
        flag: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The in-process reasoner could not be started (its runtime or thread).
    #[error("starting the embedded reasoner: {0}")]
    EmbeddedReasoner(#[source] std::io::Error),
}

/// An error and its causes on one line, `: `-separated, leaving out a cause whose text the
/// line already holds (a wrapper that prints its source as well as returning it would
/// otherwise show it twice).
pub fn one_line<'a>(
    chain: impl IntoIterator<Item = &'a (dyn std::error::Error + 'static)>,
) -> String {
    let mut line = String::new();
    for e in chain {
        let text = e.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

impl Error {
    /// An error writing `path`, keeping `source`.
    pub fn write(path: impl Into<PathBuf>, source: impl Into<BoxError>) -> Self {
        Self::Write { path: path.into(), source: source.into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_shows_each_cause_once() {
        let io = std::io::Error::other("disk on fire");
        let inner = Error::Read { path: "a.json".into(), source: io };
        let outer = anyhow::Error::new(inner).context("loading the graph");
        // `Read` prints its source and returns it: the cause appears once.
        assert_eq!(one_line(outer.chain()), "loading the graph: reading a.json: disk on fire");
    }

    /// Issue 19: a map error used to print its cause two or three times.
    #[test]
    fn issue_19_a_map_error_prints_its_cause_once() {
        let dir = tempfile::tempdir().unwrap();
        for (name, bytes) in [("missing.png", None), ("broken.png", Some(&b"\x89PNG\r\n"[..]))] {
            let path = dir.path().join(name);
            if let Some(b) = bytes {
                std::fs::write(&path, b).unwrap();
            }
            let e = anyhow::Error::new(Error::from(
                fare_sim::World::from_path(&path, &Default::default()).unwrap_err(),
            ));
            let line = one_line(e.chain());
            let root = e.chain().last().unwrap().to_string();
            assert_eq!(line.matches(root.as_str()).count(), 1, "{line}");
            assert!(line.contains(name), "{line}");
        }
    }
}
