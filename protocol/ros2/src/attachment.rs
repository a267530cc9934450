//! The attachment rmw_zenoh puts on every sample (and drops samples without): since Jazzy
//! 0.2.4 (and Humble 0.1.2, Kilted) 33 bytes, `i64` sequence number LE, `i64` source timestamp
//! (ns since the UNIX epoch) LE, then the 16-byte publisher GID with its length byte `0x10`
//! in front: exactly `zenoh_ext::z_serialize(&(seq, ts, gid))`.
//!
//! Subscribers use the sequence number to detect loss per publisher GID (a jump of more than
//! one raises MESSAGE_LOST), so a publisher starts at 1 and counts up by one.

use crate::error::AttachmentError;
use zenoh::bytes::ZBytes;

/// What every rmw_zenoh sample carries beside its payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Attachment {
    /// Per-publisher sequence number, from 1.
    pub sequence_number: i64,
    /// When the sample was published, ns since the UNIX epoch.
    pub source_timestamp_ns: i64,
    /// The publisher's GID (any 16 bytes that stay the same for that publisher).
    pub source_gid: [u8; 16],
}

impl Attachment {
    /// Length of the encoded attachment, bytes.
    pub const LEN: usize = 33;

    /// The attachment as Zenoh bytes (`z_serialize` of the triple).
    pub fn to_zbytes(&self) -> ZBytes {
        zenoh_ext::z_serialize(&(self.sequence_number, self.source_timestamp_ns, self.source_gid))
    }

    /// The attachment's 33 bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.to_zbytes().to_bytes().into_owned()
    }

    /// Reads an attachment. Anything but the 33-byte form is an error; the labelled format of
    /// rmw_zenoh ≤ 0.2.3 is recognised and named.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, AttachmentError> {
        // Old format: z_serialize of ("sequence_number", i64, "source_timestamp", i64,
        // "source_gid", bytes); a string is a LEB128 length (15) and its bytes.
        if bytes.len() > 16 && bytes[0] == 15 && &bytes[1..16] == b"sequence_number" {
            return Err(AttachmentError::LegacyFormat);
        }
        if bytes.len() != Self::LEN {
            return Err(AttachmentError::Malformed {
                len: bytes.len(),
                reason: format!("want {} bytes", Self::LEN),
            });
        }
        if bytes[16] != 16 {
            return Err(AttachmentError::Malformed {
                len: bytes.len(),
                reason: format!("GID length byte is {}, want 16", bytes[16]),
            });
        }
        let (seq, ts, gid) = zenoh_ext::z_deserialize::<(i64, i64, [u8; 16])>(&ZBytes::from(bytes))
            .map_err(|e| AttachmentError::Malformed { len: bytes.len(), reason: e.to_string() })?;
        Ok(Self { sequence_number: seq, source_timestamp_ns: ts, source_gid: gid })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_seq_ts_len_gid() {
        let gid: [u8; 16] = std::array::from_fn(|i| (i * 7) as u8);
        let a = Attachment {
            sequence_number: 42,
            source_timestamp_ns: 1_793_854_588_123_456_789,
            source_gid: gid,
        };
        let b = a.to_bytes();
        // the value eclipse-zenoh 1.10.2 Python's z_serialize gives (ros2-zenoh.md §1.6)
        let want = "2a0000000000000015a5cd5f3e0de5181000070e151c232a31383f464d545b6269";
        let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
        assert_eq!(hex, want);
        assert_eq!(Attachment::from_bytes(&b), Ok(a));
    }

    #[test]
    fn rejects_other_shapes() {
        let a = Attachment { sequence_number: 1, source_timestamp_ns: 2, source_gid: [9; 16] }
            .to_bytes();
        assert!(matches!(
            Attachment::from_bytes(&a[..32]),
            Err(AttachmentError::Malformed { len: 32, .. })
        ));
        let mut long = a.clone();
        long.push(0);
        assert!(Attachment::from_bytes(&long).is_err());
        let mut bad_len = a.clone();
        bad_len[16] = 15;
        assert!(Attachment::from_bytes(&bad_len).is_err());
        assert_eq!(
            Attachment::from_bytes(&[]),
            Err(AttachmentError::Malformed { len: 0, reason: "want 33 bytes".into() })
        );
        let mut legacy = vec![15u8];
        legacy.extend_from_slice(b"sequence_number");
        legacy.extend_from_slice(&[0; 20]);
        assert_eq!(Attachment::from_bytes(&legacy), Err(AttachmentError::LegacyFormat));
    }
}
