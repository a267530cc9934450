//! Planner configuration: embedded TOML defaults per environment, optional user overrides,
//! validated once into [`AgentConfig`].
//!
//! Two stages, as in ripgrep's flags: [`ConfigFile`] mirrors the file (unknown keys are
//! errors), [`AgentConfig`] holds checked values with units resolved.

use crate::communities::GlobalGraphConfig;
use crate::error::{Error, Result};
use crate::guidance::GuidanceConfig;
use crate::planner::PlannerParams;
use fare_protocol::config_file;
use fare_sim::generate::WorldKind;
use fare_sim::{LidarConfig, RobotBody, SimConfig};
use serde::Deserialize;
use std::path::Path;

/// Largest planner or training TOML a user may name, bytes.
pub const MAX_CONFIG_BYTES: u64 = fare_protocol::input::MIB;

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

impl From<WorldKind> for ConfigBase {
    /// The embedded default for a generated world of `kind`.
    fn from(kind: WorldKind) -> Self {
        match kind {
            WorldKind::Indoor => ConfigBase::Indoor,
            WorldKind::Forest => ConfigBase::Forest,
            WorldKind::Warehouse => ConfigBase::Warehouse,
        }
    }
}

impl ConfigBase {
    /// The embedded default for a world made by the generator of `kind`, or for a map file
    /// (`None`).
    pub fn for_world(kind: Option<WorldKind>) -> Self {
        kind.map_or(ConfigBase::Map, ConfigBase::from)
    }

    fn text(self) -> (&'static str, &'static str) {
        match self {
            ConfigBase::Indoor => {
                ("embedded indoor.toml", include_str!("../../../configs/planner/indoor.toml"))
            }
            ConfigBase::Forest => {
                ("embedded forest.toml", include_str!("../../../configs/planner/forest.toml"))
            }
            ConfigBase::Warehouse => {
                ("embedded warehouse.toml", include_str!("../../../configs/planner/warehouse.toml"))
            }
            ConfigBase::Map => {
                ("embedded map.toml", include_str!("../../../configs/planner/map.toml"))
            }
        }
    }
}

/// The file as written. Sections that are one component's parameters deserialise straight
/// into that component's type; the others are split over [`AgentConfig`] below.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// `[graph]`.
    pub graph: GraphSection,
    /// `[communities]`.
    pub communities: GlobalGraphConfig,
    /// `[guidance]`.
    pub guidance: GuidanceConfig,
    /// `[sensor]`.
    pub sensor: SensorSection,
    /// `[episode]`.
    pub episode: EpisodeSection,
    /// `[planner.*]`.
    pub planner: PlannerParams,
}

/// `[graph]` of the config file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphSection {
    /// Lattice spacing, metres.
    pub node_resolution_m: f64,
    /// Utility range, metres.
    pub utility_range_m: f64,
    /// Counts at or below this are 0 while a reachable node sees more
    /// ([`Utility::sweep_if_exhausted`](crate::graph::Utility::sweep_if_exhausted)).
    pub min_utility: u32,
    /// Frontier down-sampling block, cells.
    pub frontier_block_cells: u32,
    /// Radius of the robot's body, metres.
    pub robot_radius_m: f64,
    /// Planning cell of map files and `run`'s incoming grids, metres.
    pub map_cell_m: f64,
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
    /// Decision cap, at least.
    pub max_steps: u32,
    /// Decisions allowed per square metre of the map's free area, when that is more than
    /// `max_steps`.
    pub max_steps_per_m2: f64,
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
    /// Counts at or below this are 0 while a reachable node sees more
    /// ([`Utility::sweep_if_exhausted`](crate::graph::Utility::sweep_if_exhausted)).
    pub min_utility: u32,
    /// Frontier down-sampling block, cells.
    pub frontier_block_cells: u32,
    /// Planning cell that map files and `run`'s incoming grids are pooled to, metres (the
    /// robot's body is `sim.body`).
    pub map_cell_m: f64,
    /// Global belief graph construction and refresh.
    pub communities: GlobalGraphConfig,
    /// When a reasoner path may be followed.
    pub guidance: GuidanceConfig,
    /// The robot's body (footprint, sensor) and the simulator's motion (speed, scan
    /// spacing).
    pub sim: SimConfig,
    /// Decision cap: a failure guard, not a budget ([`AgentConfig::cap_for`] raises it for a
    /// large map).
    pub max_steps: u32,
    /// Decisions allowed per m² of free area (`episode.max_steps_per_m2`).
    pub max_steps_per_m2: f64,
    /// Coverage that ends an episode as complete, 0–1.
    pub complete_coverage: f64,
    /// Parameters of the planners that have any.
    pub planner: PlannerParams,
}

