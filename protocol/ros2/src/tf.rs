//! A small TF buffer: the latest transform of each frame from `/tf` and `/tf_static`, and
//! lookups that compose the chain between two frames (map → odom → base_link).
//!
//! Semantics follow tf2's "latest" lookup (time 0): each child frame has one parent, a newer
//! transform replaces the older one, and there is no interpolation in time. A lookup also
//! returns the oldest stamp of the non-static transforms it used, so the caller can refuse a
//! stale pose. Every refusal is a [`TfError`] and leaves the buffer unchanged.

use crate::error::TfError;
use crate::geometry::transform_to_isometry;
use crate::msg::{TFMessage, Time, TransformStamped};
use nalgebra::Isometry3;
use std::collections::HashMap;

/// Longest chain from a frame to its root that a lookup walks.
pub const MAX_CHAIN: usize = 64;

/// The frame a frame id names, the one form frames are stored and compared in.
///
/// ROS 2 frame ids carry no leading `/` (tf2 strips it): `/map` and `map` are the same frame.
/// So every leading `/` is dropped; nothing else changes (`a/b` stays `a/b`). Use it on every
/// frame id that comes from outside — a header's `frame_id`, a `child_frame_id`, a configured
/// frame — before comparing or storing it.
pub fn frame_name(frame_id: &str) -> &str {
    frame_id.trim_start_matches('/')
}

/// The frames the agent's pose is resolved through.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TfFrames {
    /// The global frame of the map and of goals.
    pub map: String,
    /// The odometry frame between them (only used for error messages: the chain is found).
    pub odom: String,
    /// The robot's body frame.
    pub base: String,
}

impl Default for TfFrames {
    fn default() -> Self {
        Self { map: "map".into(), odom: "odom".into(), base: "base_link".into() }
    }
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    /// parent ← child
    iso: Isometry3<f64>,
    stamp: Time,
    is_static: bool,
}

/// One step of a walk to the root.
#[derive(Debug, Clone)]
struct Hop {
    /// The frame reached.
    frame: String,
    /// frame ← the frame the walk started from.
    from_start: Isometry3<f64>,
    /// Oldest stamp of the dynamic transforms walked so far.
    oldest: Option<Time>,
}

/// A transform found by [`TfBuffer::lookup`].
#[derive(Debug, Clone, PartialEq)]
pub struct Lookup {
    /// target ← source: maps coordinates in the source frame to the target frame.
    pub iso: Isometry3<f64>,
    /// The oldest stamp among the dynamic transforms of the chain (`None` if all static).
    pub oldest_stamp: Option<Time>,
}

/// Outcome of applying one [`TFMessage`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TfUpdate {
    /// Transforms stored.
    pub accepted: usize,
    /// Transforms refused, with why.
    pub rejected: Vec<TfError>,
}

/// The latest transform of every frame.
#[derive(Debug, Clone, Default)]
pub struct TfBuffer {
    edges: HashMap<String, Edge>,
}

