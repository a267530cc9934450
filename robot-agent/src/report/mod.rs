//! What an exploration leaves behind: `metrics.json`, `coverage.csv` and `trajectory.png`.

pub mod chart;
pub mod graph_json;
pub mod plot;
pub mod summary;
pub mod text;

pub use plot::{draw_communities, draw_trajectory};
pub use summary::{RunSummary, write_coverage_csv};