/// Range checks of one configuration, each naming its key; the first failure is the error.
struct Checks<'a> {
    source_name: &'a str,
}

impl Checks<'_> {
    /// `Ok` when `ok`, else `key must be {want}, got {got}`.
    fn check(&self, ok: bool, key: &str, want: &str, got: f64) -> Result<()> {
        if ok {
            return Ok(());
        }
        Err(Error::ConfigValue {
            source_name: self.source_name.into(),
            key: key.into(),
            problem: format!("must be {want}, got {got}"),
        })
    }

    /// `v` is finite and within `lo..=hi`.
    fn within(&self, v: f64, lo: f64, hi: f64, key: &str, want: &str) -> Result<()> {
        self.check(v.is_finite() && (lo..=hi).contains(&v), key, want, v)
    }
}

impl ConfigFile {
    /// Checks every range and relation between keys.
    fn check(&self, source_name: &str) -> Result<()> {
        let c = Checks { source_name };
        self.check_graph_and_sensor(&c)?;
        self.check_communities(&c)?;
        self.check_episode(&c)?;
        self.check_planners(&c)
    }

    fn check_graph_and_sensor(&self, c: &Checks<'_>) -> Result<()> {
        let (g, s) = (&self.graph, &self.sensor);
        let res = "graph.node_resolution_m";
        c.within(g.node_resolution_m, 0.1, 10.0, res, "between 0.1 and 10 metres")?;
        c.within(g.robot_radius_m, 0.0, 5.0, "graph.robot_radius_m", "between 0 and 5 metres")?;
        c.within(g.map_cell_m, 0.05, 5.0, "graph.map_cell_m", "between 0.05 and 5 metres")?;
        let in_range = |v: f64, max: f64| v.is_finite() && v > 0.0 && v <= max;
        c.check(in_range(s.range_m, 100.0), "sensor.range_m", "in (0, 100] metres", s.range_m)?;
        // The beams per scan (360 / step) bound every scan's time: 3600 at most.
        let step = s.angle_step_deg;
        c.within(step, 0.1, 10.0, "sensor.angle_step_deg", "between 0.1 and 10 degrees")?;
        c.check(
            g.utility_range_m.is_finite()
                && g.utility_range_m > 0.0
                && g.utility_range_m <= s.range_m,
            "graph.utility_range_m",
            "positive and at most sensor.range_m",
            g.utility_range_m,
        )?;
        c.check(
            g.min_utility <= 10_000,
            "graph.min_utility",
            "between 0 and 10000",
            f64::from(g.min_utility),
        )?;
        c.check(
            (1..=16).contains(&g.frontier_block_cells),
            "graph.frontier_block_cells",
            "between 1 and 16",
            f64::from(g.frontier_block_cells),
        )
    }

    fn check_communities(&self, c: &Checks<'_>) -> Result<()> {
        let k = &self.communities;
        c.check(
            (1..=256).contains(&k.top_k),
            "communities.top_k",
            "between 1 and 256",
            k.top_k as f64,
        )?;
        let growth = k.refresh_growth;
        c.within(growth, 0.0, 100.0, "communities.refresh_growth", "a fraction between 0 and 100")?;
        c.check(
            (1..=1_000_000).contains(&k.refresh_interval),
            "communities.refresh_interval",
            "between 1 and 1000000",
            f64::from(k.refresh_interval),
        )?;
        c.check(
            k.incremental_from >= 1,
            "communities.incremental_from",
            "at least 1 viewpoint",
            k.incremental_from as f64,
        )?;
        let gd = &self.guidance;
        c.check(
            (1..=86_400_000).contains(&gd.stale_ms),
            "guidance.stale_ms",
            "between 1 and 86400000 milliseconds",
            gd.stale_ms as f64,
        )?;
        c.check(
            (1..=1_000_000).contains(&gd.stale_decisions),
            "guidance.stale_decisions",
            "between 1 and 1000000",
            gd.stale_decisions as f64,
        )
    }

    fn check_episode(&self, c: &Checks<'_>) -> Result<()> {
        let e = &self.episode;
        c.check(
            (1..=1_000_000).contains(&e.max_steps),
            "episode.max_steps",
            "between 1 and 1000000",
            f64::from(e.max_steps),
        )?;
        c.within(
            e.max_steps_per_m2,
            0.0,
            100.0,
            "episode.max_steps_per_m2",
            "between 0 and 100 decisions per square metre",
        )?;
        c.within(e.speed_mps, 0.01, 100.0, "episode.speed_mps", "between 0.01 and 100 m/s")?;
        let spacing = e.scan_spacing_m;
        c.within(spacing, 0.05, 100.0, "episode.scan_spacing_m", "between 0.05 and 100 metres")?;
        c.check(
            e.complete_coverage > 0.0 && e.complete_coverage <= 1.0,
            "episode.complete_coverage",
            "in (0, 1]",
            e.complete_coverage,
        )
    }

