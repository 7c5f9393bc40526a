//! The simulator's facade: the [`Sim`] that owns the rapier world, and its fixed step.
//!
//! Each concern keeps its half of `Sim`'s methods in its own file: the robot model and its
//! state in `robot.rs`, the servos and commands in `control.rs`, the objects and geometry
//! queries in `world.rs`, the F/T sensor and contacts in `sensing.rs`, the drawable geometry in
//! `geometry.rs`. A step is always the same three stages, in this order: the servo update and
//! any push on the tool, rapier's step, then the tick and every sensor reading.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Vector3};
use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::geometry::ColliderHandle;
use rapier3d::pipeline::PhysicsWorld;

use crate::control::Controller;
use crate::convert::{f32_of, pose_to_na, vec_from_na};
use crate::error::{SimError, invalid};
use crate::guard;
use crate::robot::RobotModel;
use crate::sensing::Sensors;
use crate::spec::{DEFAULT_ITERATIONS_PER_SUBSTEP, DEFAULT_SOLVER_ITERATIONS, WorldSpec};
use crate::srdf;
use crate::world::ObjectEntry;

/// Natural frequency of contacts between two dynamic bodies (fingers and a grasped peg), Hz.
pub const DYNAMIC_CONTACT_FREQUENCY_HZ: f64 = 120.0;

/// Each collider's name: its object's, or its robot link's. Looked up for every contact point
/// the sensors sum, hence the fixed, fast hash.
pub(crate) type ColliderNames = rustc_hash::FxHashMap<ColliderHandle, String>;

/// A simulated robot arm in a world of named objects. See the crate docs for an example.
pub struct Sim {
    pub(crate) world: PhysicsWorld,
    pub(crate) dt_secs: f64,
    pub(crate) tick: u64,
    pub(crate) robot: RobotModel,
    pub(crate) objects: BTreeMap<String, ObjectEntry>,
    /// The name of every collider: its object's, or its robot link's.
    pub(crate) collider_names: ColliderNames,
    pub(crate) control: Controller,
    pub(crate) sensors: Sensors,
    /// The push on the tool point during the next step ([`Sim::apply_tool_force`]).
    pub(crate) tool_force_world_n: Vector3<f64>,
    /// The twists on objects during the next step ([`Sim::apply_object_torque`]).
    pub(crate) object_torques: Vec<(RigidBodyHandle, Vector3<f64>)>,
    /// Set when rapier panicked inside a step ([`Sim::try_step`]): the world is lost.
    pub(crate) failure: Option<(u64, String)>,
    /// Hand rapier's solver every speculative contact, inert or not (`speculative.rs`): the
    /// reference the tests compare the hook's results with. Tests only: a build has no such
    /// switch.
    #[cfg(test)]
    pub(crate) every_speculative_contact: bool,
    /// What relative mesh files of objects added later are resolved against: `Sim::new`'s.
    pub(crate) base_dir: PathBuf,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("tick", &self.tick)
            .field("dt_secs", &self.dt_secs)
            .field("urdf", &self.robot.urdf_path)
            .field("objects", &self.objects.keys().collect::<Vec<_>>())
            .finish_non_exhaustive()
    }
}

