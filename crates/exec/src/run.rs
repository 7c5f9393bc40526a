//! Running a scenario: the control loop (spec Section 4), a short sequence
//! of calls into its rooms under `run/`: the scenario's faults (`faults.rs`),
//! the merge of the servos' commands (`mixing.rs`), divergence detection
//! (`divergence.rs`), the membership check of the realized trace and its
//! [`Defect`] (`membership.rs`), the recording adapter (`recording.rs`) and
//! the report with the scenario's expectation (`report.rs`).

mod divergence;
mod faults;
mod membership;
mod mixing;
mod recording;
mod report;

pub use divergence::RUNAWAY_JOINT_SPEED_RADPS;
pub use membership::{Defect, Departure};
pub use recording::{NoRecorder, pose};
pub use report::{ExpectationResult, RunReport, RunStats, StatSample};

use crate::channels::ChannelBank;
use crate::eval::Sensed;
use crate::interp::{Interp, Monitored, Status, TraceEvent};
use crate::scenario::Scenario;
use faults::Faults;
use membership::TraceCheck;
use recording::Recording;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use taskgram_record::{self as rec, Recorder};
use taskgram_sim::{Sim, SimError};
use taskgram_traces::{Outcome, OutcomePoint};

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
    /// The simulation diverged (NaN or runaway velocities), or rapier panicked in a step.
    Diverged { message: String },
    /// Stopped from outside (Ctrl-C).
    Interrupted,
    /// The simulator refused a command or a fault.
    SimError(String),
}

/// The trace's outcome for a run that ended so; `None` when it was aborted.
fn outcome_of(end: &RunEnd) -> Option<Outcome> {
    match end {
        RunEnd::Finished(o) => Some(*o),
        RunEnd::Timeout { .. } => Some(Outcome::Nonterminating),
        RunEnd::Diverged { .. } | RunEnd::Interrupted | RunEnd::SimError(_) => None,
    }
}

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
    opts: RunOptions,
    recording: Recording,
    trace_check: TraceCheck<'s>,
    interp: Interp<'s>,
    faults: Faults<'s>,
    /// The contact forces the monitors read, low-passed tick by tick.
    channels: ChannelBank,
    stats: RunStats,
    /// Events of the trace already fed to the membership check and the recorder.
    published: usize,
    /// What the monitors found at the last tick, for its sample.
    monitored: Vec<Monitored>,
    /// The axes the servos commanded at the last tick, to check a new set once.
    commanded_axes: mixing::CommandedAxes,
    /// The servos' commands of this tick and the running tasks with their start times:
    /// buffers kept from tick to tick.
    commands: Vec<(taskgram_language::TaskId, crate::servo::Command)>,
    running: Vec<(taskgram_language::TaskId, f64)>,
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

