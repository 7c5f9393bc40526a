//! Outcome points: the distinct ways a program can end, and the point of a
//! given trace.
//!
//! - success: a successful trace whose last event is not a condition found false;
//! - `¬σ`: a successful trace that ends by skipping the conditional on `σ`;
//! - `¬I_t` / `¬G_T`: a failure, at the first failure event of the trace;
//! - `C_t`: a non-terminating trace, at the last servo started that never ended.

use crate::analysis::Facts;
use crate::lang::{Label, LabelKind, Language, Outcome};
use crate::machine::Machine;
use std::collections::BTreeSet;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutcomePoint {
    Success,
    /// Ended successfully by `¬σ`; the label is `¬σ`.
    CondFalse(Label),
    /// `¬I_t` of task `t`.
    InvariantBroken(u32),
    /// `¬G_T` of composite `T`.
    GoalFailed(u32),
    /// `C_t` of task `t` never ended.
    Nonterminating(u32),
}

impl OutcomePoint {
    pub fn outcome(self) -> Outcome {
        match self {
            OutcomePoint::Success | OutcomePoint::CondFalse(_) => Outcome::Success,
            OutcomePoint::InvariantBroken(_) | OutcomePoint::GoalFailed(_) => Outcome::Failure,
            OutcomePoint::Nonterminating(_) => Outcome::Nonterminating,
        }
    }

    /// The point as users write it: `success`, `¬σ`, `¬I_t`, `¬G_T`, `C_t`.
    pub fn name(self, lang: &Language) -> String {
        match self {
            OutcomePoint::Success => "success".into(),
            OutcomePoint::CondFalse(l) => lang.name(l).to_string(),
            OutcomePoint::InvariantBroken(t) => {
                lang.name(lang.tasks[t as usize].broken).to_string()
            }
            OutcomePoint::GoalFailed(t) => {
                lang.name(lang.tasks[t as usize].goal_failed).to_string()
            }
            OutcomePoint::Nonterminating(t) => lang.name(lang.tasks[t as usize].start).to_string(),
        }
    }

    /// Parse a point as written in a scenario's expectation.
    pub fn parse(lang: &Language, text: &str) -> Option<OutcomePoint> {
        let t = crate::lang::normalize_event(text);
        if t == "success" {
            return Some(OutcomePoint::Success);
        }
        let l = lang.label(&t)?;
        if lang.is_cond_false(l)
            && !matches!(
                lang.kind(l),
                LabelKind::InvariantBroken | LabelKind::GoalFailed
            )
        {
            return Some(OutcomePoint::CondFalse(l));
        }
        let task = lang.label_task(l)?;
        match lang.kind(l) {
            LabelKind::InvariantBroken => Some(OutcomePoint::InvariantBroken(task)),
            LabelKind::GoalFailed => Some(OutcomePoint::GoalFailed(task)),
            LabelKind::Start => Some(OutcomePoint::Nonterminating(task)),
            _ => None,
        }
    }

    /// The point of a member trace with the given outcome.
    pub fn of_trace(lang: &Language, events: &[Label], outcome: Outcome) -> OutcomePoint {
        match outcome {
            Outcome::Success => match events.last() {
                Some(l) if lang.is_cond_false(*l) => OutcomePoint::CondFalse(*l),
                _ => OutcomePoint::Success,
            },
            Outcome::Failure => {
                for l in events {
                    if let Some(t) = lang.label_task(*l) {
                        match lang.kind(*l) {
                            LabelKind::InvariantBroken => return OutcomePoint::InvariantBroken(t),
                            LabelKind::GoalFailed => return OutcomePoint::GoalFailed(t),
                            _ => {}
                        }
                    }
                }
                OutcomePoint::Success
            }
            Outcome::Nonterminating => {
                // Match ends to starts per task; the latest open start hangs.
                let mut open: Vec<Vec<usize>> = vec![Vec::new(); lang.tasks.len()];
                for (i, l) in events.iter().enumerate() {
                    let Some(t) = lang.label_task(*l) else {
                        continue;
                    };
                    match lang.kind(*l) {
                        LabelKind::Start => open[t as usize].push(i),
                        LabelKind::Goal | LabelKind::InvariantBroken | LabelKind::GoalFailed => {
                            open[t as usize].pop();
                        }
                        _ => {}
                    }
                }
                let last = open
                    .iter()
                    .enumerate()
                    .filter_map(|(t, v)| v.last().map(|i| (*i, t)))
                    .max();
                match last {
                    Some((_, t)) => OutcomePoint::Nonterminating(t as u32),
                    None => OutcomePoint::Success,
                }
            }
        }
    }
}

