//! The run summary (`metrics.json`) and the exploration curve (`coverage.csv`).

use crate::error::{Error, Result};
use fare_agent::decision::StageTimings;
use fare_agent::episode::{DoneReason, Episode};
use fare_agent::guidance::GuidanceCounters;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Mean time per stage over an episode, milliseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StageMeans {
    /// Scan integration and frontiers.
    pub mapping: f64,
    /// Viewpoint graph update.
    pub graph: f64,
    /// Utility update.
    pub utility: f64,
    /// Shortest paths.
    pub paths: f64,
    /// Guidance.
    pub guidance: f64,
    /// Global belief graph.
    pub communities: f64,
    /// Planner.
    pub planning: f64,
}

/// Everything `metrics.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// World name (`indoor`, `forest`, `warehouse`, or the map file's stem).
    pub world: String,
    /// World seed (0 for map files).
    pub seed: u64,
    /// Planner name.
    pub planner: String,
    /// Explored fraction of the observable free area, 0–1.
    pub coverage: f64,
    /// `complete`, `no_utility` or `step_cap`.
    pub done_reason: DoneReason,
    /// Distance travelled, metres.
    pub distance_m: f64,
    /// Distance travelled along edges already travelled before (either way), metres.
    pub retraced_m: f64,
    /// `retraced_m` ÷ `distance_m` (0 before any motion).
    pub retraced_share: f64,
    /// Travel time at the configured speed, seconds.
    pub time_s: f64,
    /// Decisions made (moves executed).
    pub steps: u32,
    /// Mean decision time, milliseconds.
    pub decision_ms_mean: f64,
    /// 95th-percentile decision time, milliseconds.
    pub decision_ms_p95: f64,
    /// Mean time per stage, milliseconds.
    pub stage_ms_mean: StageMeans,
    /// Explored part of the observable area, square metres.
    pub explored_m2: f64,
    /// Area the robot's footprint can reach from the start, square metres.
    pub reachable_m2: f64,
    /// Free area that can be seen from the reachable area (the target of `coverage`),
    /// square metres.
    pub observable_m2: f64,
    /// Explored area per metre travelled, m²/m.
    pub explored_m2_per_m: f64,
    /// Lattice spacing used, metres.
    pub node_resolution_m: f64,
    /// Map cell size, metres.
    pub cell_m: f64,
    /// Map size, metres (width, height).
    pub map_size_m: (f64, f64),
    /// Active viewpoints at the end.
    pub graph_nodes: usize,
    /// Edges at the end.
    pub graph_edges: usize,
    /// Viewpoints added where the lattice missed what the body could reach
    /// ([`fare_agent::graph::bridge`]).
    pub bridges: u64,
    /// Full community refreshes of the global graph during the run.
    pub global_refreshes: u32,
    /// Global nodes at the end.
    pub global_nodes: usize,
    /// `none`, `embedded` or `remote`.
    pub reasoner: String,
    /// Decisions per guidance mode, mode switches, reasoner paths accepted (and of those
    /// from the LLM) and rejected; written as top-level keys of metrics.json.
    #[serde(flatten)]
    pub guidance: GuidanceCounters,
    /// Global graphs published on the link.
    pub graphs_sent: u64,
    /// Payloads on the robot's path key that did not decode (logged and dropped).
    pub link_bad_messages: u64,
    /// Liveliness changes, switches and rejections with their decision index.
    pub guidance_events: Vec<fare_agent::guidance::GuidanceEvent>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

impl RunSummary {
    /// Summarises a finished episode.
    pub fn from_episode(ep: &Episode, seed: u64, done: DoneReason, node_resolution_m: f64) -> Self {
        let m = ep.sim.metrics();
        let mut totals: Vec<f64> = ep.decisions.iter().map(StageTimings::total_ms).collect();
        totals.sort_by(f64::total_cmp);
        let n = ep.decisions.len().max(1) as f64;
        let mean = |f: fn(&StageTimings) -> f64| ep.decisions.iter().map(f).sum::<f64>() / n;
        let spec = ep.sim.world().grid.spec;
        RunSummary {
            world: ep.sim.world().name.clone(),
            seed,
            planner: ep.agent.planner_name().to_string(),
            coverage: ep.sim.coverage(),
            done_reason: done,
            distance_m: m.distance_m,
            retraced_m: ep.retraced_m,
            retraced_share: ep.retraced_share(),
            time_s: m.time_s,
            steps: m.steps,
            decision_ms_mean: totals.iter().sum::<f64>() / n,
            decision_ms_p95: percentile(&totals, 95.0),
            stage_ms_mean: StageMeans {
                mapping: mean(|t| t.mapping_ms),
                graph: mean(|t| t.graph_ms),
                utility: mean(|t| t.utility_ms),
                paths: mean(|t| t.paths_ms),
                communities: mean(|t| t.communities_ms),
                guidance: mean(|t| t.guidance_ms),
                planning: mean(|t| t.planning_ms),
            },
            explored_m2: m.explored_m2,
            reachable_m2: m.reachable_m2,
            observable_m2: m.observable_m2,
            explored_m2_per_m: m.explored_per_metre(),
            node_resolution_m,
            cell_m: spec.resolution_m,
            map_size_m: spec.extent_m(),
            graph_nodes: ep.agent.model.graph.active_count(),
            graph_edges: ep.agent.model.graph.edge_count(),
            bridges: ep.agent.model.bridges(),
            global_refreshes: ep.agent.model.global.refreshes(),
            global_nodes: ep.agent.model.global.current().map_or(0, |g| g.nodes.len()),
            reasoner: "none".into(),
            guidance: ep.agent.guidance.counters,
            graphs_sent: 0,
            link_bad_messages: 0,
            guidance_events: ep.agent.guidance.events.clone(),
        }
    }

    /// Writes the summary as pretty JSON.
    pub fn write_json(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::write(path, e))?;
        std::fs::write(path, text + "\n").map_err(|e| Error::write(path, e))
    }
}

/// Writes `step,distance_m,time_s,coverage,decision_ms,x_m,y_m`, one row per decision (row 0
/// is the start, before any decision; `x_m,y_m` is where the robot stood after the step).
pub fn write_coverage_csv(ep: &Episode, path: &Path) -> Result<()> {
    let out = |e: std::io::Error| Error::write(path, e);
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(out)?);
    writeln!(f, "step,distance_m,time_s,coverage,decision_ms,x_m,y_m").map_err(out)?;
    for s in &ep.sim.metrics().curve {
        let ms = match s.step {
            0 => 0.0,
            k => ep.decisions.get(k as usize - 1).map_or(0.0, StageTimings::total_ms),
        };
        let at = ep.trajectory.get(s.step as usize).copied().unwrap_or_else(|| ep.sim.pose());
        writeln!(
            f,
            "{},{:.3},{:.3},{:.6},{:.4},{:.2},{:.2}",
            s.step, s.distance_m, s.time_s, s.coverage, ms, at.x, at.y
        )
        .map_err(out)?;
    }
    f.flush().map_err(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn percentile_is_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(super::percentile(&v, 95.0), 95.0);
        assert_eq!(super::percentile(&[3.0], 95.0), 3.0);
        assert_eq!(super::percentile(&[], 95.0), 0.0);
    }
}