impl<'s> Run<'s> {
    /// Writes the recording's header and does the interpreter's zero-time work before the
    /// first tick.
    pub fn start(
        scenario: &'s Scenario,
        sim: Sim,
        recorder: &mut dyn Recorder,
        opts: RunOptions,
    ) -> Run<'s> {
        let recording = Recording::begin(recorder, scenario, &sim);
        let mut interp = Interp::new(&scenario.program, &scenario.plans);
        let mut channels = ChannelBank::new(&scenario.plans.channels, sim.dt_secs());
        let mut sensed = Sensed::read(&sim);
        channels.update(&sim, &mut sensed);
        let status = interp.advance(&sim, &sensed);
        let mut run = Run {
            scenario,
            sim,
            opts,
            recording,
            trace_check: TraceCheck::new(&scenario.analysis.language),
            interp,
            faults: Faults::new(scenario),
            channels,
            stats: RunStats::default(),
            published: 0,
            commanded_axes: mixing::CommandedAxes::new(),
            commands: Vec::new(),
            running: Vec::new(),
            monitored: Vec::new(),
            sensed,
            status,
            end: None,
        };
        if run.opts.log_every > 0 {
            // The state the run starts from, so that a viewer shows the world where it is
            // from t = 0 rather than at the origin until the first logged step.
            run.log_tick(recorder, Vec::new());
        }
        run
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
            self.end = self.tick_inner(recorder, &mut Sim::try_step);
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
            self.end = self.tick_inner(recorder, &mut |sim| {
                step(sim);
                Ok(())
            });
        }
        self.end.as_ref()
    }

    fn tick_inner(
        &mut self,
        recorder: &mut dyn Recorder,
        step: &mut dyn FnMut(&mut Sim) -> Result<(), SimError>,
    ) -> Option<RunEnd> {
        self.publish_events(recorder);
        if let Some(end) = self.decided().or_else(|| self.time_limit()) {
            return Some(end);
        }
        let mut commands = std::mem::take(&mut self.commands);
        self.interp
            .commands_into(&self.sim, &self.sensed, &mut commands);
        let end = self.tick_with_commands(recorder, step, &commands);
        self.commands = commands;
        end
    }

    /// The rest of a tick, once the servos have given `commands`.
    fn tick_with_commands(
        &mut self,
        recorder: &mut dyn Recorder,
        step: &mut dyn FnMut(&mut Sim) -> Result<(), SimError>,
        commands: &[(taskgram_language::TaskId, crate::servo::Command)],
    ) -> Option<RunEnd> {
        let mixed = mixing::mix(commands);
        let plans = &self.scenario.plans;
        if let Some(message) = divergence::runaway_command(commands, &mixed, plans, &self.sim) {
            return Some(RunEnd::Diverged { message });
        }
        // A new set of commanded axes (a servo started): can the arm do them from here?
        if mixed.commanded_axes != self.commanded_axes {
            self.commanded_axes.clone_from(&mixed.commanded_axes);
            if let Some(m) = mixing::uncontrollable(commands, &mixed, plans, &self.sim) {
                return Some(RunEnd::SimError(m));
            }
        }
        let released = self.faults.gripper_released();
        if let Err(e) = mixed
            .apply(&mut self.sim, released)
            .and_then(|()| self.faults.apply_due(&mut self.sim))
        {
            return Some(RunEnd::SimError(e.to_string()));
        }
        self.faults.disturb(&mut self.sim);
        // A panic inside rapier ends the run as divergence does: aborted, with the message,
        // the recording finalized by `finish`.
        if let Err(e) = step(&mut self.sim) {
            return Some(RunEnd::Diverged {
                message: e.to_string(),
            });
        }
        self.sensed.reread(&self.sim);
        self.channels.update(&self.sim, &mut self.sensed);
        if let Some(message) = divergence::diverged(&self.sensed, &self.sim) {
            return Some(RunEnd::Diverged { message });
        }
        let logged = self.opts.log_every > 0 && self.sim.tick().is_multiple_of(self.opts.log_every);
        self.monitor(logged);
        if self.opts.keep_samples {
            let sample = StatSample::of(&self.sensed, self.running_names());
            self.stats.samples.push(sample);
        }
        if logged {
            let servo_commands = mixing::servo_commands(commands, &self.scenario.plans);
            self.log_tick(recorder, servo_commands);
        }
        None
    }

    /// Feeds the events the interpreter produced since the last call to the membership
    /// check and the recorder.
    fn publish_events(&mut self, recorder: &mut dyn Recorder) {
        for e in &self.interp.events[self.published..] {
            self.trace_check.feed(e);
            self.recording.event(recorder, e);
        }
        self.published = self.interp.events.len();
    }

    /// The end the grammar or the outside world decided: the trace's outcome, or Ctrl-C.
    fn decided(&self) -> Option<RunEnd> {
        match self.status {
            Status::Succeeded => return Some(RunEnd::Finished(Outcome::Success)),
            Status::Failed => return Some(RunEnd::Finished(Outcome::Failure)),
            Status::Running => {}
        }
        let stop = self.opts.stop.as_ref();
        stop.is_some_and(|s| s.load(Ordering::Relaxed))
            .then_some(RunEnd::Interrupted)
    }

    /// A servo or composite past its timeout, or the run past its limit (within half a
    /// step, so that a limit of N steps takes N steps).
    fn time_limit(&mut self) -> Option<RunEnd> {
        let now = self.sim.time_secs();
        let half_step = 0.5 * self.sim.dt_secs();
        self.interp.running_into(&mut self.running);
        for &(t, started) in &self.running {
            let task = self.scenario.plans.task(t);
            if let Some(limit) = task.timeout_secs
                && now - started >= limit - half_step
            {
                return Some(RunEnd::Timeout {
                    task: Some(task.name.clone()),
                    after_secs: limit,
                });
            }
        }
        let max_sim_secs = self.scenario.file.run.max_sim_secs;
        (now >= max_sim_secs - half_step).then_some(RunEnd::Timeout {
            task: None,
            after_secs: max_sim_secs,
        })
    }

    /// Goals and invariants of what runs, then the interpreter's zero-time work. The
    /// predicates' samples are kept for the recording on a `logged` tick only.
    fn monitor(&mut self, logged: bool) {
        self.monitored.clear();
        let samples = logged.then_some(&mut self.monitored);
        let mut status = self.interp.monitor(&self.sim, &self.sensed, samples);
        if status == Status::Running {
            status = self.interp.advance(&self.sim, &self.sensed);
        }
        self.status = status;
    }

    fn running_names(&self) -> Vec<String> {
        self.running_tasks().into_iter().map(String::from).collect()
    }

    fn log_tick(&mut self, recorder: &mut dyn Recorder, commands: Vec<rec::ServoCommand>) {
        let active = self.running_names();
        self.recording.tick(
            recorder,
            &self.sim,
            &self.sensed,
            commands,
            &self.monitored,
            active,
        );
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
    pub fn finish(mut self, recorder: &mut dyn Recorder) -> RunReport {
        self.publish_events(recorder);
        let end = self.end.take().unwrap_or(RunEnd::Interrupted);
        let outcome = outcome_of(&end);
        if let RunEnd::Timeout { task, after_secs } = &end {
            self.recording
                .timeout(recorder, task.as_deref(), *after_secs, &self.sim);
        }
        let Run {
            scenario,
            sim,
            recording,
            trace_check,
            interp,
            stats,
            ..
        } = self;
        let lang = &scenario.analysis.language;
        let defect = trace_check.finish(outcome);
        let trace_labels: Vec<_> = interp
            .events
            .iter()
            .filter_map(|e| lang.label(&e.label))
            .collect();
        let point = outcome.map(|o| OutcomePoint::of_trace(lang, &trace_labels, o).name(lang));
        let member = defect.is_none() && outcome.is_some();
        // Checked only on a trace that has an outcome and whose every event the language
        // knows (a non-member's unknown event would shift the positions a formula reads).
        let properties: Vec<rec::PropertyVerdict> = match outcome {
            Some(o) if trace_labels.len() == interp.events.len() => {
                taskgram_traces::realized::check_properties(
                    &scenario.program,
                    lang,
                    &trace_labels,
                    o,
                )
                .into_iter()
                .map(|v| rec::PropertyVerdict {
                    name: v.name,
                    formula: v.formula,
                    holds: v.holds,
                })
                .collect()
            }
            _ => Vec::new(),
        };
        let expectation = report::expectation(scenario, &interp.events, outcome, point.as_deref());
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
                _ => recording.error().map(String::from),
            },
            properties: properties.clone(),
        };
        let recording_error = recording.finish(recorder, &summary);
        RunReport {
            scenario: scenario.name.clone(),
            events: interp.events,
            end,
            outcome,
            point,
            member,
            defect: defect.as_ref().map(ToString::to_string),
            defect_detail: defect,
            expectation,
            properties,
            ticks: sim.tick(),
            sim_secs: sim.time_secs(),
            stats,
            recording_error,
        }
    }
}
