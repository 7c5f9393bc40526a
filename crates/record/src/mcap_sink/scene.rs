//! The scene of `/scene`: every body's shapes as a Foxglove scene entity, frame-locked to the
//! body's frame, so that `/tf` moves it.

use foxglove::messages as fg;

use super::timestamp;
use crate::{Body, Geometry, Pose, Shape};

/// The scene at the run's start: one entity per body, named after it.
pub(super) fn scene_update(bodies: &[Body]) -> fg::SceneUpdate {
    let entities = bodies
        .iter()
        .map(|body| {
            let [r, g, b, a] = body.color.map(f64::from);
            let mut entity = fg::SceneEntity {
                timestamp: Some(timestamp(0.0)),
                frame_id: body.name.clone(),
                id: body.name.clone(),
                // Moves with its frame as `/tf` updates it.
                frame_locked: true,
                ..Default::default()
            };
            for shape in &body.shapes {
                add_shape(&mut entity, shape, fg::Color { r, g, b, a });
            }
            entity
        })
        .collect();
    fg::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

pub(super) fn fg_pose(pose: &Pose) -> fg::Pose {
    let [x, y, z] = pose.translation;
    let [qx, qy, qz, qw] = pose.rotation_xyzw;
    fg::Pose {
        position: Some(fg::Vector3 { x, y, z }),
        orientation: Some(fg::Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    }
}

/// A pose composed with an offset along the pose's own z axis, for the
/// two spheres of a capsule.
fn offset_along_z(pose: &Pose, dz: f64) -> Pose {
    let [x, y, z, w] = pose.rotation_xyzw;
    // The rotated z axis is the third column of the rotation matrix.
    let axis = [
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    ];
    let t = pose.translation;
    Pose {
        translation: [
            t[0] + dz * axis[0],
            t[1] + dz * axis[1],
            t[2] + dz * axis[2],
        ],
        rotation_xyzw: pose.rotation_xyzw,
    }
}

/// Adds one shape's primitives to a scene entity. Foxglove has no capsule
/// or plane: a capsule is a cylinder and two spheres, a plane a thin 20 m
/// square just below z = 0.
fn add_shape(entity: &mut fg::SceneEntity, shape: &Shape, color: fg::Color) {
    let pose = &shape.body_from_shape;
    let size = |x: f64, y: f64, z: f64| Some(fg::Vector3 { x, y, z });
    match &shape.geometry {
        Geometry::Box {
            half_extents_m: [hx, hy, hz],
        } => entity.cubes.push(fg::CubePrimitive {
            pose: Some(fg_pose(pose)),
            size: size(2.0 * hx, 2.0 * hy, 2.0 * hz),
            color: Some(color),
        }),
        Geometry::Sphere { radius_m: r } => entity.spheres.push(fg::SpherePrimitive {
            pose: Some(fg_pose(pose)),
            size: size(2.0 * r, 2.0 * r, 2.0 * r),
            color: Some(color),
        }),
        Geometry::Cylinder {
            radius_m: r,
            half_height_m: h,
        }
        | Geometry::Capsule {
            radius_m: r,
            half_height_m: h,
        } => {
            entity.cylinders.push(fg::CylinderPrimitive {
                pose: Some(fg_pose(pose)),
                size: size(2.0 * r, 2.0 * r, 2.0 * h),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(color),
            });
            // A capsule's ends: a sphere at each end of its cylinder.
            if matches!(shape.geometry, Geometry::Capsule { .. }) {
                for dz in [-h, *h] {
                    entity.spheres.push(fg::SpherePrimitive {
                        pose: Some(fg_pose(&offset_along_z(pose, dz))),
                        size: size(2.0 * r, 2.0 * r, 2.0 * r),
                        color: Some(color),
                    });
                }
            }
        }
        Geometry::Mesh {
            vertices_m,
            triangles,
        } => {
            entity.triangles.push(fg::TriangleListPrimitive {
                pose: Some(fg_pose(pose)),
                points: vertices_m
                    .iter()
                    .map(|&[x, y, z]| fg::Point3 { x, y, z })
                    .collect(),
                color: Some(color),
                colors: Vec::new(),
                indices: triangles.iter().flatten().copied().collect(),
            });
        }
        Geometry::Plane => entity.cubes.push(fg::CubePrimitive {
            pose: Some(fg_pose(&offset_along_z(pose, -0.0005))),
            size: size(20.0, 20.0, 0.001),
            color: Some(color),
        }),
    }
}
