//! Links joined by fixed joints made one rigid body before the URDF becomes a multibody
//! (MuJoCo's `fusestatic`; [`crate::RobotSpec::fuse_fixed_links`]).
//!
//! A link on a `fixed` joint moves exactly as its parent does: the two are one rigid body.
//! rapier3d-urdf removes such a link only when it is empty (a frame: `tool0`, `ft_sensor`); one
//! with collision or inertia (a sensor's housing, a probe, a hand) stays a multibody link of its
//! own, on a joint with no degree of freedom, and every multibody link costs its share of the
//! mass matrix, its factorisation and the forward kinematics at every step. So each link on a
//! fixed joint is fused into its *target*, the nearest link above it whose parent joint moves
//! (or the root): its inertia is merged into the target's ([`merged_inertial`]), its collisions
//! (and visuals) move there, and it is left empty for the converter to squeeze away
//! ([`fuse_fixed_links`]). The moving joints below it hang from the target instead.
//!
//! The colliders themselves are those the converter built for the file as written, moved onto
//! the target's body ([`move_colliders`]), so that every collider still knows its own link:
//! contact reports, the F/T sensor's tool side, the recording and the start-overlap check name
//! the links of the file, not the bodies they became.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Vector3};
use rapier3d_urdf::urdf_rs::{self, Inertial, JointType, Robot};
use rapier3d_urdf::{UrdfLoaderOptions, UrdfRobot};

use crate::convert::{iso_from_xyz_rpy, pose_from_na, pose_to_na};

/// The converter's robot, fused or not, and what the file as written says about its links.
pub(crate) struct Converted {
    /// What the multibody is built from.
    pub(crate) robot: UrdfRobot,
    /// Per link of `robot`, the URDF link each of its colliders was built for, in order.
    pub(crate) collider_owners: Vec<Vec<String>>,
    /// The links the converter makes a body of in the file as written, in its order.
    pub(crate) own_links: Vec<String>,
    /// The pairs of `own_links` indices a joint joins in the file as written, both ways round.
    pub(crate) own_neighbours: HashSet<(usize, usize)>,
}

/// Converts `robot` with `options`, its links on fixed joints fused when `fuse` is set. The
/// colliders are built for the file as written, so each knows its own link, and moved onto the
/// fused bodies after ([`move_colliders`]); the fused robot is converted without colliders, for
/// its bodies and joints.
pub(crate) fn convert(
    robot: &Robot,
    options: UrdfLoaderOptions,
    fuse: bool,
    zero_frames: &BTreeMap<String, Isometry3<f64>>,
) -> Converted {
    // Mesh filenames are absolute after resolution, so the mesh directory is irrelevant.
    let mut unfused = UrdfRobot::from_robot(robot, options.clone(), Path::new(""));
    let names: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
    let own_links = unfused
        .links
        .iter()
        .map(|l| names[l.urdf_link_index].clone())
        .collect();
    let own_neighbours = unfused
        .joints
        .iter()
        .flat_map(|j| [(j.link1, j.link2), (j.link2, j.link1)])
        .collect();
    let (robot, collider_owners) = if fuse {
        let options = UrdfLoaderOptions {
            create_colliders_from_collision_shapes: false,
            ..options
        };
        let mut fused = UrdfRobot::from_robot(
            &fuse_fixed_links(robot, zero_frames),
            options,
            Path::new(""),
        );
        let targets = fusion_targets(robot);
        let owners = move_colliders(&mut unfused, &mut fused, &names, &targets, zero_frames);
        (fused, owners)
    } else {
        let owners = unfused
            .links
            .iter()
            .map(|l| vec![names[l.urdf_link_index].clone(); l.colliders.len()])
            .collect();
        (unfused, owners)
    };
    Converted {
        robot,
        collider_owners,
        own_links,
        own_neighbours,
    }
}

/// For every link, the link it becomes part of: itself when it is a root or its parent joint
/// moves, otherwise its parent's target. Chains of fixed links end at one target.
pub(crate) fn fusion_targets(robot: &Robot) -> BTreeMap<String, String> {
    let parent_joint: BTreeMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    robot
        .links
        .iter()
        .map(|link| {
            let mut target = link.name.as_str();
            // A tree (checked when the file was parsed): the walk ends at a root.
            while let Some(joint) = parent_joint
                .get(target)
                .filter(|j| j.joint_type == JointType::Fixed)
            {
                target = joint.parent.link.as_str();
            }
            (link.name.clone(), target.to_string())
        })
        .collect()
}

/// `link`'s frame in its target's frame (`target_from_link`), from the links' frames with all
/// joints at zero ([`crate::urdf::zero_config_frames`]): only fixed joints lie between them.
pub(crate) fn target_from_link(
    zero_frames: &BTreeMap<String, Isometry3<f64>>,
    target: &str,
    link: &str,
) -> Isometry3<f64> {
    if target == link {
        return Isometry3::identity();
    }
    let frame = |name: &str| zero_frames.get(name).copied().unwrap_or_default();
    frame(target).inverse() * frame(link)
}

