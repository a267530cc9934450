//! The codec: bincode 2 (`config::standard()`: varint integers, little endian) behind size,
//! version, robot-id and semantic checks.
//!
//! A payload is exactly one message, nothing before or after it. [`decode`] takes bytes from the
//! network and never panics: it refuses a payload over the kind's limit before reading a byte,
//! decodes under an allocation limit proportional to the payload (a forged length prefix cannot
//! make it reserve gigabytes), refuses trailing bytes, another protocol version and a bad robot
//! id, then applies [`Message::validate`]. [`encode`] applies the same checks to an outgoing
//! message, so whatever it returns, [`decode`] accepts.

use bincode::config::{self, Config};
use bincode::error::DecodeError;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::PROTOCOL_VERSION;
use crate::error::ProtocolError;
use crate::keys::check_robot_id;
use crate::messages::{
    EnvironmentMsg, GlobalGraphMsg, GlobalPathMsg, Header, MapUpdateMsg, PoseMsg,
    ReasonerStatusMsg, StatusMsg, WaypointMsg,
};
use crate::validate::{self, ValidationError};

const KIB: usize = 1024;
const MIB: usize = 1024 * KIB;

/// Largest payload the codec handles, whatever a kind's [`Message::MAX_BYTES`] says.
pub const MAX_PAYLOAD_BYTES: usize = 8 * MIB;

/// A message of the protocol: a serde type with a kind name, a size limit and semantic rules.
pub trait Message: Serialize + DeserializeOwned {
    /// Short name of the kind, used in errors (`"graph"`, `"path"`, …).
    const KIND: &'static str;
    /// Largest encoding accepted, in bytes (at most [`MAX_PAYLOAD_BYTES`]).
    const MAX_BYTES: usize;
    /// The message's header.
    fn header(&self) -> &Header;
    /// Checks the kind's semantic rules (see the [`validate`] module).
    ///
    /// # Errors
    /// The first rule broken.
    fn validate(&self) -> Result<(), ValidationError>;
}

macro_rules! message {
    ($ty:ty, $kind:literal, $max:expr, $rules:path) => {
        impl Message for $ty {
            const KIND: &'static str = $kind;
            const MAX_BYTES: usize = $max;
            fn header(&self) -> &Header {
                &self.header
            }
            fn validate(&self) -> Result<(), ValidationError> {
                $rules(self)
            }
        }
    };
}

message!(GlobalGraphMsg, "graph", 256 * KIB, validate::graph);
message!(GlobalPathMsg, "path", 16 * KIB, validate::path);
message!(EnvironmentMsg, "env", 16 * KIB, validate::env);
message!(StatusMsg, "status", 4 * KIB, validate::status);
message!(ReasonerStatusMsg, "reasoner status", 4 * KIB, validate::reasoner_status);
message!(MapUpdateMsg, "map", 8 * MIB, validate::map);
message!(PoseMsg, "pose", KIB, validate::pose);
message!(WaypointMsg, "waypoint", KIB, validate::waypoint);

fn max_bytes<M: Message>() -> usize {
    M::MAX_BYTES.min(MAX_PAYLOAD_BYTES)
}

/// The checks shared by [`encode`] and [`decode`]: version, robot id, then the kind's rules.
fn check<M: Message>(m: &M) -> Result<(), ProtocolError> {
    let h = m.header();
    if h.version != PROTOCOL_VERSION {
        return Err(ProtocolError::WrongVersion {
            kind: M::KIND,
            got: h.version,
            want: PROTOCOL_VERSION,
        });
    }
    check_robot_id(&h.robot_id)?;
    m.validate().map_err(|rule| ProtocolError::Invalid { kind: M::KIND, rule })
}

/// Encodes `m` after checking it as [`decode`] would.
///
/// # Errors
/// [`ProtocolError::WrongVersion`], [`ProtocolError::BadRobotId`] or [`ProtocolError::Invalid`]
/// when `m` would be refused by a receiver; [`ProtocolError::TooLarge`] when its encoding is over
/// [`Message::MAX_BYTES`].
pub fn encode<M: Message>(m: &M) -> Result<Vec<u8>, ProtocolError> {
    check(m)?;
    let bytes = bincode::serde::encode_to_vec(m, config::standard())
        .map_err(|e| ProtocolError::Malformed { kind: M::KIND, reason: e.to_string() })?;
    let max = max_bytes::<M>();
    if bytes.len() > max {
        return Err(ProtocolError::TooLarge { kind: M::KIND, len: bytes.len(), max });
    }
    Ok(bytes)
}

/// bincode's limit counts the bytes a decode claims in memory, and an honest value claims at
/// most 8 per wire byte (a one-byte varint `u64` claims 8); a `String` claims its length before
/// it allocates. So the limit for a payload of `len` bytes is `8 × len`, rounded up to a bucket
/// (const generics want a constant): a forged length prefix is refused before any allocation
/// over 32 KiB for a small message, 2 MiB for a graph, 64 MiB for a map.
fn decode_limited<M: DeserializeOwned>(bytes: &[u8]) -> Result<(M, usize), DecodeError> {
    use bincode::serde::decode_from_slice;
    fn go<M: DeserializeOwned>(bytes: &[u8], c: impl Config) -> Result<(M, usize), DecodeError> {
        decode_from_slice(bytes, c)
    }
    let c = config::standard();
    match bytes.len() {
        n if n <= 4 * KIB => go(bytes, c.with_limit::<{ 8 * 4 * KIB }>()),
        n if n <= 256 * KIB => go(bytes, c.with_limit::<{ 8 * 256 * KIB }>()),
        _ => go(bytes, c.with_limit::<{ 8 * MAX_PAYLOAD_BYTES }>()),
    }
}

/// Decodes one message of kind `M` from a whole payload and checks it.
///
/// Never panics, whatever `bytes` holds.
///
/// # Errors
/// In the order checked: [`ProtocolError::TooLarge`] (before decoding),
/// [`ProtocolError::Malformed`], [`ProtocolError::TrailingBytes`],
/// [`ProtocolError::WrongVersion`], [`ProtocolError::BadRobotId`], [`ProtocolError::Invalid`].
pub fn decode<M: Message>(bytes: &[u8]) -> Result<M, ProtocolError> {
    let max = max_bytes::<M>();
    if bytes.len() > max {
        return Err(ProtocolError::TooLarge { kind: M::KIND, len: bytes.len(), max });
    }
    let (m, read) = decode_limited::<M>(bytes)
        .map_err(|e| ProtocolError::Malformed { kind: M::KIND, reason: reason(&e) })?;
    if read != bytes.len() {
        return Err(ProtocolError::TrailingBytes {
            kind: M::KIND,
            extra: bytes.len().saturating_sub(read),
        });
    }
    check(&m)?;
    Ok(m)
}

fn reason(e: &DecodeError) -> String {
    match e {
        DecodeError::UnexpectedEnd { .. } => "truncated".into(),
        DecodeError::LimitExceeded => "a length prefix exceeds the payload".into(),
        e => e.to_string(),
    }
}