    fn check_planners(&self, c: &Checks<'_>) -> Result<()> {
        let (t, d) = (&self.planner.tare, &self.planner.dsvp);
        for (key, v) in [
            ("planner.tare.horizon_m", t.horizon_m),
            ("planner.tare.cell_m", t.cell_m),
            ("planner.dsvp.horizon_m", d.horizon_m),
        ] {
            c.within(v, 1.0, 1000.0, key, "between 1 and 1000 metres")?;
        }
        c.check(
            (1..=10_000).contains(&t.min_cover_points),
            "planner.tare.min_cover_points",
            "between 1 and 10000",
            t.min_cover_points as f64,
        )?;
        c.within(t.switch_margin, 0.0, 1.0, "planner.tare.switch_margin", "between 0 and 1")?;
        for (key, v) in [
            ("planner.tare.cover_samples", t.cover_samples),
            ("planner.tare.cover_top_k", t.cover_top_k),
        ] {
            c.check((1..=100).contains(&v), key, "between 1 and 100", v as f64)?;
        }
        c.check(
            (1..=100_000).contains(&d.rrt_samples),
            "planner.dsvp.rrt_samples",
            "between 1 and 100000",
            d.rrt_samples as f64,
        )?;
        c.check(
            d.rrt_step_m.is_finite() && d.rrt_step_m >= 0.1 && d.rrt_step_m <= d.horizon_m,
            "planner.dsvp.rrt_step_m",
            "at least 0.1 metres and at most planner.dsvp.horizon_m",
            d.rrt_step_m,
        )?;
        c.within(d.frontier_bias, 0.0, 1.0, "planner.dsvp.frontier_bias", "between 0 and 1")?;
        c.within(d.direction_coeff, 0.0, 100.0, "planner.dsvp.direction_coeff", "between 0 and 100")
    }

    /// The checked values, with units resolved into the components' parameters.
    fn into_config(self) -> AgentConfig {
        let (g, s, e) = (self.graph, self.sensor, self.episode);
        AgentConfig {
            node_resolution_m: g.node_resolution_m,
            utility_range_m: g.utility_range_m,
            min_utility: g.min_utility,
            frontier_block_cells: g.frontier_block_cells,
            map_cell_m: g.map_cell_m,
            communities: self.communities,
            guidance: self.guidance,
            sim: SimConfig {
                body: RobotBody {
                    radius_m: g.robot_radius_m,
                    lidar: LidarConfig { range_m: s.range_m, angle_step_deg: s.angle_step_deg },
                },
                speed_mps: e.speed_mps,
                scan_spacing_m: e.scan_spacing_m,
            },
            max_steps: e.max_steps,
            max_steps_per_m2: e.max_steps_per_m2,
            complete_coverage: e.complete_coverage,
            planner: self.planner,
        }
    }
}

/// TOML text as a table; `source_name` names it in errors.
fn parse_table(text: &str, source_name: &str) -> Result<toml::Table> {
    text.parse().map_err(|source| Error::ConfigParse { source_name: source_name.into(), source })
}

impl AgentConfig {
    /// The decision cap for a map with `free_m2` of free area: `max_steps`, or
    /// `max_steps_per_m2` per square metre when that is more (a campus is not cut off where a
    /// building would be done; the cap stays a failure when hit).
    pub fn cap_for(&self, free_m2: f64) -> u32 {
        let by_area = (self.max_steps_per_m2 * free_m2.max(0.0)).ceil().min(f64::from(u32::MAX));
        self.max_steps.max(by_area as u32)
    }

    /// The embedded default for `base`.
    pub fn embedded(base: ConfigBase) -> Result<Self> {
        Self::load(base, None)
    }

    /// The embedded default for `base` with the keys of `user` (a TOML file) on top.
    pub fn load(base: ConfigBase, user: Option<&Path>) -> Result<Self> {
        let (name, text) = base.text();
        let mut table = parse_table(text, name)?;
        let mut source_name = name.to_string();
        if let Some(path) = user {
            source_name = path.display().to_string();
            let text = fare_protocol::input::read_text(path, MAX_CONFIG_BYTES)?;
            config_file::overlay(&mut table, parse_table(&text, &source_name)?, "")
                .map_err(|e| Error::config(&source_name, e))?;
        }
        Self::from_table(table, &source_name)
    }

