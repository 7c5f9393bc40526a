//! Running a scenario: the control loop (spec Section 4), faults, timeouts,
//! divergence detection, recording, and the checks of the realized trace
//! against the predicted language and the scenario's expectation.

use crate::eval::Sensed;
use crate::interp::{Interp, Monitored, Status, TraceEvent};
use crate::scenario::{Fault, Scenario};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use taskgram_record::{self as rec, EventKind, Recorder};
use taskgram_sim::nalgebra::{Isometry3, Vector3};
use taskgram_sim::{Sim, SimError};
use taskgram_traces::{Checker, Outcome, OutcomePoint};

#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Log every N-th tick to the recorder (events are always logged); 0: log no tick, for
    /// a recorder that keeps none (the samples are then not even built).
    pub log_every: u64,
    /// Set from another thread (Ctrl-C) to stop the run cleanly.
    pub stop: Option<Arc<AtomicBool>>,
    /// Keep the per-tick [`RunStats`] samples in the report (about 230 bytes a tick: tests
    /// and benchmarks read them). `taskgram run` does not, so that its memory does not grow
    /// with the run's length.
    pub keep_samples: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            log_every: 1,
            stop: None,
            keep_samples: true,
        }
    }
}

/// How the run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// The grammar decided: the trace has an outcome.
    Finished(Outcome),
    /// A servo or the whole run passed its time limit: nonterminating.
    Timeout {
        task: Option<String>,
        after_secs: f64,
    },
    /// The simulation diverged (NaN or runaway velocities).
    Diverged { message: String },
    /// Stopped from outside (Ctrl-C).
    Interrupted,
    /// The simulator refused a command or a fault.
    SimError(String),
}

/// Whether the run met the scenario's expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationResult {
    /// What the scenario expected, as written ("trace C_P G_P", "point ¬I_Q").
    pub expected: String,
    pub ok: bool,
}

#[derive(Debug, Clone)]
pub struct RunReport {
    pub scenario: String,
    pub events: Vec<TraceEvent>,
    pub end: RunEnd,
    /// `None` when the run was aborted (divergence, interrupt, error).
    pub outcome: Option<Outcome>,
    /// The outcome point of the realized trace.
    pub point: Option<String>,
    /// Whether the realized trace is in the predicted language.
    pub member: bool,
    /// When not a member: where it left the language (a defect of taskgram).
    pub defect: Option<String>,
    pub expectation: Option<ExpectationResult>,
    pub ticks: u64,
    pub sim_secs: f64,
    /// Tool–object normal force and position samples, for control-quality checks.
    pub stats: RunStats,
    /// The first error a recorder reported. The run goes on without stopping
    /// for it; the recordings may be incomplete from that point.
    pub recording_error: Option<String>,
}

/// Per-tick samples the tests and the README's numbers use.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    /// (time, task running, fz applied to the environment (N), contacts by object name)
    pub samples: Vec<StatSample>,
}

#[derive(Debug, Clone)]
pub struct StatSample {
    pub time_secs: f64,
    pub tasks: Vec<String>,
    pub force_world_n: [f64; 3],
    pub tool_position: [f64; 3],
    pub contacts: Vec<(String, f64)>,
}

impl RunReport {
    /// Whether the run passes: a member that meets its expectation.
    pub fn passed(&self) -> bool {
        self.member && self.outcome.is_some() && self.expectation.as_ref().is_none_or(|e| e.ok)
    }

    pub fn trace(&self) -> Vec<String> {
        self.events.iter().map(|e| e.label.clone()).collect()
    }
}

/// A diverging simulation is detected when a joint moves faster than this.
pub const RUNAWAY_JOINT_SPEED_RADPS: f64 = 100.0;

/// Build the scenario's world and run it; see [`run_with_sim`].
pub fn run(
    scenario: &Scenario,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
) -> Result<RunReport, SimError> {
    let sim = Sim::new(&scenario.file.world, scenario.dir())?;
    Ok(run_with_sim(scenario, sim, recorder, opts))
}

