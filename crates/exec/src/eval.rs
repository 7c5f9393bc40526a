//! Evaluating predicates on a snapshot of what the robot senses this tick,
//! with the margin (how far from flipping) for logging and the sub-predicate
//! that decided the value, for the events that say which part broke.

use std::cmp::Ordering;

use crate::vocab::{CPred, Expr, Leaf, ObjectSignal, Reading, Signal};
use taskgram_language::lexer::{ArithOp, CmpOp};
use taskgram_sim::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use taskgram_sim::{FingerContact, Sim, ToolContact};

/// What the sensors say this tick, read once and shared by every predicate
/// and servo.
#[derive(Debug, Clone, Default)]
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
    /// The smaller of the two fingers' squeezing forces (every contact of each finger summed,
    /// as the finger's motor feels it), N; 0 without a gripper.
    pub gripper_force_n: f64,
    /// The direction the fingers move along, world frame.
    pub gripper_axis_world: Option<Vector3<f64>>,
    pub joint_positions: Vec<f64>,
    /// This tick's reading of each of the program's contact channels
    /// ([`crate::vocab::Plans::channels`]), filled by [`crate::channels::ChannelBank`].
    pub channels: Vec<Reading>,
}

impl Sensed {
    /// The sensors' state after the last step; the channels are left empty for the run's
    /// [`crate::channels::ChannelBank`] to fill.
    pub fn read(sim: &Sim) -> Sensed {
        let mut sensed = Sensed::default();
        sensed.reread(sim);
        sensed
    }

    /// [`Sensed::read`] into this one, reusing its vectors and strings (the 1 kHz loop's
    /// reading: the same values, no allocation once the buffers have grown).
    pub fn reread(&mut self, sim: &Sim) {
        let w = sim.wrench();
        self.world_from_tool = sim.tool_pose();
        let (v, omega) = sim.tool_twist_at(&self.world_from_tool);
        self.tick = sim.tick();
        self.time_secs = sim.time_secs();
        self.tool_velocity_mps = v;
        self.tool_angular_radps = omega;
        self.force_world_n = w.force_world_n;
        self.torque_world_nm = w.torque_world_nm;
        self.torque_at_tool_world_nm = w.torque_at_tool_world_nm;
        self.force_sensor_n = w.force_sensor_n;
        self.torque_sensor_nm = w.torque_sensor_nm;
        sim.contacts().clone_into(&mut self.contacts);
        sim.finger_contacts().clone_into(&mut self.fingers);
        self.gripper_force_n = squeeze(&self.fingers);
        self.gripper_width_m = sim.gripper_width();
        self.gripper_axis_world = sim.gripper_axis_world();
        sim.joint_positions_into(&mut self.joint_positions);
        self.channels.clear();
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

    fn channel(&self, i: usize) -> Reading {
        self.channels.get(i).copied().unwrap_or_default()
    }
}

/// The gripper's squeezing force: each finger's contacts summed, the weaker finger's.
fn squeeze(fingers: &[FingerContact]) -> f64 {
    let mut per_finger: Vec<(&str, f64)> = Vec::new();
    for f in fingers {
        match per_finger.iter_mut().find(|(n, _)| *n == f.finger) {
            Some(e) => e.1 += f.normal_force_n,
            None => per_finger.push((&f.finger, f.normal_force_n)),
        }
    }
    if per_finger.len() >= 2 {
        per_finger
            .iter()
            .map(|(_, f)| *f)
            .fold(f64::INFINITY, f64::min)
    } else {
        0.0
    }
}

/// Memory of one predicate instance (a running servo's goal, say).
#[derive(Debug, Clone, Default)]
pub struct PredState {
    /// Per force node: since when (s) it has held without interruption.
    since_secs: Vec<Option<f64>>,
    /// Per `holding` node: where the object's centre was in the tool frame when the fingers
    /// got their grip (cleared when they lose it).
    grip_anchor: Vec<Option<Vector3<f64>>>,
    /// Per `start(v)`: the value `v` had when the servo started.
    start_values: Vec<Option<f64>>,
}

impl PredState {
    pub fn new(pred: &CPred) -> PredState {
        let n = pred.slots();
        PredState {
            since_secs: vec![None; n],
            grip_anchor: vec![None; n],
            start_values: vec![None; n],
        }
    }

