//! Kinematics on SE(3): pose errors, damped least squares (plain and prioritized), joint
//! velocity saturation.
//!
//! Pure functions on nalgebra f64 types, so the executor can reuse them (e.g. to servo to a
//! pose) and they can be tested without a simulator.
//!
//! # Task priority
//!
//! [`prioritized_least_squares`] solves two tasks in order, as Siciliano and Slotine, "A
//! general framework for managing multiple tasks in highly redundant robotic systems" (ICAR
//! 1991), and Nakamura, Hanafusa and Yoshikawa (1987) do: the primary task `J₁ q̇ = v₁` first,
//! `q̇₁ = J₁^# v₁`, then the secondary `J₂ q̇ = v₂` as far as the primary's null space allows,
//! `q̇ = q̇₁ + (J₂N₁)^# (v₂ − J₂ q̇₁)` with `N₁ = I − J₁⁺J₁`; what is left of the joint space,
//! the null space `N` of both, takes a posture velocity, `q̇ += N·k·(q_posture − q)` (the
//! controller's gain is [`crate::control::POSTURE_GAIN_PER_S`]). `^#` is a damped
//! pseudo-inverse from the singular value decomposition, damped only near a singularity (Chiaverini 1997's singular
//! region: `λ² = (1 − (σ_min/ε)²) λ_max²` for `σ_min < ε`), so a task the arm cannot fully
//! do slows in its hard direction instead of exploding; the null-space projectors are the
//! undamped ones (singular values above [`RANK_TOLERANCE`]), so the lower task never leaks
//! into the higher.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, SMatrix, SVector, Vector3, Vector6};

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
    let mut qd = DVector::zeros(jacobian.ncols());
    damped_least_squares_into(jacobian, twist, &mut qd);
    qd
}

/// [`damped_least_squares`] written into `qd`, resized to the Jacobian's columns if it is not:
/// the servo update keeps one vector from tick to tick.
pub fn damped_least_squares_into(
    jacobian: &DMatrix<f64>,
    twist: &Vector6<f64>,
    qd: &mut DVector<f64>,
) {
    // J Jᵀ summed column by column into a fixed 6 × 6: no heap matrix in the 1 kHz loop.
    let mut jjt = Matrix6::zeros();
    for c in 0..jacobian.ncols() {
        let column: Vector6<f64> = jacobian.fixed_view::<6, 1>(0, c).into_owned();
        jjt.syger(1.0, &column, &column, 1.0);
    }
    jjt.fill_upper_triangle_with_lower_triangle();
    // sqrt(det(J Jᵀ)) is the product of its Cholesky factor's diagonal; a J Jᵀ too near
    // singular to factor has none (0).
    let manipulability = jjt
        .cholesky()
        .map_or(0.0, |c| c.l_dirty().diagonal().product());
    let ramp = (1.0 - manipulability / DLS_MANIPULABILITY_THRESHOLD).max(0.0);
    let lambda2 = DLS_DAMPING_MIN.powi(2) + (ramp * DLS_DAMPING_MAX).powi(2);
    let damped = jjt + Matrix6::identity() * lambda2;
    // J Jᵀ + λ² I is symmetric positive definite, so Cholesky always succeeds for λ > 0.
    let y = damped
        .cholesky()
        .map_or_else(Vector6::zeros, |c| c.solve(twist));
    if qd.len() != jacobian.ncols() {
        *qd = DVector::zeros(jacobian.ncols());
    }
    jacobian.tr_mul_to(&y, qd);
}

/// Singular values at or below this count as zero: for the rank of a task's rows and for the
/// null-space projectors. A joint that cannot move the tool along a task's direction gives
/// exactly zero up to rounding (1e-16); a near-singular configuration gives far more.
pub const RANK_TOLERANCE: f64 = 1e-6;
/// Below this smallest singular value of a prioritized task's rows (m or rad per rad) its
/// pseudo-inverse is damped (Chiaverini's singular region).
pub const PRIORITY_SINGULAR_REGION: f64 = 0.02;

/// A matrix's damped pseudo-inverse `A^#` and the undamped projector `I − A⁺A` onto its null
/// space, from one eigen-decomposition of its Gram matrix (its singular values and vectors).
#[derive(Debug, Clone)]
pub struct DampedInverse {
    /// `A^# = V diag(σ/(σ² + λ²)) Uᵀ` (n × m).
    pub inverse: DMatrix<f64>,
    /// `I − A⁺A` (n × n), with singular values at or below [`RANK_TOLERANCE`] taken as zero.
    pub null_projector: DMatrix<f64>,
    /// How many singular values exceed [`RANK_TOLERANCE`].
    pub rank: usize,
}