impl Sim {
    /// Builds the world: loads the robot's URDF (relative paths against `base_dir`), places it,
    /// sets its initial joints, and adds the objects (their mesh files, if not yet loaded,
    /// against `base_dir` too, now and when objects are added later).
    pub fn new(spec: &WorldSpec, base_dir: &Path) -> Result<Sim, SimError> {
        // Every number within its bounds before rapier sees any (a scenario loader reports
        // them all, with their places, before it gets here).
        if let Some(p) = spec.check().into_iter().next() {
            return Err(invalid(p.path.join("."), p.message));
        }
        let iterations = spec.solver_iterations.unwrap_or(DEFAULT_SOLVER_ITERATIONS);
        let mut world = PhysicsWorld::new();
        world.gravity = vec_from_na(&Vector3::from(spec.gravity));
        world.integration_parameters.dt = f32_of(spec.dt_secs);
        world.integration_parameters.num_solver_iterations = iterations;
        world.integration_parameters.num_internal_pgs_iterations = spec
            .iterations_per_substep
            .unwrap_or(DEFAULT_ITERATIONS_PER_SUBSTEP);
        // Rapier's contact springs scale with the bodies' masses; between two light dynamic
        // bodies (a 50 g finger and a 100 g peg) its default 30 Hz lets a 20 N grasp sink 5 mm
        // into the peg. 120 Hz keeps it under 0.5 mm; contacts with fixed bodies keep rapier's
        // stiffer default.
        world
            .integration_parameters
            .contact_softness
            .natural_frequency = f32_of(DYNAMIC_CONTACT_FREQUENCY_HZ);

        // Rapier recycles a contact pair's points while the pair's relative pose has moved less
        // than 5 cm (at a length unit of 1 m) since its last full update: a quasi-static game
        // speed-up that leaves contacts stale by centimetres. A peg sliding into a hole with
        // 0.5 mm of clearance then stops on the points it had with the rim before it entered.
        world.integration_parameters.contact_recycling = false;
        let mut collider_names = ColliderNames::default();
        let robot = RobotModel::load(&mut world, spec, base_dir, &mut collider_names)?;
        if let Some(srdf) = &spec.robot.srdf {
            let (path, pairs) = srdf::read(srdf, base_dir)?;
            let links = robot.link_frames.iter().map(|(n, _)| n.as_str()).collect();
            srdf::apply(&mut world, &path, &pairs, &collider_names, &links)?;
        }
        let joint_count = robot.joints.len();
        let posture = match &spec.robot.posture {
            Some(p) if p.len() != joint_count => {
                return Err(SimError::JointCount {
                    what: "robot.posture",
                    expected: joint_count,
                    given: p.len(),
                });
            }
            Some(p) => p.clone(),
            None => robot.joints.iter().map(|j| j.target_pos).collect(),
        };
        let control = Controller::new(posture, spec.robot.posture.is_some(), &robot.joints);
        let mut sim = Sim {
            world,
            dt_secs: spec.dt_secs,
            tick: 0,
            robot,
            objects: BTreeMap::new(),
            collider_names,
            control,
            sensors: Sensors::new(&spec.sensor, spec.dt_secs),
            tool_force_world_n: Vector3::zeros(),
            object_torques: Vec::new(),
            failure: None,
            #[cfg(test)]
            every_speculative_contact: false,
            base_dir: base_dir.to_path_buf(),
        };
        sim.set_gravity_compensation(true);
        for object in &spec.objects {
            sim.add_object(object)?;
        }
        // A fixture the scenario loader has read keeps its objects; one built in code is read
        // now.
        for fixture in &spec.fixtures {
            let mut fixture = fixture.clone();
            fixture.load(base_dir)?;
            for object in fixture.objects() {
                sim.add_object(object)?;
            }
        }
        sim.refresh_queries();
        sim.check_start_overlaps()?;
        Ok(sim)
    }

    // ----- time -----

    /// Advances the world by one fixed step, then updates every sensor reading.
    ///
    /// A panic inside rapier propagates; [`Sim::try_step`] is the guarded step a run uses.
    pub fn step(&mut self) {
        self.before_physics();
        self.physics_step();
        self.after_physics();
    }

    /// [`Sim::step`] with a guard around rapier's step: a panic inside the physics engine is
    /// caught (nothing printed) and returned as [`SimError::PhysicsPanic`]. The world is then
    /// in an unknown state: the tick does not advance, and every later call returns the same
    /// error without stepping. Readings stay those of the last good step.
    pub fn try_step(&mut self) -> Result<(), SimError> {
        if self.failure.is_none() {
            self.before_physics();
            match guard::guarded(|| self.physics_step()) {
                Ok(()) => {
                    self.after_physics();
                    return Ok(());
                }
                Err(message) => self.failure = Some((self.tick + 1, message)),
            }
        }
        let (tick, message) = self.failure.clone().unwrap_or_default();
        #[allow(clippy::cast_precision_loss)]
        let time_secs = tick as f64 * self.dt_secs;
        Err(SimError::PhysicsPanic {
            tick,
            time_secs,
            message,
        })
    }

    /// The part of a step before rapier's: the servo update and the push on the tool.
    fn before_physics(&mut self) {
        self.apply_commands();
        let force = self.tool_force_world_n;
        if force != Vector3::zeros() {
            let point = self.tool_pose().translation.vector;
            if let Some(rb) = self.world.bodies.get_mut(self.robot.tool.body) {
                rb.add_force_at_point(vec_from_na(&force), vec_from_na(&point), true);
            }
        }
        for (body, torque) in &self.object_torques {
            if let Some(rb) = self.world.bodies.get_mut(*body) {
                rb.add_torque(vec_from_na(torque), true);
            }
        }
    }

