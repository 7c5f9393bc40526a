//! The grammar interpreter (spec Section 4): leftmost derivation of the
//! main symbol; servos run until their goal or invariant decides; parallel
//! branches advance in the same ticks, in branch order; conditionals are
//! evaluated once (the else branch, if any, runs after `¬σ`); composite tasks
//! monitor their inherited invariant.
//!
//! The interpreter is a tree of processes (one per parallel branch), each a
//! stack of frames. Zero-time work (expanding nonterminals, starting
//! servos, evaluating conditions) happens in [`Interp::advance`]; per-tick
//! monitoring of goals and invariants in [`Interp::monitor`].

use crate::eval::{Decision, Env, PredState, Sensed, Verdict, eval};
use crate::servo::{Command, Servo};
use crate::vocab::{Plans, TaskPlan};
use taskgram_language::{Element, NtId, Program, TaskId, TaskKind};
use taskgram_record::EventKind;
use taskgram_sim::Sim;
use taskgram_sim::nalgebra::UnitQuaternion;

/// One event of the realized trace, with the simulated time and tick of its detection.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceEvent {
    /// As the trace language writes it: `C_P`, `G_P`, `¬I_P`, `¬G_T`, `σ`, `¬σ`.
    pub label: String,
    pub kind: EventKind,
    /// The task or condition.
    pub subject: String,
    pub tick: u64,
    pub time_secs: f64,
    /// Which predicate decided, with its margin, as a sentence.
    pub detail: String,
    /// For a goal, invariant or condition event: the sub-predicate that decided it.
    pub decided_by: Option<DecidedBy>,
}

/// The sub-predicate that decided a goal, invariant or condition event, and what it read:
/// `abs(fx) < 6` broke with `abs(fx)` = 6.24 N.
#[derive(Debug, Clone, PartialEq)]
pub struct DecidedBy {
    /// As the program writes it.
    pub predicate: String,
    /// Its own value (under a `not`, the opposite of the event's predicate).
    pub holds: bool,
    /// What it read, the value and its unit (`""`: none).
    pub reading: Option<(String, f64, &'static str)>,
    /// Its own margin, positive when it holds.
    pub margin: f64,
}

impl DecidedBy {
    fn of(d: &Decision<'_>) -> DecidedBy {
        DecidedBy {
            predicate: d.leaf.text.clone(),
            holds: d.holds,
            reading: d
                .leaf
                .reads
                .as_ref()
                .zip(d.reading)
                .map(|((what, unit), v)| (what.clone(), v, *unit)),
            margin: d.margin,
        }
    }

    /// `abs(fx) < 6 broke: abs(fx) = 6.24 N (margin -0.24)`; `broke` is the verb for a leaf
    /// that is false.
    pub fn describe(&self, broke: &str) -> String {
        let verb = if self.holds { "holds" } else { broke };
        let mut out = format!("{} {verb}", self.predicate);
        if let Some((what, v, unit)) = &self.reading {
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            out.push_str(&format!(": {what} = {}{unit}", short(*v)));
        }
        out.push_str(&format!(" (margin {})", short(self.margin)));
        out
    }
}

/// A number in at most four decimals, without trailing zeros: `6.24`, `-0.0001`, `12`.
fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// An event's detail and decision from a verdict: `prefix` then the deciding part.
fn decided(prefix: &str, v: &Verdict<'_>, broke: &str) -> (String, Option<DecidedBy>) {
    match v.decided_by.as_ref().map(DecidedBy::of) {
        Some(d) => (format!("{prefix}{}", d.describe(broke)), Some(d)),
        None => (format!("{prefix}margin {}", short(v.margin)), None),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Running,
    Succeeded,
    Failed,
}

#[derive(Debug)]
struct RunningServo {
    task: TaskId,
    servo: Servo,
    started_secs: f64,
    goal: PredState,
    invariant: PredState,
}

#[derive(Debug)]
enum Frame<'p> {
    /// The main symbol, before anything ran.
    Main,
    Rest {
        elems: &'p [Element],
        pos: usize,
    },
    Servo(Box<RunningServo>),
    Par(Vec<Proc<'p>>),
    /// Composite task: everything above this frame runs inside it.
    Composite {
        task: TaskId,
        started_secs: f64,
        goal: PredState,
        invariant: PredState,
    },
}

#[derive(Debug)]
struct Proc<'p> {
    stack: Vec<Frame<'p>>,
    status: Status,
}

impl<'p> Proc<'p> {
    fn new(elems: &'p [Element]) -> Proc<'p> {
        let mut stack = Vec::new();
        if !elems.is_empty() {
            stack.push(Frame::Rest { elems, pos: 0 });
        }
        Proc {
            stack,
            status: Status::Running,
        }
    }
}

/// A predicate sample for recording: (name, role, value, margin).
pub type Monitored = (String, taskgram_record::PredicateRole, bool, f64);

pub struct Interp<'p> {
    program: &'p Program,
    plans: &'p Plans,
    root: Proc<'p>,
    pub events: Vec<TraceEvent>,
}

impl std::fmt::Debug for Interp<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Interp")
            .field("events", &self.events.len())
            .finish()
    }
}

