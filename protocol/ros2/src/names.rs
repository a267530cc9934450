//! ROS 2 names: validation of node names, namespaces and topics, and resolution of a topic to
//! its fully qualified name (what rmw_zenoh puts into keys and tokens).
//!
//! Rules (ROS 2 "Topic and Service name mapping" design): tokens of `[A-Za-z0-9_]` separated by
//! `/`, no token starting with a digit, no `__`, no empty token, no trailing `/`. A topic that
//! starts with `/` is absolute and ignores the namespace; `~/x` is private to the node
//! (`<namespace>/<node>/x`); anything else is relative to the namespace. Substitutions (`{…}`)
//! are not supported.

use crate::error::NameError;

/// Highest domain id ROS 2 allows (the DDS port mapping's limit; rmw_zenoh keeps it).
pub const MAX_DOMAIN_ID: u32 = 232;

fn bad(what: &'static str, name: &str, reason: &'static str) -> NameError {
    NameError { what, name: name.to_string(), reason }
}

fn check_token(what: &'static str, full: &str, token: &str) -> Result<(), NameError> {
    if token.is_empty() {
        return Err(bad(what, full, "empty name token (`//`, or a trailing `/`)"));
    }
    if !token.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') {
        return Err(bad(what, full, "only letters, digits, `_` and `/` are allowed"));
    }
    if token.as_bytes()[0].is_ascii_digit() {
        return Err(bad(what, full, "a name token must not start with a digit"));
    }
    if token.contains("__") {
        return Err(bad(what, full, "repeated underscores are not allowed"));
    }
    Ok(())
}

/// Checks a domain id (0–[`MAX_DOMAIN_ID`]).
pub fn check_domain_id(id: u32) -> Result<(), NameError> {
    if id > MAX_DOMAIN_ID {
        return Err(bad("domain id", &id.to_string(), "ROS 2 domain ids are 0..=232"));
    }
    Ok(())
}

/// Checks a node name: one token, e.g. `fare_agent`.
pub fn check_node_name(name: &str) -> Result<(), NameError> {
    if name.contains('/') {
        return Err(bad("node name", name, "a node name has no `/`"));
    }
    check_token("node name", name, name)
}

/// Checks a namespace: `/` or `/`-separated tokens with a leading `/`, e.g. `/robot1`.
pub fn check_namespace(ns: &str) -> Result<(), NameError> {
    if ns == "/" {
        return Ok(());
    }
    let Some(rest) = ns.strip_prefix('/') else {
        return Err(bad("namespace", ns, "a namespace starts with `/`"));
    };
    rest.split('/').try_for_each(|t| check_token("namespace", ns, t))
}

/// Resolves `topic` for node `node` in namespace `ns` to its fully qualified name (leading
/// `/`, no trailing `/`).
///
/// ```
/// use fare_ros2::names::resolve_topic;
/// assert_eq!(resolve_topic("/", "fare_agent", "map").unwrap(), "/map");
/// assert_eq!(resolve_topic("/robot1", "fare_agent", "map").unwrap(), "/robot1/map");
/// assert_eq!(resolve_topic("/robot1", "fare_agent", "/map").unwrap(), "/map");
/// assert_eq!(resolve_topic("/r1", "fare_agent", "~/status").unwrap(), "/r1/fare_agent/status");
/// assert!(resolve_topic("/", "fare_agent", "2map").is_err());
/// ```
pub fn resolve_topic(ns: &str, node: &str, topic: &str) -> Result<String, NameError> {
    check_namespace(ns)?;
    check_node_name(node)?;
    let base = if ns == "/" { "" } else { ns };
    let full = if let Some(abs) = topic.strip_prefix('/') {
        format!("/{abs}")
    } else if topic == "~" {
        format!("{base}/{node}")
    } else if let Some(private) = topic.strip_prefix("~/") {
        format!("{base}/{node}/{private}")
    } else {
        format!("{base}/{topic}")
    };
    if topic.contains('{') || topic.contains('}') {
        return Err(bad("topic", topic, "substitutions ({…}) are not supported"));
    }
    if full == "/" {
        return Err(bad("topic", topic, "a topic needs a name"));
    }
    full[1..].split('/').try_for_each(|t| check_token("topic", topic, t))?;
    Ok(full)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_ros_rules() {
        assert!(check_node_name("fare_agent").is_ok());
        assert!(check_node_name("fare agent").is_err());
        assert!(check_node_name("a/b").is_err());
        assert!(check_node_name("").is_err());
        assert!(check_node_name("a__b").is_err());
        assert!(check_namespace("/").is_ok());
        assert!(check_namespace("/robot1/arm").is_ok());
        assert!(check_namespace("robot1").is_err());
        assert!(check_namespace("/robot1/").is_err());
        assert!(check_domain_id(232).is_ok());
        assert!(check_domain_id(233).is_err());
    }

    #[test]
    fn topics_resolve_against_namespace_and_node() {
        assert_eq!(resolve_topic("/", "n", "tf_static").unwrap(), "/tf_static");
        assert_eq!(resolve_topic("/a/b", "n", "goal_pose").unwrap(), "/a/b/goal_pose");
        assert_eq!(resolve_topic("/a", "n", "~").unwrap(), "/a/n");
        assert!(resolve_topic("/", "n", "map/").is_err());
        assert!(resolve_topic("/", "n", "/").is_err());
        assert!(resolve_topic("/", "n", "{node}/x").is_err());
        assert!(resolve_topic("/", "n", "a//b").is_err());
    }
}
