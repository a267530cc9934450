//! CDR payloads as rmw_zenoh sends them: a 4-byte encapsulation header, then the message in
//! plain CDR (XCDR1), little-endian, aligned relative to the first byte after the header.
//!
//! The serde part is `cdr-encoding` (the RustDDS authors' crate): its decoder works on a
//! slice and checks every length against the bytes that remain *before* allocating, so a
//! forged `0xFFFF_FFFF` sequence length fails as truncated instead of reserving 4 GiB; it skips
//! padding without looking at it (Fast-CDR leaves padding uninitialised, so real ROS payloads
//! carry garbage there); and it reports how many bytes it consumed, so trailing junk is seen.
//! The header is ours: `00 01` (CDR little-endian) is what we write, `00 00` (big-endian) is
//! also read, anything else is [`CdrError::UnknownEncapsulation`]. The two option bytes are
//! ignored, as Fast-CDR does.
//!
//! Limits: a payload longer than its type's [`RosType::max_bytes`](crate::msg::RosType) is
//! refused before decoding; at most 3 bytes may follow the message (end padding).

use crate::error::CdrError;
use crate::msg::RosMessage;
use byteorder::{BigEndian, LittleEndian};
use cdr_encoding::Error as CdrEncodingError;

/// Header of a little-endian plain-CDR payload.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Header of a big-endian plain-CDR payload.
pub const CDR_BE_HEADER: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Encodes `msg` as a little-endian CDR payload with its encapsulation header, the bytes
/// rmw_zenoh puts on the wire. Padding is zero.
pub fn encode<M: RosMessage>(msg: &M) -> Result<Vec<u8>, CdrError> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(&CDR_LE_HEADER);
    // The serializer counts from where it starts writing, so alignment is relative to the
    // first byte after the header, as CDR wants.
    cdr_encoding::to_writer::<M, LittleEndian, _>(&mut out, msg)
        .map_err(|e| CdrError::Malformed { type_name: M::TYPE.name, reason: e.to_string() })?;
    if out.len() > M::TYPE.max_bytes {
        return Err(CdrError::TooLarge {
            type_name: M::TYPE.name,
            len: out.len(),
            max: M::TYPE.max_bytes,
        });
    }
    Ok(out)
}

/// Decodes a CDR payload (header included) into `M`. Never panics; see the module docs for
/// what is accepted.
pub fn decode<M: RosMessage>(payload: &[u8]) -> Result<M, CdrError> {
    let type_name = M::TYPE.name;
    if payload.len() > M::TYPE.max_bytes {
        return Err(CdrError::TooLarge { type_name, len: payload.len(), max: M::TYPE.max_bytes });
    }
    let Some((header, body)) = payload.split_first_chunk::<4>() else {
        return Err(CdrError::Truncated {
            type_name,
            reason: format!(
                "{} bytes, shorter than the 4-byte encapsulation header",
                payload.len()
            ),
        });
    };
    let decoded = match [header[0], header[1]] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<M, LittleEndian>(body),
        [0x00, 0x00] => cdr_encoding::from_bytes::<M, BigEndian>(body),
        id => return Err(CdrError::UnknownEncapsulation { type_name, id }),
    };
    let (msg, used) = decoded.map_err(|e| match e {
        CdrEncodingError::Eof => {
            CdrError::Truncated { type_name, reason: "data ends inside a field".into() }
        }
        other => CdrError::Malformed { type_name, reason: other.to_string() },
    })?;
    let extra = body.len().saturating_sub(used);
    if extra > 3 {
        return Err(CdrError::TrailingBytes { type_name, extra });
    }
    Ok(msg)
}
