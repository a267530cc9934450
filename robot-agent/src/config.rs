//! Planner configuration: embedded TOML defaults per environment, optional user overrides,
//! validated once into [`AgentConfig`].
//!
//! Two stages, as in ripgrep's flags: [`ConfigFile`] mirrors the file (unknown keys are
//! errors), [`AgentConfig`] holds checked values with units resolved.

use crate::communities::GlobalGraphConfig;
use crate::error::{Error, Result};
use crate::guidance::GuidanceConfig;
use crate::planner::PlannerParams;
use crate::planner::dsvp::DsvpParams;
use crate::planner::tare::TareParams;
use fare_sim::{LidarConfig, SimConfig};
use serde::Deserialize;
use std::path::Path;

/// Which embedded default to start from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigBase {
    /// `configs/planner/indoor.toml`.
    Indoor,
    /// `configs/planner/forest.toml`.
    Forest,
    /// `configs/planner/warehouse.toml`.
    Warehouse,
    /// `configs/planner/map.toml`, for map files.
    Map,
}

impl ConfigBase {
    fn text(self) -> (&'static str, &'static str) {
        match self {
            ConfigBase::Indoor => {
                ("embedded indoor.toml", include_str!("../../configs/planner/indoor.toml"))
            }
            ConfigBase::Forest => {
                ("embedded forest.toml", include_str!("../../configs/planner/forest.toml"))
            }
            ConfigBase::Warehouse => {
                ("embedded warehouse.toml", include_str!("../../configs/planner/warehouse.toml"))
            }
            ConfigBase::Map => {
                ("embedded map.toml", include_str!("../../configs/planner/map.toml"))
            }
        }
    }
}

/// The file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// `[graph]`.
    pub graph: GraphSection,
    /// `[communities]`.
    pub communities: CommunitiesSection,
    /// `[guidance]`.
    pub guidance: GuidanceSection,
    /// `[sensor]`.
    pub sensor: SensorSection,
    /// `[episode]`.
    pub episode: EpisodeSection,
    /// `[planner.*]`.
    pub planner: PlannerSection,
}

/// `[planner]` of the config file: one table per planner that has parameters.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    /// `[planner.tare]`.
    pub tare: TareSection,
    /// `[planner.dsvp]`.
    pub dsvp: DsvpSection,
}

/// `[planner.tare]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TareSection {
    /// Local horizon side, metres.
    pub horizon_m: f64,
    /// Global cell side, metres.
    pub cell_m: f64,
    /// New frontier points a viewpoint must add to join the local cover.
    pub min_cover_points: usize,
}

/// `[planner.dsvp]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DsvpSection {
    /// Local horizon side, metres.
    pub horizon_m: f64,
    /// Tree samples per replanning.
    pub rrt_samples: usize,
    /// Longest tree edge, metres.
    pub rrt_step_m: f64,
    /// Sampler seed.
    pub seed: u64,
}

/// `[graph]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphSection {
    /// Lattice spacing, metres.
    pub node_resolution_m: f64,
    /// Utility range, metres.
    pub utility_range_m: f64,
    /// Counts at or below this are 0.
    pub min_utility: u32,
    /// Frontier down-sampling block, cells.
    pub frontier_block_cells: u32,
}

/// `[communities]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommunitiesSection {
    /// Kept communities.
    pub top_k: usize,
    /// Louvain seed.
    pub seed: u64,
    /// Growth fraction that triggers a refresh.
    pub refresh_growth: f64,
    /// Decisions between refreshes at most.
    pub refresh_interval: u32,
}

/// `[guidance]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceSection {
    /// Oldest usable reasoner path, milliseconds.
    pub stale_ms: u64,
    /// Oldest usable reasoner path, decisions.
    pub stale_decisions: u64,
}

/// `[sensor]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// LiDAR range, metres.
    pub range_m: f64,
    /// Angle between beams, degrees.
    pub angle_step_deg: f64,
}

/// `[episode]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeSection {
    /// Decision cap.
    pub max_steps: u32,
    /// Speed for time, m/s.
    pub speed_mps: f64,
    /// Scan spacing while moving, metres.
    pub scan_spacing_m: f64,
    /// Coverage that counts as complete, 0–1.
    pub complete_coverage: f64,
}

/// Checked configuration of the agent and its simulated episode.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentConfig {
    /// Lattice spacing, metres.
    pub node_resolution_m: f64,
    /// Utility range, metres.
    pub utility_range_m: f64,
    /// Counts at or below this are 0.
    pub min_utility: u32,
    /// Frontier down-sampling block, cells.
    pub frontier_block_cells: u32,
    /// Global belief graph construction and refresh.
    pub communities: GlobalGraphConfig,
    /// When a reasoner path may be followed.
    pub guidance: GuidanceConfig,
    /// Simulator parameters (sensor, speed, scan spacing).
    pub sim: SimConfig,
    /// Decision cap.
    pub max_steps: u32,
    /// Coverage that ends an episode as complete, 0–1.
    pub complete_coverage: f64,
    /// Parameters of the planners that have any.
    pub planner: PlannerParams,
}

