//! The protocol's integration tests, as one test binary.
//!
//! - `roundtrip`: arbitrary valid messages of every kind survive encode → decode unchanged.
//! - `malformed`: each rule of the codec and of validation, one test named after it, and
//!   random or truncated input that must never panic.

mod malformed;
mod roundtrip;