impl TfBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of frames with a parent.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether no transform was stored yet.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Stores one transform (from `/tf_static` when `is_static`). Refused, leaving the buffer
    /// as it was: empty or equal frame ids, unusable numbers, or a parent that descends from
    /// the child (a loop).
    pub fn set_transform(&mut self, t: &TransformStamped, is_static: bool) -> Result<(), TfError> {
        let (parent, child) = (frame_name(&t.header.frame_id), frame_name(&t.child_frame_id));
        if parent.is_empty() || child.is_empty() || parent == child {
            return Err(TfError::BadFrameIds {
                parent: t.header.frame_id.clone(),
                child: t.child_frame_id.clone(),
            });
        }
        let iso = transform_to_isometry(&t.transform).map_err(|problem| TfError::BadTransform {
            parent: parent.into(),
            child: child.into(),
            problem,
        })?;
        // Would `child` become its own ancestor? Walk up from the new parent.
        let mut chain = vec![parent.to_string()];
        let mut at = parent;
        while let Some(e) = self.edges.get(at) {
            if e.parent == child {
                chain.push(child.to_string());
                return Err(TfError::Loop {
                    parent: parent.into(),
                    child: child.into(),
                    chain: chain.join(" → "),
                });
            }
            if chain.len() > MAX_CHAIN {
                break;
            }
            chain.push(e.parent.clone());
            at = &e.parent;
        }
        self.edges.insert(
            child.to_string(),
            Edge { parent: parent.to_string(), iso, stamp: t.header.stamp, is_static },
        );
        Ok(())
    }

    /// Stores every transform of a message; refusals are returned, not fatal.
    pub fn apply(&mut self, msg: &TFMessage, is_static: bool) -> TfUpdate {
        let mut update = TfUpdate::default();
        for t in &msg.transforms {
            match self.set_transform(t, is_static) {
                Ok(()) => update.accepted += 1,
                Err(e) => update.rejected.push(e),
            }
        }
        update
    }

    fn known(&self, frame: &str) -> bool {
        self.edges.contains_key(frame) || self.edges.values().any(|e| e.parent == frame)
    }

    /// The chain from `frame` up to its root, `frame` itself first (with the identity).
    fn to_root(&self, frame: &str) -> Result<Vec<Hop>, TfError> {
        let mut hop =
            Hop { frame: frame.to_string(), from_start: Isometry3::identity(), oldest: None };
        let mut out = Vec::new();
        while let Some(e) = self.edges.get(&hop.frame) {
            if out.len() >= MAX_CHAIN {
                return Err(TfError::TooDeep { frame: frame.into(), max: MAX_CHAIN });
            }
            let next = Hop {
                frame: e.parent.clone(),
                from_start: e.iso * hop.from_start,
                oldest: if e.is_static { hop.oldest } else { older(hop.oldest, e.stamp) },
            };
            out.push(hop);
            hop = next;
        }
        out.push(hop);
        Ok(out)
    }

    /// target ← source, composed through their common ancestor.
    pub fn lookup(&self, target: &str, source: &str) -> Result<Lookup, TfError> {
        let (target, source) = (frame_name(target), frame_name(source));
        for f in [target, source] {
            if !self.known(f) {
                return Err(TfError::UnknownFrame { frame: f.into() });
            }
        }
        let up_source = self.to_root(source)?;
        let up_target = self.to_root(target)?;
        for s in &up_source {
            if let Some(t) = up_target.iter().find(|t| t.frame == s.frame) {
                let oldest = match (s.oldest, t.oldest) {
                    (Some(a), Some(b)) => older(Some(a), b),
                    (a, b) => a.or(b),
                };
                return Ok(Lookup {
                    iso: t.from_start.inverse() * s.from_start,
                    oldest_stamp: oldest,
                });
            }
        }
        Err(TfError::NotConnected { target: target.into(), source_frame: source.into() })
    }

    /// The robot's pose: `frames.map` ← `frames.base`.
    pub fn robot_pose(&self, frames: &TfFrames) -> Result<Lookup, TfError> {
        self.lookup(&frames.map, &frames.base)
    }
}