struct Ctx<'a> {
    sim: &'a Sim,
    sensed: &'a Sensed,
    events: &'a mut Vec<TraceEvent>,
}

impl<'a> Ctx<'a> {
    fn emit(&mut self, label: String, kind: EventKind, subject: &str, detail: String) {
        self.emit_decided(label, kind, subject, (detail, None));
    }

    fn emit_decided(
        &mut self,
        label: String,
        kind: EventKind,
        subject: &str,
        (detail, decided_by): (String, Option<DecidedBy>),
    ) {
        self.events.push(TraceEvent {
            label,
            kind,
            subject: subject.to_string(),
            tick: self.sensed.tick,
            time_secs: self.sensed.time_secs,
            detail,
            decided_by,
        });
    }

    /// What a predicate of a composite or a condition reads: world axes.
    fn env(&self, started_secs: f64) -> Env<'a> {
        self.env_in(started_secs, None)
    }

    /// What a servo's goal and invariant read: its task frame's axes (`None`: the world's).
    fn env_in(&self, started_secs: f64, axes: Option<UnitQuaternion<f64>>) -> Env<'a> {
        Env {
            sensed: self.sensed,
            sim: self.sim,
            started_secs,
            axes,
        }
    }

    /// The axes a task's predicates would read in if its servo started now.
    fn axes_at_start(&self, plan: &TaskPlan) -> Option<UnitQuaternion<f64>> {
        let strategy = plan.strategy.as_ref()?;
        Servo::start(strategy, self.sensed, self.sim).axes(self.sensed, self.sim)
    }
}

impl<'p> Interp<'p> {
    pub fn new(program: &'p Program, plans: &'p Plans) -> Interp<'p> {
        Interp {
            program,
            plans,
            root: Proc {
                stack: vec![Frame::Main],
                status: Status::Running,
            },
            events: Vec::new(),
        }
    }

    pub fn status(&self) -> Status {
        self.root.status
    }

    /// Do all zero-time work: expand, start servos, evaluate conditions,
    /// finish parallel strings and composites. Call once before the first
    /// tick, and after every [`Interp::monitor`].
    pub fn advance(&mut self, sim: &Sim, sensed: &Sensed) -> Status {
        let mut ctx = Ctx {
            sim,
            sensed,
            events: &mut self.events,
        };
        if self.root.status == Status::Running {
            self.root.status = advance(self.program, self.plans, &mut self.root, &mut ctx);
        }
        self.root.status
    }

    /// Check every running composite's invariant (outermost first), then
    /// every running servo's invariant and goal, in branch order.
    pub fn monitor(
        &mut self,
        sim: &Sim,
        sensed: &Sensed,
        samples: Option<&mut Vec<Monitored>>,
    ) -> Status {
        let mut ctx = Ctx {
            sim,
            sensed,
            events: &mut self.events,
        };
        if self.root.status == Status::Running {
            self.root.status = monitor(self.program, self.plans, &mut self.root, &mut ctx, samples);
        }
        self.root.status
    }

    /// Commands of every running servo, in branch order, with the task.
    pub fn commands(&self, sim: &Sim, sensed: &Sensed) -> Vec<(TaskId, Command)> {
        let mut out = Vec::new();
        self.commands_into(sim, sensed, &mut out);
        out
    }

    /// [`Interp::commands`] into `out`, in its own buffer (the 1 kHz loop's).
    pub fn commands_into(&self, sim: &Sim, sensed: &Sensed, out: &mut Vec<(TaskId, Command)>) {
        out.clear();
        collect_commands(&self.root, sim, sensed, out);
    }

    /// Running servos and composites with their start time and timeout:
    /// (task, started_secs, timeout_secs).
    pub fn running(&self) -> Vec<(TaskId, f64)> {
        let mut out = Vec::new();
        self.running_into(&mut out);
        out
    }

    /// [`Interp::running`] into `out`, in its own buffer.
    pub fn running_into(&self, out: &mut Vec<(TaskId, f64)>) {
        out.clear();
        collect_running(&self.root, out);
    }
}