    /// The state of a predicate whose task starts now: every `start(v)` takes its value.
    /// (Without this, a `start(v)` takes its value when the predicate is first evaluated: a
    /// composite's goal is evaluated only when its grammar ends.)
    pub fn starting(pred: &CPred, env: &Env<'_>) -> PredState {
        let mut state = PredState::new(pred);
        let mut starts = Vec::new();
        pred.for_each_expr(&mut |e| {
            if let Expr::Start { expr, slot } = e {
                starts.push((&**expr, *slot));
            }
        });
        for (expr, slot) in starts {
            let v = value(expr, env, &mut state);
            state.start_values[slot] = Some(v);
        }
        state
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

/// A predicate's value this tick, with its margin and the sub-predicate that decided it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict<'p> {
    pub value: bool,
    /// Positive when true, in the predicate's own units (N, m, ...); `and` takes the smaller
    /// margin, `or` the larger, `not` negates.
    pub margin: f64,
    pub decided_by: Option<Decision<'p>>,
}

/// The leaf of a predicate that decided its value: for `and`, the false part (or, when
/// true, the one nearest to breaking); for `or`, the true part (or, when false, the one
/// nearest to holding); `not` keeps its operand's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision<'p> {
    pub leaf: &'p Leaf,
    /// The leaf's own value (under a `not`, the opposite of the predicate's).
    pub holds: bool,
    /// What the leaf reads, in [`Leaf::reads`]'s unit.
    pub reading: Option<f64>,
    /// The leaf's own margin.
    pub margin: f64,
}

impl<'p> Verdict<'p> {
    fn of(value: bool, margin: f64) -> Verdict<'p> {
        Verdict {
            value,
            margin,
            decided_by: None,
        }
    }

    fn leaf(value: bool, margin: f64, leaf: &'p Leaf, reading: Option<f64>) -> Verdict<'p> {
        Verdict {
            value,
            margin,
            decided_by: Some(Decision {
                leaf,
                holds: value,
                reading,
                margin,
            }),
        }
    }
}

/// The predicate's value, margin and deciding leaf.
pub fn eval<'p>(p: &'p CPred, env: &Env<'_>, state: &mut PredState) -> Verdict<'p> {
    match p {
        CPred::Const(b) => Verdict::of(*b, if *b { 1.0 } else { -1.0 }),
        CPred::Not(a) => {
            let v = eval(a, env, state);
            Verdict {
                value: !v.value,
                margin: -v.margin,
                decided_by: v.decided_by,
            }
        }
        CPred::And(a, b) => {
            let va = eval(a, env, state);
            let vb = eval(b, env, state);
            let pick_a = match (va.value, vb.value) {
                (false, true) => true,
                (true, false) => false,
                // Nearer to breaking; `a` on a tie (or a NaN).
                _ => vb.margin.partial_cmp(&va.margin) != Some(Ordering::Less),
            };
            Verdict {
                value: va.value && vb.value,
                margin: va.margin.min(vb.margin),
                decided_by: if pick_a { va } else { vb }.decided_by,
            }
        }
        CPred::Or(a, b) => {
            let va = eval(a, env, state);
            let vb = eval(b, env, state);
            let pick_a = match (va.value, vb.value) {
                (true, false) => true,
                (false, true) => false,
                // Nearer to holding; `a` on a tie (or a NaN).
                _ => vb.margin.partial_cmp(&va.margin) != Some(Ordering::Greater),
            };
            Verdict {
                value: va.value || vb.value,
                margin: va.margin.max(vb.margin),
                decided_by: if pick_a { va } else { vb }.decided_by,
            }
        }
        CPred::Cmp { lhs, op, rhs, leaf } => {
            let l = value(lhs, env, state);
            let r = value(rhs, env, state);
            let (v, m) = match op {
                CmpOp::Lt => (l < r, r - l),
                CmpOp::Le => (l <= r, r - l),
                CmpOp::Gt => (l > r, l - r),
                CmpOp::Ge => (l >= r, l - r),
                CmpOp::Eq => (l == r, -(l - r).abs()),
                CmpOp::Ne => (l != r, (l - r).abs()),
            };
            // The side the leaf reads: the one that is not a constant.
            let reading = if matches!(lhs, Expr::Const(_)) { r } else { l };
            // NaN compares false on every side: report it as false.
            if l.is_nan() || r.is_nan() {
                Verdict::leaf(false, f64::NAN, leaf, Some(reading))
            } else {
                Verdict::leaf(v, m, leaf, Some(reading))
            }
        }
        CPred::Force {
            channel,
            min_force_n,
            dwell_secs,
            raw,
            slot,
            leaf,
        } => {
            let r = env.sensed.channel(*channel);
            // Unless raw, a tick counts only when the force and its low-passed value both
            // reach the threshold: a one-tick impact lifts the filtered value for many ticks
            // after it, the force itself for one.
            let force = if *raw {
                r.raw_n
            } else {
                r.raw_n.min(r.filtered_n)
            };
            let now = r.touching && force >= *min_force_n;
            let mut margin = force - min_force_n;
            if !now && margin >= 0.0 {
                margin = -1e-9;
            }
            let since = &mut state.since_secs[*slot];
            if now {
                let t0 = *since.get_or_insert(env.sensed.time_secs);
                // Half a step of slack so a dwell of N steps takes N steps.
                let held = env.sensed.time_secs - t0 + 0.5 * env.sim.dt_secs() >= *dwell_secs;
                Verdict::leaf(held, margin, leaf, Some(force))
            } else {
                *since = None;
                Verdict::leaf(false, margin, leaf, Some(force))
            }
        }
        CPred::At {
            target,
            tol_m,
            rpy,
            angle_tol_rad,
            leaf,
        } => {
            let position = target.map(|t| {
                let d = (env.sensed.tool_position() - Vector3::from(t)).norm();
                (d <= *tol_m, tol_m - d, d)
            });
            let orientation = rpy.map(|[r, p, y]| {
                let goal = UnitQuaternion::from_euler_angles(r, p, y);
                let a = angle_between(&goal, &env.sensed.world_from_tool.rotation);
                (a <= *angle_tol_rad, angle_tol_rad - a, a)
            });
            // The reading is the one quantity the leaf reads (see the compiler's `at`).
            let (v, m, reading) = match (position, orientation) {
                (Some((v, m, d)), None) => (v, m, Some(d)),
                (None, Some((v, m, a))) => (v, m, Some(a)),
                (Some((vp, mp, _)), Some((vo, mo, _))) => (vp && vo, mp.min(mo), None),
                (None, None) => (false, -1.0, None),
            };
            Verdict::leaf(v, m, leaf, reading)
        }
        CPred::PathClear { object, leaf } => match env.sim.path_clear(object) {
            Ok(true) => Verdict::leaf(true, 1.0, leaf, None),
            // An object removed by a fault has no path to it.
            Ok(false) | Err(_) => Verdict::leaf(false, -1.0, leaf, None),
        },
        CPred::Holding {
            object,
            min_force_n,
            max_slip_m,
            slot,
            leaf,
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
                    Verdict::leaf(
                        moving_with > 0.0,
                        grip.min(moving_with),
                        leaf,
                        Some(weakest),
                    )
                }
                _ => {
                    *anchor = None;
                    Verdict::leaf(false, grip.min(-1e-9), leaf, Some(weakest))
                }
            }
        }
        CPred::GripSensed {
            object,
            width_tol_m,
            min_force_n,
            leaf,
        } => {
            let s = env.sensed;
            let nominal = s.gripper_axis_world.map(|a| object.width_along(&a));
            let fit = match (s.gripper_width_m, nominal) {
                (Some(w), Some(n)) => width_tol_m - (w - n).abs(),
                _ => -1.0,
            };
            let grip = s.gripper_force_n - min_force_n;
            Verdict::leaf(
                grip >= 0.0 && fit > 0.0,
                grip.min(fit),
                leaf,
                Some(s.gripper_force_n),
            )
        }
    }
}