    /// The part of a step after rapier's: the tick and every sensor reading.
    fn after_physics(&mut self) {
        // Only a step that pushed on the tool has a force to take off it: `get_mut` marks the
        // body as changed by the user, and rapier's next step would then bump its active-set
        // epoch and rebuild its solver's joint layout, although nothing about the body changed.
        if self.tool_force_world_n != Vector3::zeros()
            && let Some(rb) = self.world.bodies.get_mut(self.robot.tool.body)
        {
            // `add_force_at_point` adds a torque about the body's centre of mass too, and
            // rapier keeps user forces and torques until they are reset, each on its own.
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        // `reset_forces` leaves torques: rapier keeps a torque until `reset_torques`.
        for (body, _) in std::mem::take(&mut self.object_torques) {
            if let Some(rb) = self.world.bodies.get_mut(body) {
                rb.reset_torques(false);
            }
        }
        self.tick += 1;
        let force = self.tool_force_world_n;
        self.update_sensors(force);
        self.tool_force_world_n = Vector3::zeros();
    }

    /// Steps taken since construction.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time, `tick × dt`, s.
    #[allow(clippy::cast_precision_loss)]
    pub fn time_secs(&self) -> f64 {
        self.tick as f64 * self.dt_secs
    }

    /// The fixed step, s.
    pub fn dt_secs(&self) -> f64 {
        self.dt_secs
    }

    // ----- disturbances -----

    /// Pushes on the tool point with a world-frame force during the next step only (a
    /// disturbance, a hand pushing the tool). The F/T sensor feels it like any contact.
    pub fn apply_tool_force(&mut self, force_world_n: Vector3<f64>) {
        self.tool_force_world_n += force_world_n;
    }

    // ----- internals -----

    /// rapier's step, with the solver's inert speculative contacts left out (`speculative.rs`).
    fn physics_step(&mut self) {
        let every = self.every_speculative_contact();
        step_world(&mut self.world, every);
    }

    /// Whether a test asked for every speculative contact (`every_speculative_contact`); never
    /// outside the tests.
    fn every_speculative_contact(&self) -> bool {
        #[cfg(test)]
        return self.every_speculative_contact;
        #[cfg(not(test))]
        false
    }

    pub(crate) fn body_pose(&self, body: RigidBodyHandle) -> Isometry3<f64> {
        self.world
            .bodies
            .get(body)
            .map_or_else(Isometry3::identity, |rb| pose_to_na(rb.position()))
    }

    /// Collider poses and the query structures follow body edits only at the next step;
    /// queries right after an edit must already see it.
    ///
    /// A zero-length step is rapier's way to apply edits and refresh collision detection
    /// without advancing time (the separate collision pipeline corrupts the island state).
    pub(crate) fn refresh_queries(&mut self) {
        let dt = self.world.integration_parameters.dt;
        self.world.integration_parameters.dt = 0.0;
        self.physics_step();
        self.world.integration_parameters.dt = dt;
    }
}

/// The stages of [`Sim::step`] one by one, for benchmarks that time rapier's step inside a real
/// step (`taskgram bench`, `benches/step.rs`). Behind the `bench` feature: nothing else should
/// step the world in parts.
#[cfg(feature = "bench")]
impl Sim {
    /// The part of [`Sim::step`] before rapier's step: the servo update and the tool force.
    /// `begin_step`, [`Sim::step_physics_only`], [`Sim::finish_step`] is exactly [`Sim::step`].
    pub fn begin_step(&mut self) {
        self.before_physics();
    }

    /// The part of [`Sim::step`] after rapier's step: the tick and every sensor reading.
    /// See [`Sim::begin_step`].
    pub fn finish_step(&mut self) {
        self.after_physics();
    }

    /// Advances the physics alone by one step: no servo update, no sensing, no tick.
    ///
    /// For measuring what [`Sim::step`]'s control and sensing cost on top of rapier; a
    /// simulation driven this way alone has stale readings.
    pub fn step_physics_only(&mut self) {
        self.physics_step();
    }
}

/// One rapier step of `world`, through the hook that leaves inert speculative contacts out of
/// the solve (`speculative.rs`), unless `every_speculative_contact`.
fn step_world(world: &mut PhysicsWorld, every_speculative_contact: bool) {
    if every_speculative_contact {
        world.step();
        return;
    }
    let hooks = crate::speculative::InertContacts {
        dt: world.integration_parameters.dt,
    };
    world.step_with_events(&hooks, &());
}
