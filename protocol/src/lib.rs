//! Wire protocol between the robot agent and the reasoner service.
//!
//! Every message that crosses the Zenoh link, with its key expression, codec and validation:
//!
//! - [`messages`]: the serde types. Each starts with a [`Header`] (protocol version, robot id,
//!   sequence number, timestamp). The robot publishes its pruned global belief graph
//!   ([`GlobalGraphMsg`]), a description of its environment ([`EnvironmentMsg`]) and telemetry
//!   ([`StatusMsg`]); the reasoner answers a graph with a global path ([`GlobalPathMsg`]) whose
//!   `graph_seq` names the graph it was planned on, and reports its LLM telemetry
//!   ([`ReasonerStatusMsg`]). On a real robot a hardware adapter feeds the
//!   agent occupancy maps ([`MapUpdateMsg`]) and poses ([`PoseMsg`]) and drives to its waypoints
//!   ([`WaypointMsg`]).
//! - [`codec`]: [`encode`] and [`decode`], bincode 2 under a size limit per kind
//!   ([`Message::MAX_BYTES`]), refusing trailing bytes, other [`PROTOCOL_VERSION`]s and robot ids
//!   that would break a key. Decoding never panics.
//! - [`validate`]: the semantic rules ([`Message::validate`], run by both `encode` and `decode`)
//!   and [`check_path_against_graph`], which the robot runs on every path before following it,
//!   against the graph the path answers.
//! - [`keys`]: the key expressions, with the robot id in them so that one reasoner serves many
//!   robots.
//! - [`error`]: [`ProtocolError`] for the codec, wrapping [`ValidationError`] for the rules.
//! - [`input`]: reading files that come from outside (maps, configs, models): a regular file,
//!   under a size cap, before any byte is read; [`config_file`]: TOML into typed configs,
//!   naming the key at fault; `session` (cargo feature `zenoh`): the Zenoh session config of
//!   every process.
//!
//! | key                          | message            | from → to               | limit   |
//! |------------------------------|--------------------|-------------------------|---------|
//! | `fare/<robot>/graph`         | [`GlobalGraphMsg`] | robot → reasoner        | 256 KiB |
//! | `fare/<robot>/path`          | [`GlobalPathMsg`]  | reasoner → robot        | 16 KiB  |
//! | `fare/<robot>/env`           | [`EnvironmentMsg`] | robot → reasoner        | 16 KiB  |
//! | `fare/<robot>/status`        | [`StatusMsg`]      | robot → anyone          | 4 KiB   |
//! | `fare/<robot>/status/reasoner`| [`ReasonerStatusMsg`] | reasoner → anyone   | 4 KiB   |
//! | `fare/<robot>/map`           | [`MapUpdateMsg`]   | hardware → robot        | 8 MiB   |
//! | `fare/<robot>/pose`          | [`PoseMsg`]        | hardware → robot        | 1 KiB   |
//! | `fare/<robot>/waypoint`      | [`WaypointMsg`]    | robot → hardware        | 1 KiB   |
//! | `fare/<robot>/alive/agent`   | liveliness token   | robot agent             |         |
//! | `fare/<robot>/alive/reasoner`| liveliness token   | reasoner, per robot     |         |
//!
//! A reasoner serving many robots subscribes to [`keys::ALL_GRAPHS`] and [`keys::ALL_ENVS`],
//! watches [`keys::ALL_AGENTS_ALIVE`], and finds the robot of a sample with [`keys::robot_of`].
//!
//! ```
//! use fare_protocol::{
//!     GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, GuidepostWeights, Header, PathSource, Point,
//!     check_path_against_graph, decode, encode, keys,
//! };
//!
//! let node = |id, x, explored| GraphNode { id, x, y: 0.0, utility: 3, explored, members: 1 };
//! let graph = GlobalGraphMsg {
//!     header: Header::new("r1", 41, 1_700_000_000_000),
//!     robot_node: 0,
//!     nodes: vec![node(0, 0.0, true), node(1, 2.0, false)],
//!     edges: vec![GraphEdge { a: 0, b: 1, cost_m: 2.0 }],
//! };
//! let path = GlobalPathMsg {
//!     header: Header::new("r1", 7, 1_700_000_000_250),
//!     graph_seq: 41,
//!     nodes: vec![0, 1],
//!     waypoints: vec![Point::new(0.0, 0.0), Point::new(2.0, 0.0)],
//!     strategy: "nearest frontier".into(),
//!     source: PathSource::Heuristic,
//!     guideposts: GuidepostWeights::default(),
//! };
//! check_path_against_graph(&path, &graph)?;
//!
//! let bytes = encode(&path)?; // published on keys::path("r1")
//! assert_eq!(keys::path("r1"), "fare/r1/path");
//! let received: GlobalPathMsg = decode(&bytes)?;
//! assert_eq!(received, path);
//! assert!(decode::<GlobalPathMsg>(&bytes[..bytes.len() - 1]).is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod codec;
pub mod config_file;
pub mod error;
pub mod input;
pub mod keys;
pub mod messages;
#[cfg(feature = "zenoh")]
pub mod session;
pub mod validate;

pub use codec::{MAX_PAYLOAD_BYTES, Message, decode, encode};
pub use error::ProtocolError;
pub use messages::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, GraphEdge, GraphNode, GuidanceMode,
    GuidepostWeights, Header, MapUpdateMsg, PathSource, Point, PoseMsg, ReasonerStatusMsg,
    RejectCount, StatusMsg, WaypointMsg, now_ms,
};
pub use validate::{ValidationError, check_path_against_graph};

/// Version carried by every message; a receiver rejects other versions.
pub const PROTOCOL_VERSION: u16 = 2;