/// Run the scenario in a world already built from it ([`Scenario::build_sim`]), so that a
/// caller can refuse a bad URDF before it creates any recording. Whatever ends the run (the
/// grammar, a time limit, divergence, an interrupt), the recorder gets its summary.
pub fn run_with_sim(
    scenario: &Scenario,
    sim: Sim,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
) -> RunReport {
    let mut run = Run::start(scenario, sim, recorder, opts.clone());
    while run.tick(recorder).is_none() {}
    run.finish(recorder)
}

/// A run driven one control tick at a time: [`run_with_sim`] is `start`, `tick` until it
/// returns the end, then `finish`. Benchmarks use it to measure ticks of a scenario mid-way
/// (with the `bench` feature, `Run::sim_mut` exposes the world and `Run::tick_with` times a
/// tick's physics).
pub struct Run<'s> {
    scenario: &'s Scenario,
    sim: Sim,
    /// The recording's bodies, in the header's order: every tick sample lists their poses.
    header_bodies: Vec<rec::Body>,
    opts: RunOptions,
    rec_error: Option<String>,
    checker: Checker<'s>,
    defect: Option<String>,
    interp: Interp<'s>,
    faults: Vec<(f64, &'s Fault)>,
    next_fault: usize,
    forces: Vec<(f64, Vector3<f64>)>,
    released: bool,
    stats: RunStats,
    seen_events: usize,
    monitored: Vec<Monitored>,
    sensed: Sensed,
    status: Status,
    end: Option<RunEnd>,
}

impl std::fmt::Debug for Run<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run")
            .field("scenario", &self.scenario.name)
            .field("tick", &self.sim.tick())
            .field("end", &self.end)
            .finish_non_exhaustive()
    }
}

/// A recorder that fails does not stop the run; its first error is reported.
fn record(rec_error: &mut Option<String>, r: Result<(), rec::RecordError>) {
    if let Err(e) = r
        && rec_error.is_none()
    {
        *rec_error = Some(e.to_string());
    }
}