    /// Parses and checks a complete configuration from TOML text.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        Self::from_table(parse_table(text, source_name)?, source_name)
    }

    fn from_table(table: toml::Table, source_name: &str) -> Result<Self> {
        let file: ConfigFile =
            config_file::from_table(table).map_err(|e| Error::config(source_name, e))?;
        file.check(source_name)?;
        Ok(file.into_config())
    }

    /// Lattice stride in cells of size `cell_m` (at least 1).
    pub fn stride_cells(&self, cell_m: f64) -> u32 {
        (self.node_resolution_m / cell_m).round().max(1.0) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_decision_cap_grows_with_the_free_area_beyond_max_steps() {
        let c = AgentConfig::embedded(ConfigBase::Indoor).unwrap();
        assert_eq!((c.max_steps, c.max_steps_per_m2), (4000, 0.5));
        // An 80 x 60 m building keeps the floor; a 400 x 300 m campus does not.
        assert_eq!(c.cap_for(80.0 * 60.0), 4000);
        assert_eq!(c.cap_for(400.0 * 300.0), 60_000);
        assert_eq!(c.cap_for(-1.0), 4000);
        let none = AgentConfig { max_steps_per_m2: 0.0, ..c };
        assert_eq!(none.cap_for(1e9), 4000);
    }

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
            (
                "[graph]\nnode_resolution_m = \"big\"\n",
                "graph.node_resolution_m is not valid: invalid type",
            ),
            // every key has a bounded range, and it is named
            ("[sensor]\nangle_step_deg = 0.0001\n", "sensor.angle_step_deg must be between 0.1"),
            ("[sensor]\nangle_step_deg = nan\n", "sensor.angle_step_deg must be"),
            ("[episode]\nspeed_mps = 1e-300\n", "episode.speed_mps must be between 0.01"),
            ("[episode]\nscan_spacing_m = inf\n", "episode.scan_spacing_m must be"),
            ("[episode]\nmax_steps = 0\n", "episode.max_steps must be between 1"),
            ("[episode]\nmax_steps = -1\n", "episode.max_steps is not valid"),
            ("[episode]\nmax_steps_per_m2 = -0.5\n", "episode.max_steps_per_m2 must be between 0"),
            ("[episode]\ncomplete_coverage = nan\n", "episode.complete_coverage"),
            ("[communities]\nrefresh_growth = 1e300\n", "communities.refresh_growth must be"),
            ("[communities]\ntop_k = 1.5\n", "communities.top_k is not valid"),
            ("[guidance]\nstale_ms = 0\n", "guidance.stale_ms must be between 1"),
            ("[graph]\nmin_utility = 4000000000\n", "graph.min_utility must be"),
            ("[graph]\nnode_res = 1.0\n", "unknown key graph.node_res"),
            (
                "[sensor]\nrange_m = 4.0\n",
                "graph.utility_range_m must be positive and at most sensor.range_m",
            ),
            ("[episode]\ncomplete_coverage = 1.5\n", "episode.complete_coverage"),
            ("[planner.tare]\nhorizon_m = 0.0\n", "planner.tare.horizon_m must be"),
            ("[planner.tare]\ncover_samples = 0\n", "planner.tare.cover_samples must be"),
            ("[planner.dsvp]\nrrt_step_m = 50.0\n", "planner.dsvp.rrt_step_m must be"),
            ("[planner.dsvp]\nbranches = 3\n", "unknown key planner.dsvp.branches"),
            ("[planner.dsvp]\nfrontier_bias = 1.5\n", "planner.dsvp.frontier_bias must be"),
            ("[planner.dsvp]\nrelocation = \"nearest\"\n", "planner.dsvp.relocation is not valid"),
            ("[planner.tare]\nswitch_margin = -0.1\n", "planner.tare.switch_margin must be"),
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

    /// a config that is a device or a FIFO is refused before it is opened.
    #[cfg(unix)]
    #[test]
    fn special_files_are_refused_without_reading() {
        let e = AgentConfig::load(ConfigBase::Indoor, Some(Path::new("/dev/zero"))).unwrap_err();
        assert!(e.to_string().contains("/dev/zero: not a regular file"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("cfg.toml");
        if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
            let e = AgentConfig::load(ConfigBase::Indoor, Some(&fifo)).unwrap_err().to_string();
            assert!(e.contains("cfg.toml: not a regular file (it is a FIFO)"), "{e}");
        }
    }
}
