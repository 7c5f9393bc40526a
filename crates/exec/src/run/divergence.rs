//! Divergence detection: a controller that commands a velocity that is not a
//! number, or a simulation whose state stops being finite or runs away, ends
//! the run (aborted: no outcome) instead of recording nonsense.

use super::mixing::Mixed;
use crate::eval::Sensed;
use crate::servo::Command;
use crate::vocab::Plans;
use taskgram_language::TaskId;
use taskgram_sim::Sim;

/// A diverging simulation is detected when a joint moves faster than this.
pub const RUNAWAY_JOINT_SPEED_RADPS: f64 = 100.0;

/// A servo whose command is not a finite number (a gain or target that overflowed) is a
/// divergence of the controller, caught before the command reaches the simulator.
pub(crate) fn runaway_command(
    commands: &[(TaskId, Command)],
    mixed: &Mixed,
    plans: &Plans,
    sim: &Sim,
) -> Option<String> {
    let finite = mixed
        .twist
        .iter()
        .chain(mixed.joints.as_deref().unwrap_or(&[]))
        .all(|x| x.is_finite());
    if finite {
        return None;
    }
    let task = commands
        .iter()
        .find(|(_, c)| {
            c.twist.iter().flatten().any(|x| !x.is_finite())
                || c.joint_velocities.iter().flatten().any(|x| !x.is_finite())
        })
        .map(|(t, _)| plans.task(*t).name.clone())
        .unwrap_or_else(|| "?".into());
    Some(format!(
        "the controller diverged at tick {} (t = {:.3} s): servo `{task}` commanded a velocity that is not a finite number",
        sim.tick(),
        sim.time_secs()
    ))
}

/// The simulation after a step: the tool's pose and force finite, no joint running away.
pub(crate) fn diverged(s: &Sensed, sim: &Sim) -> Option<String> {
    let p = s.tool_position();
    if !(p.iter().all(|x| x.is_finite()) && s.force_world_n.iter().all(|x| x.is_finite())) {
        return Some(format!(
            "the simulation diverged at tick {} (t = {:.3} s): the tool pose or force is not finite",
            s.tick, s.time_secs
        ));
    }
    if let Some((i, v)) = sim
        .joint_velocities_iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite() || v.abs() > RUNAWAY_JOINT_SPEED_RADPS)
    {
        let names = sim.joint_names();
        return Some(format!(
            "the simulation diverged at tick {} (t = {:.3} s): joint `{}` moves at {v:.1} rad/s",
            s.tick,
            s.time_secs,
            names.get(i).map(String::as_str).unwrap_or("?")
        ));
    }
    None
}