/// `robot` with every link on a fixed joint fused into its target: its collisions moved to the
/// target (their origins composed, so they stay where they were), its inertial merged into the
/// target's, its moving child joints re-attached to the target, and the link itself left with
/// no collision, visual or inertial, which the converter squeezes away. Links and joints keep
/// their indices, so the converter's `urdf_link_index` and `source_urdf_joint_index` still
/// point into `robot`.
pub(crate) fn fuse_fixed_links(
    robot: &Robot,
    zero_frames: &BTreeMap<String, Isometry3<f64>>,
) -> Robot {
    let targets = fusion_targets(robot);
    let index = crate::urdf::link_index(robot);
    let mut fused = robot.clone();
    // Composed here in f64; the converter would compose them itself when it squeezes the empty
    // link, but through its own f32 poses.
    for joint in &mut fused.joints {
        let target = &targets[&joint.parent.link];
        if joint.joint_type == JointType::Fixed || *target == joint.parent.link {
            continue;
        }
        let origin = target_from_link(zero_frames, target, &joint.parent.link)
            * iso_from_xyz_rpy(joint.origin.xyz.0, joint.origin.rpy.0);
        joint.origin = urdf_pose(&origin);
        joint.parent.link.clone_from(target);
    }
    let mut inertials: BTreeMap<usize, Vec<(Isometry3<f64>, Inertial)>> = BTreeMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        let target = &targets[&link.name];
        if *target == link.name {
            continue;
        }
        let t = index[target.as_str()];
        let target_from_link = target_from_link(zero_frames, target, &link.name);
        for collision in &link.collision {
            let mut moved = collision.clone();
            moved.origin = urdf_pose(
                &(target_from_link
                    * iso_from_xyz_rpy(collision.origin.xyz.0, collision.origin.rpy.0)),
            );
            fused.links[t].collision.push(moved);
        }
        // Not drawn from the URDF, but what makes a link non-empty to the converter: a target
        // that took a link with a visual keeps a body, as that link had one.
        for visual in &link.visual {
            let mut moved = visual.clone();
            moved.origin = urdf_pose(
                &(target_from_link * iso_from_xyz_rpy(visual.origin.xyz.0, visual.origin.rpy.0)),
            );
            fused.links[t].visual.push(moved);
        }
        if !is_zero(&link.inertial) {
            inertials
                .entry(t)
                .or_insert_with(|| vec![(Isometry3::identity(), robot.links[t].inertial.clone())])
                .push((target_from_link, link.inertial.clone()));
        }
        let emptied = &mut fused.links[i];
        emptied.collision.clear();
        emptied.visual.clear();
        emptied.inertial = Inertial::default();
    }
    // A target that took no mass keeps its own inertial exactly as the file gives it.
    for (t, parts) in inertials {
        fused.links[t].inertial = merged_inertial(&parts);
    }
    fused
}

/// One inertial equivalent to `parts`, each an inertial with its link's frame in the common
/// frame (`frame_from_link`): the total mass, the centre of mass
/// `c = Σ mᵢ cᵢ / Σ mᵢ`, and the inertia about `c` in the common frame's axes,
/// `I = Σ Rᵢ Iᵢ Rᵢᵀ + mᵢ (|dᵢ|² E − dᵢ dᵢᵀ)` with `dᵢ = cᵢ − c` (parallel axes), where `Rᵢ`
/// turns inertial `i`'s axes (its link's frame and its origin's `rpy`) into the common ones.
/// The result's origin has no rotation and the full tensor. Massless parts (an inertia with
/// no mass) add their rotated inertia only; when all are massless the centre is the origin.
pub(crate) fn merged_inertial(parts: &[(Isometry3<f64>, Inertial)]) -> Inertial {
    let placed: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = parts
        .iter()
        .map(|(frame_from_link, inertial)| {
            let link_from_inertial = iso_from_xyz_rpy(inertial.origin.xyz.0, inertial.origin.rpy.0);
            let frame_from_inertial = frame_from_link * link_from_inertial;
            let i = &inertial.inertia;
            let tensor = Matrix3::new(
                i.ixx, i.ixy, i.ixz, //
                i.ixy, i.iyy, i.iyz, //
                i.ixz, i.iyz, i.izz,
            );
            let rotation = frame_from_inertial.rotation.to_rotation_matrix();
            (
                inertial.mass.value,
                frame_from_inertial.translation.vector,
                rotation.matrix() * tensor * rotation.matrix().transpose(),
            )
        })
        .collect();
    let mass_kg: f64 = placed.iter().map(|(m, _, _)| m).sum();
    let centre = if mass_kg > 0.0 {
        placed.iter().map(|(m, c, _)| c * *m).sum::<Vector3<f64>>() / mass_kg
    } else {
        Vector3::zeros()
    };
    let inertia: Matrix3<f64> = placed
        .iter()
        .map(|(m, c, rotated)| {
            let d = c - centre;
            rotated + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
        })
        .sum();
    Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(centre.into()),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: mass_kg },
        inertia: urdf_rs::Inertia {
            ixx: inertia[(0, 0)],
            ixy: inertia[(0, 1)],
            ixz: inertia[(0, 2)],
            iyy: inertia[(1, 1)],
            iyz: inertia[(1, 2)],
            izz: inertia[(2, 2)],
        },
    }
}

