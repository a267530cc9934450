//! Errors of the ROS 2 edge: one enum per concern (CDR, attachment, names, grids, geometry and
//! TF), gathered in [`Error`] for the node, the recorder and callers that want one type.

use thiserror::Error;

/// Why a CDR payload could not be decoded (or a message encoded). No input makes the codec
/// panic.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum CdrError {
    /// The payload is longer than the type's [`max_bytes`](crate::msg::RosType::max_bytes);
    /// checked before any byte is read (on encode: the encoding would be).
    #[error("{type_name} payload of {len} bytes exceeds the {max}-byte limit")]
    TooLarge {
        /// ROS type name.
        type_name: &'static str,
        /// Payload length, bytes.
        len: usize,
        /// The type's limit, bytes.
        max: usize,
    },
    /// Shorter than the 4-byte encapsulation header, or the data ends inside a field.
    #[error("{type_name} payload truncated: {reason}")]
    Truncated {
        /// ROS type name.
        type_name: &'static str,
        /// Where it ended.
        reason: String,
    },
    /// The encapsulation header names something other than plain CDR (`00 00` big-endian,
    /// `00 01` little-endian): e.g. XCDR2 (`00 06`…), a parameter list (`00 02`/`00 03`).
    #[error("{type_name} payload has unsupported encapsulation {id:02x?} (want 00 01 or 00 00)")]
    UnknownEncapsulation {
        /// ROS type name.
        type_name: &'static str,
        /// The first two header bytes.
        id: [u8; 2],
    },
    /// The bytes are not a CDR encoding of the type: a bool other than 0/1, a string that is
    /// not UTF-8, a sequence length beyond the remaining data, …
    #[error("malformed {type_name} payload: {reason}")]
    Malformed {
        /// ROS type name.
        type_name: &'static str,
        /// What the decoder reported.
        reason: String,
    },
    /// A complete message is followed by more than the 3 bytes of end padding a CDR stream may
    /// carry: most likely a different definition of the type.
    #[error("{type_name} payload has {extra} bytes after the message")]
    TrailingBytes {
        /// ROS type name.
        type_name: &'static str,
        /// Bytes left over.
        extra: usize,
    },
}

/// Why a sample's attachment is not rmw_zenoh's 33-byte `(seq, timestamp, gid)`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum AttachmentError {
    /// The sample has no attachment (rmw_zenoh drops such samples too).
    #[error("sample has no attachment")]
    Missing,
    /// The attachment is rmw_zenoh's labelled format of Jazzy ≤ 0.2.3 (`"sequence_number"`,
    /// …), which this crate does not speak.
    #[error("attachment is the labelled format of rmw_zenoh ≤ 0.2.3 (Jazzy), not supported")]
    LegacyFormat,
    /// Wrong length or a GID length byte other than 16.
    #[error("malformed attachment ({len} bytes): {reason}")]
    Malformed {
        /// Attachment length, bytes.
        len: usize,
        /// What was wrong.
        reason: String,
    },
}

/// Why a ROS name (node, namespace, topic) is not valid.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("bad ROS {what} {name:?}: {reason}")]
pub struct NameError {
    /// `node name`, `namespace`, `topic`, `enclave` or `domain id`.
    pub what: &'static str,
    /// The name as given.
    pub name: String,
    /// The rule it breaks.
    pub reason: &'static str,
}

/// Why a pose, transform or quaternion cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A component is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NotFinite {
        /// Which component (`translation.x`, `rotation.w`, …).
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The quaternion has (nearly) zero norm and describes no rotation.
    #[error("quaternion has norm {norm:e}: no rotation")]
    ZeroQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// The quaternion's norm is further from 1 than [`crate::geometry::QUATERNION_NORM_TOLERANCE`]
    /// (tf2 rejects these too).
    #[error("quaternion has norm {norm}, not 1")]
    NotNormalised {
        /// Its norm.
        norm: f64,
    },
}

