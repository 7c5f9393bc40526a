//! What the wrist force/torque sensor and the fingers feel, read each step from the contact
//! impulses rapier applied, and the sensor's imperfections (filter, noise, bias).

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Vector3, Vector6};
use rapier3d::geometry::ColliderHandle;
use rapier3d::pipeline::PhysicsWorld;
use smallvec::SmallVec;

use crate::convert::vec_to_na;
use crate::error::SimError;
use crate::geometry::BodyKind;
use crate::sim::Sim;
use crate::spec::SensorSpec;

/// A force/torque reading: what the environment exerts on the tool side of the sensor.
///
/// Conventions, stated once for the whole project:
///
/// - **Sign.** The wrench is what the environment exerts *on the tool*: pressing the tool down
///   onto a table reads a force of `+z` in the world frame, and a torque with the right-hand
///   rule about the axis it would turn the tool. (What the tool applies is minus this.)
/// - **Frames and points.** `force_sensor_n` and `torque_sensor_nm` are the sensor's own reading:
///   sensor axes, torque about the sensor origin. `force_world_n` and `torque_world_nm` are the
///   same wrench in world axes (torque still about the sensor origin). `torque_at_tool_world_nm`
///   is the torque about the tool point `E`, world axes: the reading shifted with the URDF's
///   sensor-to-tool transform, `τ_E = τ_S − (E − S) × f`, as a controller shifts a real sensor's
///   reading. A force applied at `E` itself therefore has no torque about `E`, whatever its lever
///   to the sensor.
/// - **What is in it.** Gravity and inertia of the tool are not: the reading is that of an ideally
///   gravity-compensated sensor, so it is zero in free space. The sensor's filter, noise and bias
///   ([`SensorSpec`]) are applied to the sensor-frame reading, before the shift: they reach the
///   tool-point torque as they would on a real arm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force in the sensor frame, N.
    pub force_sensor_n: Vector3<f64>,
    /// Torque about the sensor origin in the sensor frame, N·m.
    pub torque_sensor_nm: Vector3<f64>,
    /// The same force in world axes, N.
    pub force_world_n: Vector3<f64>,
    /// The same torque (about the sensor origin) in world axes, N·m.
    pub torque_world_nm: Vector3<f64>,
    /// The torque about the tool point `E`, world axes, N·m.
    pub torque_at_tool_world_nm: Vector3<f64>,
}

impl Wrench {
    /// Builds the reading from the sensor-frame wrench (torque about the sensor origin);
    /// `sensor_from_tool` places the tool point `E` in the sensor frame.
    pub fn from_sensor(
        world_from_sensor: &Isometry3<f64>,
        sensor_from_tool: &Isometry3<f64>,
        force_sensor_n: Vector3<f64>,
        torque_sensor_nm: Vector3<f64>,
    ) -> Wrench {
        let tool_point_in_sensor = sensor_from_tool.translation.vector;
        let torque_at_tool_sensor = torque_sensor_nm - tool_point_in_sensor.cross(&force_sensor_n);
        Wrench {
            force_sensor_n,
            torque_sensor_nm,
            force_world_n: world_from_sensor.rotation * force_sensor_n,
            torque_world_nm: world_from_sensor.rotation * torque_sensor_nm,
            torque_at_tool_world_nm: world_from_sensor.rotation * torque_at_tool_sensor,
        }
    }
}

/// A named thing touching the tool (the links beyond the F/T sensor).
#[derive(Debug, PartialEq, Default)]
pub struct ToolContact {
    /// The object's name, or the robot link's name if the tool touches the robot itself.
    pub object: String,
    /// Sum of the normal contact forces, N (always ≥ 0).
    pub normal_force_n: f64,
    /// Force-weighted contact normal, pointing from the object into the tool (world frame).
    pub normal_world: Vector3<f64>,
}

