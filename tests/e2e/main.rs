//! End-to-end tests: real processes, as a user runs them.

mod bad_input;
mod bench;
mod communities;
mod explore;
mod fleet;
mod link;
mod llm;
mod operations;
mod robot_build;
mod ros2;
mod secure;
mod slam;
