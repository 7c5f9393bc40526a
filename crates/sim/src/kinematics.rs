//! Kinematics on SE(3): pose errors, damped least squares, joint velocity saturation.
//!
//! Pure functions on nalgebra f64 types, so the executor can reuse them (e.g. to servo to a
//! pose) and they can be tested without a simulator.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, Vector3, Vector6};

/// The error that takes `current` to `target`, in the world frame: `(position_m, rotation_rad)`.
///
/// The rotation error is the axis-angle vector of `target.rotation * current.rotation⁻¹` (the
/// logarithm on SO(3)), so it is correct for large errors and never suffers from Euler-angle
/// wrap-around; applying the angular velocity `rotation_rad / t` for `t` seconds closes it.
pub fn pose_error(
    current: &Isometry3<f64>,
    target: &Isometry3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let position = target.translation.vector - current.translation.vector;
    let rotation = (target.rotation * current.rotation.inverse()).scaled_axis();
    (position, rotation)
}

/// `pose` moved by the world-frame twist `(linear, angular)` held for `dt_secs`: the rotation
/// is applied about the pose's own origin, as a tool-centre-point twist is.
pub fn integrate_twist(
    pose: &Isometry3<f64>,
    linear_mps: &Vector3<f64>,
    angular_radps: &Vector3<f64>,
    dt_secs: f64,
) -> Isometry3<f64> {
    let mut next = *pose;
    next.translation.vector += linear_mps * dt_secs;
    next.rotation =
        nalgebra::UnitQuaternion::from_scaled_axis(angular_radps * dt_secs) * pose.rotation;
    next
}

/// Damping of the least-squares inverse far from singularities (m or rad).
pub const DLS_DAMPING_MIN: f64 = 1e-3;
/// Damping reached at a singularity.
pub const DLS_DAMPING_MAX: f64 = 0.05;
/// Below this manipulability `sqrt(det(J Jᵀ))` the damping ramps up towards the maximum.
pub const DLS_MANIPULABILITY_THRESHOLD: f64 = 2e-3;

/// Joint velocities `q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v` for the twist `v = [linear; angular]`.
///
/// `jacobian` is 6 × n (linear rows first). λ grows as the arm nears a singularity, measured by
/// the manipulability `sqrt(det(J Jᵀ))` (cheaper than an SVD every millisecond), so the motion
/// there slows down instead of exploding.
pub fn damped_least_squares(jacobian: &DMatrix<f64>, twist: &Vector6<f64>) -> DVector<f64> {
    let jjt: Matrix6<f64> = (jacobian * jacobian.transpose())
        .fixed_view::<6, 6>(0, 0)
        .into_owned();
    let manipulability = jjt.determinant().max(0.0).sqrt();
    let ramp = (1.0 - manipulability / DLS_MANIPULABILITY_THRESHOLD).max(0.0);
    let lambda2 = DLS_DAMPING_MIN.powi(2) + (ramp * DLS_DAMPING_MAX).powi(2);
    let damped = jjt + Matrix6::identity() * lambda2;
    // J Jᵀ + λ² I is symmetric positive definite, so Cholesky always succeeds for λ > 0.
    let y = damped
        .cholesky()
        .map_or_else(Vector6::zeros, |c| c.solve(twist));
    jacobian.transpose() * y
}

/// Scales `qd` uniformly so no joint exceeds its velocity limit (keeping the direction of
/// motion), then stops any joint that would leave its position limits within `margin`.
pub fn saturate_joint_velocities(
    qd: &mut [f64],
    max_velocity: &[f64],
    positions: &[f64],
    limits: &[Option<[f64; 2]>],
    margin: f64,
) {
    let scale = qd
        .iter()
        .zip(max_velocity)
        .map(|(v, max)| v.abs() / max)
        .fold(1.0, f64::max);
    for (i, v) in qd.iter_mut().enumerate() {
        *v /= scale;
        if let Some([lower, upper]) = limits[i]
            && ((positions[i] <= lower + margin && *v < 0.0)
                || (positions[i] >= upper - margin && *v > 0.0))
        {
            *v = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::iso_from_xyz_rpy;

    #[test]
    fn pose_error_is_the_se3_log_even_across_pi() {
        let current = iso_from_xyz_rpy([0.0; 3], [0.0, 0.0, 3.0]);
        let target = iso_from_xyz_rpy([0.1, 0.0, 0.0], [0.0, 0.0, -3.0]);
        let (dp, dr) = pose_error(&current, &target);
        assert!((dp - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
        // The short way round is +0.283 rad about z, not -6 rad.
        assert!(
            (dr - Vector3::new(0.0, 0.0, 2.0 * std::f64::consts::PI - 6.0)).norm() < 1e-9,
            "{dr}"
        );
        let closed = integrate_twist(&current, &dp, &dr, 1.0);
        let (dp2, dr2) = pose_error(&closed, &target);
        assert!(dp2.norm() < 1e-12 && dr2.norm() < 1e-9);
    }

    #[test]
    fn dls_inverts_a_well_conditioned_jacobian() {
        let jacobian =
            DMatrix::<f64>::from_fn(6, 6, |r, c| if r == c { 1.0 + r as f64 } else { 0.1 });
        let twist = Vector6::new(0.1, -0.2, 0.05, 0.0, 0.3, -0.1);
        let qd = damped_least_squares(&jacobian, &twist);
        let back = &jacobian * &qd;
        for i in 0..6 {
            assert!((back[i] - twist[i]).abs() < 1e-4, "{back}");
        }
    }

    #[test]
    fn saturation_keeps_direction_and_respects_limits() {
        let mut qd = [4.0, -2.0, 1.0];
        saturate_joint_velocities(
            &mut qd,
            &[2.0, 2.0, 2.0],
            &[0.0, 0.0, 1.0],
            &[None, None, Some([-1.0, 1.0])],
            0.01,
        );
        assert_eq!(qd, [2.0, -1.0, 0.0]);
    }
}
