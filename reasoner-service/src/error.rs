//! Errors of the reasoner: [`Error`] for what stops the service from starting or serving
//! (a bad config file or flag, a Zenoh failure), each naming the file, key or action and
//! keeping its cause as its source (not repeated in its text); [`LlmError`] for why one LLM answer was lost or refused — every variant
//! has a short snake_case [`reason`](LlmError::reason) used in telemetry (`rejected` counts by
//! reason), and none stops the service.

#[cfg(feature = "service")]
use std::path::PathBuf;
use thiserror::Error;

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What keeps the reasoner from starting or serving.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// The service config file is missing, not a regular file, too large or not UTF-8.
    #[error("config {0}")]
    ConfigInput(fare_protocol::input::InputError),
    /// The service config file is not TOML of the expected shape (a syntax error, an unknown
    /// key, a value of the wrong type).
    #[cfg(feature = "service")]
    #[error("config {}", path.display())]
    ConfigParse {
        /// The file.
        path: PathBuf,
        /// What the TOML reader refused.
        #[source]
        source: toml::de::Error,
    },
    /// A setting is out of range or does not fit with another one.
    #[error("{origin}: {key} {problem}")]
    ConfigValue {
        /// Where the setting came from: `config <file>` or `command line`.
        origin: String,
        /// The key, e.g. `llm.timeout_s`.
        key: String,
        /// What is wrong with it, e.g. `must be in 16..=32768, got 1`.
        problem: String,
    },
    /// The `[guideposts]` weights are out of range.
    #[error("{origin}")]
    Guideposts {
        /// Where the weights came from: `config <file>` or `command line`.
        origin: String,
        /// Which weight and why.
        #[source]
        source: fare_protocol::ValidationError,
    },
    /// A Zenoh config file could not be read, or a command-line override does not apply.
    #[cfg(feature = "service")]
    #[error(transparent)]
    Session(#[from] fare_protocol::session::SessionConfigError),
    /// A Zenoh operation of the service failed (declaring a subscriber or token, publishing).
    #[cfg(feature = "service")]
    #[error("zenoh: {action}")]
    Zenoh {
        /// What the service was doing.
        action: &'static str,
        /// Zenoh's reason.
        #[source]
        source: zenoh::Error,
    },
    /// The HTTP client of the LLM endpoint could not be built.
    #[cfg(feature = "service")]
    #[error("LLM client")]
    HttpClient(#[source] reqwest::Error),
}

/// A failed LLM call or a refused answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LlmError {
    /// No answer within the configured total timeout (or the connect timeout).
    #[error("no answer within {timeout_ms} ms")]
    Timeout {
        /// The limit that ran out, milliseconds.
        timeout_ms: u64,
    },
    /// The server could not be reached or the connection broke.
    #[error("transport: {0}")]
    Transport(String),
    /// The server answered with an HTTP error status.
    #[error("HTTP {status}: {body}")]
    Http {
        /// The status code.
        status: u16,
        /// The start of the body (at most 300 bytes).
        body: String,
    },
    /// The body was not the dialect's response shape.
    #[error("unexpected response: {0}")]
    BadResponse(String),
    /// The answer stopped at `max_tokens` (`finish_reason = "length"`).
    #[error("answer truncated at max_tokens ({max_tokens})")]
    Truncated {
        /// The limit in force.
        max_tokens: u32,
    },
    /// The answer held no text once `<think>` blocks were removed.
    #[error("empty answer")]
    Empty,
    /// No JSON object could be read from the answer.
    #[error("no JSON object in the answer: {0}")]
    NoJson(String),
    /// The JSON did not have the schema's shape.
    #[error("answer does not match the schema: {0}")]
    Schema(String),
    /// A node id of the path is not in the graph.
    #[error("node {id} is not a node of the graph")]
    UnknownId {
        /// The id found.
        id: i64,
    },
    /// The path does not start at the robot's node.
    #[error("the path must start at the robot's node {robot_node}, not {first}")]
    WrongStart {
        /// The first id of the path.
        first: u32,
        /// The robot's node.
        robot_node: u32,
    },
    /// Two consecutive nodes are not joined by an edge (and joining is off).
    #[error("nodes {from} and {to} are not adjacent")]
    NotAdjacent {
        /// Earlier node.
        from: u32,
        /// Later node.
        to: u32,
    },
    /// Two consecutive nodes are not connected at all.
    #[error("no path joins nodes {from} and {to}")]
    Unreachable {
        /// Earlier node.
        from: u32,
        /// Later node.
        to: u32,
    },
    /// The path ends at an explored node.
    #[error("the path ends at node {id}, which is explored; it must end at an unexplored node")]
    ExploredTarget {
        /// The last id.
        id: u32,
    },
    /// The path, once joined, is longer than a path message may be.
    #[error("the path has {len} nodes, more than {max}")]
    TooLong {
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
}

impl LlmError {
    /// The short reason counted in telemetry.
    pub fn reason(&self) -> &'static str {
        match self {
            Self::Timeout { .. } => "timeout",
            Self::Transport(_) => "transport",
            Self::Http { .. } => "http_error",
            Self::BadResponse(_) => "bad_response",
            Self::Truncated { .. } => "truncated",
            Self::Empty => "empty",
            Self::NoJson(_) => "no_json",
            Self::Schema(_) => "schema",
            Self::UnknownId { .. } => "unknown_id",
            Self::WrongStart { .. } => "wrong_start",
            Self::NotAdjacent { .. } => "not_adjacent",
            Self::Unreachable { .. } => "unreachable",
            Self::ExploredTarget { .. } => "explored_target",
            Self::TooLong { .. } => "too_long",
        }
    }

    /// Whether asking again with the error text can help: the model said something wrong.
    /// Transport failures, timeouts and HTTP errors go straight to the heuristic instead.
    pub fn worth_a_retry(&self) -> bool {
        !matches!(
            self,
            Self::Timeout { .. } | Self::Transport(_) | Self::Http { .. } | Self::BadResponse(_)
        )
    }
}
