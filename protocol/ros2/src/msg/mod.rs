//! ROS 2 message types as plain serde structs, each with its ROS identity.
//!
//! Every struct mirrors its `.msg` definition field by field, in order, because plain CDR has
//! no field tags: the order *is* the layout. [`RosMessage::TYPE`] carries what rmw_zenoh needs
//! around the payload: the ROS name (`nav_msgs/msg/OccupancyGrid`), the DDS name that goes into
//! key expressions and liveliness tokens (`nav_msgs::msg::dds_::OccupancyGrid_`), the RIHS01
//! type hash of Jazzy and Kilted (Humble keys carry [`TYPE_HASH_NOT_SUPPORTED`] instead), the
//! largest payload we accept, and the `ros2msg` definition an MCAP schema needs.
//!
//! The definitions, and so the hashes, are the same in Humble, Jazzy and Kilted for every type
//! here (checked against rosbags' three typestores and the Kilted wheels' type descriptions
//! by the test suite); only the key format differs, see [`Distro`].

/// Declares a type's [`RosType`] constant and its [`RosMessage`] impl.
macro_rules! ros_message {
    ($ty:ty, $name:literal, $hash:literal, max = $max:expr, deps = [$($dep:ty),*], fields = $fields:literal) => {
        impl $crate::msg::RosMessage for $ty {
            const TYPE: &'static $crate::msg::RosType = &$crate::msg::RosType {
                name: $name,
                hash: $hash,
                max_bytes: $max,
                fields: $fields,
                deps: &[$(<$dep as $crate::msg::RosMessage>::TYPE),*],
            };
        }
    };
}

mod builtin_interfaces;
mod geometry_msgs;
mod nav_msgs;
mod sensor_msgs;
mod std_msgs;
mod tf2_msgs;
mod visualization_msgs;

pub use builtin_interfaces::{Duration, Time};
pub use geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion, Transform,
    TransformStamped, Twist, TwistWithCovariance, Vector3,
};
pub use nav_msgs::{MAX_GRID_CELLS, MapMetaData, OccupancyGrid, Odometry, Path};
pub use sensor_msgs::CompressedImage;
pub use std_msgs::{ColorRGBA, Header, StringMsg};
pub use tf2_msgs::TFMessage;
pub use visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Payload limit of small fixed-size messages and of those with a header (frame ids are short).
pub const SMALL_MAX_BYTES: usize = 8 * 1024;
/// Payload limit of messages with sequences of poses, transforms, points or bytes
/// ([`Path`], [`TFMessage`], [`Marker`], [`MarkerArray`], …).
pub const LARGE_MAX_BYTES: usize = 32 * 1024 * 1024;

/// What rmw_zenoh puts where the type hash goes on Humble, which has no type hashes.
pub const TYPE_HASH_NOT_SUPPORTED: &str = "TypeHashNotSupported";

/// The ROS 2 distribution whose key format to speak.
///
/// Humble's rmw_zenoh puts [`TYPE_HASH_NOT_SUPPORTED`] where Jazzy and Kilted put the RIHS01
/// hash, so the two cannot see each other's topics; pick the robot's distro.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Distro {
    /// Humble Hawksbill (rmw_zenoh 0.1.x): no type hashes.
    Humble,
    /// Jazzy Jalisco (rmw_zenoh 0.2.x): RIHS01 hashes.
    #[default]
    Jazzy,
    /// Kilted Kaiju (rmw_zenoh 0.6.x): RIHS01 hashes, the same as Jazzy's for these types.
    Kilted,
}

impl Distro {
    /// Parses `humble`, `jazzy` or `kilted` (any case); `None` for anything else.
    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "humble" => Some(Self::Humble),
            "jazzy" => Some(Self::Jazzy),
            "kilted" => Some(Self::Kilted),
            _ => None,
        }
    }

    /// Whether this distro's keys and tokens carry RIHS01 type hashes.
    pub fn has_type_hashes(self) -> bool {
        !matches!(self, Self::Humble)
    }
}

/// The identity of one ROS 2 message type.
#[derive(Debug, PartialEq, Eq)]
pub struct RosType {
    /// Full ROS name, `<package>/msg/<Type>`.
    pub name: &'static str,
    /// RIHS01 type hash (REP-2016) of the definition, as in Jazzy and Kilted.
    pub hash: &'static str,
    /// The largest CDR payload accepted for this type, in bytes, header included; checked
    /// before any byte is decoded, and on encode.
    pub max_bytes: usize,
    /// The type's own fields in `.msg` syntax (nested types by `pkg/Type`), without comments
    /// or constants.
    pub fields: &'static str,
    /// The message types its fields use, directly.
    pub deps: &'static [&'static RosType],
}

