//! Errors of the codec ([`ProtocolError`]); the semantic rules have their own
//! [`ValidationError`]. [`one_line`] is how every binary of the workspace prints an error.
//!
//! The convention of every error type in the workspace: a variant's text is its own context
//! only, and its cause is its [`source`](std::error::Error::source), never both, so the chain
//! printed by [`one_line`] shows each cause once.

use thiserror::Error;

use crate::validate::ValidationError;

/// An error and its causes on one line, `: `-separated.
pub fn one_line<'a>(
    chain: impl IntoIterator<Item = &'a (dyn std::error::Error + 'static)>,
) -> String {
    chain.into_iter().map(|e| e.to_string()).collect::<Vec<_>>().join(": ")
}

/// [`one_line`] of `e` and its sources.
pub fn error_line(e: &(dyn std::error::Error + 'static)) -> String {
    one_line(std::iter::successors(Some(e), |e| e.source()))
}

/// Why a message could not be encoded or decoded.
///
/// `kind` is the [`Message::KIND`](crate::Message::KIND) of the message concerned
/// (`"graph"`, `"path"`, …). Every decode error is an ordinary value: no input makes the codec
/// panic.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ProtocolError {
    /// The payload (or the encoding of an outgoing message) is longer than the kind's
    /// [`MAX_BYTES`](crate::Message::MAX_BYTES); on decode this is checked before any byte is
    /// read.
    #[error("{kind} message of {len} bytes exceeds the {max}-byte limit")]
    TooLarge {
        /// Message kind.
        kind: &'static str,
        /// Length of the payload, in bytes.
        len: usize,
        /// Limit for this kind, in bytes.
        max: usize,
    },

    /// The payload is not a bincode encoding of the message: truncated, a bad enum tag, invalid
    /// UTF-8, a bool that is neither 0 nor 1, a length prefix beyond the decode limit, …
    #[error("malformed {kind} message: {reason}")]
    Malformed {
        /// Message kind.
        kind: &'static str,
        /// What the decoder (or encoder) reported.
        reason: String,
    },

    /// The payload holds a complete message followed by bytes that belong to none.
    #[error("{kind} message is followed by {extra} trailing bytes")]
    TrailingBytes {
        /// Message kind.
        kind: &'static str,
        /// Number of bytes left over after the message.
        extra: usize,
    },

    /// The header's version is not this crate's [`PROTOCOL_VERSION`](crate::PROTOCOL_VERSION).
    #[error("{kind} message has protocol version {got}, expected {want}")]
    WrongVersion {
        /// Message kind.
        kind: &'static str,
        /// Version found in the header.
        got: u16,
        /// Version this crate speaks.
        want: u16,
    },

    /// A robot id is empty, longer than 64 characters, or has a character outside
    /// `[A-Za-z0-9_-]` (see [`check_robot_id`](crate::keys::check_robot_id)).
    #[error("bad robot id {id:?}: want 1-64 characters of [A-Za-z0-9_-]")]
    BadRobotId {
        /// The offending id.
        id: String,
    },

    /// The message is well formed but breaks a semantic rule of
    /// [`Message::validate`](crate::Message::validate).
    ///
    /// The rule is part of this error's own text (a rejected sample is logged on one line),
    /// so it is not also given as the error's [`source`](std::error::Error::source).
    #[error("invalid {kind} message: {rule}")]
    Invalid {
        /// Message kind.
        kind: &'static str,
        /// The rule that was broken.
        rule: ValidationError,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::error::Error as _;

    #[test]
    fn an_invalid_message_names_its_rule_once() {
        let rule = ValidationError::EmptyPath;
        let e = ProtocolError::Invalid { kind: "path", rule: rule.clone() };
        assert_eq!(e.to_string(), format!("invalid path message: {rule}"));
        assert!(e.source().is_none(), "the rule is in the text, not repeated as a cause");
    }
}
