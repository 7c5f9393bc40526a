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
                out.insert(OutcomePoint::InvariantBroken(t as u32));
                out.insert(OutcomePoint::Nonterminating(t as u32));
            }
            Some(start) => {
                if facts.productive[start as usize] {
                    out.insert(OutcomePoint::GoalFailed(t as u32));
                }
                if grammar_can_run(lang, facts, start) {
                    out.insert(OutcomePoint::InvariantBroken(t as u32));
                }
            }
        }
    }
    out.into_iter().collect()
}

/// Whether a primitive servo can start inside the grammar rooted at `start`.
fn grammar_can_run(lang: &Language, facts: &Facts, start: u32) -> bool {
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
                    crate::lang::Elem::Cond { body, .. } => alts.push(*body),
                    crate::lang::Elem::Par(bs) => alts.extend(bs.iter().copied()),
                }
                let productive = match e {
                    crate::lang::Elem::Nt(n) => facts.productive[*n as usize],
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