/// The damping λ² of a damped inverse with singular values `sigma`: `λ_min²`, plus
/// `(1 − (σ_min/ε)²) λ_max²` when the smallest one above [`RANK_TOLERANCE`] is inside the
/// singular region `ε =` [`PRIORITY_SINGULAR_REGION`].
fn singular_damping(sigma: impl Iterator<Item = f64>) -> f64 {
    let sigma_min = sigma
        .filter(|s| *s > RANK_TOLERANCE)
        .fold(f64::INFINITY, f64::min);
    if sigma_min < PRIORITY_SINGULAR_REGION {
        let r = sigma_min / PRIORITY_SINGULAR_REGION;
        DLS_DAMPING_MIN.powi(2) + (1.0 - r * r) * DLS_DAMPING_MAX.powi(2)
    } else {
        DLS_DAMPING_MIN.powi(2)
    }
}

/// The damped pseudo-inverse of `a` (m × n, any shape, m or n may be zero) and its null-space
/// projector. The damping is `λ² = (1 − (σ_min/ε)²) λ_max²` when the smallest singular value
/// above the rank tolerance, `σ_min`, is below `ε =` [`PRIORITY_SINGULAR_REGION`], with
/// `λ_max =` [`DLS_DAMPING_MAX`], and [`DLS_DAMPING_MIN`]² otherwise.
pub fn damped_inverse(a: &DMatrix<f64>) -> DampedInverse {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return DampedInverse {
            inverse: DMatrix::zeros(n, m),
            null_projector: DMatrix::identity(n, n),
            rank: 0,
        };
    }
    // The singular values and vectors from the eigen-decomposition of the smaller Gram
    // matrix (A Aᵀ, m × m, for a task's few rows; Aᵀ A otherwise): the same `A^#` and `I − A⁺A`
    // as from the SVD of A, at a fraction of the cost in the 1 kHz loop (σ² = eigenvalue).
    let rows_side = m <= n;
    let gram = if rows_side {
        a * a.transpose()
    } else {
        a.transpose() * a
    };
    let eigen = gram.symmetric_eigen();
    let sigma: Vec<f64> = eigen
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt())
        .collect();
    let lambda2 = singular_damping(sigma.iter().copied());
    let mut inverse = DMatrix::zeros(n, m);
    let mut null_projector = DMatrix::identity(n, n);
    let mut rank = 0;
    for (k, s) in sigma.iter().copied().enumerate() {
        if s <= RANK_TOLERANCE {
            continue;
        }
        rank += 1;
        let w = eigen.eigenvectors.column(k);
        // Left and right singular vectors u, v with σ u = A v: from u (rows side) v = Aᵀu/σ,
        // from v (columns side) u = A v/σ. Rank-one updates in place: no temporaries.
        let (u, v) = if rows_side {
            let v = a.tr_mul(&w) / s;
            (w.into_owned(), v)
        } else {
            let u = a * w / s;
            (u, w.into_owned())
        };
        inverse.ger(s / (s * s + lambda2), &v, &u, 1.0);
        null_projector.ger(-1.0, &v, &v, 1.0);
    }
    DampedInverse {
        inverse,
        null_projector,
        rank,
    }
}

/// The solution of a prioritized solve: the joint velocities and the null space left over.
#[derive(Debug, Clone)]
pub struct PrioritizedSolution {
    /// `q̇ = q̇₁ + (J₂N₁)^# (v₂ − J₂ q̇₁)`.
    pub joint_velocities: DVector<f64>,
    /// The projector onto the joint motions that change neither task (n × n): where a
    /// posture velocity may go.
    pub null_projector: DMatrix<f64>,
}