/// Every outcome point the program can reach, computed from the grammar
/// alone (no enumeration).
pub fn predicted_points(lang: &Language, facts: &Facts) -> Vec<OutcomePoint> {
    points_avoiding(lang, facts, &[])
}

/// The outcome points of the language in which the events marked in `dead` never
/// happen; `facts` must be [`crate::analysis::facts_avoiding`] of the same `dead`.
pub fn points_avoiding(lang: &Language, facts: &Facts, dead: &[bool]) -> Vec<OutcomePoint> {
    let is_dead = |l: Label| dead.get(l.0 as usize).copied().unwrap_or(false);
    let mut out = BTreeSet::new();
    if facts.main_productive
        && (facts.main_nullable || facts.main_last.iter().any(|l| !lang.is_cond_false(*l)))
    {
        out.insert(OutcomePoint::Success);
    }
    if facts.main_productive {
        for l in &facts.main_last {
            if lang.is_cond_false(*l) {
                out.insert(OutcomePoint::CondFalse(*l));
            }
        }
    }
    for (t, info) in lang.tasks.iter().enumerate() {
        if !facts.startable[t] {
            continue;
        }
        match info.composite {
            None => {
                if !is_dead(info.broken) {
                    out.insert(OutcomePoint::InvariantBroken(t as u32));
                }
                out.insert(OutcomePoint::Nonterminating(t as u32));
            }
            Some(start) => {
                if facts.productive[start as usize] && !is_dead(info.goal_failed) {
                    out.insert(OutcomePoint::GoalFailed(t as u32));
                }
                if !is_dead(info.broken) && grammar_can_run(lang, facts, start, &is_dead) {
                    out.insert(OutcomePoint::InvariantBroken(t as u32));
                }
            }
        }
    }
    out.into_iter().collect()
}

/// Whether a primitive servo can start inside the grammar rooted at `start`.
fn grammar_can_run(
    lang: &Language,
    facts: &Facts,
    start: u32,
    is_dead: &dyn Fn(Label) -> bool,
) -> bool {
    // A primitive servo inside, reachable from `start`: walk the live
    // reference graph restricted to that grammar's derivations.
    let mut seen = vec![false; lang.nts.len()];
    let mut stack = vec![start];
    let mut alts_seen = vec![false; lang.alts.len()];
    while let Some(nt) = stack.pop() {
        if std::mem::replace(&mut seen[nt as usize], true) {
            continue;
        }
        let mut alts: Vec<u32> = lang.nts[nt as usize].clone();
        while let Some(a) = alts.pop() {
            if std::mem::replace(&mut alts_seen[a as usize], true) {
                continue;
            }
            for e in &lang.alts[a as usize] {
                match e {
                    crate::lang::Elem::Servo(t) => match lang.tasks[*t as usize].composite {
                        None => return true,
                        Some(s) => stack.push(s),
                    },
                    crate::lang::Elem::Nt(n) => stack.push(*n),
                    crate::lang::Elem::Cond {
                        yes,
                        no,
                        body,
                        else_body,
                    } => {
                        if !is_dead(*yes) {
                            alts.push(*body);
                        }
                        if let Some(b) = else_body
                            && !is_dead(*no)
                        {
                            alts.push(*b);
                        }
                    }
                    crate::lang::Elem::Par(bs) => alts.extend(bs.iter().copied()),
                }
                // What comes after an element runs only when the element can succeed.
                let productive = match e {
                    crate::lang::Elem::Nt(n) => facts.productive[*n as usize],
                    crate::lang::Elem::Servo(t) => !is_dead(lang.tasks[*t as usize].goal),
                    _ => true,
                };
                if !productive {
                    break;
                }
            }
        }
    }
    false
}

/// The default bounds of [`shortest_examples`]: the longest example it looks
/// for, and the member prefixes it visits before giving up on a point. Large
/// enough for every bundled program; the work budget bounds the time.
pub const EXAMPLE_MAX_LEN: usize = 200;
pub const EXAMPLE_MAX_NODES: usize = 200_000;

