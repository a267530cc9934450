//! Key expressions, with the robot id in them so that one reasoner serves many robots.
//!
//! Every key is `fare/<robot>/<topic>`. The functions build the key for one robot; they do not
//! check the id, so call [`check_robot_id`] on ids that come from outside first. The `ALL_*`
//! constants are the wildcards a reasoner subscribes to, and [`robot_of`] tells which robot a
//! received key belongs to.

use crate::error::ProtocolError;

/// Longest robot id, in characters.
pub const MAX_ROBOT_ID_LEN: usize = 64;

/// Every robot's global graph, for a reasoner serving many robots.
pub const ALL_GRAPHS: &str = "fare/*/graph";
/// Every robot's environment description.
pub const ALL_ENVS: &str = "fare/*/env";
/// Every robot agent's liveliness token.
pub const ALL_AGENTS_ALIVE: &str = "fare/*/alive/agent";

/// Topics after `fare/<robot>/`, as [`robot_of`] recognises them.
const TOPICS: [&str; 10] = [
    "graph",
    "path",
    "env",
    "status",
    "status/reasoner",
    "map",
    "pose",
    "waypoint",
    "alive/agent",
    "alive/reasoner",
];

/// Robot → reasoner: the robot's pruned global belief graph ([`GlobalGraphMsg`](crate::GlobalGraphMsg)).
pub fn graph(robot: &str) -> String {
    format!("fare/{robot}/graph")
}

/// Reasoner → robot: the global path for robot `robot` ([`GlobalPathMsg`](crate::GlobalPathMsg)).
pub fn path(robot: &str) -> String {
    format!("fare/{robot}/path")
}

/// Robot → reasoner: the environment description ([`EnvironmentMsg`](crate::EnvironmentMsg)).
pub fn env(robot: &str) -> String {
    format!("fare/{robot}/env")
}

/// Robot → anyone: telemetry ([`StatusMsg`](crate::StatusMsg)).
pub fn status(robot: &str) -> String {
    format!("fare/{robot}/status")
}

/// Reasoner → anyone: the reasoner's telemetry for robot `robot`
/// ([`ReasonerStatusMsg`](crate::ReasonerStatusMsg)).
pub fn reasoner_status(robot: &str) -> String {
    format!("fare/{robot}/status/reasoner")
}

/// Hardware adapter → robot agent: occupancy map update ([`MapUpdateMsg`](crate::MapUpdateMsg)).
pub fn map(robot: &str) -> String {
    format!("fare/{robot}/map")
}

/// Hardware adapter → robot agent: the robot's pose ([`PoseMsg`](crate::PoseMsg)).
pub fn pose(robot: &str) -> String {
    format!("fare/{robot}/pose")
}

/// Robot agent → hardware adapter: the next waypoint ([`WaypointMsg`](crate::WaypointMsg)).
pub fn waypoint(robot: &str) -> String {
    format!("fare/{robot}/waypoint")
}

/// Liveliness token the robot agent declares while it runs.
pub fn agent_alive(robot: &str) -> String {
    format!("fare/{robot}/alive/agent")
}

/// Liveliness token the reasoner declares for each robot it serves.
pub fn reasoner_alive(robot: &str) -> String {
    format!("fare/{robot}/alive/reasoner")
}

/// The robot id in `key`, when `key` is one of this module's keys with a valid robot id.
///
/// ```
/// use fare_protocol::keys;
/// assert_eq!(keys::robot_of("fare/r7/graph"), Some("r7"));
/// assert_eq!(keys::robot_of("fare/r7/alive/agent"), Some("r7"));
/// assert_eq!(keys::robot_of("fare/*/graph"), None);
/// assert_eq!(keys::robot_of("fare/r7/unknown"), None);
/// ```
pub fn robot_of(key: &str) -> Option<&str> {
    let rest = key.strip_prefix("fare/")?;
    let (robot, topic) = rest.split_once('/')?;
    (TOPICS.contains(&topic) && check_robot_id(robot).is_ok()).then_some(robot)
}

/// Checks that `id` can stand in a key expression: 1–64 characters of `[A-Za-z0-9_-]`.
///
/// That rules out `/` (a key separator), `*`, `$`, `?` and `#` (wildcards and reserved
/// characters) and anything else that would change a key's meaning.
///
/// # Errors
/// [`ProtocolError::BadRobotId`] when the id breaks the rule.
pub fn check_robot_id(id: &str) -> Result<(), ProtocolError> {
    let ok = (1..=MAX_ROBOT_ID_LEN).contains(&id.len())
        && id.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if ok { Ok(()) } else { Err(ProtocolError::BadRobotId { id: id.to_owned() }) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_carry_the_robot_id() {
        assert_eq!(graph("r7"), "fare/r7/graph");
        assert_eq!(path("r7"), "fare/r7/path");
        assert_eq!(env("r7"), "fare/r7/env");
        assert_eq!(status("r7"), "fare/r7/status");
        assert_eq!(reasoner_status("r7"), "fare/r7/status/reasoner");
        assert_eq!(map("r7"), "fare/r7/map");
        assert_eq!(pose("r7"), "fare/r7/pose");
        assert_eq!(waypoint("r7"), "fare/r7/waypoint");
        assert_eq!(agent_alive("r7"), "fare/r7/alive/agent");
        assert_eq!(reasoner_alive("r7"), "fare/r7/alive/reasoner");
    }

    #[test]
    fn robot_of_inverts_every_key() {
        let builders: [fn(&str) -> String; 10] = [
            graph,
            path,
            env,
            status,
            reasoner_status,
            map,
            pose,
            waypoint,
            agent_alive,
            reasoner_alive,
        ];
        for build in builders {
            assert_eq!(robot_of(&build("robot_1-a")), Some("robot_1-a"));
        }
        for key in [ALL_GRAPHS, ALL_ENVS, ALL_AGENTS_ALIVE, "fare//graph", "fare/r7", "x/r7/graph"]
        {
            assert_eq!(robot_of(key), None, "{key}");
        }
    }

    #[test]
    fn robot_ids_that_break_keys_are_rejected() {
        assert!(check_robot_id("r7").is_ok());
        assert!(check_robot_id(&"a".repeat(64)).is_ok());
        for bad in ["", "a/b", "a*", "$r", "r?", "r#", "r 7", "é", &"a".repeat(65)] {
            assert!(check_robot_id(bad).is_err(), "{bad:?}");
        }
    }
}