/// A named thing touching a named object (a held peg touching the hole's bottom).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectContact {
    /// The other object's name, or the robot link's name.
    pub other: String,
    /// Whether the other body is a robot link (a finger holding the object) or an object.
    pub other_kind: BodyKind,
    /// Sum of the normal contact forces, N (always ≥ 0).
    pub normal_force_n: f64,
}

// `Clone` by hand for both: the derived `clone_from` allocates a new name, and the executor
// copies the contacts into its readings every tick (`<[T]>::clone_into`, which calls
// `clone_from` on the elements already there).
impl Clone for ToolContact {
    fn clone(&self) -> Self {
        ToolContact {
            object: self.object.clone(),
            normal_force_n: self.normal_force_n,
            normal_world: self.normal_world,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.object.clone_from(&source.object);
        self.normal_force_n = source.normal_force_n;
        self.normal_world = source.normal_world;
    }
}

/// A named thing touching one gripper finger.
#[derive(Debug, PartialEq, Default)]
pub struct FingerContact {
    /// The finger's joint name (e.g. `finger_left_joint`).
    pub finger: String,
    /// The object's name, or a robot link's name.
    pub object: String,
    /// Sum of the normal contact forces, N.
    pub normal_force_n: f64,
}

impl Clone for FingerContact {
    fn clone(&self) -> Self {
        FingerContact {
            finger: self.finger.clone(),
            object: self.object.clone(),
            normal_force_n: self.normal_force_n,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.finger.clone_from(&source.finger);
        self.object.clone_from(&source.object);
        self.normal_force_n = source.normal_force_n;
    }
}

/// Filter, noise and bias state of the sensor, advanced once per step.
#[derive(Debug, Clone)]
pub(crate) struct SensorModel {
    alpha: f64,
    filtered: Option<Vector6<f64>>,
    noise_std: [f64; 2],
    rng: SplitMix64,
    pub bias: [f64; 6],
}

impl SensorModel {
    pub fn new(spec: &SensorSpec, dt_secs: f64) -> SensorModel {
        // First-order low-pass discretised exactly for a constant step: y += α (x − y).
        let alpha = spec.lowpass_hz.map_or(1.0, |fc| {
            1.0 - (-2.0 * std::f64::consts::PI * fc * dt_secs).exp()
        });
        SensorModel {
            alpha,
            filtered: None,
            noise_std: [spec.noise_std_n, spec.noise_std_nm],
            rng: SplitMix64(spec.seed),
            bias: spec.bias,
        }
    }

    /// Turns the true sensor-frame wrench `[f; τ]` into the reported one.
    pub fn measure(&mut self, truth: Vector6<f64>) -> Vector6<f64> {
        let filtered = match self.filtered {
            Some(prev) => prev + (truth - prev) * self.alpha,
            None => truth,
        };
        self.filtered = Some(filtered);
        let mut out = filtered;
        if self.noise_std == [0.0; 2] {
            // No noise on either axis: no sequence to keep in step, and no draws to pay for.
            for (o, b) in out.iter_mut().zip(self.bias) {
                *o += b;
            }
            return out;
        }
        for i in 0..6 {
            let std = self.noise_std[i / 3];
            // Draw even when std is 0 so that turning noise on for forces only does not
            // shift the torque noise sequence.
            let n = self.rng.gaussian();
            out[i] += std * n + self.bias[i];
        }
        out
    }
}

/// A tiny, fixed PRNG: the noise sequence for a seed never changes with a dependency update.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    #[allow(clippy::cast_precision_loss)]
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal by Box–Muller (one of the pair is dropped: simplicity over speed).
    fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// What the sensors read after the last step, and the F/T sensor's state.
#[derive(Debug, Clone)]
pub(crate) struct Sensors {
    pub(crate) model: SensorModel,
    pub(crate) wrench: Wrench,
    pub(crate) tool_contacts: Vec<ToolContact>,
    pub(crate) finger_contacts: Vec<FingerContact>,
}

impl Sensors {
    /// Nothing felt yet.
    pub(crate) fn new(spec: &SensorSpec, dt_secs: f64) -> Sensors {
        Sensors {
            model: SensorModel::new(spec, dt_secs),
            wrench: Wrench::default(),
            tool_contacts: Vec::new(),
            finger_contacts: Vec::new(),
        }
    }
}

impl Sim {
    /// The wrist F/T reading after the last step (filtered, noisy and biased as configured).
    pub fn wrench(&self) -> Wrench {
        self.sensors.wrench
    }

