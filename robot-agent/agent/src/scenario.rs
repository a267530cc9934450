//! Scenarios: the world an episode runs in and the agent configuration for it, from a plain
//! spec — a generated world (kind, size, seed) or a map file — with optional overrides (a
//! planner TOML, a decision cap).
//!
//! This is the one place that turns a world's name into a world and picks the embedded
//! planner defaults for it (by what the world is, [`World::kind`]): `explore`, `graph`,
//! `bench`, `train` and the `sim` binary all come through here.

use crate::config::{AgentConfig, ConfigBase};
use crate::error::{Error, Result};
use fare_sim::generate::{WorldKind, WorldSize, generate};
use fare_sim::{MapOptions, Point2, World};
use std::fmt;
use std::path::{Path, PathBuf};

/// Where a world comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum WorldSource {
    /// A procedural world: the same kind, size and seed give the same world everywhere.
    Generated {
        /// Which generator.
        kind: WorldKind,
        /// How large.
        size: WorldSize,
        /// The generator's seed.
        seed: u64,
    },
    /// A map file: `.yaml`/`.yml` (ROS map_server) or `.png` (DungeonMaps).
    MapFile(PathBuf),
}

impl WorldSource {
    /// The world named `name` — `indoor`, `forest`, `warehouse`, or the path of an existing
    /// map file — with `size` and `seed` for a generated one.
    ///
    /// # Errors
    /// [`Error::UnknownWorld`] when `name` is neither.
    pub fn parse(name: &str, size: WorldSize, seed: u64) -> Result<Self> {
        if let Ok(kind) = name.parse::<WorldKind>() {
            return Ok(Self::Generated { kind, size, seed });
        }
        let path = Path::new(name);
        if !path.exists() {
            return Err(Error::UnknownWorld { name: name.into() });
        }
        Ok(Self::MapFile(path.into()))
    }

    /// Generates or reads the world (a map file with the default [`MapOptions`]).
    ///
    /// # Errors
    /// [`Error::Sim`] when the map file cannot be read or the world not be generated.
    pub fn build(&self) -> Result<World> {
        self.build_with(&MapOptions::default())
    }

    /// Generates the world, or reads the map file pooled and checked as `opts` says.
    ///
    /// # Errors
    /// [`Error::Sim`] when the map file cannot be read or the world not be generated.
    pub fn build_with(&self, opts: &MapOptions) -> Result<World> {
        Ok(match self {
            Self::Generated { kind, size, seed } => generate(*kind, *size, *seed)?,
            Self::MapFile(path) => World::from_path(path, opts)?,
        })
    }

    /// The embedded planner defaults for this world ([`ConfigBase::for_world`]).
    pub fn config_base(&self) -> ConfigBase {
        match self {
            Self::Generated { kind, .. } => ConfigBase::from(*kind),
            Self::MapFile(_) => ConfigBase::Map,
        }
    }

    /// The seed a run on this world reports: the generator's, 0 for a map file.
    pub fn seed(&self) -> u64 {
        match self {
            Self::Generated { seed, .. } => *seed,
            Self::MapFile(_) => 0,
        }
    }

    /// Whether this is a DungeonMaps PNG (whose distances are also given in pixels).
    pub fn is_dungeon_png(&self) -> bool {
        match self {
            Self::Generated { .. } => false,
            Self::MapFile(path) => path
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| e.eq_ignore_ascii_case("png")),
        }
    }
}

impl fmt::Display for WorldSource {
    /// The kind's name, or the map file's path as given.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Generated { kind, .. } => f.write_str(kind.name()),
            Self::MapFile(path) => write!(f, "{}", path.display()),
        }
    }
}

/// A scenario as asked for: the world, and what to change in its embedded planner defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSpec {
    /// The world.
    pub world: WorldSource,
    /// A planner TOML whose keys override the embedded defaults for this kind of world.
    pub config: Option<PathBuf>,
    /// Override of `episode.max_steps` (at least 1).
    pub max_steps: Option<u32>,
    /// Start position for a map file (`--start X,Y`, metres, map frame), overriding the
    /// map's own.
    pub start: Option<Point2>,
}

/// A world and the agent configuration to explore it with.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The world.
    pub world: World,
    /// The checked configuration: the embedded default for what the world is
    /// ([`ConfigBase::for_world`]), the spec's overrides on top.
    pub config: AgentConfig,
}

impl ScenarioSpec {
    /// `world` with its embedded defaults as they are.
    pub fn new(world: WorldSource) -> Self {
        Self { world, config: None, max_steps: None, start: None }
    }

    /// Builds the world and its configuration.
    ///
    /// # Errors
    /// The world's ([`WorldSource::build`]) or the configuration's ([`AgentConfig::load`]).
    pub fn build(&self) -> Result<Scenario> {
        let mut config = AgentConfig::load(self.world.config_base(), self.config.as_deref())?;
        if self.start.is_some() && !matches!(self.world, WorldSource::MapFile(_)) {
            return Err(Error::StartNeedsMap { world: self.world.to_string() });
        }
        let opts = MapOptions {
            cell_m: config.map_cell_m,
            robot_radius_m: config.sim.body.radius_m,
            start: self.start,
        };
        let world = self.world.build_with(&opts)?;
        config.max_steps = match self.max_steps {
            Some(n) => n.max(1),
            None => config.cap_for(world.grid.free_count() as f64 * world.grid.spec.cell_area_m2()),
        };
        Ok(Scenario { world, config })
    }
}

