//! Errors of the simulator crate: bad map files, bad world parameters, impossible moves.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in the simulator.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A map file could not be read or is malformed; `path` names the file and `source`
    /// says what was wrong (printed by the error chain, not by this message).
    #[error("map file {path}")]
    MapFile {
        /// The file that was being read or written.
        path: PathBuf,
        /// What was wrong with it.
        #[source]
        source: MapFileError,
    },
    /// A world could not be generated or built with the parameters given.
    #[error("invalid world: {0}")]
    InvalidWorld(String),
    /// A move would cross an occupied cell or leave the map; the robot did not move.
    #[error(
        "move from ({from_x:.2}, {from_y:.2}) to ({to_x:.2}, {to_y:.2}) is blocked at cell ({cell_x}, {cell_y})"
    )]
    Blocked {
        /// Start of the blocked segment, metres.
        from_x: f64,
        /// Start of the blocked segment, metres.
        from_y: f64,
        /// End of the blocked segment, metres.
        to_x: f64,
        /// End of the blocked segment, metres.
        to_y: f64,
        /// First cell on the segment that is not free.
        cell_x: i64,
        /// First cell on the segment that is not free.
        cell_y: i64,
    },
}

impl Error {
    /// A [`MapFileError`] about the file at `path`.
    pub(crate) fn map_file(path: &std::path::Path, source: MapFileError) -> Self {
        Error::MapFile { path: path.to_path_buf(), source }
    }
}

/// What is wrong with a map file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapFileError {
    /// The file could not be opened, read or written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The YAML is not valid or lacks a required key.
    #[error("bad YAML: {0}")]
    Yaml(String),
    /// A value in the file is out of range (for example a negative resolution).
    #[error("bad value: {0}")]
    Value(String),
    /// The file could not be read under the rules for map files (not a regular file, over the
    /// size cap, not UTF-8).
    #[error("{0}")]
    Read(String),
    /// The map is larger than a stated limit (pixels or planning cells).
    #[error("too large: {0}")]
    TooLarge(String),
    /// The image could not be decoded, or has an unsupported layout.
    #[error("bad image: {0}")]
    Image(String),
    /// The file's extension names no format this crate reads.
    #[error("unknown map format (expected .yaml/.yml map_server or .png DungeonMaps)")]
    UnknownFormat,
    /// The map has no usable start pose.
    #[error("no start pose: {0}")]
    NoStart(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_error_names_the_file_and_leaves_the_problem_to_its_cause() {
        let e = Error::map_file("m.yaml".as_ref(), MapFileError::Value("negate is 2".into()));
        assert_eq!(e.to_string(), "map file m.yaml");
        // Printed as a chain, each part once.
        let chain = |e: Error| format!("{:#}", anyhow::Error::new(e));
        assert_eq!(chain(e), "map file m.yaml: bad value: negate is 2");
        let io = std::io::Error::other("disk on fire");
        assert_eq!(
            chain(Error::map_file("m.pgm".as_ref(), io.into())),
            "map file m.pgm: disk on fire"
        );
    }
}