fn older(a: Option<Time>, b: Time) -> Option<Time> {
    Some(match a {
        Some(a) if a.as_nanos() <= b.as_nanos() => a,
        _ => b,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{isometry_to_transform, planar};
    use crate::msg::{Header, Quaternion, Transform, Vector3};
    use nalgebra::{Translation3, UnitQuaternion};

    fn tf(parent: &str, child: &str, x: f64, y: f64, yaw: f64, sec: i32) -> TransformStamped {
        let iso = Isometry3::from_parts(
            Translation3::new(x, y, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        TransformStamped {
            header: Header::new(Time { sec, nanosec: 0 }, parent),
            child_frame_id: child.into(),
            transform: isometry_to_transform(&iso),
        }
    }

    #[test]
    fn composes_map_odom_base_link() {
        let mut b = TfBuffer::new();
        b.set_transform(&tf("map", "odom", 1.0, 0.0, std::f64::consts::FRAC_PI_2, 5), false)
            .unwrap();
        b.set_transform(&tf("odom", "base_link", 2.0, 0.0, 0.0, 7), false).unwrap();
        b.set_transform(&tf("base_link", "laser", 0.1, 0.0, 0.0, 0), true).unwrap();
        let l = b.robot_pose(&TfFrames::default()).unwrap();
        let (x, y, yaw) = planar(&l.iso);
        assert!(
            (x - 1.0).abs() < 1e-9
                && (y - 2.0).abs() < 1e-9
                && (yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-9
        );
        assert_eq!(l.oldest_stamp, Some(Time { sec: 5, nanosec: 0 }));
        // the other way round, and across branches
        let inv = b.lookup("base_link", "map").unwrap();
        assert!((inv.iso * l.iso).translation.vector.norm() < 1e-9);
        let laser_in_odom = b.lookup("odom", "laser").unwrap();
        assert!((laser_in_odom.iso.translation.vector.x - 2.1).abs() < 1e-9);
        // a newer odom → base_link replaces the old one
        b.set_transform(&tf("odom", "base_link", 3.0, 0.0, 0.0, 8), false).unwrap();
        let (_, y2, _) = planar(&b.robot_pose(&TfFrames::default()).unwrap().iso);
        assert!((y2 - 3.0).abs() < 1e-9);
    }

    #[test]
    fn refuses_loops_unknown_frames_and_bad_numbers() {
        let mut b = TfBuffer::new();
        b.set_transform(&tf("map", "odom", 0.0, 0.0, 0.0, 1), false).unwrap();
        b.set_transform(&tf("odom", "base_link", 0.0, 0.0, 0.0, 1), false).unwrap();
        assert!(matches!(
            b.set_transform(&tf("base_link", "map", 0.0, 0.0, 0.0, 1), false),
            Err(TfError::Loop { .. })
        ));
        assert!(matches!(
            b.set_transform(&tf("odom", "odom", 0.0, 0.0, 0.0, 1), false),
            Err(TfError::BadFrameIds { .. })
        ));
        assert!(matches!(
            b.set_transform(&tf("", "x", 0.0, 0.0, 0.0, 1), false),
            Err(TfError::BadFrameIds { .. })
        ));
        let mut zero = tf("odom", "wheel", 0.0, 0.0, 0.0, 1);
        zero.transform.rotation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(matches!(b.set_transform(&zero, false), Err(TfError::BadTransform { .. })));
        let nan = TransformStamped {
            header: Header::new(Time::default(), "odom"),
            child_frame_id: "wheel".into(),
            transform: Transform {
                translation: Vector3 { x: f64::NAN, y: 0.0, z: 0.0 },
                rotation: Quaternion::default(),
            },
        };
        assert!(matches!(b.set_transform(&nan, false), Err(TfError::BadTransform { .. })));
        assert_eq!(b.len(), 2, "refusals change nothing");
        assert!(matches!(b.lookup("map", "camera"), Err(TfError::UnknownFrame { .. })));
        b.set_transform(&tf("world", "other", 0.0, 0.0, 0.0, 1), false).unwrap();
        assert!(matches!(b.lookup("map", "other"), Err(TfError::NotConnected { .. })));
    }

    #[test]
    fn a_leading_slash_names_the_same_frame() {
        for (id, name) in [("/map", "map"), ("map", "map"), ("//map", "map"), ("/a/b", "a/b")] {
            assert_eq!(frame_name(id), name, "{id}");
        }
        assert_eq!(frame_name("/"), "");
        let mut b = TfBuffer::new();
        b.set_transform(&tf("/map", "odom", 1.0, 0.0, 0.0, 1), false).unwrap();
        b.set_transform(&tf("odom", "/base_link", 2.0, 0.0, 0.0, 1), false).unwrap();
        let l = b.lookup("map", "/base_link").unwrap();
        assert!((l.iso.translation.vector.x - 3.0).abs() < 1e-9);
        assert!(matches!(
            b.set_transform(&tf("/odom", "odom", 0.0, 0.0, 0.0, 1), false),
            Err(TfError::BadFrameIds { .. })
        ));
    }

    #[test]
    fn chains_longer_than_the_limit_are_refused() {
        let mut b = TfBuffer::new();
        for i in 0..MAX_CHAIN + 2 {
            b.set_transform(&tf(&format!("f{i}"), &format!("f{}", i + 1), 0.1, 0.0, 0.0, 1), false)
                .unwrap();
        }
        assert!(matches!(
            b.lookup("f0", &format!("f{}", MAX_CHAIN + 2)),
            Err(TfError::TooDeep { .. })
        ));
        assert!(b.lookup("f0", "f10").is_ok());
    }
}