/// The alternative to take for nonterminal `n`: the first whose first
/// servo is applicable now (its invariant holds); one that does not begin
/// with a servo is always applicable; if none is, the first.
fn choose<'p>(program: &'p Program, plans: &Plans, n: NtId, ctx: &Ctx<'_>) -> &'p [Element] {
    let alts = &program.nonterminal(n).alts;
    for alt in alts {
        match alt.elements.first() {
            Some(Element::Servo(t, _)) => {
                let plan = plans.task(*t);
                let inv = &plan.invariant;
                let env = ctx.env_in(ctx.sensed.time_secs, ctx.axes_at_start(plan));
                let ok = eval(inv, &env, &mut PredState::starting(inv, &env)).value;
                if ok {
                    return &alt.elements;
                }
            }
            _ => return &alt.elements,
        }
    }
    alts.first().map(|a| a.elements.as_slice()).unwrap_or(&[])
}

/// Keeps a predicate's verdict for the recording as `prefix` + the task's name (`I_P`,
/// `G_P`), when this tick's samples are kept at all.
fn record_sample(
    samples: Option<&mut Vec<Monitored>>,
    prefix: &str,
    task: &str,
    role: taskgram_record::PredicateRole,
    verdict: &Verdict<'_>,
) {
    if let Some(samples) = samples {
        samples.push((
            format!("{prefix}{task}"),
            role,
            verdict.value,
            verdict.margin,
        ));
    }
}

fn label(program: &Program, prefix: &str, t: TaskId) -> String {
    format!("{prefix}{}", program.task(t).name)
}

