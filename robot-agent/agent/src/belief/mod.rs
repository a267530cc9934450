//! Steps 1–2 of a decision: the robot's belief map and its frontiers.
//!
//! [`BeliefGrid`] holds free / occupied / unknown per cell, [`update`] integrates LiDAR scans
//! ([`slam`]: SLAM grids that grow and change) and reports which cells changed ([`ChangeSet`]), and [`FrontierMap`] keeps the frontier
//! cells (known free next to unknown) and their down-sampled points up to date around those
//! changes only.

pub mod frontier;
pub mod grid;
pub mod slam;
pub mod update;

pub use frontier::FrontierMap;
pub use grid::{BeliefGrid, CellBox, CellState};
pub use slam::{FollowCounters, MapFollower, MapRefusal};
pub use update::ChangeSet;