/// Moves the colliders the converter built for the robot as written (`unfused`) onto the
/// bodies of the fused robot (`fused`, converted without colliders), each placed by its link's
/// frame in its target's, and returns, per link of `fused`, the original link of each of its
/// colliders in order. `names` are the URDF's link names by index.
pub(crate) fn move_colliders(
    unfused: &mut UrdfRobot,
    fused: &mut UrdfRobot,
    names: &[String],
    targets: &BTreeMap<String, String>,
    zero_frames: &BTreeMap<String, Isometry3<f64>>,
) -> Vec<Vec<String>> {
    let mut owners = vec![Vec::new(); fused.links.len()];
    for link in &mut unfused.links {
        let name = &names[link.urdf_link_index];
        let target = &targets[name];
        let Some(f) = fused
            .links
            .iter()
            .position(|l| names[l.urdf_link_index] == *target)
        else {
            // Its target has no body: then nothing was fused into it, and this link had no
            // collider to move either (its collisions would have made the target non-empty).
            continue;
        };
        let target_from_link = target_from_link(zero_frames, target, name);
        for mut collider in std::mem::take(&mut link.colliders) {
            if target != name {
                let placed = target_from_link * pose_to_na(collider.collider.position());
                collider.collider.set_position(pose_from_na(&placed));
            }
            fused.links[f].colliders.push(collider);
            owners[f].push(name.clone());
        }
    }
    owners
}

fn is_zero(inertial: &Inertial) -> bool {
    let i = &inertial.inertia;
    inertial.mass.value == 0.0
        && [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]
            .iter()
            .all(|v| *v == 0.0)
}

fn urdf_pose(pose: &Isometry3<f64>) -> urdf_rs::Pose {
    let (roll, pitch, yaw) = pose.rotation.euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3(pose.translation.vector.into()),
        rpy: urdf_rs::Vec3([roll, pitch, yaw]),
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod inertial_tests {
    use super::*;

    fn inertial(mass: f64, xyz: [f64; 3], rpy: [f64; 3], diagonal: [f64; 3]) -> Inertial {
        Inertial {
            origin: urdf_rs::Pose {
                xyz: urdf_rs::Vec3(xyz),
                rpy: urdf_rs::Vec3(rpy),
            },
            mass: urdf_rs::Mass { value: mass },
            inertia: urdf_rs::Inertia {
                ixx: diagonal[0],
                ixy: 0.0,
                ixz: 0.0,
                iyy: diagonal[1],
                iyz: 0.0,
                izz: diagonal[2],
            },
        }
    }

    #[test]
    fn two_point_masses_merge_into_the_textbook_dumbbell() {
        // 1 kg and 3 kg on the x axis, 4 m apart: centre 3 m from the first, and about it
        // m₁d₁² + m₂d₂² = 9 + 3 = 12 kg·m² about y and z, nothing about x.
        let parts = [
            (
                Isometry3::identity(),
                inertial(1.0, [0.0; 3], [0.0; 3], [0.0; 3]),
            ),
            (
                Isometry3::translation(4.0, 0.0, 0.0),
                inertial(3.0, [0.0; 3], [0.0; 3], [0.0; 3]),
            ),
        ];
        let m = merged_inertial(&parts);
        assert_eq!(m.mass.value, 4.0);
        assert_eq!(m.origin.xyz.0, [3.0, 0.0, 0.0]);
        let i = &m.inertia;
        assert_eq!([i.ixx, i.iyy, i.izz], [0.0, 12.0, 12.0]);
        assert_eq!([i.ixy, i.ixz, i.iyz], [0.0; 3]);
    }

    #[test]
    fn a_rotated_inertial_is_turned_into_the_common_axes() {
        // A rod's inertia (small about its axis x) under a quarter turn about z, once by the
        // link's frame and once by the inertial's own rpy: both times its axis is y.
        let rod = [0.01, 1.0, 1.0];
        let quarter = std::f64::consts::FRAC_PI_2;
        for (frame, rpy) in [
            (Isometry3::rotation(Vector3::z() * quarter), [0.0, 0.0, 0.0]),
            (Isometry3::identity(), [0.0, 0.0, quarter]),
        ] {
            let m = merged_inertial(&[(frame, inertial(2.0, [0.0; 3], rpy, rod))]);
            let i = &m.inertia;
            for (got, want) in [(i.ixx, 1.0), (i.iyy, 0.01), (i.izz, 1.0), (i.ixy, 0.0)] {
                assert!((got - want).abs() < 1e-12, "{:?}", m.inertia);
            }
        }
    }
}
