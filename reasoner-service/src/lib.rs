//! The slow-thinking side of FARE: it subscribes to robots' global belief graphs and answers
//! with global paths (heuristic reasoner by default, an LLM when configured).
//!
//! The service arrives with the Zenoh link; until then this crate only states what it speaks.
#![deny(missing_docs)]
// No unwrap on wire, file or user input in library code; tests may.
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

/// The protocol version this service speaks.
pub fn protocol_version() -> u16 {
    fare_protocol::PROTOCOL_VERSION
}