fn advance<'p>(
    program: &'p Program,
    plans: &'p Plans,
    proc: &mut Proc<'p>,
    ctx: &mut Ctx<'_>,
) -> Status {
    loop {
        let Some(top) = proc.stack.last_mut() else {
            return Status::Succeeded;
        };
        match top {
            Frame::Rest { elems, pos } => {
                let elems: &'p [Element] = elems;
                let e = &elems[*pos];
                *pos += 1;
                if *pos == elems.len() {
                    proc.stack.pop();
                }
                match e {
                    Element::Nonterminal(n, _) => {
                        let alt = choose(program, plans, *n, ctx);
                        if !alt.is_empty() {
                            proc.stack.push(Frame::Rest { elems: alt, pos: 0 });
                        }
                    }
                    Element::Servo(t, _) => {
                        if start_task(program, plans, proc, *t, ctx) == Status::Failed {
                            return Status::Failed;
                        }
                    }
                    Element::Conditional {
                        cond,
                        body,
                        else_body,
                        ..
                    } => {
                        let p = plans.condition(*cond);
                        let env = ctx.env(ctx.sensed.time_secs);
                        let verdict = eval(p, &env, &mut PredState::starting(p, &env));
                        let name = program.cond_name(*cond);
                        let detail = decided("", &verdict, "is false");
                        if verdict.value {
                            ctx.emit_decided(name.clone(), EventKind::ConditionTrue, &name, detail);
                            if !body.elements.is_empty() {
                                proc.stack.push(Frame::Rest {
                                    elems: &body.elements,
                                    pos: 0,
                                });
                            }
                        } else {
                            ctx.emit_decided(
                                format!("¬{name}"),
                                EventKind::ConditionFalse,
                                &name,
                                detail,
                            );
                            // `(σ <> β else γ)`: the else branch runs after `¬σ`.
                            if let Some(other) = else_body
                                && !other.elements.is_empty()
                            {
                                proc.stack.push(Frame::Rest {
                                    elems: &other.elements,
                                    pos: 0,
                                });
                            }
                        }
                    }
                    Element::Parallel(branches, _) => {
                        proc.stack.push(Frame::Par(
                            branches.iter().map(|b| Proc::new(&b.elements)).collect(),
                        ));
                    }
                }
            }
            Frame::Main => {
                proc.stack.pop();
                match program.main {
                    taskgram_language::Main::Grammar(g) => {
                        let alt = choose(program, plans, program.grammar(g).start, ctx);
                        if !alt.is_empty() {
                            proc.stack.push(Frame::Rest { elems: alt, pos: 0 });
                        }
                    }
                    taskgram_language::Main::Task(t) => {
                        if start_task(program, plans, proc, t, ctx) == Status::Failed {
                            return Status::Failed;
                        }
                    }
                }
            }
            Frame::Servo(_) => return Status::Running,
            Frame::Par(branches) => {
                for b in branches.iter_mut() {
                    if b.status == Status::Running {
                        b.status = advance(program, plans, b, ctx);
                    }
                }
                if branches.iter().any(|b| b.status == Status::Running) {
                    return Status::Running;
                }
                let failed = branches.iter().any(|b| b.status == Status::Failed);
                proc.stack.pop();
                if failed {
                    return Status::Failed;
                }
            }
            Frame::Composite {
                task,
                started_secs,
                goal,
                ..
            } => {
                let t = *task;
                let plan = plans.task(t);
                let verdict = eval(&plan.goal, &ctx.env(*started_secs), goal);
                let name = program.task(t).name.clone();
                if verdict.value {
                    ctx.emit_decided(
                        label(program, "G_", t),
                        EventKind::Goal,
                        &name,
                        decided("", &verdict, "is false"),
                    );
                    proc.stack.pop();
                } else {
                    ctx.emit_decided(
                        label(program, "¬G_", t),
                        EventKind::GoalFailed,
                        &name,
                        decided("grammar done, goal false: ", &verdict, "is false"),
                    );
                    return Status::Failed;
                }
            }
        }
    }
}

/// `C_t`: start a servo (checking at once whether its invariant is already
/// false or its goal already true) or a composite's grammar.
fn start_task<'p>(
    program: &'p Program,
    plans: &'p Plans,
    proc: &mut Proc<'p>,
    t: TaskId,
    ctx: &mut Ctx<'_>,
) -> Status {
    let task = program.task(t);
    let plan = plans.task(t);
    let now = ctx.sensed.time_secs;
    ctx.emit(
        label(program, "C_", t),
        EventKind::Start,
        &task.name,
        String::new(),
    );
    let env = ctx.env(now);
    if let TaskKind::Composite(g) = &task.kind {
        let goal = PredState::starting(&plan.goal, &env);
        let invariant = PredState::starting(&plan.invariant, &env);
        proc.stack.push(Frame::Composite {
            task: t,
            started_secs: now,
            goal,
            invariant,
        });
        let alt = choose(program, plans, program.grammar(*g).start, ctx);
        if !alt.is_empty() {
            proc.stack.push(Frame::Rest { elems: alt, pos: 0 });
        }
        return Status::Running;
    }
    // The servo is built first: its goal and invariant read in its task frame.
    let servo = plan
        .strategy
        .as_ref()
        .map(|strategy| Servo::start(strategy, ctx.sensed, ctx.sim));
    let axes = servo.as_ref().and_then(|s| s.axes(ctx.sensed, ctx.sim));
    let env = ctx.env_in(now, axes);
    let mut inv = PredState::starting(&plan.invariant, &env);
    let verdict = eval(&plan.invariant, &env, &mut inv);
    if !verdict.value {
        let detail = decided("invariant false at start: ", &verdict, "broke");
        ctx.emit_decided(
            label(program, "¬I_", t),
            EventKind::InvariantBroken,
            &task.name,
            detail,
        );
        return Status::Failed;
    }
    let mut goal = PredState::starting(&plan.goal, &env);
    let verdict = eval(&plan.goal, &env, &mut goal);
    if verdict.value {
        let detail = decided("goal already held at start: ", &verdict, "is false");
        ctx.emit_decided(label(program, "G_", t), EventKind::Goal, &task.name, detail);
        return Status::Running;
    }
    let Some(servo) = servo else {
        return Status::Failed;
    };
    proc.stack.push(Frame::Servo(Box::new(RunningServo {
        task: t,
        servo,
        started_secs: now,
        goal,
        invariant: inv,
    })));
    Status::Running
}