/// The work the search for examples may do (units of [`Machine::with_budget`]): a few
/// seconds at most, after which the points not yet reached have no example.
pub const EXAMPLE_WORK_BUDGET: u64 = 10_000_000;

/// One shortest example trace per outcome point, found breadth-first over
/// the trie of member prefixes. Gives up on a point after `max_nodes`
/// prefixes, `max_len` events or [`EXAMPLE_WORK_BUDGET`]; the examples found
/// are shortest all the same, since every shorter prefix was searched first.
pub fn shortest_examples(
    lang: &Language,
    wanted: &[OutcomePoint],
    max_len: usize,
    max_nodes: usize,
) -> Vec<(OutcomePoint, Option<Vec<Label>>)> {
    let mut machine = Machine::with_budget(lang, EXAMPLE_WORK_BUDGET);
    let mut found: Vec<(OutcomePoint, Option<Vec<Label>>)> =
        wanted.iter().map(|p| (*p, None)).collect();
    let mut missing = found.len();
    let mut frontier: Vec<(Vec<Label>, Vec<u32>)> = vec![(Vec::new(), machine.initial())];
    let mut nodes = 0usize;
    let mut len = 0usize;
    while missing > 0 && !frontier.is_empty() && len <= max_len && nodes <= max_nodes {
        let mut next_frontier = Vec::new();
        for (word, confs) in &frontier {
            if machine.exhausted() {
                // The configurations of this level may be incomplete: an example found
                // from them could be a trace with the wrong outcome point.
                return found;
            }
            for c in confs {
                if let Some(o) = machine.accepts(*c) {
                    let p = OutcomePoint::of_trace(lang, word, o);
                    if let Some(slot) = found.iter_mut().find(|(q, w)| *q == p && w.is_none()) {
                        slot.1 = Some(word.clone());
                        missing -= 1;
                    }
                }
            }
            if missing == 0 {
                break;
            }
            let mut labels = Vec::new();
            for c in confs {
                machine.expected(*c, &mut labels);
            }
            labels.sort();
            labels.dedup();
            for l in labels {
                let mut succ = Vec::new();
                for c in confs {
                    machine.step(*c, l, &mut succ);
                }
                succ.sort_unstable();
                succ.dedup();
                if !succ.is_empty() {
                    let mut w = word.clone();
                    w.push(l);
                    next_frontier.push((w, succ));
                    nodes += 1;
                }
            }
            if nodes > max_nodes {
                break;
            }
        }
        frontier = next_frontier;
        len += 1;
    }
    found
}

/// An outcome point of the predicted language that cannot happen when the program runs:
/// every trace ending there needs an event that a constant predicate rules out (a task
/// whose invariant is `true` never gives `¬I_t`; one whose goal is `false` never `G_t`).
/// Coverage should not ask a suite to realize it.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpossiblePoint {
    pub point: OutcomePoint,
    /// Why, in words: ``the invariant of `P` is `true`, so `¬I_P` never happens``.
    pub reason: String,
}

/// An event that never happens, because the predicate deciding it is constant.
#[derive(Debug, Clone, PartialEq)]
pub struct DeadEvent {
    pub label: Label,
    /// ``the goal of `H` is `false` ``.
    pub reason: String,
    /// The constant predicate.
    pub span: taskgram_language::Span,
}

/// The value of a predicate that does not depend on the world: `true`, `not false`,
/// `x and false`...
pub fn constant(p: &taskgram_language::ast::Pred) -> Option<bool> {
    use taskgram_language::ast::Pred;
    match p {
        Pred::Const(b, _) => Some(*b),
        Pred::Not(x, _) => constant(x).map(|b| !b),
        Pred::And(a, b, _) => match (constant(a), constant(b)) {
            (Some(false), _) | (_, Some(false)) => Some(false),
            (Some(true), Some(true)) => Some(true),
            _ => None,
        },
        Pred::Or(a, b, _) => match (constant(a), constant(b)) {
            (Some(true), _) | (_, Some(true)) => Some(true),
            (Some(false), Some(false)) => Some(false),
            _ => None,
        },
        _ => None,
    }
}