impl<'s> Run<'s> {
    /// Writes the recording's header and does the interpreter's zero-time work before the
    /// first tick.
    pub fn start(
        scenario: &'s Scenario,
        sim: Sim,
        recorder: &mut dyn Recorder,
        opts: RunOptions,
    ) -> Run<'s> {
        let header = header(scenario, &sim);
        let mut rec_error: Option<String> = None;
        record(&mut rec_error, recorder.begin(&header));
        let lang = &scenario.analysis.language;
        let mut faults: Vec<(f64, &Fault)> = scenario
            .file
            .faults
            .iter()
            .map(|f| (f.at_secs(), f))
            .collect();
        faults.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut interp = Interp::new(&scenario.program, &scenario.plans);
        let sensed = Sensed::read(&sim);
        let status = interp.advance(&sim, &sensed);
        if opts.log_every > 0 {
            // The state the run starts from, so that a viewer shows the world where it is
            // from t = 0 rather than at the origin until the first logged step.
            let active = interp
                .running()
                .iter()
                .map(|(t, _)| scenario.plans.task(*t).name.clone())
                .collect();
            let initial = sample(&header.bodies, &sim, &sensed, Vec::new(), &[], active);
            record(&mut rec_error, recorder.tick(&initial));
        }
        Run {
            scenario,
            sim,
            header_bodies: header.bodies,
            opts,
            rec_error,
            checker: Checker::new(lang),
            defect: None,
            interp,
            faults,
            next_fault: 0,
            forces: Vec::new(),
            released: false,
            stats: RunStats::default(),
            seen_events: 0,
            monitored: Vec::new(),
            sensed,
            status,
            end: None,
        }
    }

    /// The simulated world.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The simulated world, mutable: for benchmarks that step it outside the run.
    #[cfg(feature = "bench")]
    pub fn sim_mut(&mut self) -> &mut Sim {
        &mut self.sim
    }

    /// The events of the trace so far.
    pub fn events(&self) -> &[TraceEvent] {
        &self.interp.events
    }

    /// Names of the running servos and composites.
    pub fn running_tasks(&self) -> Vec<&'s str> {
        self.interp
            .running()
            .iter()
            .map(|(t, _)| self.scenario.plans.task(*t).name.as_str())
            .collect()
    }

    /// What the sensors read at the last tick.
    pub fn sensed(&self) -> &Sensed {
        &self.sensed
    }

    /// One control tick: feed the new events to the membership check and the recorder, then
    /// (unless the run has ended) commands, faults, one simulator step, monitors. Returns the
    /// end once the run has ended; further calls do nothing.
    pub fn tick(&mut self, recorder: &mut dyn Recorder) -> Option<&RunEnd> {
        if self.end.is_none() {
            self.end = self.tick_inner(recorder, &mut Sim::step);
        }
        self.end.as_ref()
    }

    /// [`Run::tick`] with the simulator's step done by `step` (which must call
    /// [`Sim::step`], or its parts): for benchmarks that time the physics inside a tick.
    #[cfg(feature = "bench")]
    pub fn tick_with(
        &mut self,
        recorder: &mut dyn Recorder,
        step: &mut dyn FnMut(&mut Sim),
    ) -> Option<&RunEnd> {
        if self.end.is_none() {
            self.end = self.tick_inner(recorder, step);
        }
        self.end.as_ref()
    }

    fn tick_inner(
        &mut self,
        recorder: &mut dyn Recorder,
        step: &mut dyn FnMut(&mut Sim),
    ) -> Option<RunEnd> {
        let scenario = self.scenario;
        let lang = &scenario.analysis.language;
        let sim = &mut self.sim;
        let interp = &mut self.interp;
        let checker = &mut self.checker;
        let defect = &mut self.defect;
        let rec_error = &mut self.rec_error;
        let opts = &self.opts;
        let faults = &self.faults;
        let forces = &mut self.forces;
        let monitored = &mut self.monitored;
        // Feed the new events to the membership check and the recorder.
        for e in &interp.events[self.seen_events..] {
            if defect.is_none() {
                match lang.label(&e.label) {
                    Some(l) if checker.feed(l) => {}
                    _ => {
                        let expected: Vec<&str> =
                            checker.expected().iter().map(|l| lang.name(*l)).collect();
                        *defect = Some(format!(
                            "event {} `{}` at t = {:.3} s left the predicted language (expected one of: {})",
                            checker.matched() + 1,
                            e.label,
                            e.time_secs,
                            expected.join(", ")
                        ));
                    }
                }
            }
            record(rec_error, recorder.event(&event_record(e)));
        }
        self.seen_events = interp.events.len();
        if self.status != Status::Running {
            return Some(RunEnd::Finished(if self.status == Status::Succeeded {
                Outcome::Success
            } else {
                Outcome::Failure
            }));
        }
        if opts
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
        {
            return Some(RunEnd::Interrupted);
        }
        // Time limits: a servo or composite past its timeout, or the run past its limit.
        let max_sim_secs = scenario.file.run.max_sim_secs;
        let now = sim.time_secs();
        for (t, started) in interp.running() {
            if let Some(limit) = scenario.plans.task(t).timeout_secs
                && now - started >= limit - 0.5 * sim.dt_secs()
            {
                return Some(RunEnd::Timeout {
                    task: Some(scenario.plans.task(t).name.clone()),
                    after_secs: limit,
                });
            }
        }
        if now >= max_sim_secs - 0.5 * sim.dt_secs() {
            return Some(RunEnd::Timeout {
                task: None,
                after_secs: max_sim_secs,
            });
        }
        let sensed = &self.sensed;
        // Commands of the running servos, merged per axis; unowned axes are held.
        let commands = interp.commands(sensed);
        let mut twist = [0.0; 6];
        let mut joints = None;
        let mut gripper = None;
        let mut servo_commands = Vec::new();
        for (t, c) in &commands {
            for (i, v) in c.twist.iter().enumerate() {
                if let Some(v) = v {
                    twist[i] = *v;
                }
            }
            if let Some(q) = &c.joint_velocities {
                joints = Some(q.clone());
            }
            if c.gripper.is_some() {
                gripper = c.gripper;
            }
            servo_commands.push(rec::ServoCommand {
                task: scenario.plans.task(*t).name.clone(),
                linear_mps: [
                    c.twist[0].unwrap_or(0.0),
                    c.twist[1].unwrap_or(0.0),
                    c.twist[2].unwrap_or(0.0),
                ],
                angular_radps: [
                    c.twist[3].unwrap_or(0.0),
                    c.twist[4].unwrap_or(0.0),
                    c.twist[5].unwrap_or(0.0),
                ],
            });
        }
        if let Some(message) = runaway_command(&commands, &twist, joints.as_deref(), scenario, sim)
        {
            return Some(RunEnd::Diverged { message });
        }
        let applied = match &joints {
            Some(q) => sim.command_joint_velocities(q),
            None => {
                sim.command_tool_twist(
                    Vector3::new(twist[0], twist[1], twist[2]),
                    Vector3::new(twist[3], twist[4], twist[5]),
                );
                Ok(())
            }
        };
        let applied = applied.and_then(|()| match (self.released, gripper) {
            (true, _) => sim.command_gripper(1.0, 200.0),
            (false, Some((w, f))) => sim.command_gripper(w, f),
            (false, None) => Ok(()),
        });
        if let Err(e) = applied {
            return Some(RunEnd::SimError(e.to_string()));
        }
        // Faults due by now, then disturbances for this step.
        let mut fault_error = None;
        while self.next_fault < faults.len()
            && faults[self.next_fault].0 <= now + 0.5 * sim.dt_secs()
        {
            let r = match faults[self.next_fault].1 {
                Fault::Remove { object, .. } => sim.remove_object(object),
                Fault::Move {
                    object,
                    position,
                    rpy,
                    ..
                } => sim.move_object(object, *position, *rpy),
                Fault::Add { object, .. } => sim.add_object(object),
                Fault::Detach { .. } => {
                    self.released = true;
                    if sim.gripper_width().is_some() {
                        sim.command_gripper(1.0, 200.0)
                    } else {
                        Ok(())
                    }
                }
                Fault::Force {
                    force_n,
                    duration_secs,
                    ..
                } => {
                    forces.push((now + duration_secs, Vector3::from(*force_n)));
                    Ok(())
                }
                Fault::Bias { bias, .. } => {
                    sim.set_sensor_bias(*bias);
                    Ok(())
                }
            };
            self.next_fault += 1;
            if let Err(e) = r {
                fault_error = Some(e.to_string());
                break;
            }
        }
        if let Some(e) = fault_error.take() {
            return Some(RunEnd::SimError(e));
        }
        forces.retain(|(until, _)| *until > now);
        for (_, f) in forces.iter() {
            sim.apply_tool_force(*f);
        }
        step(sim);
        self.sensed = Sensed::read(sim);
        let sensed = &self.sensed;
        if let Some(message) = diverged(sensed, sim) {
            return Some(RunEnd::Diverged { message });
        }
        let log = opts.log_every > 0 && sim.tick().is_multiple_of(opts.log_every);
        monitored.clear();
        let mut status = interp.monitor(sim, sensed, Some(monitored));
        if status == Status::Running {
            status = interp.advance(sim, sensed);
        }
        self.status = status;
        if opts.keep_samples {
            self.stats.samples.push(StatSample {
                time_secs: sensed.time_secs,
                tasks: interp
                    .running()
                    .iter()
                    .map(|(t, _)| scenario.plans.task(*t).name.clone())
                    .collect(),
                force_world_n: sensed.force_world_n.into(),
                tool_position: sensed.tool_position().into(),
                contacts: sensed
                    .contacts
                    .iter()
                    .map(|c| (c.object.clone(), c.normal_force_n))
                    .collect(),
            });
        }
        if log {
            let active: Vec<String> = interp
                .running()
                .iter()
                .map(|(t, _)| scenario.plans.task(*t).name.clone())
                .collect();
            record(
                rec_error,
                recorder.tick(&sample(
                    &self.header_bodies,
                    sim,
                    sensed,
                    servo_commands,
                    monitored,
                    active,
                )),
            );
        }
        None
    }

    /// The per-tick stats samples kept (with [`RunOptions::keep_samples`]) since the last
    /// call, oldest first. A caller that folds them as the run goes (the suite's determinism
    /// digest) holds one tick's worth instead of the whole run's; what it drains is not in
    /// the report.
    pub fn drain_samples(&mut self) -> std::vec::Drain<'_, StatSample> {
        self.stats.samples.drain(..)
    }

    /// Feeds the events of the last step, writes the recording's summary and returns the
    /// report. Call after [`Run::tick`] has returned the end.
    pub fn finish(self, recorder: &mut dyn Recorder) -> RunReport {
        let Run {
            scenario,
            sim,
            mut rec_error,
            mut checker,
            mut defect,
            interp,
            seen_events,
            stats,
            end,
            ..
        } = self;
        let end = end.unwrap_or(RunEnd::Interrupted);
        let lang = &scenario.analysis.language;
        // Events of the last step.
        for e in &interp.events[seen_events..] {
            if defect.is_none() && !lang.label(&e.label).is_some_and(|l| checker.feed(l)) {
                defect = Some(format!(
                    "event `{}` at t = {:.3} s left the predicted language",
                    e.label, e.time_secs
                ));
            }
            record(&mut rec_error, recorder.event(&event_record(e)));
        }
        let outcome = match &end {
            RunEnd::Finished(o) => Some(*o),
            RunEnd::Timeout { .. } => Some(Outcome::Nonterminating),
            _ => None,
        };
        if let RunEnd::Timeout { task, after_secs } = &end {
            let subject = task.clone().unwrap_or_else(|| "run".into());
            let e = rec::EventRecord {
                label: String::new(),
                kind: EventKind::Timeout,
                subject: subject.clone(),
                tick: sim.tick(),
                time_secs: sim.time_secs(),
                detail: format!("`{subject}` ran past its limit of {after_secs} s"),
            };
            record(&mut rec_error, recorder.event(&e));
        }
        let trace_labels: Vec<_> = interp
            .events
            .iter()
            .filter_map(|e| lang.label(&e.label))
            .collect();
        if defect.is_none()
            && let Some(o) = outcome
            && !checker.outcomes().contains(&o)
        {
            defect = Some(format!(
                "the realized trace is not a member with outcome {o} (possible: {:?})",
                checker.outcomes()
            ));
        }
        let point = outcome.map(|o| OutcomePoint::of_trace(lang, &trace_labels, o).name(lang));
        let member = defect.is_none() && outcome.is_some();
        let expectation = expectation(scenario, &interp.events, outcome, point.as_deref());
        let summary = rec::RunSummary {
            outcome: outcome
                .map(|o| o.as_str().to_string())
                .unwrap_or_else(|| "aborted".into()),
            member,
            ticks: sim.tick(),
            sim_secs: sim.time_secs(),
            error: match &end {
                RunEnd::Diverged { message } => Some(message.clone()),
                RunEnd::Interrupted => Some("interrupted".into()),
                RunEnd::SimError(m) => Some(m.clone()),
                _ => rec_error.clone(),
            },
        };
        record(&mut rec_error, recorder.finish(&summary));
        RunReport {
            scenario: scenario.name.clone(),
            events: interp.events,
            end,
            outcome,
            point,
            member,
            defect,
            expectation,
            ticks: sim.tick(),
            sim_secs: sim.time_secs(),
            stats,
            recording_error: rec_error,
        }
    }
}

