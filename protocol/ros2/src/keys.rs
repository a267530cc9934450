//! rmw_zenoh's key expressions and liveliness tokens.
//!
//! - data: `<domain>/<topic without leading and trailing '/'>/<dds type>/<type hash>`, e.g.
//!   `0/map/nav_msgs::msg::dds_::OccupancyGrid_/RIHS01_8d34…`; a namespace adds levels
//!   (`0/robot1/map/…`); Humble puts `TypeHashNotSupported` where the hash goes.
//! - node token: `@ros2_lv/<domain>/<zid>/<nid>/<nid>/NN/<enclave>/<namespace>/<node>`
//! - endpoint token: `@ros2_lv/<domain>/<zid>/<nid>/<eid>/<MP|MS>/<enclave>/<namespace>/<node>/<topic>/<dds type>/<hash>/<qos>`
//!
//! In tokens every field has its `/` replaced by `%` (so the root namespace and enclave are
//! `%`, and `/map` is `%map`). ROS nodes count subscribers from these tokens: slam_toolbox
//! publishes `/map` only while it sees one, so a subscriber without its token gets no map.

use crate::msg::{Distro, RosType};
use crate::qos::Qos;

/// Prefix of every ROS graph token.
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// The key expression of a topic's data. `fqn` is a fully qualified name
/// ([`crate::names::resolve_topic`]).
///
/// ```
/// use fare_ros2::{keys, msg::{Distro, OccupancyGrid, RosMessage}};
/// assert_eq!(
///     keys::topic_key(0, "/map", OccupancyGrid::TYPE, Distro::Humble),
///     "0/map/nav_msgs::msg::dds_::OccupancyGrid_/TypeHashNotSupported"
/// );
/// ```
pub fn topic_key(domain_id: u32, fqn: &str, ty: &RosType, distro: Distro) -> String {
    let name = fqn.strip_prefix('/').unwrap_or(fqn);
    let name = name.strip_suffix('/').unwrap_or(name);
    format!("{domain_id}/{name}/{}/{}", ty.dds_name(), ty.hash_for(distro))
}

/// Replaces every `/` by `%`, as rmw_zenoh does for token fields.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The ROS graph identity of one node: where its tokens live.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    /// `ROS_DOMAIN_ID`.
    pub domain_id: u32,
    /// The Zenoh session id, as `ZenohId`'s `Display` writes it.
    pub zid: String,
    /// The node's entity id within the session.
    pub node_id: u32,
    /// Security enclave, `/` when none.
    pub enclave: String,
    /// Namespace, `/` for the root.
    pub namespace: String,
    /// Node name.
    pub name: String,
}

/// The kind of an endpoint token.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndpointKind {
    /// A publisher (`MP`).
    Publisher,
    /// A subscription (`MS`).
    Subscription,
}

impl EndpointKind {
    fn code(self) -> &'static str {
        match self {
            Self::Publisher => "MP",
            Self::Subscription => "MS",
        }
    }
}

impl NodeIdentity {
    fn prefix(&self, entity_id: u32, kind: &str) -> String {
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{entity_id}/{kind}/{}/{}/{}",
            self.domain_id,
            self.zid,
            self.node_id,
            mangle(&self.enclave),
            mangle(&self.namespace),
            mangle(&self.name)
        )
    }

    /// The node's `NN` token.
    pub fn node_token(&self) -> String {
        self.prefix(self.node_id, "NN")
    }

    /// The token of publisher or subscription `entity_id` on `fqn`.
    pub fn endpoint_token(
        &self,
        entity_id: u32,
        kind: EndpointKind,
        fqn: &str,
        ty: &RosType,
        distro: Distro,
        qos: &Qos,
    ) -> String {
        format!(
            "{}/{}/{}/{}/{}",
            self.prefix(entity_id, kind.code()),
            mangle(fqn),
            mangle(&ty.dds_name()),
            mangle(ty.hash_for(distro)),
            qos.to_token()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{OccupancyGrid, PoseStamped, RosMessage, StringMsg};

    fn id(ns: &str) -> NodeIdentity {
        NodeIdentity {
            domain_id: 0,
            zid: "a1b2c3".into(),
            node_id: 0,
            enclave: "/".into(),
            namespace: ns.into(),
            name: "fare_agent".into(),
        }
    }

    #[test]
    fn keys_match_the_rmw_zenoh_design_examples() {
        assert_eq!(
            topic_key(0, "/chatter", StringMsg::TYPE, Distro::Jazzy),
            "0/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        assert!(
            topic_key(0, "/robot1/chatter", StringMsg::TYPE, Distro::Kilted)
                .starts_with("0/robot1/chatter/")
        );
        assert_eq!(
            topic_key(7, "/goal_pose", PoseStamped::TYPE, Distro::Jazzy),
            "7/goal_pose/geometry_msgs::msg::dds_::PoseStamped_/RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
        );
    }

    #[test]
    fn tokens_have_the_rmw_zenoh_layout() {
        assert_eq!(id("/").node_token(), "@ros2_lv/0/a1b2c3/0/0/NN/%/%/fare_agent");
        assert_eq!(id("/robot1").node_token(), "@ros2_lv/0/a1b2c3/0/0/NN/%/%robot1/fare_agent");
        let t = id("/").endpoint_token(
            1,
            EndpointKind::Subscription,
            "/map",
            OccupancyGrid::TYPE,
            Distro::Jazzy,
            &Qos::latched(1),
        );
        assert_eq!(
            t,
            "@ros2_lv/0/a1b2c3/0/1/MS/%/%/fare_agent/%map/nav_msgs::msg::dds_::OccupancyGrid_/RIHS01_8d348150c12913a31ee0ec170fbf25089e4745d17035792a1ba94d6f0bc0cfc7/1:1:1,1:,:,:,,"
        );
        let h = id("/").endpoint_token(
            2,
            EndpointKind::Publisher,
            "/goal_pose",
            PoseStamped::TYPE,
            Distro::Humble,
            &Qos::reliable(10),
        );
        assert!(h.ends_with("/MP/%/%/fare_agent/%goal_pose/geometry_msgs::msg::dds_::PoseStamped_/TypeHashNotSupported/1:2:1,10:,:,:,,"), "{h}");
        // 13 fields, none empty, as rmw_zenoh's parser requires
        assert_eq!(t.split('/').count(), 13);
        assert!(t.split('/').all(|p| !p.is_empty()));
    }
}