/// `--start X,Y`: two finite numbers, metres.
///
/// # Errors
/// A message saying what is wrong, for the command line.
pub fn parse_start(s: &str) -> std::result::Result<Point2, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().map_err(|e| format!("{t:?}: {e}")))
        .collect::<std::result::Result<_, _>>()?;
    match v[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok(Point2::new(x, y)),
        _ => Err(format!("expected X,Y in metres (two finite numbers), got {s:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_a_generated_kind_or_an_existing_map_file() {
        let w = WorldSource::parse("forest", WorldSize::Small, 3).unwrap();
        assert_eq!(
            w,
            WorldSource::Generated { kind: WorldKind::Forest, size: WorldSize::Small, seed: 3 }
        );
        assert_eq!((w.to_string().as_str(), w.seed(), w.is_dungeon_png()), ("forest", 3, false));
        let e = WorldSource::parse("jungle", WorldSize::Small, 3).unwrap_err();
        assert!(e.to_string().contains("\"jungle\" is neither a world kind"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("forest.yaml");
        let generated = w.build().unwrap();
        fare_sim::mapfile::ros::save(&generated, &yaml).unwrap();
        let name = yaml.to_str().unwrap();
        let m = WorldSource::parse(name, WorldSize::Small, 3).unwrap();
        assert_eq!((m.to_string().as_str(), m.seed()), (name, 0));
        // A map file named after a generated kind gets the map defaults.
        let s = ScenarioSpec { max_steps: Some(0), ..ScenarioSpec::new(m) }.build().unwrap();
        assert_eq!(s.world.kind, None);
        let map_defaults = AgentConfig::embedded(ConfigBase::Map).unwrap();
        assert_eq!(s.config, AgentConfig { max_steps: 1, ..map_defaults });
        let g = ScenarioSpec::new(w).build().unwrap();
        assert_eq!(g.config, AgentConfig::embedded(ConfigBase::Forest).unwrap());
        assert_eq!(parse_start(" 1.5, -2").unwrap(), Point2::new(1.5, -2.0));
        for bad in ["1", "1,2,3", "a,b", "nan,1", "1,inf"] {
            assert!(parse_start(bad).is_err(), "{bad}");
        }
    }

    /// Runs greedy on `world` saved as a map file with its origin at `origin`.
    fn greedy_on(world: &World, origin: Point2, dir: &Path) -> crate::episode::Episode {
        let mut w = world.clone();
        w.grid.spec.origin = origin;
        w.start = Point2::new(world.start.x + origin.x, world.start.y + origin.y);
        let p = dir.join(format!("at_{}_{}.yaml", origin.x, origin.y));
        fare_sim::mapfile::ros::save(&w, &p).unwrap();
        let s = ScenarioSpec::new(WorldSource::MapFile(p)).build().unwrap();
        let planner = crate::planner::PlannerKind::Greedy.build().unwrap();
        let mut ep = crate::episode::Episode::new(s.world, &s.config, planner);
        ep.run(|_| {}).unwrap();
        ep
    }

    #[test]
    fn the_decision_cap_follows_the_size_of_the_world_unless_one_is_asked_for() {
        let cap = |size: WorldSize, max_steps: Option<u32>| {
            let world = WorldSource::Generated { kind: WorldKind::Forest, size, seed: 1 };
            ScenarioSpec { max_steps, ..ScenarioSpec::new(world) }.build().unwrap().config.max_steps
        };
        assert_eq!(cap(WorldSize::Medium, None), 4000);
        let campus = cap(WorldSize::Custom { width_m: 400.0, height_m: 300.0 }, None);
        assert!((40_000..=60_000).contains(&campus), "{campus}");
        assert_eq!(cap(WorldSize::Custom { width_m: 400.0, height_m: 300.0 }, Some(10)), 10);
    }

    #[test]
    fn the_same_map_at_two_origins_gives_identical_episodes() {
        let world = generate(WorldKind::Indoor, WorldSize::Small, 2).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let a = greedy_on(&world, Point2::new(0.0, 0.0), dir.path());
        // Whole cells away (0.4 m): -308 and +142 cells.
        let b = greedy_on(&world, Point2::new(-123.2, 56.8), dir.path());
        let (ma, mb) = (a.sim.metrics(), b.sim.metrics());
        assert_eq!(ma.steps, mb.steps);
        assert!(
            (ma.distance_m - mb.distance_m).abs() < 1e-6,
            "{} vs {}",
            ma.distance_m,
            mb.distance_m
        );
        let curve = |m: &fare_sim::EpisodeMetrics| -> Vec<f64> {
            m.curve.iter().map(|c| c.coverage).collect()
        };
        assert_eq!(curve(ma), curve(mb));
        assert_eq!(a.done(), b.done());
    }
}