/// A servo whose command is not a finite number (a gain or target that overflowed) is a
/// divergence of the controller, caught before the command reaches the simulator.
fn runaway_command(
    commands: &[(taskgram_language::TaskId, crate::servo::Command)],
    twist: &[f64; 6],
    joints: Option<&[f64]>,
    scenario: &Scenario,
    sim: &Sim,
) -> Option<String> {
    let finite = twist
        .iter()
        .chain(joints.unwrap_or(&[]))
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
        .map(|(t, _)| scenario.plans.task(*t).name.clone())
        .unwrap_or_else(|| "?".into());
    Some(format!(
        "the controller diverged at tick {} (t = {:.3} s): servo `{task}` commanded a velocity that is not a finite number",
        sim.tick(),
        sim.time_secs()
    ))
}

fn diverged(s: &Sensed, sim: &Sim) -> Option<String> {
    let p = s.tool_position();
    if !(p.iter().all(|x| x.is_finite()) && s.force_world_n.iter().all(|x| x.is_finite())) {
        return Some(format!(
            "the simulation diverged at tick {} (t = {:.3} s): the tool pose or force is not finite",
            s.tick, s.time_secs
        ));
    }
    let qd = sim.joint_velocities();
    if let Some((i, v)) = qd
        .iter()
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

fn expectation(
    scenario: &Scenario,
    events: &[TraceEvent],
    outcome: Option<Outcome>,
    point: Option<&str>,
) -> Option<ExpectationResult> {
    let e = &scenario.file.expect;
    let lang = &scenario.analysis.language;
    if let Some(t) = &e.trace {
        let want: Vec<String> = taskgram_traces::split_events(t)
            .iter()
            .map(|x| taskgram_traces::normalize_event(x))
            .collect();
        let got: Vec<String> = events.iter().map(|e| e.label.clone()).collect();
        return Some(ExpectationResult {
            expected: format!("trace {}", want.join(" ")),
            ok: want == got && outcome.is_some(),
        });
    }
    if let Some(p) = &e.point {
        let want = OutcomePoint::parse(lang, p).map(|p| p.name(lang));
        return Some(ExpectationResult {
            expected: format!("outcome point {}", want.clone().unwrap_or_default()),
            ok: want.as_deref() == point,
        });
    }
    if let Some(o) = &e.outcome {
        return Some(ExpectationResult {
            expected: format!("outcome {o}"),
            ok: outcome.map(|x| x.as_str()) == Some(o.as_str()),
        });
    }
    None
}

fn event_record(e: &TraceEvent) -> rec::EventRecord {
    rec::EventRecord {
        label: e.label.clone(),
        kind: e.kind,
        subject: e.subject.clone(),
        tick: e.tick,
        time_secs: e.time_secs,
        detail: e.detail.clone(),
    }
}

pub fn pose(p: &Isometry3<f64>) -> rec::Pose {
    let q = p.rotation.quaternion();
    rec::Pose {
        translation: p.translation.vector.into(),
        rotation_xyzw: [q.i, q.j, q.k, q.w],
    }
}

fn header(scenario: &Scenario, sim: &Sim) -> rec::RunHeader {
    use taskgram_sim::ShapeKind;
    let bodies = sim
        .bodies()
        .into_iter()
        .map(|b| rec::Body {
            color: match b.kind {
                taskgram_sim::BodyKind::Link => [0.6, 0.65, 0.75, 1.0],
                taskgram_sim::BodyKind::Object => [0.75, 0.6, 0.45, 1.0],
            },
            kind: match b.kind {
                taskgram_sim::BodyKind::Link => rec::BodyKind::Link,
                taskgram_sim::BodyKind::Object => rec::BodyKind::Object,
            },
            name: b.name,
            shapes: b
                .shapes
                .into_iter()
                .filter_map(|s| {
                    let geometry = match s.shape {
                        ShapeKind::Box { size } => rec::Geometry::Box {
                            half_extents_m: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                        },
                        ShapeKind::Sphere { radius } => rec::Geometry::Sphere { radius_m: radius },
                        ShapeKind::Cylinder { radius, height } => rec::Geometry::Cylinder {
                            radius_m: radius,
                            half_height_m: height / 2.0,
                        },
                        ShapeKind::Capsule { radius, height } => rec::Geometry::Capsule {
                            radius_m: radius,
                            half_height_m: height / 2.0,
                        },
                        ShapeKind::Mesh {
                            vertices,
                            triangles,
                        } => rec::Geometry::Mesh {
                            vertices_m: vertices,
                            triangles,
                        },
                        ShapeKind::Other(_) => return None,
                    };
                    Some(rec::Shape {
                        body_from_shape: pose(&s.body_from_shape),
                        geometry,
                    })
                })
                .collect(),
        })
        .collect();
    // Attachments are named as the scenario names its files (the scenario by its file name,
    // the program and the URDF by the paths written in it, relative to the scenario), so a
    // recording neither carries the paths of the machine it was made on nor depends on the
    // directory the run was started from.
    let scenario_name = scenario.path.file_name().map_or_else(
        || scenario.path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut attachments = vec![
        (scenario_name, scenario.text.clone()),
        (
            scenario.file.program.clone(),
            scenario.program_source.text.clone(),
        ),
    ];
    let urdf = scenario.dir().join(&scenario.file.world.robot.urdf);
    if let Ok(text) = std::fs::read_to_string(&urdf) {
        attachments.push((scenario.file.world.robot.urdf.display().to_string(), text));
    }
    rec::RunHeader {
        scenario_name: scenario.name.clone(),
        attachments,
        program_text: scenario.program_source.text.clone(),
        dt_secs: sim.dt_secs(),
        bodies,
        joint_names: sim.joint_names(),
        tool_frame: scenario.file.world.robot.tool_link.clone(),
        sensor_frame: scenario.file.world.robot.sensor_link.clone(),
        metadata: vec![
            ("taskgram_version".into(), env!("CARGO_PKG_VERSION").into()),
            ("main".into(), scenario.program.main_name().to_string()),
        ],
    }
}

fn sample(
    header_bodies: &[rec::Body],
    sim: &Sim,
    s: &Sensed,
    commands: Vec<rec::ServoCommand>,
    monitored: &[Monitored],
    active: Vec<String>,
) -> rec::TickSample {
    let poses = sim.body_poses();
    rec::TickSample {
        tick: s.tick,
        time_secs: s.time_secs,
        body_poses: header_bodies
            .iter()
            .map(|body| {
                // By name: a removed object is gone from the sim's list.
                poses
                    .iter()
                    .find(|(name, _)| *name == body.name)
                    .map(|(_, p)| pose(p))
            })
            .collect(),
        tool_pose: pose(&s.world_from_tool),
        force_sensor_n: s.force_sensor_n.into(),
        torque_sensor_nm: s.torque_sensor_nm.into(),
        force_world_n: s.force_world_n.into(),
        torque_world_nm: s.torque_world_nm.into(),
        joint_positions_rad: s.joint_positions.clone(),
        joint_velocities_radps: sim.joint_velocities(),
        commands,
        predicates: monitored
            .iter()
            .map(|(name, role, value, margin)| rec::PredicateSample {
                name: name.clone(),
                role: *role,
                value: *value,
                margin: *margin,
            })
            .collect(),
        active_tasks: active,
    }
}

/// A recorder that records nothing, for runs without files.
#[derive(Debug, Default)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn begin(&mut self, _: &rec::RunHeader) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn event(&mut self, _: &rec::EventRecord) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn tick(&mut self, _: &rec::TickSample) -> Result<(), rec::RecordError> {
        Ok(())
    }
    fn finish(&mut self, _: &rec::RunSummary) -> Result<(), rec::RecordError> {
        Ok(())
    }
}