/// Two tasks solved in order (see the module's *Task priority*): `primary` rows `J₁` (k × n)
/// with velocities `v₁` are met exactly when the arm can (up to the damping near a
/// singularity); `secondary` rows `J₂` with `v₂` as far as `J₁`'s null space allows, in the
/// least-squares sense.
pub fn prioritized_least_squares(
    primary: &DMatrix<f64>,
    primary_velocity: &DVector<f64>,
    secondary: &DMatrix<f64>,
    secondary_velocity: &DVector<f64>,
) -> PrioritizedSolution {
    let first = damped_inverse(primary);
    let qd1 = &first.inverse * primary_velocity;
    let projected = secondary * &first.null_projector;
    let second = damped_inverse(&projected);
    let residual = secondary_velocity - secondary * &qd1;
    let joint_velocities = qd1 + &first.null_projector * (&second.inverse * residual);
    // The null space of both: N₁ minus what J₂N₁ uses of it (J₂N₁'s row space lies in N₁'s).
    let null_projector = &first.null_projector * second.null_projector;
    PrioritizedSolution {
        joint_velocities,
        null_projector,
    }
}

/// The most joints [`prioritized_least_squares_fixed`] takes: every arm of `robots/` moves its
/// tool with at most seven.
pub const FIXED_SOLVE_JOINTS: usize = 8;

/// Six task rows over [`FIXED_SOLVE_JOINTS`] joints.
pub type TaskRows = SMatrix<f64, 6, FIXED_SOLVE_JOINTS>;
/// Joint velocities of the fixed-size solve.
pub type JointVector = SVector<f64, FIXED_SOLVE_JOINTS>;
/// A projector on the joints of the fixed-size solve.
pub type JointProjector = SMatrix<f64, FIXED_SOLVE_JOINTS, FIXED_SOLVE_JOINTS>;

/// [`damped_inverse`] of six rows over [`FIXED_SOLVE_JOINTS`] joints, on the stack: rows and
/// columns of zeros (fewer task rows, fewer joints) are singular directions it leaves out.
fn damped_inverse_fixed(a: &TaskRows) -> (SMatrix<f64, FIXED_SOLVE_JOINTS, 6>, JointProjector) {
    let eigen = (a * a.transpose()).symmetric_eigen();
    let sigma = eigen.eigenvalues.map(|l| l.max(0.0).sqrt());
    let lambda2 = singular_damping(sigma.iter().copied());
    let mut inverse = SMatrix::<f64, FIXED_SOLVE_JOINTS, 6>::zeros();
    let mut null_projector = JointProjector::identity();
    for (k, s) in sigma.iter().copied().enumerate() {
        if s <= RANK_TOLERANCE {
            continue;
        }
        let u: Vector6<f64> = eigen.eigenvectors.column(k).into_owned();
        let v = a.tr_mul(&u) / s;
        inverse.ger(s / (s * s + lambda2), &v, &u, 1.0);
        null_projector.ger(-1.0, &v, &v, 1.0);
    }
    (inverse, null_projector)
}