impl RosType {
    /// The package, e.g. `nav_msgs`.
    pub fn package(&self) -> &'static str {
        self.name.split('/').next().unwrap_or(self.name)
    }

    /// The short type name, e.g. `OccupancyGrid`.
    pub fn short_name(&self) -> &'static str {
        self.name.rsplit('/').next().unwrap_or(self.name)
    }

    /// The DDS type name rmw_zenoh uses in keys and tokens, e.g.
    /// `nav_msgs::msg::dds_::OccupancyGrid_`.
    pub fn dds_name(&self) -> String {
        format!("{}::msg::dds_::{}_", self.package(), self.short_name())
    }

    /// The hash field of keys and tokens for `distro`.
    pub fn hash_for(&self, distro: Distro) -> &'static str {
        if distro.has_type_hashes() { self.hash } else { TYPE_HASH_NOT_SUPPORTED }
    }

    /// The `ros2msg` schema text an MCAP channel needs: the type's fields, then one
    /// `MSG: pkg/Type` section per type it uses (depth first, each once), separated by lines of
    /// 80 `=`, the layout rosbag2 writes.
    pub fn msgdef(&self) -> String {
        let mut text = self.fields.to_string();
        let mut seen: Vec<&'static str> = vec![self.name];
        let mut stack: Vec<&'static RosType> = self.deps.iter().rev().copied().collect();
        while let Some(t) = stack.pop() {
            if seen.contains(&t.name) {
                continue;
            }
            seen.push(t.name);
            text.push_str(&"=".repeat(80));
            text.push_str(&format!("\nMSG: {}/{}\n", t.package(), t.short_name()));
            text.push_str(t.fields);
            stack.extend(t.deps.iter().rev().copied());
        }
        text
    }
}

/// A ROS 2 message: a serde struct in CDR field order with its [`RosType`].
pub trait RosMessage:
    Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq + Send + 'static
{
    /// This message's type identity.
    const TYPE: &'static RosType;
}

/// Every type this crate defines, nested ones included (for hash checks and schema tests).
pub const ALL_TYPES: &[&RosType] = &[
    Time::TYPE,
    Duration::TYPE,
    Header::TYPE,
    ColorRGBA::TYPE,
    StringMsg::TYPE,
    Point::TYPE,
    Quaternion::TYPE,
    Pose::TYPE,
    PoseStamped::TYPE,
    Vector3::TYPE,
    Transform::TYPE,
    TransformStamped::TYPE,
    PoseWithCovariance::TYPE,
    PoseWithCovarianceStamped::TYPE,
    Twist::TYPE,
    TwistWithCovariance::TYPE,
    MapMetaData::TYPE,
    OccupancyGrid::TYPE,
    Odometry::TYPE,
    Path::TYPE,
    TFMessage::TYPE,
    UVCoordinate::TYPE,
    MeshFile::TYPE,
    CompressedImage::TYPE,
    Marker::TYPE,
    MarkerArray::TYPE,
];

/// `int8[]` / `uint8[]` as one CDR byte sequence (u32 length + raw bytes) instead of one serde
/// call per element.
pub(crate) mod int8_seq {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[i8], s: S) -> Result<S::Ok, S::Error> {
        let bytes: Vec<u8> = v.iter().map(|&c| c as u8).collect();
        s.serialize_bytes(&bytes)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<i8>, D::Error> {
        let bytes = serde_bytes::ByteBuf::deserialize(d)?;
        Ok(bytes.into_iter().map(|b| b as i8).collect())
    }
}

/// `float64[36]` (a 6 × 6 row-major covariance): a CDR fixed array has no length prefix, and
/// serde derives arrays only up to 32 elements.
pub(crate) mod covariance {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::ser::SerializeTuple;
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64; 36], s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for x in v {
            t.serialize_element(x)?;
        }
        t.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 36], D::Error> {
        struct Cov;
        impl<'de> Visitor<'de> for Cov {
            type Value = [f64; 36];
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64 values")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; 36], A::Error> {
                let mut out = [0.0; 36];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot =
                        seq.next_element()?.ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(out)
            }
        }
        d.deserialize_tuple(36, Cov)
    }
}
