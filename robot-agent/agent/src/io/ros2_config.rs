//! The `[ros2]` table: domain, namespace, node name, distro, topics, frames, pose source and
//! timing of the ROS 2 face. The defaults are the embedded `configs/ros2.toml` (every key
//! commented there); a file given with `--ros2-config` overrides any of them, and
//! `ROS_DOMAIN_ID` overrides the domain.

use crate::error::{Error, Result};
use fare_ros2::msg::Distro;
use fare_ros2::{NodeConfig, TfFrames, names};
use serde::Deserialize;
use std::path::Path;

/// The shipped defaults.
pub const DEFAULT_TOML: &str = include_str!("../../../../configs/ros2.toml");

/// Largest `--ros2-config` file read, bytes.
const MAX_FILE_BYTES: u64 = 256 * 1024;

/// Where the robot pose comes from (`pose_source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PoseSource {
    /// `frames.map` ← `frames.base` composed from `/tf` and `/tf_static`.
    Tf,
    /// `nav_msgs/Odometry` on `topics.pose`.
    Odometry,
    /// `geometry_msgs/PoseWithCovarianceStamped` on `topics.pose`.
    Pose,
}

/// Topic names, relative (resolved under the namespace) unless they start with `/`.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Topics {
    /// The occupancy grid.
    pub map: String,
    /// Dynamic transforms.
    pub tf: String,
    /// Static transforms.
    pub tf_static: String,
    /// The pose topic when `pose_source` is not `tf`.
    pub pose: String,
    /// Goals for Nav2.
    pub goal: String,
    /// The global belief graph as markers.
    pub graph_markers: String,
    /// The planned path.
    pub path: String,
    /// The status line.
    pub status: String,
}

/// Frame names.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frames {
    /// The global frame.
    pub map: String,
    /// The odometry frame.
    pub odom: String,
    /// The robot's body.
    pub base: String,
}

/// The `[ros2]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2Config {
    /// `ROS_DOMAIN_ID`, 0–232.
    pub domain_id: u32,
    /// Node namespace.
    pub namespace: String,
    /// Node name.
    pub node_name: String,
    /// Key format.
    pub distro: Distro,
    /// Where the pose comes from.
    pub pose_source: PoseSource,
    /// Largest age of a moving transform behind the newest one on `/tf`, seconds.
    pub max_pose_age_s: f64,
    /// Decide again after this long without a new map or pose, seconds.
    pub replan_period_s: f64,
    /// Topic names.
    pub topics: Topics,
    /// Frame names.
    pub frames: Frames,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    ros2: toml::Table,
}

fn parse(text: &str, source_name: &str) -> Result<toml::Table> {
    let table: toml::Table = text
        .parse()
        .map_err(|source| Error::ConfigParse { source_name: source_name.into(), source })?;
    let file: File = toml::Value::Table(table)
        .try_into()
        .map_err(|source| Error::ConfigParse { source_name: source_name.into(), source })?;
    Ok(file.ros2)
}

impl Ros2Config {
    /// The embedded defaults with `user`'s keys on top, then `ROS_DOMAIN_ID` (when set).
    ///
    /// # Errors
    /// An unreadable file, TOML of the wrong shape, an unknown key, a value out of range, or
    /// a `ROS_DOMAIN_ID` that is not a domain id.
    pub fn load(user: Option<&Path>) -> Result<Self> {
        let mut table = parse(DEFAULT_TOML, "configs/ros2.toml (embedded)")?;
        let mut source = "configs/ros2.toml (embedded)".to_string();
        if let Some(path) = user {
            source = path.display().to_string();
            let text = fare_protocol::input::read_text(path, MAX_FILE_BYTES)?;
            fare_protocol::config_file::overlay(&mut table, parse(&text, &source)?, "ros2.")
                .map_err(|e| Error::config(&source, e))?;
        }
        let env = fare_ros2::node::domain_id_from_env().map_err(|e| Error::ConfigValue {
            source_name: "environment".into(),
            key: "ROS_DOMAIN_ID".into(),
            problem: e.to_string(),
        })?;
        Self::from_table(table, &source, env)
    }

    fn from_table(table: toml::Table, source: &str, env_domain: Option<u32>) -> Result<Self> {
        let mut cfg: Ros2Config =
            fare_protocol::config_file::from_table(table).map_err(|e| Error::config(source, e))?;
        if let Some(id) = env_domain {
            cfg.domain_id = id;
        }
        cfg.check(source)?;
        Ok(cfg)
    }