/// The events of the language that constant predicates rule out: `¬I_t` of a task whose
/// invariant is constantly true, `G_t` of one whose goal is constantly false, `¬G_T` of a
/// composite whose goal is constantly true, `¬σ` / `σ` of a condition constantly true /
/// false. Conditions on `G_t` and `I_t` share these labels, and are ruled out with them.
pub fn dead_events(program: &taskgram_language::Program, lang: &Language) -> Vec<DeadEvent> {
    let mut out = Vec::new();
    let mut push = |name: String, reason: String, span| {
        if let Some(label) = lang.label(&name)
            && !out.iter().any(|d: &DeadEvent| d.label == label)
        {
            out.push(DeadEvent {
                label,
                reason,
                span,
            });
        }
    };
    for t in &program.tasks {
        if let Some(p) = &t.invariant
            && constant(p) == Some(true)
        {
            push(
                format!("¬I_{}", t.name),
                format!("the invariant of `{}` is `true`", t.name),
                p.span(),
            );
        }
        if let Some(p) = &t.goal {
            match constant(p) {
                Some(false) => push(
                    format!("G_{}", t.name),
                    format!("the goal of `{}` is `false`", t.name),
                    p.span(),
                ),
                Some(true) if t.is_composite() => push(
                    format!("¬G_{}", t.name),
                    format!("the goal of `{}` is `true`", t.name),
                    p.span(),
                ),
                _ => {}
            }
        }
    }
    for c in &program.conditions {
        if let Some(p) = &c.pred
            && let Some(v) = constant(p)
        {
            let (label, word) = if v {
                (format!("¬{}", c.name), "true")
            } else {
                (c.name.clone(), "false")
            };
            push(
                label,
                format!("condition `{}` is `{word}`", c.name),
                p.span(),
            );
        }
    }
    out
}

/// The outcome points among `points` that no run can reach, given the events that never
/// happen: the points of the language without those events are the possible ones.
pub fn impossible_points(
    lang: &Language,
    points: &[OutcomePoint],
    dead: &[DeadEvent],
) -> Vec<ImpossiblePoint> {
    if dead.is_empty() {
        return Vec::new();
    }
    let mask = |events: &[&DeadEvent]| {
        let mut m = vec![false; lang.label_count()];
        for d in events {
            m[d.label.0 as usize] = true;
        }
        m
    };
    let reachable = |events: &[&DeadEvent]| {
        let m = mask(events);
        let facts = crate::analysis::facts_avoiding(lang, &m);
        points_avoiding(lang, &facts, &m)
    };
    let all: Vec<&DeadEvent> = dead.iter().collect();
    let possible = reachable(&all);
    // Which events alone rule a point out: the reason to give.
    let alone: Vec<Vec<OutcomePoint>> = dead.iter().map(|d| reachable(&[d])).collect();
    points
        .iter()
        .filter(|p| !possible.contains(p))
        .map(|p| {
            let causes: Vec<&DeadEvent> = dead
                .iter()
                .zip(&alone)
                .filter(|(_, pts)| !pts.contains(p))
                .map(|(d, _)| d)
                .collect();
            let causes = if causes.is_empty() {
                all.clone()
            } else {
                causes
            };
            let reason = causes
                .iter()
                .map(|d| {
                    let event = lang.name(d.label);
                    if point_label(lang, *p) == Some(d.label) {
                        format!("{}, so `{event}` never happens", d.reason)
                    } else {
                        format!(
                            "every trace ending there passes `{event}`, which never happens ({})",
                            d.reason
                        )
                    }
                })
                .collect::<Vec<_>>()
                .join("; ");
            ImpossiblePoint { point: *p, reason }
        })
        .collect()
}

/// The event a point is named after, when it ends the trace: `¬I_t`, `¬G_T`, `¬σ`.
fn point_label(lang: &Language, p: OutcomePoint) -> Option<Label> {
    match p {
        OutcomePoint::InvariantBroken(t) => Some(lang.tasks[t as usize].broken),
        OutcomePoint::GoalFailed(t) => Some(lang.tasks[t as usize].goal_failed),
        OutcomePoint::CondFalse(l) => Some(l),
        OutcomePoint::Success | OutcomePoint::Nonterminating(_) => None,
    }
}
