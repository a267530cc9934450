//! Poses and transforms with nalgebra: ROS messages ↔ `Isometry3`, with the checks a pose from
//! the wire needs (finite numbers, a quaternion that is a rotation) and the planar view the
//! agent plans in (x, y, yaw).

use crate::error::GeometryError;
use crate::msg::{Point, Pose, Quaternion, Transform, Vector3};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// How far a quaternion's norm may be from 1 before it is refused (tf2 uses the same bound on
/// the squared norm: 0.01). Closer ones are normalised.
pub const QUATERNION_NORM_TOLERANCE: f64 = 0.01;

/// Below this norm a quaternion is treated as zero.
const ZERO_NORM: f64 = 1e-9;

fn finite(field: &'static str, value: f64) -> Result<f64, GeometryError> {
    if value.is_finite() { Ok(value) } else { Err(GeometryError::NotFinite { field, value }) }
}

/// A unit quaternion from a ROS quaternion: finite components, norm within
/// [`QUATERNION_NORM_TOLERANCE`] of 1 (then normalised).
pub fn unit_quaternion(q: &Quaternion) -> Result<UnitQuaternion<f64>, GeometryError> {
    let (x, y, z, w) = (
        finite("rotation.x", q.x)?,
        finite("rotation.y", q.y)?,
        finite("rotation.z", q.z)?,
        finite("rotation.w", q.w)?,
    );
    let nq = nalgebra::Quaternion::new(w, x, y, z);
    let norm = nq.norm();
    if norm < ZERO_NORM {
        return Err(GeometryError::ZeroQuaternion { norm });
    }
    if (norm * norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(GeometryError::NotNormalised { norm });
    }
    Ok(UnitQuaternion::from_quaternion(nq))
}

fn translation(x: f64, y: f64, z: f64) -> Result<Translation3<f64>, GeometryError> {
    Ok(Translation3::new(
        finite("translation.x", x)?,
        finite("translation.y", y)?,
        finite("translation.z", z)?,
    ))
}

/// The isometry of a pose (pose frame ← body).
pub fn pose_to_isometry(p: &Pose) -> Result<Isometry3<f64>, GeometryError> {
    let t = translation(p.position.x, p.position.y, p.position.z)?;
    Ok(Isometry3::from_parts(t, unit_quaternion(&p.orientation)?))
}

/// The isometry of a transform (parent ← child).
pub fn transform_to_isometry(t: &Transform) -> Result<Isometry3<f64>, GeometryError> {
    let tr = translation(t.translation.x, t.translation.y, t.translation.z)?;
    Ok(Isometry3::from_parts(tr, unit_quaternion(&t.rotation)?))
}

fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }
}

/// The pose of an isometry.
pub fn isometry_to_pose(iso: &Isometry3<f64>) -> Pose {
    let v = iso.translation.vector;
    Pose { position: Point { x: v.x, y: v.y, z: v.z }, orientation: quaternion(&iso.rotation) }
}

/// The transform of an isometry.
pub fn isometry_to_transform(iso: &Isometry3<f64>) -> Transform {
    let v = iso.translation.vector;
    Transform {
        translation: Vector3 { x: v.x, y: v.y, z: v.z },
        rotation: quaternion(&iso.rotation),
    }
}

/// The planar pose at (x, y) metres, heading `yaw` radians about +z.
pub fn planar_pose(x: f64, y: f64, yaw: f64) -> Pose {
    let iso = Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    );
    isometry_to_pose(&iso)
}

/// The planar view of an isometry: (x, y, yaw) with yaw in (−π, π] about +z (roll and pitch
/// dropped).
pub fn planar(iso: &Isometry3<f64>) -> (f64, f64, f64) {
    let v = iso.translation.vector;
    let (_, _, yaw) = iso.rotation.euler_angles();
    (v.x, v.y, yaw)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_poses_round_trip() {
        for yaw in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let p = planar_pose(1.5, -2.0, yaw);
            let (x, y, back) = planar(&pose_to_isometry(&p).unwrap());
            assert!((x - 1.5).abs() < 1e-12 && (y + 2.0).abs() < 1e-12);
            assert!((back - yaw).abs() < 1e-12, "{back} vs {yaw}");
        }
    }

    #[test]
    fn bad_quaternions_and_numbers_are_refused() {
        let zero = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(matches!(unit_quaternion(&zero), Err(GeometryError::ZeroQuaternion { .. })));
        let long = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 2.0 };
        assert!(matches!(unit_quaternion(&long), Err(GeometryError::NotNormalised { .. })));
        let nan = Quaternion { x: f64::NAN, ..Quaternion::default() };
        assert!(matches!(
            unit_quaternion(&nan),
            Err(GeometryError::NotFinite { field: "rotation.x", .. })
        ));
        let nearly = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.004 };
        assert!((unit_quaternion(&nearly).unwrap().w - 1.0).abs() < 1e-12);
        let mut p = Pose::default();
        p.position.y = f64::INFINITY;
        assert!(matches!(
            pose_to_isometry(&p),
            Err(GeometryError::NotFinite { field: "translation.y", .. })
        ));
    }
}