    fn check(&self, source: &str) -> Result<()> {
        let bad = |key: &str, problem: String| Error::ConfigValue {
            source_name: source.into(),
            key: format!("ros2.{key}"),
            problem,
        };
        names::check_domain_id(self.domain_id).map_err(|e| bad("domain_id", e.to_string()))?;
        names::check_namespace(&self.namespace).map_err(|e| bad("namespace", e.to_string()))?;
        names::check_node_name(&self.node_name).map_err(|e| bad("node_name", e.to_string()))?;
        for (key, v) in
            [("max_pose_age_s", self.max_pose_age_s), ("replan_period_s", self.replan_period_s)]
        {
            // a Duration is made of it: bounded, so that cannot overflow
            if !(v.is_finite() && v > 0.0 && v <= 86_400.0) {
                let problem = format!("must be more than 0 and at most 86400 seconds, got {v}");
                return Err(bad(key, problem));
            }
        }
        let t = &self.topics;
        for (key, topic) in [
            ("map", &t.map),
            ("tf", &t.tf),
            ("tf_static", &t.tf_static),
            ("pose", &t.pose),
            ("goal", &t.goal),
            ("graph_markers", &t.graph_markers),
            ("path", &t.path),
            ("status", &t.status),
        ] {
            names::resolve_topic(&self.namespace, &self.node_name, topic)
                .map_err(|e| bad(&format!("topics.{key}"), e.to_string()))?;
        }
        let f = &self.frames;
        for (key, frame) in [("map", &f.map), ("odom", &f.odom), ("base", &f.base)] {
            let name = fare_ros2::frame_name(frame);
            if name.is_empty() || name.contains(char::is_whitespace) {
                return Err(bad(
                    &format!("frames.{key}"),
                    format!("{frame:?} is not a frame name"),
                ));
            }
        }
        Ok(())
    }

    /// The node this configuration declares, named `node_name`.
    pub fn node(&self) -> NodeConfig {
        self.node_named(&self.node_name)
    }

    /// The node of this configuration under another name (`sim` plays the robot as
    /// `fare_sim`).
    pub fn node_named(&self, name: &str) -> NodeConfig {
        NodeConfig {
            domain_id: self.domain_id,
            namespace: self.namespace.clone(),
            name: name.into(),
            enclave: "/".into(),
            distro: self.distro,
        }
    }

    /// The frames the robot pose is resolved through.
    pub fn tf_frames(&self) -> TfFrames {
        TfFrames {
            map: self.frames.map.clone(),
            odom: self.frames.odom.clone(),
            base: self.frames.base.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_text(text: &str, env: Option<u32>) -> Result<Ros2Config> {
        let mut table = parse(DEFAULT_TOML, "default")?;
        fare_protocol::config_file::overlay(&mut table, parse(text, "user")?, "ros2.")
            .map_err(|e| Error::config("user", e))?;
        Ros2Config::from_table(table, "user", env)
    }

    #[test]
    fn the_shipped_defaults_load() {
        let c = load_text("[ros2]", None).unwrap();
        assert_eq!((c.domain_id, c.node_name.as_str()), (0, "fare_agent"));
        assert_eq!(c.distro, Distro::Jazzy);
        assert_eq!(c.pose_source, PoseSource::Tf);
        assert_eq!(c.topics.goal, "goal_pose");
        assert_eq!(c.tf_frames(), TfFrames::default());
    }

    #[test]
    fn a_file_overrides_keys_and_the_environment_the_domain() {
        let c = load_text(
            "[ros2]\ndomain_id = 7\ndistro = \"humble\"\nnamespace = \"/robot1\"\n[ros2.frames]\nbase = \"base_footprint\"\n",
            None,
        )
        .unwrap();
        assert_eq!(
            (c.domain_id, c.distro, c.frames.base.as_str()),
            (7, Distro::Humble, "base_footprint")
        );
        assert_eq!(c.node().namespace, "/robot1");
        assert_eq!(load_text("[ros2]\ndomain_id = 7\n", Some(42)).unwrap().domain_id, 42);
    }

    #[test]
    fn bad_values_name_their_key() {
        for (text, key) in [
            ("[ros2]\ndomain_id = 300\n", "ros2.domain_id"),
            ("[ros2]\nnode_name = \"bad name\"\n", "ros2.node_name"),
            ("[ros2]\nmax_pose_age_s = -1.0\n", "ros2.max_pose_age_s"),
            ("[ros2]\nreplan_period_s = 1e300\n", "ros2.replan_period_s must be more than 0"),
            ("[ros2.topics]\ngoal = \"goal//pose\"\n", "ros2.topics.goal"),
            ("[ros2.frames]\nmap = \"\"\n", "ros2.frames.map"),
        ] {
            let e = load_text(text, None).unwrap_err().to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        let e = load_text("[ros2]\ndomian_id = 1\n", None).unwrap_err().to_string();
        assert!(e.contains("unknown key ros2.domian_id"), "{e}");
        assert!(load_text("[ros2]\ndistro = \"rolling\"\n", None).is_err());
        assert!(load_text("[ros2]\npose_source = \"gps\"\n", None).is_err());
    }
}
