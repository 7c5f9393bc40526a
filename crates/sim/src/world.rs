//! The world's named objects: adding, removing and moving them, and the geometry queries
//! the executor's predicates ask about them (distance from the tool, a clear path to it).
//!
//! An object is one rapier body with one collider, fixed or movable ([`ObjectSpec::movable`]),
//! named in the Sim's collider names so contacts with it are reported by name. A movable object
//! with a [`JointSpec`] is held by an impulse joint to a fixed anchor body (no collider) at the
//! pose its spec gives: a revolute joint about its axis, its friction a motor with target
//! velocity 0 whose torque is bounded by the friction (static while the torque stays below,
//! sliding against it above: Coulomb friction), its limits the joint's. After every
//! edit the query structures are refreshed at once, so a query right after an edit sees it.

use nalgebra::{Isometry3, Vector3};
use rapier3d::dynamics::{
    CoefficientCombineRule, ImpulseJointHandle, MotorModel, RevoluteJointBuilder, RigidBodyBuilder,
    RigidBodyHandle,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, SharedShape};
use rapier3d::parry::query::{self, ShapeCastOptions};

use crate::convert::{f32_of, iso_from_xyz_rpy, pose_from_na, vec_from_na, vec_to_na};
use crate::error::{SimError, invalid};
use crate::sim::Sim;
use crate::spec::{DEFAULT_FRICTION, JointSpec, ObjectSpec, ShapeSpec};

/// A named object of the world: its spec as added, its body and its one collider.
#[derive(Debug)]
pub(crate) struct ObjectEntry {
    pub(crate) spec: ObjectSpec,
    pub(crate) body: RigidBodyHandle,
    pub(crate) collider: ColliderHandle,
    /// The joint holding it to the world, if its spec has one.
    pub(crate) joint: Option<JointEntry>,
}

/// An object's joint: the fixed body it is held to and the joint itself.
#[derive(Debug)]
pub(crate) struct JointEntry {
    pub(crate) anchor: RigidBodyHandle,
    #[allow(dead_code)] // removed with the anchor; kept to name the joint when debugging
    pub(crate) handle: ImpulseJointHandle,
    /// The joint's axis in the object's frame, unit length.
    pub(crate) axis: Vector3<f64>,
}

/// The damping of the friction motor of a joint ([`JointSpec::Revolute`]), 1/s: large, so that
/// below its bounded torque the motor holds the joint still within a step (what makes the
/// friction static); the bound, not this, sets the sliding torque. Acceleration-based (scaled
/// by the body's inertia): force-based, the same damping on a light cap's tiny inertia made
/// the motor overshoot, and a torque below the friction spun it.
const JOINT_FRICTION_DAMPING: f32 = 1e8;

/// The density of an object whose spec gives no `mass_kg`, kg/m³: water's.
const DEFAULT_DENSITY_KG_M3: f64 = 1000.0;

impl Sim {
    /// Whether an object of that name is in the world.
    pub fn has_object(&self, name: &str) -> bool {
        self.objects.contains_key(name)
    }

    /// Names of the objects, sorted.
    pub fn object_names(&self) -> Vec<String> {
        self.objects.keys().cloned().collect()
    }

    /// The spec an object was added with (its position is where it was added, not where it is).
    pub fn object_spec(&self, name: &str) -> Option<&ObjectSpec> {
        self.objects.get(name).map(|o| &o.spec)
    }