/// Why the TF buffer refused a transform or could not answer a lookup.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TfError {
    /// The frame has never been seen in any transform.
    #[error("unknown frame {frame:?}")]
    UnknownFrame {
        /// The frame.
        frame: String,
    },
    /// Both frames are known but lie in different trees.
    #[error("no transform chain between {target:?} and {source_frame:?}")]
    NotConnected {
        /// Target frame.
        target: String,
        /// Source frame.
        source_frame: String,
    },
    /// The transform would make a frame its own ancestor.
    #[error("transform {parent:?} → {child:?} would close a loop: {chain}")]
    Loop {
        /// Parent frame.
        parent: String,
        /// Child frame.
        child: String,
        /// The existing chain from `parent` up to `child`.
        chain: String,
    },
    /// An empty frame id, or parent equal to child.
    #[error("bad frame ids: parent {parent:?}, child {child:?}")]
    BadFrameIds {
        /// Parent frame.
        parent: String,
        /// Child frame.
        child: String,
    },
    /// The transform's numbers cannot be used. The problem is part of this error's own text
    /// (a refused transform is logged on one line), not also its source.
    #[error("transform {parent:?} → {child:?}: {problem}")]
    BadTransform {
        /// Parent frame.
        parent: String,
        /// Child frame.
        child: String,
        /// What was wrong.
        problem: GeometryError,
    },
    /// The chain is longer than [`crate::tf::MAX_CHAIN`] frames.
    #[error("transform chain from {frame:?} is longer than {max} frames")]
    TooDeep {
        /// Where the walk started.
        frame: String,
        /// The limit.
        max: usize,
    },
}

/// Why an occupancy grid cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GridError {
    /// Width or height is 0.
    #[error("grid is {width} × {height}: empty")]
    Empty {
        /// Cells along x.
        width: u32,
        /// Cells along y.
        height: u32,
    },
    /// A side exceeds [`crate::grid::MAX_GRID_SIDE`] or the cell count
    /// [`crate::grid::MAX_GRID_CELLS`].
    #[error(
        "grid is {width} × {height}: beyond the limit of {max_side} cells a side and {max_cells} cells"
    )]
    TooLarge {
        /// Cells along x.
        width: u32,
        /// Cells along y.
        height: u32,
        /// Side limit.
        max_side: u32,
        /// Cell-count limit.
        max_cells: usize,
    },
    /// `data.len() != width × height`.
    #[error("grid data has {got} cells, width × height is {expected}")]
    DataLength {
        /// width × height.
        expected: u64,
        /// `data.len()`.
        got: usize,
    },
    /// The resolution is NaN, infinite, zero or negative.
    #[error("grid resolution {0} m is not a positive finite number")]
    BadResolution(f32),
    /// The origin pose cannot be used. The problem is part of this error's own text, not
    /// also its source.
    #[error("grid origin: {0}")]
    BadOrigin(GeometryError),
    /// A cell holds neither −1 (unknown) nor a percentage 0–100.
    #[error("grid cell {index} holds {value}, not -1 or 0..=100")]
    BadCell {
        /// Row-major index.
        index: usize,
        /// Its value.
        value: i8,
    },
}

/// Any error of this crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Encoding or decoding a payload.
    #[error(transparent)]
    Cdr(#[from] CdrError),
    /// A bad ROS name or domain id.
    #[error(transparent)]
    Name(#[from] NameError),
    /// Zenoh refused a declaration or a put.
    #[error("zenoh: {what}: {reason}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's message.
        reason: String,
    },
    /// A topic of a recording was first written with another type.
    #[error("recording: topic {topic:?} has type {had}, not {got}")]
    TopicType {
        /// The topic.
        topic: String,
        /// Its type so far.
        had: &'static str,
        /// The type now written.
        got: &'static str,
    },
    /// Writing the MCAP file.
    #[error("recording: {0}")]
    Mcap(String),
    /// Opening or writing a file; the message names the file, its source says why.
    #[error("{path}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// This crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn a_file_error_names_the_file_and_leaves_the_reason_to_its_source() {
        let e = Error::Io { path: "run.mcap".into(), source: std::io::Error::other("disk full") };
        assert_eq!(e.to_string(), "run.mcap");
        assert_eq!(e.source().map(ToString::to_string).as_deref(), Some("disk full"));
    }

    #[test]
    fn a_bad_transform_says_why_in_its_own_text_once() {
        let e = TfError::BadTransform {
            parent: "odom".into(),
            child: "base_link".into(),
            problem: GeometryError::ZeroQuaternion { norm: 0.0 },
        };
        assert_eq!(
            e.to_string(),
            "transform \"odom\" → \"base_link\": quaternion has norm 0e0: no rotation"
        );
        assert!(e.source().is_none());
    }
}