    /// What touches the tool (the links beyond the sensor) after the last step, one entry per
    /// object, sorted by name.
    pub fn contacts(&self) -> &[ToolContact] {
        &self.sensors.tool_contacts
    }

    /// What touches each gripper finger after the last step (empty without a gripper).
    pub fn finger_contacts(&self) -> &[FingerContact] {
        &self.sensors.finger_contacts
    }

    /// What touches a named object after the last step, one entry per other body (objects and
    /// robot links), sorted by name: the solver's normal forces, which no sensor of a real cell
    /// measures. Read on demand, so a run that asks for none pays nothing.
    pub fn object_contacts(&self, object: &str) -> Result<Vec<ObjectContact>, SimError> {
        let ours = self.object_collider(object)?;
        let inv_dt = 1.0 / self.dt_secs;
        let mut per_other: BTreeMap<&str, f64> = BTreeMap::new();
        for_each_contact(&self.world, ours, &[], |other, _, normal_impulse, _, _| {
            let name = self.collider_names.get(&other).map_or("?", String::as_str);
            *per_other.entry(name).or_insert(0.0) += normal_impulse * inv_dt;
        });
        Ok(per_other
            .into_iter()
            .filter(|(_, f)| *f > 0.0)
            .map(|(other, normal_force_n)| ObjectContact {
                other_kind: if self.objects.contains_key(other) {
                    BodyKind::Object
                } else {
                    BodyKind::Link
                },
                other: other.to_string(),
                normal_force_n,
            })
            .collect())
    }

    /// Replaces the sensor's constant offset `[fx, fy, fz, tx, ty, tz]` (sensor frame).
    pub fn set_sensor_bias(&mut self, bias: [f64; 6]) {
        self.sensors.model.bias = bias;
    }