fn value(e: &Expr, env: &Env<'_>, state: &mut PredState) -> f64 {
    let s = env.sensed;
    match e {
        Expr::Const(c) => *c,
        Expr::Abs(a) => value(a, env, state).abs(),
        Expr::Neg(a) => -value(a, env, state),
        Expr::Arith(op, a, b) => {
            let (a, b) = (value(a, env, state), value(b, env, state));
            match op {
                ArithOp::Add => a + b,
                ArithOp::Sub => a - b,
                ArithOp::Mul => a * b,
                // A division by zero is infinite (or NaN for 0/0): it compares as IEEE says.
                ArithOp::Div => a / b,
            }
        }
        Expr::Start { expr, slot } => match state.start_values[*slot] {
            Some(v) => v,
            None => {
                let v = value(expr, env, state);
                state.start_values[*slot] = Some(v);
                v
            }
        },
        Expr::Distance(o) => env.sim.distance_to(o).unwrap_or(f64::INFINITY),
        Expr::ContactForce { channel, raw } => {
            let r = s.channel(*channel);
            if *raw { r.raw_n } else { r.filtered_n }
        }
        Expr::Object { object, signal } => match env.sim.object_pose(object) {
            // An object removed by a fault is nowhere.
            None => f64::NAN,
            Some(pose) => match signal {
                ObjectSignal::Position(i) => pose.translation.vector[*i],
                ObjectSignal::Tilt => {
                    let z = pose.rotation * Vector3::z();
                    z.z.clamp(-1.0, 1.0).acos()
                }
            },
        },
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
            Signal::GripperForce => s.gripper_force_n,
            // Compiled to `Expr::Object`; never alone.
            Signal::Object(_) => f64::NAN,
        },
    }
}

/// The tool point as a point, for geometry queries.
pub fn tool_point(s: &Sensed) -> Point3<f64> {
    Point3::from(s.tool_position())
}
