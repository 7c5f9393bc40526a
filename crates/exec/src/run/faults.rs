//! Faults the scenario injects into the simulation (spec Section 5): each acts
//! on the world at its time, and failures arise from the monitors, never from
//! here.

use crate::scenario::{Fault, Scenario};
use taskgram_sim::nalgebra::Vector3;
use taskgram_sim::{Sim, SimError};

/// The scenario's faults in time order, and the disturbances they leave acting.
#[derive(Debug)]
pub(crate) struct Faults<'s> {
    /// `(due at, fault)`, sorted by time.
    schedule: Vec<(f64, &'s Fault)>,
    next: usize,
    /// Pushes on the tool: `(until, force in the world frame, N)`.
    forces: Vec<(f64, Vector3<f64>)>,
    /// The gripper was made to let go: it stays open whatever the servos command.
    released: bool,
}

impl<'s> Faults<'s> {
    pub(crate) fn new(scenario: &'s Scenario) -> Faults<'s> {
        let mut schedule: Vec<(f64, &Fault)> = scenario
            .file
            .faults
            .iter()
            .map(|f| (f.at_secs(), f))
            .collect();
        schedule.sort_by(|a, b| a.0.total_cmp(&b.0));
        Faults {
            schedule,
            next: 0,
            forces: Vec::new(),
            released: false,
        }
    }

    /// Whether a fault has made the gripper let go.
    pub(crate) fn gripper_released(&self) -> bool {
        self.released
    }

    /// Applies the faults due by the coming step (within half a step of now), in time
    /// order. A fault the simulator refuses stops there: the run ends with its error.
    pub(crate) fn apply_due(&mut self, sim: &mut Sim) -> Result<(), SimError> {
        let now = sim.time_secs();
        while let Some((at, fault)) = self.schedule.get(self.next)
            && *at <= now + 0.5 * sim.dt_secs()
        {
            self.next += 1;
            match fault {
                Fault::Remove { object, .. } => sim.remove_object(object)?,
                Fault::Move {
                    object,
                    position,
                    rpy,
                    ..
                } => sim.move_object(object, *position, *rpy)?,
                Fault::Add { object, .. } => sim.add_object(object)?,
                Fault::Detach { .. } => {
                    self.released = true;
                    if sim.gripper_width().is_some() {
                        sim.open_gripper(200.0)?;
                    }
                }
                Fault::Force {
                    force_n,
                    duration_secs,
                    ..
                } => self
                    .forces
                    .push((now + duration_secs, Vector3::from(*force_n))),
                Fault::Bias { bias, .. } => sim.set_sensor_bias(*bias),
            }
        }
        Ok(())
    }

    /// Pushes on the tool for the coming step with every force fault still acting.
    pub(crate) fn disturb(&mut self, sim: &mut Sim) {
        let now = sim.time_secs();
        self.forces.retain(|(until, _)| *until > now);
        for (_, f) in &self.forces {
            sim.apply_tool_force(*f);
        }
    }
}