    /// Reads contact impulses on the tool side of the sensor and updates wrench and contacts:
    /// the part of a step after the physics. `applied_force_world_n` is the push
    /// ([`Sim::apply_tool_force`]) rapier applied at the tool point during the step.
    pub(crate) fn update_sensors(&mut self, applied_force_world_n: Vector3<f64>) {
        let inv_dt = 1.0 / self.dt_secs;
        let sensor_pose = self.sensor_pose();
        let origin = sensor_pose.translation.vector;
        let mut force = applied_force_world_n;
        let mut torque =
            (self.tool_pose().translation.vector - origin).cross(&applied_force_world_n);
        // The gripper's fingers (or jaw) are on the tool side: each finger's own contacts are
        // summed in the same pass over the tool's colliders, a finger excluding only its own
        // colliders (it feels the other finger), the wrench all of the tool's. The sums are
        // kept on the stack and keyed by borrowed names: no allocation in the 1 kHz loop
        // unless a tick touches more than a handful of objects.
        let fingers: SmallVec<[(&str, &[ColliderHandle]); 4]> = self
            .robot
            .joints
            .iter()
            .filter(|j| j.is_finger)
            .filter_map(|j| {
                let rb = self.world.bodies.get(j.child_body)?;
                Some((j.name.as_str(), rb.colliders()))
            })
            .collect();
        // (finger, object, normal force) and (object, normal force, force-weighted normal),
        // each key once, summed in contact order.
        let mut per_finger: SmallVec<[(usize, &str, f64); 8]> = SmallVec::new();
        let mut per_object: SmallVec<[(&str, f64, Vector3<f64>); 8]> = SmallVec::new();
        let tool_side = &self.robot.tool_colliders;
        let names = &self.collider_names;
        for &tool in tool_side {
            let finger = fingers.iter().position(|(_, own)| own.contains(&tool));
            let exclude = finger.map_or(tool_side.as_slice(), |f| fingers[f].1);
            for_each_contact(
                &self.world,
                tool,
                exclude,
                |other, impulse_on_tool, normal_impulse, normal_into_tool, point| {
                    let name = names.get(&other).map_or("?", String::as_str);
                    if let Some(f) = finger {
                        let sum = match per_finger.iter_mut().find(|e| e.0 == f && e.1 == name) {
                            Some(e) => &mut e.2,
                            None => {
                                per_finger.push((f, name, 0.0));
                                &mut per_finger.last_mut().expect("just pushed").2
                            }
                        };
                        *sum += normal_impulse * inv_dt;
                        if tool_side.contains(&other) {
                            return;
                        }
                    }
                    let f = impulse_on_tool * inv_dt;
                    force += f;
                    torque += (point - origin).cross(&f);
                    let entry = match per_object.iter_mut().position(|e| e.0 == name) {
                        Some(i) => &mut per_object[i],
                        None => {
                            per_object.push((name, 0.0, Vector3::zeros()));
                            per_object.last_mut().expect("just pushed")
                        }
                    };
                    entry.1 += normal_impulse * inv_dt;
                    entry.2 += normal_into_tool * normal_impulse;
                },
            );
        }
        // Fingers in joint order, objects by name; only what pushes.
        per_finger.sort_unstable_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
        refill(
            &mut self.sensors.finger_contacts,
            per_finger.iter().filter(|e| e.2 > 0.0),
            |c, &(f, object, normal_force_n)| {
                set_str(&mut c.finger, fingers[f].0);
                set_str(&mut c.object, object);
                c.normal_force_n = normal_force_n;
            },
        );
        per_object.sort_unstable_by(|a, b| a.0.cmp(b.0));
        refill(
            &mut self.sensors.tool_contacts,
            per_object.iter().filter(|e| e.1 > 0.0),
            |c, &(object, normal_force_n, weighted)| {
                set_str(&mut c.object, object);
                c.normal_force_n = normal_force_n;
                c.normal_world = weighted.try_normalize(1e-12).unwrap_or_else(Vector3::zeros);
            },
        );

        let to_sensor = sensor_pose.rotation.inverse();
        let f_s = to_sensor * force;
        let t_s = to_sensor * torque;
        let measured = self
            .sensors
            .model
            .measure(Vector6::new(f_s.x, f_s.y, f_s.z, t_s.x, t_s.y, t_s.z));
        self.sensors.wrench = Wrench::from_sensor(
            &sensor_pose,
            &self.sensor_from_tool(),
            measured.fixed_rows::<3>(0).into_owned(),
            measured.fixed_rows::<3>(3).into_owned(),
        );
    }
}

/// Makes `out` hold one element per item, each set by `set` from its item, reusing the
/// elements (and their strings' buffers) already there.
fn refill<T: Default, I>(
    out: &mut Vec<T>,
    items: impl Iterator<Item = I>,
    set: impl Fn(&mut T, I),
) {
    let mut n = 0;
    for item in items {
        if n == out.len() {
            out.push(T::default());
        }
        set(&mut out[n], item);
        n += 1;
    }
    out.truncate(n);
}

/// `s = value`, in `s`'s own buffer.
fn set_str(s: &mut String, value: &str) {
    s.clear();
    s.push_str(value);
}

/// Calls `f(other_collider, impulse_on_ours, normal_impulse, normal_into_ours, point)` for every
/// solver contact point between `ours` and a collider outside `exclude`, world frame.
///
/// Rapier applies `-normal × impulse` to the pair's first collider (its `force_dir1`) and the
/// friction impulse in a tangent basis it derives from that direction alone; the basis is
/// rebuilt here as the solver builds it, so the sum is the impulse the solver applied.
fn for_each_contact(
    world: &PhysicsWorld,
    ours: ColliderHandle,
    exclude: &[ColliderHandle],
    mut f: impl FnMut(ColliderHandle, Vector3<f64>, f64, Vector3<f64>, Vector3<f64>),
) {
    for pair in world.narrow_phase.contact_pairs_with(ours) {
        let ours_is_first = pair.collider1 == ours;
        let other = if ours_is_first {
            pair.collider2
        } else {
            pair.collider1
        };
        if exclude.contains(&other) {
            continue;
        }
        for manifold in pair.solver_manifolds() {
            let normal = vec_to_na(manifold.data.normal);
            let force_dir1 = -normal;
            let [t1, t2] = friction_basis(&force_dir1);
            for contact in &manifold.data.solver_contacts {
                let index = contact.contact_indices()[0] as usize;
                let Some(point) = manifold.points.get(index) else {
                    continue;
                };
                let normal_impulse = f64::from(point.data.impulse);
                let tangent = point.data.tangent_impulse;
                let on_first = force_dir1 * normal_impulse
                    + t1 * f64::from(tangent[0])
                    + t2 * f64::from(tangent[1]);
                let (on_ours, into_ours) = if ours_is_first {
                    (on_first, force_dir1)
                } else {
                    (-on_first, normal)
                };
                let (p1, p2) = manifold
                    .data
                    .solver_contact_world_points(contact, &world.bodies);
                let p = (vec_to_na(p1) + vec_to_na(p2)) / 2.0;
                f(other, on_ours, normal_impulse, into_ours, p);
            }
        }
    }
}

/// The friction basis of rapier 0.36's contact solver (`compute_tangent_contact_directions`):
/// `t1` is the second vector of Pixar's branchless orthonormal basis of the force direction
/// (rapier's `orthonormal_vector`), `t2 = d × t1`. A test checks friction opposes sliding.
fn friction_basis(d: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let sign = 1f64.copysign(d.z);
    let a = -1.0 / (sign + d.z);
    let b = d.x * d.y * a;
    let t1 = Vector3::new(b, sign + d.y * d.y * a, -d.y);
    [t1, d.cross(&t1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_reaches_63_percent_after_one_time_constant() {
        let spec = SensorSpec {
            lowpass_hz: Some(10.0),
            ..SensorSpec::default()
        };
        let mut model = SensorModel::new(&spec, 0.001);
        model.measure(Vector6::zeros());
        let tau_steps = (1.0 / (2.0 * std::f64::consts::PI * 10.0) / 0.001).round() as usize;
        let mut y = Vector6::zeros();
        for _ in 0..tau_steps {
            y = model.measure(Vector6::repeat(1.0));
        }
        assert!((y[0] - 0.632).abs() < 0.02, "{}", y[0]);
    }

    #[test]
    fn without_noise_the_reading_is_the_filtered_truth_plus_the_bias() {
        let spec = SensorSpec {
            bias: [0.5, -1.0, 2.0, 0.01, -0.02, 0.03],
            ..SensorSpec::default()
        };
        let mut model = SensorModel::new(&spec, 0.001);
        let truth = Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        let reading = model.measure(truth);
        assert_eq!(reading, truth + Vector6::from(spec.bias));
    }

    #[test]
    fn noise_is_seeded_and_has_the_requested_spread() {
        let spec = SensorSpec {
            noise_std_n: 0.5,
            seed: 7,
            ..SensorSpec::default()
        };
        let draw = |spec: &SensorSpec| {
            let mut m = SensorModel::new(spec, 0.001);
            (0..4000)
                .map(|_| m.measure(Vector6::zeros())[2])
                .collect::<Vec<_>>()
        };
        let a = draw(&spec);
        assert_eq!(a, draw(&spec));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let std = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        assert!(
            mean.abs() < 0.05 && (std - 0.5).abs() < 0.03,
            "mean {mean} std {std}"
        );
    }
}
