//! Collision geometry of every body, in a form a recorder or viewer can draw.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rapier3d::parry::shape::Shape;

use crate::convert::{pose_to_na, vec_to_na};
use crate::sim::Sim;

/// Whether a body is part of the robot or a named object of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A robot link, named after its URDF link.
    Link,
    /// A world object, named as in its [`crate::ObjectSpec`].
    Object,
}

/// A body's name and collision shapes; [`crate::Sim::body_poses`] gives where it is each tick.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyGeometry {
    /// URDF link name or object name.
    pub name: String,
    /// Robot link or object.
    pub kind: BodyKind,
    /// The shapes, each placed in the body's frame.
    pub shapes: Vec<ShapeGeometry>,
}

/// One collision shape of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeGeometry {
    /// Pose of the shape in its body's frame.
    pub body_from_shape: Isometry3<f64>,
    /// The shape, in its own frame.
    pub shape: ShapeKind,
}

/// A collision shape in its own frame (centred, axis along z where it has one).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A box with full side lengths.
    Box {
        /// Full side lengths along x, y, z, m.
        size: [f64; 3],
    },
    /// A cylinder along z, centred.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Full height, m.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A capsule along z, centred: a segment of length `height` swept by a sphere.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the central segment, m.
        height: f64,
    },
    /// A triangle mesh (the convex hull used as collider, for meshes from URDF).
    Mesh {
        /// Vertices, m.
        vertices: Vec<[f64; 3]>,
        /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
        triangles: Vec<[u32; 3]>,
    },
    /// A shape this description does not cover (its name, for diagnostics).
    Other(String),
}

impl Sim {
    /// Every robot link with a body in the URDF as written (collision, visual or inertia) and
    /// every object, with its collision shapes in its own frame. A link fused into its parent
    /// ([`crate::RobotSpec::fuse_fixed_links`]) is still listed on its own, with its own shapes.
    pub fn bodies(&self) -> Vec<BodyGeometry> {
        let mut out = Vec::new();
        for link in &self.robot.link_bodies {
            let link_from_body = link.frame.body_from_link.inverse();
            let mut shapes = Vec::new();
            for c in link
                .colliders
                .iter()
                .filter_map(|c| self.world.colliders.get(*c))
            {
                let local = c.position_wrt_parent().copied().unwrap_or(*c.position());
                describe(c.shape(), link_from_body * pose_to_na(&local), &mut shapes);
            }
            out.push(BodyGeometry {
                name: link.name.clone(),
                kind: BodyKind::Link,
                shapes,
            });
        }
        for (name, entry) in &self.objects {
            let mut shapes = Vec::new();
            if let Some(rb) = self.world.bodies.get(entry.body) {
                for c in rb
                    .colliders()
                    .iter()
                    .filter_map(|c| self.world.colliders.get(*c))
                {
                    let local = c.position_wrt_parent().copied().unwrap_or(*c.position());
                    describe(c.shape(), pose_to_na(&local), &mut shapes);
                }
            }
            out.push(BodyGeometry {
                name: name.clone(),
                kind: BodyKind::Object,
                shapes,
            });
        }
        out
    }

    /// The world pose of every body of [`Sim::bodies`], in the same order: a link's is its own
    /// frame's, on whichever rapier body carries it.
    pub fn body_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        self.body_poses_by_name()
            .map(|(name, pose)| (name.to_owned(), pose))
            .collect()
    }

    /// [`Sim::body_poses`] with the names borrowed: what a recording reads on every logged
    /// tick, without a string allocated per body.
    pub fn body_poses_by_name(&self) -> impl Iterator<Item = (&str, Isometry3<f64>)> + '_ {
        self.robot
            .link_bodies
            .iter()
            .map(|link| {
                // Most links are their body's own frame (every one unfused): called every
                // logged tick, so no pose product for those.
                let pose = if link.frame.body_from_link == Isometry3::identity() {
                    self.body_pose(link.frame.body)
                } else {
                    self.link_pose(&link.frame)
                };
                (link.name.as_str(), pose)
            })
            .chain(
                self.objects
                    .iter()
                    .map(|(name, o)| (name.as_str(), self.body_pose(o.body))),
            )
    }
}

/// Rapier's cylinders and capsules stand along y; the public description puts them along z.
fn y_up_to_z_up() -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
    )
}

/// Appends the description of `shape` placed at `body_from_shape` to `out`.
pub(crate) fn describe(
    shape: &dyn Shape,
    body_from_shape: Isometry3<f64>,
    out: &mut Vec<ShapeGeometry>,
) {
    let mut push = |pose: Isometry3<f64>, kind: ShapeKind| {
        out.push(ShapeGeometry {
            body_from_shape: pose,
            shape: kind,
        })
    };
    if let Some(c) = shape.as_cuboid() {
        let h = vec_to_na(c.half_extents) * 2.0;
        push(
            body_from_shape,
            ShapeKind::Box {
                size: [h.x, h.y, h.z],
            },
        );
    } else if let Some(b) = shape.as_ball() {
        push(
            body_from_shape,
            ShapeKind::Sphere {
                radius: f64::from(b.radius),
            },
        );
    } else if let Some(c) = shape.as_cylinder() {
        push(
            body_from_shape * y_up_to_z_up(),
            ShapeKind::Cylinder {
                radius: f64::from(c.radius),
                height: 2.0 * f64::from(c.half_height),
            },
        );
    } else if let Some(c) = shape.as_capsule() {
        let a = vec_to_na(c.segment.a);
        let b = vec_to_na(c.segment.b);
        let axis = b - a;
        let rotation =
            UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        let centre = Isometry3::from_parts(nalgebra::Translation3::from((a + b) / 2.0), rotation);
        push(
            body_from_shape * centre,
            ShapeKind::Capsule {
                radius: f64::from(c.radius),
                height: axis.norm(),
            },
        );
    } else if let Some(p) = shape.as_convex_polyhedron() {
        let (vertices, triangles) = p.to_trimesh();
        push(
            body_from_shape,
            ShapeKind::Mesh {
                vertices: vertices.into_iter().map(|v| vec_to_na(v).into()).collect(),
                triangles,
            },
        );
    } else if let Some(m) = shape.as_trimesh() {
        push(
            body_from_shape,
            ShapeKind::Mesh {
                vertices: m.vertices().iter().map(|v| vec_to_na(*v).into()).collect(),
                triangles: m.indices().to_vec(),
            },
        );
    } else if let Some(c) = shape.as_compound() {
        for (pose, sub) in c.shapes() {
            describe(sub.as_ref(), body_from_shape * pose_to_na(pose), out);
        }
    } else {
        push(
            body_from_shape,
            ShapeKind::Other(format!("{:?}", shape.shape_type())),
        );
    }
}