fn monitor<'p>(
    program: &'p Program,
    plans: &'p Plans,
    proc: &mut Proc<'p>,
    ctx: &mut Ctx<'_>,
    mut samples: Option<&mut Vec<Monitored>>,
) -> Status {
    use taskgram_record::PredicateRole;
    // Composites first, outermost first.
    for frame in proc.stack.iter_mut() {
        if let Frame::Composite {
            task,
            started_secs,
            invariant,
            ..
        } = frame
        {
            let t = *task;
            let plan = plans.task(t);
            let verdict = eval(&plan.invariant, &ctx.env(*started_secs), invariant);
            record_sample(
                samples.as_deref_mut(),
                "I_",
                &plan.name,
                PredicateRole::Invariant,
                &verdict,
            );
            if !verdict.value {
                let name = plan.name.clone();
                let detail = decided("inherited invariant: ", &verdict, "broke");
                ctx.emit_decided(
                    label(program, "¬I_", t),
                    EventKind::InvariantBroken,
                    &name,
                    detail,
                );
                return Status::Failed;
            }
        }
    }
    match proc.stack.last_mut() {
        Some(Frame::Servo(s)) => {
            let plan = plans.task(s.task);
            let env = ctx.env_in(s.started_secs, s.servo.axes(ctx.sensed, ctx.sim));
            let verdict = eval(&plan.invariant, &env, &mut s.invariant);
            record_sample(
                samples.as_deref_mut(),
                "I_",
                &plan.name,
                PredicateRole::Invariant,
                &verdict,
            );
            if !verdict.value {
                let detail = decided("", &verdict, "broke");
                ctx.emit_decided(
                    label(program, "¬I_", s.task),
                    EventKind::InvariantBroken,
                    &plan.name,
                    detail,
                );
                return Status::Failed;
            }
            let verdict = eval(&plan.goal, &env, &mut s.goal);
            record_sample(
                samples.as_deref_mut(),
                "G_",
                &plan.name,
                PredicateRole::Goal,
                &verdict,
            );
            if verdict.value {
                let detail = decided("", &verdict, "is false");
                ctx.emit_decided(
                    label(program, "G_", s.task),
                    EventKind::Goal,
                    &plan.name,
                    detail,
                );
                proc.stack.pop();
            }
            Status::Running
        }
        Some(Frame::Par(branches)) => {
            for b in branches.iter_mut() {
                if b.status == Status::Running {
                    b.status = monitor(program, plans, b, ctx, samples.as_deref_mut());
                }
            }
            Status::Running
        }
        _ => Status::Running,
    }
}

fn collect_commands(proc: &Proc<'_>, sim: &Sim, sensed: &Sensed, out: &mut Vec<(TaskId, Command)>) {
    if proc.status != Status::Running {
        return;
    }
    match proc.stack.last() {
        Some(Frame::Servo(s)) => out.push((s.task, s.servo.command(sensed, sim))),
        Some(Frame::Par(bs)) => {
            for b in bs {
                collect_commands(b, sim, sensed, out);
            }
        }
        _ => {}
    }
}

fn collect_running(proc: &Proc<'_>, out: &mut Vec<(TaskId, f64)>) {
    if proc.status != Status::Running {
        return;
    }
    for f in &proc.stack {
        match f {
            Frame::Composite {
                task, started_secs, ..
            } => out.push((*task, *started_secs)),
            Frame::Servo(s) => out.push((s.task, s.started_secs)),
            Frame::Par(bs) => {
                for b in bs {
                    collect_running(b, out);
                }
            }
            Frame::Rest { .. } | Frame::Main => {}
        }
    }
}