impl AgentConfig {
    /// The embedded default for `base`.
    pub fn embedded(base: ConfigBase) -> Result<Self> {
        Self::load(base, None)
    }

    /// The embedded default for `base` with the keys of `user` (a TOML file) on top.
    pub fn load(base: ConfigBase, user: Option<&Path>) -> Result<Self> {
        let (name, text) = base.text();
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::Config {
            source_name: name.into(),
            message: e.to_string(),
        })?;
        let mut source_name = name.to_string();
        if let Some(path) = user {
            source_name = path.display().to_string();
            let err = |message: String| Error::Config { source_name: source_name.clone(), message };
            let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
            let over: toml::Table =
                text.parse().map_err(|e: toml::de::Error| err(e.message().to_string()))?;
            merge(&mut table, over, "").map_err(err)?;
        }
        Self::from_table(table, &source_name)
    }

    /// Parses and checks a complete configuration from TOML text.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::Config {
            source_name: source_name.into(),
            message: e.message().to_string(),
        })?;
        Self::from_table(table, source_name)
    }

    fn from_table(table: toml::Table, source_name: &str) -> Result<Self> {
        let err = |message: String| Error::Config { source_name: source_name.into(), message };
        let file: ConfigFile = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| err(e.message().to_string()))?;
        let check = |ok: bool, key: &str, want: &str, got: f64| {
            if ok { Ok(()) } else { Err(err(format!("{key} must be {want}, got {got}"))) }
        };
        let g = &file.graph;
        let s = &file.sensor;
        let e = &file.episode;
        check(
            g.node_resolution_m.is_finite() && (0.1..=10.0).contains(&g.node_resolution_m),
            "graph.node_resolution_m",
            "between 0.1 and 10 metres",
            g.node_resolution_m,
        )?;
        check(
            s.range_m.is_finite() && s.range_m > 0.0 && s.range_m <= 100.0,
            "sensor.range_m",
            "in (0, 100] metres",
            s.range_m,
        )?;
        check(
            s.angle_step_deg.is_finite() && s.angle_step_deg > 0.0 && s.angle_step_deg <= 10.0,
            "sensor.angle_step_deg",
            "in (0, 10] degrees",
            s.angle_step_deg,
        )?;
        check(
            g.utility_range_m.is_finite()
                && g.utility_range_m > 0.0
                && g.utility_range_m <= s.range_m,
            "graph.utility_range_m",
            "positive and at most sensor.range_m",
            g.utility_range_m,
        )?;
        check(
            (1..=16).contains(&g.frontier_block_cells),
            "graph.frontier_block_cells",
            "between 1 and 16",
            g.frontier_block_cells as f64,
        )?;
        let c = &file.communities;
        check(
            (1..=256).contains(&c.top_k),
            "communities.top_k",
            "between 1 and 256",
            c.top_k as f64,
        )?;
        check(
            c.refresh_growth.is_finite() && c.refresh_growth >= 0.0,
            "communities.refresh_growth",
            "a fraction >= 0",
            c.refresh_growth,
        )?;
        check(
            c.refresh_interval >= 1,
            "communities.refresh_interval",
            "at least 1",
            c.refresh_interval as f64,
        )?;
        check(e.max_steps >= 1, "episode.max_steps", "at least 1", e.max_steps as f64)?;
        check(
            e.speed_mps.is_finite() && e.speed_mps > 0.0,
            "episode.speed_mps",
            "positive",
            e.speed_mps,
        )?;
        check(
            e.scan_spacing_m.is_finite() && e.scan_spacing_m >= 0.05,
            "episode.scan_spacing_m",
            "at least 0.05 metres",
            e.scan_spacing_m,
        )?;
        check(
            e.complete_coverage > 0.0 && e.complete_coverage <= 1.0,
            "episode.complete_coverage",
            "in (0, 1]",
            e.complete_coverage,
        )?;
        let (t, d) = (&file.planner.tare, &file.planner.dsvp);
        for (key, v) in [
            ("planner.tare.horizon_m", t.horizon_m),
            ("planner.tare.cell_m", t.cell_m),
            ("planner.dsvp.horizon_m", d.horizon_m),
        ] {
            check(
                v.is_finite() && (1.0..=1000.0).contains(&v),
                key,
                "between 1 and 1000 metres",
                v,
            )?;
        }
        check(
            (1..=10_000).contains(&t.min_cover_points),
            "planner.tare.min_cover_points",
            "between 1 and 10000",
            t.min_cover_points as f64,
        )?;
        check(
            (1..=100_000).contains(&d.rrt_samples),
            "planner.dsvp.rrt_samples",
            "between 1 and 100000",
            d.rrt_samples as f64,
        )?;
        check(
            d.rrt_step_m.is_finite() && d.rrt_step_m >= 0.1 && d.rrt_step_m <= d.horizon_m,
            "planner.dsvp.rrt_step_m",
            "at least 0.1 metres and at most planner.dsvp.horizon_m",
            d.rrt_step_m,
        )?;
        Ok(AgentConfig {
            node_resolution_m: g.node_resolution_m,
            utility_range_m: g.utility_range_m,
            min_utility: g.min_utility,
            frontier_block_cells: g.frontier_block_cells,
            communities: GlobalGraphConfig {
                top_k: c.top_k,
                seed: c.seed,
                refresh_growth: c.refresh_growth,
                refresh_interval: c.refresh_interval,
            },
            guidance: GuidanceConfig {
                stale_ms: file.guidance.stale_ms,
                stale_decisions: file.guidance.stale_decisions,
            },
            sim: SimConfig {
                lidar: LidarConfig { range_m: s.range_m, angle_step_deg: s.angle_step_deg },
                speed_mps: e.speed_mps,
                scan_spacing_m: e.scan_spacing_m,
            },
            max_steps: e.max_steps,
            complete_coverage: e.complete_coverage,
            planner: PlannerParams {
                tare: TareParams {
                    horizon_m: t.horizon_m,
                    cell_m: t.cell_m,
                    min_cover_points: t.min_cover_points,
                },
                dsvp: DsvpParams {
                    horizon_m: d.horizon_m,
                    rrt_samples: d.rrt_samples,
                    rrt_step_m: d.rrt_step_m,
                    seed: d.seed,
                },
            },
        })
    }

    /// Lattice stride in cells of size `cell_m` (at least 1).
    pub fn stride_cells(&self, cell_m: f64) -> u32 {
        (self.node_resolution_m / cell_m).round().max(1.0) as u32
    }
}

