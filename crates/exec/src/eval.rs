//! Evaluating predicates on a snapshot of what the robot senses this tick,
//! with the margin (how far from flipping) for logging.

use crate::vocab::{CPred, Expr, Signal};
use taskgram_language::lexer::CmpOp;
use taskgram_sim::nalgebra::{Isometry3, UnitQuaternion, Vector3};
use taskgram_sim::{FingerContact, Sim, ToolContact};

/// What the sensors say this tick, read once and shared by every predicate
/// and servo.
#[derive(Debug, Clone)]
pub struct Sensed {
    pub tick: u64,
    pub time_secs: f64,
    pub world_from_tool: Isometry3<f64>,
    pub tool_velocity_mps: Vector3<f64>,
    pub tool_angular_radps: Vector3<f64>,
    /// Force and torque the environment exerts on the tool (see [`taskgram_sim::Wrench`] for
    /// the conventions): world axes, the torque about the sensor origin.
    pub force_world_n: Vector3<f64>,
    pub torque_world_nm: Vector3<f64>,
    /// The torque about the tool point, world axes: what `tx ty tz` and torque laws read.
    pub torque_at_tool_world_nm: Vector3<f64>,
    /// The sensor's own reading: sensor axes, torque about the sensor origin.
    pub force_sensor_n: Vector3<f64>,
    pub torque_sensor_nm: Vector3<f64>,
    pub contacts: Vec<ToolContact>,
    pub fingers: Vec<FingerContact>,
    pub gripper_width_m: Option<f64>,
    pub joint_positions: Vec<f64>,
}

impl Sensed {
    pub fn read(sim: &Sim) -> Sensed {
        let w = sim.wrench();
        let (v, omega) = sim.tool_twist();
        Sensed {
            tick: sim.tick(),
            time_secs: sim.time_secs(),
            world_from_tool: sim.tool_pose(),
            tool_velocity_mps: v,
            tool_angular_radps: omega,
            force_world_n: w.force_world_n,
            torque_world_nm: w.torque_world_nm,
            torque_at_tool_world_nm: w.torque_at_tool_world_nm,
            force_sensor_n: w.force_sensor_n,
            torque_sensor_nm: w.torque_sensor_nm,
            contacts: sim.contacts(),
            fingers: sim.finger_contacts(),
            gripper_width_m: sim.gripper_width(),
            joint_positions: sim.joint_positions(),
        }
    }

    pub fn tool_position(&self) -> Vector3<f64> {
        self.world_from_tool.translation.vector
    }

    /// Total normal force of the tool's contacts with `object`.
    pub fn contact_force(&self, object: &str) -> Option<f64> {
        let mut found = None;
        for c in &self.contacts {
            if c.object == object {
                *found.get_or_insert(0.0) += c.normal_force_n;
            }
        }
        found
    }
}

/// Memory of one predicate instance (a running servo's goal, say).
#[derive(Debug, Clone, Default)]
pub struct PredState {
    /// Per `against` node: since when (s) it has held without interruption.
    since_secs: Vec<Option<f64>>,
    /// Per `holding` node: where the object's centre was in the tool frame when the fingers
    /// got their grip (cleared when they lose it).
    grip_anchor: Vec<Option<Vector3<f64>>>,
}

impl PredState {
    pub fn new(pred: &CPred) -> PredState {
        PredState {
            since_secs: vec![None; pred.slots()],
            grip_anchor: vec![None; pred.slots()],
        }
    }
}

/// What the evaluator needs beyond the sensed state.
#[allow(missing_debug_implementations)] // `Sim` is not `Debug`
pub struct Env<'a> {
    pub sensed: &'a Sensed,
    pub sim: &'a Sim,
    /// When the owning servo started (for `elapsed`).
    pub started_secs: f64,
    /// The rotation `world_from_task` of the owning servo's task frame this tick, in whose axes
    /// force, torque and velocity components are read; `None` for the world's.
    pub axes: Option<UnitQuaternion<f64>>,
}

impl Env<'_> {
    /// A world-frame vector's components in the task frame.
    fn in_task(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match &self.axes {
            None => *v,
            Some(r) => r.inverse() * v,
        }
    }
}

/// The angle of the rotation between two orientations, rad, in [0, π]; exact near 0 (unlike
/// `acos` of the quaternion's scalar).
pub fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let q = a.inverse() * b;
    2.0 * q.imag().norm().atan2(q.scalar().abs())
}

/// The angle between the tool's z axis and the world's −z, rad.
pub fn tilt(world_from_tool: &Isometry3<f64>) -> f64 {
    let z = world_from_tool.rotation * Vector3::z();
    let down = -Vector3::z();
    z.cross(&down).norm().atan2(z.dot(&down))
}