/// [`prioritized_least_squares`] for at most six primary rows over at most
/// [`FIXED_SOLVE_JOINTS`] joints, on the stack (no heap matrix in the 1 kHz loop). Unused
/// primary rows and unused joint columns are zero (and their velocities zero); the solution
/// is the dynamic one's, to rounding (a test compares the two).
pub fn prioritized_least_squares_fixed(
    primary: &TaskRows,
    primary_velocity: &Vector6<f64>,
    secondary: &TaskRows,
    secondary_velocity: &Vector6<f64>,
) -> (JointVector, JointProjector) {
    let (inverse1, null1) = damped_inverse_fixed(primary);
    let qd1 = inverse1 * primary_velocity;
    let projected = secondary * null1;
    let (inverse2, null2) = damped_inverse_fixed(&projected);
    let residual = secondary_velocity - secondary * qd1;
    (qd1 + null1 * (inverse2 * residual), null1 * null2)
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
    fn at_a_singularity_dls_takes_the_full_damping_and_never_moves_along_the_lost_direction() {
        // Rank 5: no joint moves the tool about z.
        let jacobian =
            DMatrix::<f64>::from_fn(6, 6, |r, c| if r == c && r < 5 { 1.0 } else { 0.0 });
        let about_z = damped_least_squares(&jacobian, &Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0));
        assert_eq!(about_z.amax(), 0.0, "{about_z}");
        // Manipulability 0: λ² = λ_min² + λ_max², so a unit twist along x gives 1 / (1 + λ²).
        let along_x = damped_least_squares(&jacobian, &Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0));
        let lambda2 = DLS_DAMPING_MIN.powi(2) + DLS_DAMPING_MAX.powi(2);
        assert!(
            (along_x[0] - 1.0 / (1.0 + lambda2)).abs() < 1e-12,
            "{along_x}"
        );
    }

    /// `A^#` and `I − A⁺A` straight from nalgebra's SVD, as `damped_inverse` defines them.
    fn svd_reference(a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>, usize) {
        let (m, n) = a.shape();
        let svd = a.clone().svd(true, true);
        let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
        let sigma = &svd.singular_values;
        let sigma_min = sigma
            .iter()
            .copied()
            .filter(|s| *s > RANK_TOLERANCE)
            .fold(f64::INFINITY, f64::min);
        let lambda2 = if sigma_min < PRIORITY_SINGULAR_REGION {
            let r = sigma_min / PRIORITY_SINGULAR_REGION;
            DLS_DAMPING_MIN.powi(2) + (1.0 - r * r) * DLS_DAMPING_MAX.powi(2)
        } else {
            DLS_DAMPING_MIN.powi(2)
        };
        let (mut inverse, mut null, mut rank) = (DMatrix::zeros(n, m), DMatrix::identity(n, n), 0);
        for (k, s) in sigma.iter().copied().enumerate() {
            if s > RANK_TOLERANCE {
                rank += 1;
                let v = v_t.row(k).transpose();
                inverse += &v * u.column(k).transpose() * (s / (s * s + lambda2));
                null -= &v * v.transpose();
            }
        }
        (inverse, null, rank)
    }

    #[test]
    fn the_damped_inverse_agrees_with_the_svd_for_every_shape_and_rank() {
        let full = |m: usize, n: usize| {
            DMatrix::<f64>::from_fn(m, n, |r, c| ((r * 7 + c * 3) as f64 * 0.37).sin() + 0.1)
        };
        let mut cases = vec![
            full(1, 7),
            full(3, 7),
            full(6, 7),
            full(6, 9),
            full(7, 5),
            full(6, 6),
        ];
        // Rank-deficient: a repeated row; a zero column (a finger's); a near-singular row pair
        // inside the damped region.
        let mut repeated = full(4, 7);
        let row = repeated.row(0).into_owned();
        repeated.set_row(3, &row);
        cases.push(repeated);
        let mut zero_column = full(6, 9);
        zero_column.column_mut(8).fill(0.0);
        cases.push(zero_column);
        let mut near = full(2, 7);
        let row = near.row(0).into_owned() + full(1, 7) * 0.005;
        near.set_row(1, &row);
        cases.push(near);
        for a in &cases {
            let d = damped_inverse(a);
            let (inverse, null, rank) = svd_reference(a);
            assert_eq!(d.rank, rank, "{a}");
            assert!(
                (&d.inverse - &inverse).amax() < 1e-9,
                "{a}: {} vs {inverse}",
                d.inverse
            );
            assert!((&d.null_projector - &null).amax() < 1e-9, "{a}");
        }
    }

    #[test]
    fn the_fixed_size_prioritized_solve_is_the_dynamic_one() {
        let full = |m: usize, n: usize, seed: f64| {
            DMatrix::<f64>::from_fn(m, n, |r, c| ((r * 7 + c * 3) as f64 * 0.37 + seed).sin())
        };
        for n in [5, 6, 7, 8] {
            for k in 0..=6 {
                let (j1, j2) = (full(k, n, 0.3), full(6, n, 1.1));
                let (v1, v2) = (
                    DVector::from_fn(k, |i, _| 0.1 * (i as f64 + 1.0)),
                    DVector::from_fn(6, |i, _| 0.05 - 0.02 * i as f64),
                );
                let dynamic = prioritized_least_squares(&j1, &v1, &j2, &v2);
                let (mut p, mut s) = (TaskRows::zeros(), TaskRows::zeros());
                p.view_mut((0, 0), (k, n)).copy_from(&j1);
                s.view_mut((0, 0), (6, n)).copy_from(&j2);
                let mut pv = Vector6::zeros();
                pv.rows_mut(0, k).copy_from(&v1);
                let sv = Vector6::from_iterator(v2.iter().copied());
                let (qd, null) = prioritized_least_squares_fixed(&p, &pv, &s, &sv);
                for c in 0..n {
                    let d = (qd[c] - dynamic.joint_velocities[c]).abs();
                    assert!(d < 1e-9, "n {n} k {k} joint {c}: {d}");
                    for c2 in 0..n {
                        let d = (null[(c, c2)] - dynamic.null_projector[(c, c2)]).abs();
                        assert!(d < 1e-9, "n {n} k {k} N[{c},{c2}]: {d}");
                    }
                }
                assert!(qd.rows(n, FIXED_SOLVE_JOINTS - n).iter().all(|v| *v == 0.0));
            }
        }
    }

    /// A 6 × 5 Jacobian (five joints, six task rows) of full column rank.
    fn five_joint_jacobian() -> DMatrix<f64> {
        DMatrix::<f64>::from_fn(6, 5, |r, c| {
            let (r, c) = (r as f64, c as f64);
            (0.7 * r + 1.3 * c).sin() + if (r - c).abs() < 0.5 { 2.0 } else { 0.0 }
        })
    }

    #[test]
    fn the_primary_rows_are_met_exactly_and_the_secondary_as_far_as_the_null_space_allows() {
        let jacobian = five_joint_jacobian();
        // Primary: rows 0..3 (three commanded directions); secondary: rows 3..6.
        let (j1, j2) = (
            jacobian.rows(0, 3).into_owned(),
            jacobian.rows(3, 3).into_owned(),
        );
        let v1 = DVector::from_vec(vec![0.1, -0.05, 0.02]);
        let v2 = DVector::from_vec(vec![0.3, -0.2, 0.1]);
        let s = prioritized_least_squares(&j1, &v1, &j2, &v2);
        let qd = &s.joint_velocities;
        assert!((&j1 * qd - &v1).norm() < 1e-5, "primary {}", &j1 * qd);
        // Five joints, three primary rows: two joint motions are left for three secondary
        // rows, which the secondary meets in the least-squares sense within them.
        let first = damped_inverse(&j1);
        assert_eq!(first.rank, 3);
        let n1 = &first.null_projector;
        let residual = &j2 * qd - &v2;
        let nudge = |d: &DVector<f64>| (&j2 * (qd + n1 * d) - &v2).norm();
        for k in 0..5 {
            let mut d = DVector::zeros(5);
            d[k] = 1e-3;
            assert!(
                nudge(&d) >= residual.norm() - 1e-9,
                "a null-space step helps the secondary"
            );
            d[k] = -1e-3;
            assert!(
                nudge(&d) >= residual.norm() - 1e-9,
                "a null-space step helps the secondary"
            );
        }
        assert!(
            residual.norm() > 1e-3,
            "three rows cannot all be met with two motions"
        );
        // No joint motion is left that changes neither task.
        assert!(s.null_projector.norm() < 1e-9, "{}", s.null_projector);
    }

    #[test]
    fn a_secondary_task_that_fits_in_the_null_space_is_met_too() {
        // 5 joints, 2 primary rows, 3 secondary rows: all five rows can be met.
        let jacobian = five_joint_jacobian().rows(0, 5).into_owned();
        let (j1, j2) = (
            jacobian.rows(0, 2).into_owned(),
            jacobian.rows(2, 3).into_owned(),
        );
        let v1 = DVector::from_vec(vec![0.1, -0.05]);
        let v2 = DVector::from_vec(vec![0.02, 0.04, -0.03]);
        let s = prioritized_least_squares(&j1, &v1, &j2, &v2);
        assert!((&j1 * &s.joint_velocities - &v1).norm() < 1e-5);
        assert!((&j2 * &s.joint_velocities - &v2).norm() < 1e-5);
    }

    #[test]
    fn a_rank_deficient_primary_is_met_where_it_can_be_and_the_null_space_is_what_is_left() {
        // Two identical primary rows: rank 1 of 2; six joints minus that one leave five.
        let row = DMatrix::from_row_slice(1, 6, &[1.0, 0.5, 0.0, -0.2, 0.0, 0.3]);
        let j1 = DMatrix::from_fn(2, 6, |_, c| row[(0, c)]);
        let d = damped_inverse(&j1);
        assert_eq!(d.rank, 1);
        let trace: f64 = (0..6).map(|i| d.null_projector[(i, i)]).sum();
        assert!((trace - 5.0).abs() < 1e-9, "{trace}");
        let qd = &d.inverse * DVector::from_vec(vec![0.1, 0.1]);
        assert!(((&row * &qd)[0] - 0.1).abs() < 1e-5);
        // Nothing commanded: no motion, and every joint motion is free.
        let none = prioritized_least_squares(
            &DMatrix::zeros(0, 6),
            &DVector::zeros(0),
            &DMatrix::zeros(0, 6),
            &DVector::zeros(0),
        );
        assert!(none.joint_velocities.norm() == 0.0);
        assert!((none.null_projector - DMatrix::<f64>::identity(6, 6)).norm() < 1e-12);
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