    /// World pose of an object's centre.
    pub fn object_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        self.objects.get(name).map(|o| self.body_pose(o.body))
    }

    /// Adds an object; its name must be new.
    pub fn add_object(&mut self, spec: &ObjectSpec) -> Result<(), SimError> {
        if self.objects.contains_key(&spec.name) {
            return Err(SimError::DuplicateObject {
                object: spec.name.clone(),
            });
        }
        if let Some(p) = spec.check().into_iter().next() {
            let field = format!("objects[{}].{}", spec.name, p.path.join("."));
            return Err(invalid(field, p.message));
        }
        // A mesh not yet read (a spec built in code) is read now, against the world's
        // base directory; the entry keeps the loaded spec, which the nominal model needs.
        let mut spec = spec.clone();
        spec.load_mesh(&self.base_dir)?;
        let spec = &spec;
        let shape = match &spec.shape {
            ShapeSpec::Box { size } => SharedShape::cuboid(
                f32_of(size[0] / 2.0),
                f32_of(size[1] / 2.0),
                f32_of(size[2] / 2.0),
            ),
            ShapeSpec::Cylinder { radius, height } => {
                SharedShape::cylinder(f32_of(height / 2.0), f32_of(*radius))
            }
            ShapeSpec::Sphere { radius } => SharedShape::ball(f32_of(*radius)),
            ShapeSpec::Mesh(mesh) => {
                let data = mesh.loaded().ok_or_else(|| {
                    invalid(format!("objects[{}].shape.mesh", spec.name), "not loaded")
                })?;
                data.collider(mesh.collision_for(spec.movable))
                    .map_err(|message| SimError::ObjectMesh {
                        object: spec.name.clone(),
                        file: mesh.file.clone(),
                        mesh_path: data.path().to_path_buf(),
                        message,
                    })?
            }
        };
        let friction = spec.friction.unwrap_or(DEFAULT_FRICTION);
        let pose = pose_from_na(&iso_from_xyz_rpy(spec.position, spec.rpy));
        let builder = if spec.movable {
            RigidBodyBuilder::dynamic().can_sleep(false)
        } else {
            RigidBodyBuilder::fixed()
        };
        let body = self.world.bodies.insert(builder.pose(pose));
        let mut collider = ColliderBuilder::new(shape)
            .friction(f32_of(friction))
            .friction_combine_rule(CoefficientCombineRule::Min)
            .active_hooks(crate::speculative::HOOKS);
        if matches!(spec.shape, ShapeSpec::Cylinder { .. }) {
            // Rapier's cylinder axis is y; the spec's is the object's z.
            collider = collider.rotation(rapier3d::math::Vector::X * std::f32::consts::FRAC_PI_2);
        }
        match (&spec.shape, spec.mass_kg) {
            // The solid the file encloses, whatever the collider approximates it with (a
            // decomposition's pieces overlap and miss corners; a hull fills the holes).
            (ShapeSpec::Mesh(mesh), m) => {
                if let Some(data) = mesh.loaded() {
                    let mass_kg = m.unwrap_or(DEFAULT_DENSITY_KG_M3 * data.volume_m3());
                    collider = collider.mass_properties(data.mass_properties(mass_kg));
                }
            }
            (_, Some(m)) => collider = collider.mass(f32_of(m)),
            (_, None) => collider = collider.density(f32_of(DEFAULT_DENSITY_KG_M3)),
        }
        let collider =
            self.world
                .colliders
                .insert_with_parent(collider, body, &mut self.world.bodies);
        let joint = spec
            .joint
            .as_ref()
            .map(|j| self.insert_joint(j, body, pose));
        self.collider_names.insert(collider, spec.name.clone());
        self.objects.insert(
            spec.name.clone(),
            ObjectEntry {
                spec: spec.clone(),
                body,
                collider,
                joint,
            },
        );
        self.refresh_queries();
        Ok(())
    }

    /// Removes an object from the world.
    pub fn remove_object(&mut self, name: &str) -> Result<(), SimError> {
        let entry = self
            .objects
            .remove(name)
            .ok_or_else(|| SimError::UnknownObject {
                object: name.into(),
            })?;
        self.collider_names.remove(&entry.collider);
        // Removing a body removes its joints too.
        self.world.remove_body_with_colliders(entry.body, true);
        if let Some(joint) = entry.joint {
            self.world.remove_body_with_colliders(joint.anchor, true);
        }
        self.refresh_queries();
        Ok(())
    }

    /// The joint of `spec`'s object, between `body` and a new fixed anchor at `pose` (the
    /// object's pose as added), both joint frames at the object's centre with the joint's
    /// axis: the joint's angle is 0 at the pose the spec gives.
    fn insert_joint(
        &mut self,
        spec: &JointSpec,
        body: RigidBodyHandle,
        pose: rapier3d::math::Pose,
    ) -> JointEntry {
        let JointSpec::Revolute {
            axis,
            friction_nm,
            limits_rad,
        } = spec;
        let axis = Vector3::from(*axis).normalize();
        let anchor = self
            .world
            .bodies
            .insert(RigidBodyBuilder::fixed().pose(pose));
        let mut joint = RevoluteJointBuilder::new(vec_from_na(&axis))
            .motor_model(MotorModel::AccelerationBased)
            .motor_velocity(0.0, JOINT_FRICTION_DAMPING)
            .motor_max_force(f32_of(*friction_nm));
        if let Some([lower, upper]) = limits_rad {
            joint = joint.limits([f32_of(*lower), f32_of(*upper)]);
        }
        let handle = self.world.impulse_joints.insert(anchor, body, joint, true);
        JointEntry {
            anchor,
            handle,
            axis,
        }
    }

    /// How far an object held by a joint has turned about the joint's axis from the pose its
    /// spec gives, rad, in (−π, π] (right-handed about the axis); `None` for an object without
    /// a joint or that is not in the world. The twist part of the body's rotation relative to
    /// its anchor, so it reads the turn even while the joint's other axes give a little.
    pub fn object_joint_angle(&self, name: &str) -> Option<f64> {
        let entry = self.objects.get(name)?;
        let joint = entry.joint.as_ref()?;
        let anchor = self.body_pose(joint.anchor);
        let body = self.body_pose(entry.body);
        let q = (anchor.rotation.inverse() * body.rotation).into_inner();
        let along = q.imag().dot(&joint.axis);
        let angle = 2.0 * along.atan2(q.w);
        // q and −q are the same rotation: fold 2·atan2 into (−π, π].
        Some(if angle > std::f64::consts::PI {
            angle - std::f64::consts::TAU
        } else if angle <= -std::f64::consts::PI {
            angle + std::f64::consts::TAU
        } else {
            angle
        })
    }

    /// Twists an object with a world-frame torque about its centre during the next step only
    /// (a disturbance: a hand turning a cap).
    pub fn apply_object_torque(
        &mut self,
        name: &str,
        torque_world_nm: Vector3<f64>,
    ) -> Result<(), SimError> {
        let body = self
            .objects
            .get(name)
            .ok_or_else(|| SimError::UnknownObject {
                object: name.into(),
            })?
            .body;
        self.object_torques.push((body, torque_world_nm));
        Ok(())
    }

    /// Teleports an object (and stops it, if movable).
    pub fn move_object(
        &mut self,
        name: &str,
        position: [f64; 3],
        rpy: [f64; 3],
    ) -> Result<(), SimError> {
        let entry = self
            .objects
            .get(name)
            .ok_or_else(|| SimError::UnknownObject {
                object: name.into(),
            })?;
        let place = [
            ("position", position, ObjectSpec::POSITION_M, "m"),
            ("rpy", rpy, ObjectSpec::ANGLE_RAD, "rad"),
        ];
        for (key, xs, bounds, unit) in place {
            if let Some(m) = xs.iter().find_map(|x| bounds.check(key, *x, unit).err()) {
                return Err(invalid(format!("objects[{name}].{key}"), m));
            }
        }
        let pose = pose_from_na(&iso_from_xyz_rpy(position, rpy));
        if let Some(rb) = self.world.bodies.get_mut(entry.body) {
            rb.set_position(pose, true);
            rb.set_linvel(rapier3d::math::Vector::ZERO, true);
            rb.set_angvel(rapier3d::math::Vector::ZERO, true);
        }
        // A jointed object's anchor goes with it: the joint holds it where it now is.
        if let Some(anchor) = entry.joint.as_ref().map(|j| j.anchor)
            && let Some(rb) = self.world.bodies.get_mut(anchor)
        {
            rb.set_position(pose, true);
        }
        self.refresh_queries();
        Ok(())
    }

    // ----- geometry queries -----

    /// Smallest distance between the tool (every collider beyond the sensor) and an object, m;
    /// 0 when touching or overlapping.
    pub fn distance_to(&self, object: &str) -> Result<f64, SimError> {
        let target = self.object_collider(object)?;
        Ok(self
            .tool_distances(target)
            .into_iter()
            .map(|(_, d)| d)
            .fold(f64::INFINITY, f64::min))
    }

    /// Whether the tool can translate straight towards `object` without touching anything else
    /// first: the tool's colliders are swept along the line from the tool's nearest point to the
    /// object's nearest point, and any other object hit before the target blocks the path.
    /// Robot links are not obstacles (the arm is assumed to follow the tool).
    pub fn path_clear(&self, object: &str) -> Result<bool, SimError> {
        let target = self.object_collider(object)?;
        let Some(target_co) = self.world.colliders.get(target) else {
            return Err(SimError::UnknownObject {
                object: object.into(),
            });
        };
        // The direction of travel: between the closest points of the nearest tool collider.
        let mut best: Option<(f64, Vector3<f64>)> = None;
        for &tool in &self.robot.tool_colliders {
            let Some(co) = self.world.colliders.get(tool) else {
                continue;
            };
            if let Ok(query::ClosestPoints::WithinMargin(p1, p2)) = query::closest_points(
                co.position(),
                co.shape(),
                target_co.position(),
                target_co.shape(),
                f32::MAX,
            ) {
                let delta = vec_to_na(p2) - vec_to_na(p1);
                if best.is_none_or(|(d, _)| delta.norm() < d) {
                    best = Some((delta.norm(), delta));
                }
            } else {
                // Already touching (or overlapping) the target: nothing can be in between.
                return Ok(true);
            }
        }
        let Some((distance, delta)) = best else {
            return Ok(true);
        };
        if distance < 1e-9 {
            return Ok(true);
        }
        let velocity = vec_from_na(&(delta / distance));
        let options = ShapeCastOptions {
            max_time_of_impact: f32_of(distance),
            target_distance: 0.0,
            // A tool resting on the table may still slide along it towards the target.
            stop_at_penetration: false,
            compute_impact_geometry_on_penetration: false,
        };
        for &tool in &self.robot.tool_colliders {
            let Some(co) = self.world.colliders.get(tool) else {
                continue;
            };
            for entry in self.objects.values() {
                if entry.collider == target {
                    continue;
                }
                let Some(other) = self.world.colliders.get(entry.collider) else {
                    continue;
                };
                let hit = query::cast_shapes(
                    co.position(),
                    velocity,
                    co.shape(),
                    other.position(),
                    rapier3d::math::Vector::ZERO,
                    other.shape(),
                    options,
                );
                if let Ok(Some(hit)) = hit
                    && f64::from(hit.time_of_impact) < distance
                {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    pub(crate) fn object_collider(&self, object: &str) -> Result<ColliderHandle, SimError> {
        self.objects
            .get(object)
            .map(|o| o.collider)
            .ok_or_else(|| SimError::UnknownObject {
                object: object.into(),
            })
    }

    fn tool_distances(&self, target: ColliderHandle) -> Vec<(ColliderHandle, f64)> {
        let Some(target_co) = self.world.colliders.get(target) else {
            return Vec::new();
        };
        self.robot
            .tool_colliders
            .iter()
            .filter_map(|&h| {
                let co = self.world.colliders.get(h)?;
                let d = query::distance(
                    co.position(),
                    co.shape(),
                    target_co.position(),
                    target_co.shape(),
                )
                .ok()?;
                Some((h, f64::from(d.distance)))
            })
            .collect()
    }
}
