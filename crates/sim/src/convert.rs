//! Conversions between rapier's f32 glam types and the f64 nalgebra types of the public API.
//!
//! The simulator runs in f32 (rapier's `f32` build); everything the executor sees is f64 so that
//! it never depends on glam or on rapier's precision choice.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

/// `x` in the simulator's precision.
#[allow(clippy::cast_possible_truncation)] // f32 is the simulator's precision, by design.
pub(crate) fn f32_of(x: f64) -> f32 {
    x as f32
}

pub(crate) fn vec_to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

#[allow(clippy::cast_possible_truncation)] // f32 is the simulator's precision, by design.
pub(crate) fn vec_from_na(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

pub(crate) fn rot_to_na(r: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(
        f64::from(r.w),
        f64::from(r.x),
        f64::from(r.y),
        f64::from(r.z),
    ))
}

#[allow(clippy::cast_possible_truncation)]
pub(crate) fn rot_from_na(r: &UnitQuaternion<f64>) -> Rotation {
    let q = r.quaternion();
    Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize()
}

pub(crate) fn pose_to_na(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_to_na(p.translation)),
        rot_to_na(p.rotation),
    )
}

pub(crate) fn pose_from_na(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_from_na(&p.translation.vector), rot_from_na(&p.rotation))
}

/// URDF and scenario files give orientations as fixed-axis roll-pitch-yaw:
/// `R = Rz(yaw) * Ry(pitch) * Rx(roll)`, which is exactly nalgebra's `from_euler_angles`.
pub(crate) fn iso_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_keeps_the_pose() {
        let iso = iso_from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.5, 0.6]);
        let back = pose_to_na(&pose_from_na(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }

    #[test]
    fn rpy_matches_urdf_convention() {
        // A pure yaw of 90 degrees maps x to y.
        let iso = iso_from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = iso.rotation * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-12);
    }
}