/// The predicate's value and margin: positive when true, in the
/// predicate's own units (N, m, ...); `and` takes the smaller margin, `or`
/// the larger, `not` negates.
pub fn eval(p: &CPred, env: &Env<'_>, state: &mut PredState) -> (bool, f64) {
    match p {
        CPred::Const(b) => (*b, if *b { 1.0 } else { -1.0 }),
        CPred::Not(a) => {
            let (v, m) = eval(a, env, state);
            (!v, -m)
        }
        CPred::And(a, b) => {
            let (va, ma) = eval(a, env, state);
            let (vb, mb) = eval(b, env, state);
            (va && vb, ma.min(mb))
        }
        CPred::Or(a, b) => {
            let (va, ma) = eval(a, env, state);
            let (vb, mb) = eval(b, env, state);
            (va || vb, ma.max(mb))
        }
        CPred::Cmp { lhs, op, rhs } => {
            let l = value(lhs, env);
            let r = value(rhs, env);
            let (v, m) = match op {
                CmpOp::Lt => (l < r, r - l),
                CmpOp::Le => (l <= r, r - l),
                CmpOp::Gt => (l > r, l - r),
                CmpOp::Ge => (l >= r, l - r),
                CmpOp::Eq => (l == r, -(l - r).abs()),
                CmpOp::Ne => (l != r, (l - r).abs()),
            };
            // NaN compares false on every side: report it as false.
            if l.is_nan() || r.is_nan() {
                (false, f64::NAN)
            } else {
                (v, m)
            }
        }
        CPred::Against {
            object,
            min_force_n,
            dwell_secs,
            slot,
        } => {
            let force = env.sensed.contact_force(object);
            let margin = force.unwrap_or(0.0) - min_force_n;
            let now = force.is_some_and(|f| f >= *min_force_n);
            let since = &mut state.since_secs[*slot];
            if now {
                let t0 = *since.get_or_insert(env.sensed.time_secs);
                // Half a step of slack so a dwell of N steps takes N steps.
                let held = env.sensed.time_secs - t0 + 0.5 * env.sim.dt_secs() >= *dwell_secs;
                (held, margin)
            } else {
                *since = None;
                (false, margin)
            }
        }
        CPred::At {
            target,
            tol_m,
            rpy,
            angle_tol_rad,
        } => {
            let position = target.map(|t| {
                let d = (env.sensed.tool_position() - Vector3::from(t)).norm();
                (d <= *tol_m, tol_m - d)
            });
            let orientation = rpy.map(|[r, p, y]| {
                let goal = UnitQuaternion::from_euler_angles(r, p, y);
                let a = angle_between(&goal, &env.sensed.world_from_tool.rotation);
                (a <= *angle_tol_rad, angle_tol_rad - a)
            });
            match (position, orientation) {
                (Some(p), None) => p,
                (None, Some(o)) => o,
                (Some((vp, mp)), Some((vo, mo))) => (vp && vo, mp.min(mo)),
                (None, None) => (false, -1.0),
            }
        }
        CPred::Contact { object } => {
            let f = match object {
                Some(o) => env.sensed.contact_force(o),
                None => (!env.sensed.contacts.is_empty())
                    .then(|| env.sensed.contacts.iter().map(|c| c.normal_force_n).sum()),
            };
            match f {
                Some(f) => (true, f.max(1e-9)),
                None => (false, -1.0),
            }
        }
        CPred::PathClear { object } => match env.sim.path_clear(object) {
            Ok(true) => (true, 1.0),
            // An object removed by a fault has no path to it.
            Ok(false) | Err(_) => (false, -1.0),
        },
        CPred::Holding {
            object,
            min_force_n,
            max_slip_m,
            slot,
        } => {
            let mut per_finger: Vec<(&str, f64)> = Vec::new();
            for f in &env.sensed.fingers {
                if f.object == *object {
                    match per_finger.iter_mut().find(|(n, _)| *n == f.finger) {
                        Some(e) => e.1 += f.normal_force_n,
                        None => per_finger.push((&f.finger, f.normal_force_n)),
                    }
                }
            }
            let weakest = if per_finger.len() >= 2 {
                per_finger
                    .iter()
                    .map(|(_, f)| *f)
                    .fold(f64::INFINITY, f64::min)
            } else {
                0.0
            };
            let grip = weakest - min_force_n;
            let anchor = &mut state.grip_anchor[*slot];
            // Where the object is in the hand; an object removed by a fault is nowhere.
            let in_hand = env.sim.object_pose(object).map(|p| {
                env.sensed
                    .world_from_tool
                    .inverse_transform_point(&p.translation.vector.into())
                    .coords
            });
            match in_hand {
                Some(here) if grip >= 0.0 => {
                    let slip = (here - *anchor.get_or_insert(here)).norm();
                    let moving_with = max_slip_m - slip;
                    (moving_with > 0.0, grip.min(moving_with))
                }
                _ => {
                    *anchor = None;
                    (false, grip.min(-1e-9))
                }
            }
        }
    }
}

fn value(e: &Expr, env: &Env<'_>) -> f64 {
    let s = env.sensed;
    match e {
        Expr::Const(c) => *c,
        Expr::Abs(a) => value(a, env).abs(),
        Expr::Distance(o) => env.sim.distance_to(o).unwrap_or(f64::INFINITY),
        Expr::ContactForce(o) => s.contact_force(o).unwrap_or(0.0),
        Expr::Signal(sig) => match *sig {
            Signal::Force(i) => env.in_task(&s.force_world_n)[i],
            Signal::Torque(i) => env.in_task(&s.torque_at_tool_world_nm)[i],
            Signal::ForceNorm => s.force_world_n.norm(),
            Signal::TorqueNorm => s.torque_at_tool_world_nm.norm(),
            Signal::SensorForce(i) => s.force_sensor_n[i],
            Signal::SensorTorque(i) => s.torque_sensor_nm[i],
            Signal::Position(i) => s.tool_position()[i],
            Signal::Velocity(i) => env.in_task(&s.tool_velocity_mps)[i],
            Signal::Speed => s.tool_velocity_mps.norm(),
            Signal::Orientation(i) => {
                let (roll, pitch, yaw) = s.world_from_tool.rotation.euler_angles();
                [roll, pitch, yaw][i]
            }
            Signal::AngularVelocity(i) => env.in_task(&s.tool_angular_radps)[i],
            Signal::Tilt => tilt(&s.world_from_tool),
            Signal::Elapsed => s.time_secs - env.started_secs,
            Signal::Time => s.time_secs,
            Signal::GripperWidth => s.gripper_width_m.unwrap_or(f64::NAN),
        },
    }
}