/// Deep-merges `over` into `base`; a key `over` has that `base` lacks is an error.
fn merge(
    base: &mut toml::Table,
    over: toml::Table,
    prefix: &str,
) -> std::result::Result<(), String> {
    for (k, v) in over {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o, &key)?,
            (Some(toml::Value::Table(_)), _) => return Err(format!("{key} must be a table")),
            (Some(slot), v) => *slot = v,
            (None, _) => return Err(format!("unknown key {key}")),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_are_valid() {
        for b in [ConfigBase::Indoor, ConfigBase::Forest, ConfigBase::Warehouse, ConfigBase::Map] {
            let c = AgentConfig::embedded(b).unwrap();
            assert!(c.node_resolution_m >= 0.4);
            // `PlannerKind::build` uses the built-in parameters: they must be the embedded ones.
            assert_eq!(c.planner, PlannerParams::default(), "{b:?}");
        }
    }

    #[test]
    fn overrides_apply_and_bad_values_name_the_key() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("my.toml");
        std::fs::write(&p, "[graph]\nnode_resolution_m = 2.0\n").unwrap();
        let c = AgentConfig::load(ConfigBase::Indoor, Some(&p)).unwrap();
        assert_eq!(c.node_resolution_m, 2.0);
        assert_eq!(c.stride_cells(0.4), 5);
        let cases = [
            ("[graph]\nnode_resolution_m = -1.0\n", "graph.node_resolution_m must be"),
            ("[graph]\nnode_resolution_m = \"big\"\n", "invalid type"),
            ("[graph]\nnode_res = 1.0\n", "unknown key graph.node_res"),
            (
                "[sensor]\nrange_m = 4.0\n",
                "graph.utility_range_m must be positive and at most sensor.range_m",
            ),
            ("[episode]\ncomplete_coverage = 1.5\n", "episode.complete_coverage"),
            ("[planner.tare]\nhorizon_m = 0.0\n", "planner.tare.horizon_m must be"),
            ("[planner.dsvp]\nrrt_step_m = 50.0\n", "planner.dsvp.rrt_step_m must be"),
            ("[planner.dsvp]\nbranches = 3\n", "unknown key planner.dsvp.branches"),
            ("[graph\n", "my.toml"),
            ("graph = 3\n", "graph must be a table"),
        ];
        for (text, want) in cases {
            std::fs::write(&p, text).unwrap();
            let e = AgentConfig::load(ConfigBase::Indoor, Some(&p)).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("my.toml"), "expected {want:?} in {e:?}");
        }
        let e = AgentConfig::load(ConfigBase::Indoor, Some(&dir.path().join("nope.toml")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("nope.toml"), "{e}");
    }
}
